//! The pose-by-pose guide of a live session, driven by the samples' own times (never the
//! wall clock, so that a stream replayed faster than real time is guided the same).
//!
//! Stillness is ς, the norm of the per-axis variances of the raw readings over the trailing
//! window, against k·ς_ref, with ς_ref the median ς over the initial rest (the detector's
//! measure, here trailing because the guide cannot look ahead). The initial rest is the first
//! pose. Then, pose by pose: turn (ς rises), settle (ς falls), hold still for the countdown;
//! motion during the hold restarts it. A held pose counts when the nearest of 26 directions
//! (6 faces, 12 edges, 8 corners of a cube around the sensor) that its specific force points
//! to is not covered yet, so the poses spread over the sphere.

use crate::detect::window::WindowSums;
use nalgebra::Vector3;
use serde::Serialize;
use std::collections::VecDeque;

/// Settings of the guide.
#[derive(Clone, Debug, PartialEq)]
pub struct GuideOptions {
    /// Length of the initial rest (s).
    pub init_s: f64,
    /// How long each pose is held (s), after the sensor has settled.
    pub hold_s: f64,
    /// The trailing window of ς (s).
    pub window_s: f64,
    /// Motion is ς above this many times ς_ref.
    pub k: f64,
    /// Poses wanted, the initial rest included (at most 26).
    pub poses: usize,
}

impl Default for GuideOptions {
    fn default() -> Self {
        GuideOptions {
            init_s: 5.0,
            hold_s: 3.0,
            window_s: 1.0,
            k: 4.0,
            poses: 24,
        }
    }
}

/// The most poses the guide can ask for: the 26 directions.
pub const MAX_POSES: usize = 26;

/// The initial rest is disturbed when some window's ς exceeds its median this many times.
const REST_SPREAD: f64 = 25.0;

/// Something the user should see.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum Event {
    /// Seconds left of the initial rest.
    Rest {
        /// Time of the sample (s).
        t: f64,
        /// Whole seconds left.
        remaining_s: u32,
    },
    /// The sensor moved during the initial rest: it starts again.
    RestMoved {
        /// Time of the sample (s).
        t: f64,
    },
    /// The noise at rest is known.
    Noise {
        /// Time of the sample (s).
        t: f64,
        /// ς_ref (raw units²).
        sigma_ref: f64,
        /// Standard deviation per axis (raw units).
        std: [f64; 3],
        /// The same relative to the reading's norm, in mg (1 g = the norm at rest).
        std_mg: [f64; 3],
    },
    /// Turn the sensor to one of the missing directions.
    Turn {
        /// Time of the sample (s).
        t: f64,
    },
    /// The sensor is turning.
    Moving {
        /// Time of the sample (s).
        t: f64,
    },
    /// The sensor is still: hold it so for the seconds left.
    Hold {
        /// Time of the sample (s).
        t: f64,
        /// Whole seconds left.
        remaining_s: u32,
    },
    /// The sensor moved before the hold was over: that pose does not count.
    Moved {
        /// Time of the sample (s).
        t: f64,
        /// Seconds it had been held.
        held_s: f64,
    },
    /// A pose in a direction that is covered already: it does not count.
    Repeated {
        /// Time of the sample (s).
        t: f64,
        /// The direction (e.g. "+x+y").
        direction: String,
    },
    /// A pose counts.
    Pose {
        /// Time of the sample (s).
        t: f64,
        /// Its number (1 is the initial rest).
        pose: usize,
        /// Poses wanted.
        of: usize,
        /// The direction its specific force points to, e.g. "+z" (z axis up).
        direction: String,
        /// The directions covered so far.
        covered: Vec<String>,
        /// The directions still missing.
        missing: Vec<String>,
    },
    /// Enough poses.
    Done {
        /// Time of the sample (s).
        t: f64,
        /// Poses held.
        poses: usize,
    },
}

/// The 26 directions and their names ("+x", "+x-y", "+x+y+z", …).
pub fn directions() -> Vec<(String, Vector3<f64>)> {
    let mut out = Vec::with_capacity(MAX_POSES);
    // Faces first, then edges, then corners: the order a person works through.
    for nonzero in 1..=3 {
        for i in [-1i32, 0, 1] {
            for j in [-1i32, 0, 1] {
                for k in [-1i32, 0, 1] {
                    let v = [i, j, k];
                    if v.iter().filter(|&&c| c != 0).count() != nonzero {
                        continue;
                    }
                    let name: String = v
                        .iter()
                        .zip(["x", "y", "z"])
                        .filter(|(c, _)| **c != 0)
                        .map(|(c, a)| format!("{}{a}", if *c > 0 { '+' } else { '-' }))
                        .collect();
                    let d = Vector3::new(f64::from(i), f64::from(j), f64::from(k)).normalize();
                    out.push((name, d));
                }
            }
        }
    }
    // Within a kind, positive before negative reads better.
    out.sort_by_key(|(n, _)| (n.len(), n.contains('-'), n.clone()));
    out
}

#[derive(Clone, Debug, PartialEq)]
enum State {
    Rest {
        start: f64,
    },
    Turn,
    Moving,
    Hold {
        start: f64,
        samples: Vec<Vector3<f64>>,
    },
    Done,
}

/// The guide of one session: feed it every sample, show what it returns.
#[derive(Clone, Debug)]
pub struct Guide {
    opts: GuideOptions,
    window: VecDeque<(f64, Vector3<f64>)>,
    /// The running sums of `window`: ς in O(1) a sample at any rate.
    sums: WindowSums,
    /// ς of every full window of the initial rest.
    rest_sigmas: Vec<f64>,
    rest_samples: Vec<Vector3<f64>>,
    sigma_ref: Option<f64>,
    state: State,
    last_second: Option<u32>,
    directions: Vec<(String, Vector3<f64>)>,
    covered: Vec<bool>,
    poses: usize,
}

impl Guide {
    /// A guide with `opts`.
    pub fn new(opts: GuideOptions) -> Guide {
        let directions = directions();
        Guide {
            covered: vec![false; directions.len()],
            directions,
            opts,
            window: VecDeque::new(),
            sums: WindowSums::default(),
            rest_sigmas: Vec::new(),
            rest_samples: Vec::new(),
            sigma_ref: None,
            state: State::Rest { start: f64::NAN },
            last_second: None,
            poses: 0,
        }
    }

    /// Poses counted so far.
    pub fn poses(&self) -> usize {
        self.poses
    }

    /// True once enough poses are held.
    pub fn is_done(&self) -> bool {
        self.state == State::Done
    }

    /// What the session is doing, in words, for a message when it stops early.
    pub fn doing(&self) -> &'static str {
        match self.state {
            State::Rest { .. } => "during the initial rest",
            State::Turn | State::Moving => "between poses",
            State::Hold { .. } => "in the middle of a pose",
            State::Done => "after the last pose",
        }
    }

    /// The names of the directions covered and missing.
    pub fn coverage(&self) -> (Vec<String>, Vec<String>) {
        let mut covered = Vec::new();
        let mut missing = Vec::new();
        for (k, (name, _)) in self.directions.iter().enumerate() {
            if self.covered[k] {
                covered.push(name.clone());
            } else {
                missing.push(name.clone());
            }
        }
        (covered, missing)
    }

    /// ς of the trailing window, None until it spans `window_s`.
    fn sigma(&self) -> Option<f64> {
        let (t0, t1) = (self.window.front()?.0, self.window.back()?.0);
        let n = self.window.len();
        if n < 3 || t1 - t0 < self.opts.window_s * (n as f64 - 1.0) / n as f64 {
            return None;
        }
        self.sums.sigma()
    }

    /// A countdown event when the whole second left changes.
    fn countdown(&mut self, t: f64, left: f64, rest: bool) -> Option<Event> {
        let remaining_s = left.max(0.0).ceil() as u32;
        if self.last_second == Some(remaining_s) {
            return None;
        }
        self.last_second = Some(remaining_s);
        Some(if rest {
            Event::Rest { t, remaining_s }
        } else {
            Event::Hold { t, remaining_s }
        })
    }

    /// Feeds the sample `accel` taken at time `t` (s); returns what to show.
    pub fn push(&mut self, t: f64, accel: Vector3<f64>) -> Vec<Event> {
        let mut events = Vec::new();
        self.window.push_back((t, accel));
        self.sums.push(&accel);
        while let Some((t0, old)) = self.window.front().copied()
            && t - t0 > self.opts.window_s
        {
            self.window.pop_front();
            self.sums.pop(&old);
        }
        if self.sums.stale() {
            self.sums = WindowSums::of(self.window.iter().map(|(_, x)| x));
        }
        let sigma = self.sigma();
        let moving = match (sigma, self.sigma_ref) {
            (Some(s), Some(r)) => s > self.opts.k * r,
            _ => false,
        };
        match std::mem::replace(&mut self.state, State::Done) {
            State::Rest { start } => {
                let start = if start.is_nan() { t } else { start };
                self.state = State::Rest { start };
                self.rest_samples.push(accel);
                if let Some(s) = sigma {
                    self.rest_sigmas.push(s);
                }
                let left = self.opts.init_s - (t - start);
                events.extend(self.countdown(t, left, true));
                if left <= 0.0 {
                    events.extend(self.finish_rest(t));
                }
            }
            State::Turn => {
                self.state = if moving {
                    events.push(Event::Moving { t });
                    State::Moving
                } else {
                    State::Turn
                };
            }
            State::Moving => {
                self.state = if !moving && sigma.is_some() {
                    self.last_second = None;
                    let left = self.opts.hold_s;
                    events.extend(self.countdown(t, left, false));
                    State::Hold {
                        start: t,
                        samples: vec![accel],
                    }
                } else {
                    State::Moving
                };
            }
            State::Hold { start, mut samples } => {
                if moving {
                    events.push(Event::Moved {
                        t,
                        held_s: t - start,
                    });
                    self.state = State::Moving;
                } else {
                    samples.push(accel);
                    let left = self.opts.hold_s - (t - start);
                    events.extend(self.countdown(t, left, false));
                    if left <= 0.0 {
                        let mean = samples.iter().sum::<Vector3<f64>>() / samples.len() as f64;
                        events.extend(self.accept(t, &mean));
                    } else {
                        self.state = State::Hold { start, samples };
                    }
                }
            }
            State::Done => {}
        }
        events
    }

    fn finish_rest(&mut self, t: f64) -> Vec<Event> {
        let mut sigmas = std::mem::take(&mut self.rest_sigmas);
        let samples = std::mem::take(&mut self.rest_samples);
        self.last_second = None;
        if sigmas.is_empty() || samples.len() < 3 {
            // The rest was shorter than one window: nothing to learn from; start again.
            self.state = State::Rest { start: f64::NAN };
            return vec![Event::RestMoved { t }];
        }
        sigmas.sort_by(f64::total_cmp);
        let median = sigmas[sigmas.len() / 2];
        let largest = sigmas[sigmas.len() - 1];
        if !(median > 0.0) || largest > REST_SPREAD * median {
            self.state = State::Rest { start: f64::NAN };
            return vec![Event::RestMoved { t }];
        }
        self.sigma_ref = Some(median);
        let (mean, se) = crate::detect::mean_and_se(&samples);
        let std = se * (samples.len() as f64).sqrt();
        let norm = mean.norm();
        let mut events = vec![Event::Noise {
            t,
            sigma_ref: median,
            std: [std.x, std.y, std.z],
            std_mg: [std.x, std.y, std.z].map(|s| s / norm * 1e3),
        }];
        events.extend(self.accept(t, &mean));
        events
    }

    /// A held pose with mean reading `mean`: counted when its direction is new.
    fn accept(&mut self, t: f64, mean: &Vector3<f64>) -> Vec<Event> {
        let d = mean.normalize();
        let (k, _) = self
            .directions
            .iter()
            .enumerate()
            .map(|(k, (_, v))| (k, v.dot(&d)))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .expect("26 directions");
        let direction = self.directions[k].0.clone();
        self.last_second = None;
        if self.covered[k] {
            self.state = State::Turn;
            return vec![Event::Repeated { t, direction }, Event::Turn { t }];
        }
        self.covered[k] = true;
        self.poses += 1;
        let (covered, missing) = self.coverage();
        let mut events = vec![Event::Pose {
            t,
            pose: self.poses,
            of: self.opts.poses,
            direction,
            covered,
            missing,
        }];
        if self.poses >= self.opts.poses {
            self.state = State::Done;
            events.push(Event::Done {
                t,
                poses: self.poses,
            });
        } else {
            self.state = State::Turn;
            events.push(Event::Turn { t });
        }
        events
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn twenty_six_named_directions_faces_first() {
        let d = directions();
        assert_eq!(d.len(), MAX_POSES);
        assert_eq!(d[0].0, "+x");
        assert_eq!(d[5].0, "-z");
        assert!(d[6].0.len() == 4 && d[25].0.len() == 6);
        for (_, v) in &d {
            assert!((v.norm() - 1.0).abs() < 1e-12);
        }
    }

    /// A noise-free rest, then a jolt during the hold, then a still pose: the guide counts
    /// the rest and the second pose, and reports the jolt.
    #[test]
    fn a_jolt_during_the_hold_is_reported_and_the_pose_is_held_again() {
        let opts = GuideOptions {
            poses: 2,
            ..GuideOptions::default()
        };
        let mut g = Guide::new(opts);
        let mut t = 0.0;
        let mut events = Vec::new();
        let mut feed = |g: &mut Guide, seconds: f64, f: &dyn Fn(f64) -> Vector3<f64>| {
            let end = t + seconds;
            while t < end {
                // A tiny deterministic dither as noise.
                let n = Vector3::new((t * 913.0).sin(), (t * 577.0).cos(), (t * 311.0).sin());
                events.extend(g.push(t, f(t) + n * 1e-3));
                t += 0.01;
            }
        };
        feed(&mut g, 6.0, &|_| Vector3::z());
        assert_eq!(g.poses(), 1);
        feed(&mut g, 2.0, &|t| {
            Vector3::new((t * 3.0).sin(), 0.0, (t * 3.0).cos())
        });
        feed(&mut g, 1.5, &|_| Vector3::x());
        feed(&mut g, 0.3, &|t| {
            Vector3::new(1.0, (t * 20.0).sin() * 0.3, 0.0)
        });
        feed(&mut g, 5.0, &|_| Vector3::x());
        assert!(
            events.iter().any(|e| matches!(e, Event::Moved { .. })),
            "{events:?}"
        );
        assert!(g.is_done(), "{events:?}");
        assert!(
            events
                .iter()
                .any(|e| matches!(e, Event::Pose { pose: 2, direction, .. } if direction == "+x"))
        );
    }
}
