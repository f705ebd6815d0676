//! Static intervals of a raw log (docs/logs.md).
//!
//! A sample is quiet when ς, the norm of the per-axis variances over a centred window
//! (default 1 s), is below k·ς_ref. ς_ref is the rest noise of the quietest part of the log
//! (or of the initial rest, `init_static_s`), which must be quiet in absolute terms
//! ([`stillness`]): a log that never rests is an error, not a log whose calmest stretch is
//! called static. With a gyroscope, a window whose mean rotation rate (less the rest bias) is
//! above [`stillness::GYRO_K`] rest-noise deviations is never quiet, and every interval found
//! must pass the absolute stillness test of [`stillness::check_static`] or it is dropped
//! (and reported). A run of quiet window centres
//! certifies every sample of those windows, so an interval spans the run widened by half a
//! window on each side; that puts its edges where the motion starts to show instead of half a
//! window inside.
//!
//! A gyroscope is the second static test at the edges of each run: the run is trimmed, by at
//! most one window at each end, while the gyroscope's ς is not below k times its reference
//! (its median ς over the initial rest, or over the samples the accelerometer finds quiet at
//! the smallest k). A turn shows in the angular rate at once but in the specific force only as
//! the angle grows, so the gyroscope sees where a turn starts; inside a rest it is not
//! trusted, because real gyroscope noise at rest is far less steady than the accelerometer's
//! (in the mpu9150 logs its variance differs 100× between rests, which would split or reject
//! good rests). Intervals shorter than `min_interval_s` are dropped; intervals with an axis
//! stuck at full scale are dropped with a warning.
//!
//! Brief pauses: where the main window found nothing, a window of the shortest rest
//! ([`MIN_REST_S`], or `min_rest_s`) looks again, by default only when the main window finds
//! fewer than [`BRIEF_BELOW`] distinct orientations. Back-to-back intervals at the same
//! orientation within their noise are one rest, merged (`Detector::keep`).
//! [`choose::calibrate_log`] tries k = 2, 3, …, 10 and keeps the one whose intervals cover the
//! most axis directions, then the smallest normalized cost Σδ²/(m − p).

pub mod choose;
pub mod stillness;
pub mod window;

pub use choose::{KTrial, LogCalibration, calibrate_log, calibrate_log_auto};

use crate::error::{Error, Result};
use crate::io::log::{Log, median_step};
use crate::positions::{Position, Positions, same_orientation};
use nalgebra::Vector3;
use std::cell::RefCell;
use std::collections::HashMap;
use std::ops::Range;
use stillness::{RestNoise, StillnessOptions, check_static_at, rest_noise};
use window::WindowSums;

/// The smallest ς reference, relative to (1 g)²: sixteen f32 epsilons, the rounding of the
/// f32 activity series.
const ROUNDING_FLOOR: f64 = 16.0 * f32::EPSILON as f64;

/// The default shortest rest (s): measured on simulated hand-held logs (docs/logs.md), 0.25 s
/// pauses are found and calibrate within their noise; shorter ones are too few samples for
/// the stillness tests to tell a pause from the slow middle of a turn.
pub const MIN_REST_S: f64 = 0.25;

/// Brief pauses are looked for by default when the main window finds fewer distinct
/// orientations than this at every k: what gauge9 needs with `--model auto`.
pub const BRIEF_BELOW: usize = 12;

/// Settings of the detector.
#[derive(Clone, Debug, PartialEq)]
pub struct DetectOptions {
    /// Length of the centred window over which ς is computed (s).
    pub window_s: f64,
    /// Shortest static interval kept (s).
    pub min_interval_s: f64,
    /// Shortest rest looked for (s): where the window finds no rest, a window this long looks
    /// again for brief pauses of at least this length (none when it is not shorter than
    /// `window_s`). None: [`MIN_REST_S`], and only when the main window finds fewer than
    /// [`BRIEF_BELOW`] distinct orientations at every k (long rests give the gyroscope's fit
    /// better attitudes than brief pauses, so brief pauses are looked for when the log needs
    /// them).
    pub min_rest_s: Option<f64>,
    /// Length of the initial rest (s) whose noise is the reference; None: the quietest part
    /// of the log.
    pub init_static_s: Option<f64>,
    /// The threshold factors k to try.
    pub ks: Vec<f64>,
    /// The absolute stillness limits.
    pub stillness: StillnessOptions,
}

impl Default for DetectOptions {
    fn default() -> Self {
        DetectOptions {
            window_s: 1.0,
            min_interval_s: 1.0,
            min_rest_s: None,
            init_static_s: None,
            ks: (2..=10).map(f64::from).collect(),
            stillness: StillnessOptions::default(),
        }
    }
}

/// One static interval: samples `start..end` of the log. A rest split by a brief disturbance
/// is one interval spanning its pieces, with the mean and standard error of their samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    /// First sample.
    pub start: usize,
    /// One past the last sample.
    pub end: usize,
    /// Time of the first sample (s).
    pub t_start: f64,
    /// Time of the last sample plus one sample step (s), so that t_end − t_start is the
    /// interval's length.
    pub t_end: f64,
    /// Mean raw reading over the whole interval (sensor units).
    pub mean: Vector3<f64>,
    /// Standard error of that mean per axis (sensor units): sample standard deviation / √n.
    pub se: Vector3<f64>,
}

impl Interval {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.end - self.start
    }

    /// True for an empty interval (never produced by the detector).
    pub fn is_empty(&self) -> bool {
        self.end == self.start
    }

    /// Length (s).
    pub fn duration(&self) -> f64 {
        self.t_end - self.t_start
    }
}

/// The mean of `samples` (zero for none), as [`mean_and_se`] gives it, without the second pass
/// over the samples its standard error takes.
pub fn mean(samples: &[Vector3<f64>]) -> Vector3<f64> {
    if samples.is_empty() {
        return Vector3::zeros();
    }
    samples.iter().sum::<Vector3<f64>>() / samples.len() as f64
}

/// The mean of `samples` and the standard error of that mean per axis (sample standard
/// deviation over √n; zero for fewer than two samples).
pub fn mean_and_se(samples: &[Vector3<f64>]) -> (Vector3<f64>, Vector3<f64>) {
    mean_and_se_of(samples.iter())
}

/// [`mean_and_se`] of samples that need not lie side by side (several ranges of a log, read
/// twice in order instead of copied: a rest can be the whole of a long log), bit for bit.
pub fn mean_and_se_of<'a>(
    samples: impl Iterator<Item = &'a Vector3<f64>> + Clone,
) -> (Vector3<f64>, Vector3<f64>) {
    let count = samples.clone().count();
    if count == 0 {
        return (Vector3::zeros(), Vector3::zeros());
    }
    let n = count as f64;
    let mean = samples.clone().sum::<Vector3<f64>>() / n;
    if count < 2 {
        return (mean, Vector3::zeros());
    }
    let ss: Vector3<f64> = samples.map(|s| (s - mean).component_mul(&(s - mean))).sum();
    (mean, (ss / ((n - 1.0) * n)).map(f64::sqrt))
}

/// Positions (mean and standard error, no known orientation) from intervals.
pub fn positions_of(intervals: &[Interval]) -> Positions {
    Positions {
        items: intervals
            .iter()
            .map(|i| Position {
                n: i.mean,
                se: Some(i.se),
                known: None,
            })
            .collect(),
    }
}

/// ς of one sensor over the log: computed once, thresholded for every k.
#[derive(Clone, Debug)]
struct Activity {
    /// ς at each window centre; +∞ where the window does not fit in the log, spans a gap, or
    /// (for the accelerometer) the gyroscope turns. f32: a threshold needs no more, and it
    /// halves the detector's memory on long logs.
    sigma: Vec<f32>,
    /// ς_ref.
    reference: f64,
}

/// Calls `each(i, sums)` for every window of 2·half + 1 samples centred on a sample i that
/// does not span a gap, with the window's running sums ([`window::WindowSums`]): O(n) whatever
/// the window, and no memory per sample.
fn sliding(
    samples: &[Vector3<f64>],
    half: usize,
    gaps: &[usize],
    mut each: impl FnMut(usize, &WindowSums),
) {
    let n = samples.len();
    if n < 2 * half + 1 {
        return;
    }
    let mut sums = WindowSums::of(&samples[..2 * half + 1]);
    let mut next_gap = 0;
    for i in half..n - half {
        let (lo, hi) = (i - half, i + half + 1);
        if i > half {
            sums.pop(&samples[lo - 1]);
            sums.push(&samples[hi - 1]);
            if sums.stale() {
                sums = WindowSums::of(&samples[lo..hi]);
            }
        }
        // A gap lies between samples g − 1 and g; the window lo..hi spans it if lo < g < hi.
        while next_gap < gaps.len() && gaps[next_gap] <= lo {
            next_gap += 1;
        }
        if next_gap < gaps.len() && gaps[next_gap] < hi {
            continue;
        }
        each(i, &sums);
    }
}

/// ς (norm of the per-axis variances over the window of 2·half + 1 samples centred on each
/// sample); +∞ where there is no such window.
fn activity_series(samples: &[Vector3<f64>], half: usize, gaps: &[usize]) -> Vec<f32> {
    let mut sigma = vec![f32::INFINITY; samples.len()];
    sliding(samples, half, gaps, |i, sums| sigma[i] = window_sigma(sums));
    sigma
}

/// ς of a window, in f32.
fn window_sigma(sums: &WindowSums) -> f32 {
    sums.sigma().unwrap_or(f64::INFINITY) as f32
}

/// A sensor's activity, one byte a sample: its ς is not kept, only how many of the thresholds
/// k·ς_ref (k of the detector's ascending list) it reaches, which is all the detector asks of
/// it and a quarter of the memory of an f32 ς (the gyroscope's, and the accelerometer's over
/// the short window).
#[derive(Clone, Debug)]
struct Levels {
    /// Per sample, the number of thresholds its ς is at or above (the list's length where
    /// there is no window).
    level: Vec<u8>,
    /// The threshold factors, ascending.
    ks: Vec<f64>,
    /// ς_ref.
    reference: f64,
}

impl Levels {
    fn new(
        gyro: &[Vector3<f64>],
        half: usize,
        gaps: &[usize],
        ks: &[f64],
        reference: f64,
    ) -> Result<Levels> {
        let mut ks = ks.to_vec();
        ks.sort_by(f64::total_cmp);
        let none = u8::try_from(ks.len()).map_err(|_| {
            Error::Data("the detector takes at most 255 threshold factors k".into())
        })?;
        let mut level = vec![none; gyro.len()];
        sliding(gyro, half, gaps, |i, sums| {
            let sigma = f64::from(window_sigma(sums));
            level[i] = ks.iter().take_while(|&&k| sigma >= k * reference).count() as u8;
        });
        Ok(Levels {
            level,
            ks,
            reference,
        })
    }

    /// Whether sample `i` is quiet at threshold factor `k`: its ς below k·ς_ref, exactly so
    /// for the k of the list; another k counts as the largest of the list below it.
    fn quiet(&self, i: usize, k: f64) -> bool {
        self.ks
            .iter()
            .rposition(|&x| x <= k)
            .is_some_and(|j| usize::from(self.level[i]) <= j)
    }
}

/// Whether the mean rotation rate of a gyroscope window (`sums`), less the rest bias, is above
/// `limit` rest-noise deviations on some axis: a turn, not quiet at any k.
fn turning(sums: &WindowSums, bias: &Vector3<f64>, sd: &Vector3<f64>, limit: f64) -> bool {
    let mean = sums.mean().unwrap_or(*bias);
    (0..3).any(|a| (mean[a] - bias[a]).abs() > limit * sd[a].max(f64::MIN_POSITIVE))
}

/// What the detector's passes over a log share: the log, its gaps (indices of the samples
/// after one), the main window's half length (samples), the options and the rest noise.
struct Passes<'a> {
    log: &'a Log,
    gaps: &'a [usize],
    half: usize,
    opts: &'a DetectOptions,
    rest: &'a RestNoise,
}

impl Passes<'_> {
    /// The gyroscope's levels over the main window, when the log has one: its ς reference is
    /// the rest noise's, or without a given initial rest the median ς over every sample quiet
    /// in the accelerometer's `accel` (the gyroscope's noise varies between rests far more
    /// than the accelerometer's).
    fn gyro_levels(&self, accel: &Activity) -> Result<Option<Levels>> {
        let (Some(g), Some(_), Some(sd)) =
            (&self.log.gyro, &self.rest.gyro_bias, &self.rest.gyro_sd)
        else {
            return Ok(None);
        };
        let mut reference = sd.component_mul(sd).norm().max(f64::MIN_POSITIVE);
        if self.opts.init_static_s.is_none() {
            let k_min = self.opts.ks.iter().copied().fold(f64::INFINITY, f64::min);
            // At most a million samples of it: the median needs no more, and a long log then
            // costs no memory per sample here.
            let stride = (self.log.len() / 1_000_000).max(1);
            let mut rests: Vec<f32> = Vec::new();
            sliding(g, self.half, self.gaps, |i, sums| {
                if i.is_multiple_of(stride) && f64::from(accel.sigma[i]) < k_min * accel.reference {
                    rests.push(window_sigma(sums));
                }
            });
            if let Some(r) = quantile(rests, 0.5).filter(|r| *r > 0.0) {
                reference = r;
            }
        }
        Ok(Some(Levels::new(
            g,
            self.half,
            self.gaps,
            &self.opts.ks,
            reference,
        )?))
    }

    /// The accelerometer's levels over the window of the shortest rest `min_rest` (s) at the
    /// median step `dt`, when that window is shorter than the main one; a window the
    /// gyroscope sees turning (beyond its finite GYRO_K limit) is quiet at no k.
    fn short_levels(&self, reference: f64, dt: f64, min_rest: f64) -> Result<Option<Short>> {
        let short_half = ((min_rest / dt / 2.0).round() as usize).max(1);
        if short_half >= self.half {
            return Ok(None);
        }
        let (log, opts) = (self.log, self.opts);
        let mut levels = Levels::new(&log.accel, short_half, self.gaps, &opts.ks, reference)?;
        if let (Some(g), Some(bias), Some(sd)) =
            (&log.gyro, &self.rest.gyro_bias, &self.rest.gyro_sd)
            && opts.stillness.gyro_k.is_finite()
        {
            let none = levels.ks.len() as u8;
            sliding(g, short_half, self.gaps, |i, sums| {
                if turning(sums, bias, sd, opts.stillness.gyro_k) {
                    levels.level[i] = none;
                }
            });
        }
        Ok(Some(Short {
            levels,
            half: short_half,
            min_samples: ((min_rest / dt).round() as usize).max(4),
        }))
    }
}

/// The second look for brief pauses: the accelerometer's activity over a window of the
/// shortest rest (and no turn in it), searched only where the main window found nothing.
#[derive(Clone, Debug)]
struct Short {
    levels: Levels,
    /// Half the short window, in samples.
    half: usize,
    /// Shortest pause kept (samples).
    min_samples: usize,
}

/// The q-quantile (0..1) of the finite values of `values`, None when there are none.
fn quantile(mut v: Vec<f32>, q: f64) -> Option<f64> {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return None;
    }
    let k = ((v.len() - 1) as f64 * q).round() as usize;
    Some(f64::from(*v.select_nth_unstable_by(k, f32::total_cmp).1))
}

/// Everything about a log that does not depend on k: its ς series and references, the gaps,
/// the saturation levels.
#[derive(Clone, Debug)]
pub struct Detector<'a> {
    log: &'a Log,
    t: &'a [f64],
    half: usize,
    min_samples: usize,
    accel: Activity,
    gyro: Option<Levels>,
    /// The brief pauses' window, when it is shorter than the main one.
    short: Option<Short>,
    /// Per axis, the log's (min, max) when a static stretch sits on it (a stuck axis).
    extremes: [(f64, f64); 3],
    /// Things the user should know about the log itself (gaps).
    pub warnings: Vec<String>,
    rest: RestNoise,
    stillness: StillnessOptions,
    /// The window's length (s).
    window_s: f64,
    /// The verdict on every stretch judged so far, by its samples.
    verdicts: RefCell<HashMap<(usize, usize, usize), Verdict>>,
}

/// The samples of one kept interval (several stretches when pieces were merged), and whether
/// the short window found it.
#[derive(Clone, Debug)]
struct Piece {
    ranges: Vec<Range<usize>>,
    short: bool,
}

/// What the detector makes of one candidate stretch of samples.
#[derive(Clone, Debug)]
enum Verdict {
    Kept(Interval),
    Stuck(Interval, usize),
    Moving(Interval, String),
}

/// What the detector found at one threshold factor.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Detection {
    /// The static intervals, in time order.
    pub kept: Vec<Interval>,
    /// Intervals dropped because an axis is stuck at full scale, with the axis.
    pub stuck: Vec<(Interval, usize)>,
    /// Intervals dropped because they fail the absolute stillness test, with why.
    pub moving: Vec<(Interval, String)>,
}

/// Gaps: steps longer than this many median steps. Real loggers jitter by tens of percent;
/// three steps means samples were lost.
const GAP_STEPS: f64 = 3.0;

/// An interval is stuck on an axis when at least half of its samples sit exactly on that
/// axis's extreme over the whole log. A quiet pose reaches the log's extreme in noise tails at
/// most (hand turns overshoot 1 g), even on coarsely quantized data, while clipping a pose
/// one noise σ beyond full scale already puts 84 % of its samples there.
const STUCK_SHARE: f64 = 0.5;

/// Samples per block of the edge refinement, and how many of the block mean's standard errors
/// mark motion: 4 standard errors is crossed by noise alone about once in 10⁴ blocks per axis,
/// and a 5-sample block (50 ms at 100 Hz) reacts within a few samples.
const EDGE_BLOCK: usize = 5;
const EDGE_SE: f64 = 4.0;

impl<'a> Detector<'a> {
    /// Prepares the detection of `log` with `opts` (everything but k).
    pub fn new(log: &'a Log, opts: &DetectOptions) -> Result<Detector<'a>> {
        let t = log.times()?;
        let n = log.len();
        if n < 3 {
            return Err(Error::Data(format!(
                "{}: {n} samples are too few for a log",
                log.file
            )));
        }
        if !(opts.window_s > 0.0) || !(opts.min_interval_s >= 0.0) {
            return Err(Error::Data(
                "the detector's window and minimum interval must be positive".into(),
            ));
        }
        let dt = median_step(t);
        let half = ((opts.window_s / dt / 2.0).round() as usize).max(1);
        let duration = t[n - 1] - t[0] + dt;
        if n < 2 * half + 1 {
            return Err(Error::Data(format!(
                "{}: the log lasts {duration:.3} s ({n} samples), shorter than one detector \
                 window of {} s: record rests of several seconds between the turns",
                log.file, opts.window_s
            )));
        }
        let mut warnings = Vec::new();
        let gaps: Vec<usize> = (1..n)
            .filter(|&j| t[j] - t[j - 1] > GAP_STEPS * dt)
            .collect();
        for &g in gaps.iter().take(5) {
            warnings.push(format!(
                "{}:{}: time gap of {:.3} s (median step {:.4} s): no static interval spans it",
                log.file,
                log.lines.get(g),
                t[g] - t[g - 1],
                dt
            ));
        }
        if gaps.len() > 5 {
            warnings.push(format!("{}: {} time gaps in all", log.file, gaps.len()));
        }
        // The rest noise: of the initial rest when the user gives one, else of the quietest
        // part of the log; either must be quiet in g (a log that never rests is refused here).
        let initial = match opts.init_static_s {
            Some(rest) if rest > duration => {
                return Err(Error::Data(format!(
                    "{}: --init-static {rest} s is longer than the log ({duration:.2} s)",
                    log.file
                )));
            }
            Some(rest) => Some(0..(0..n).take_while(|&i| t[i] - t[0] < rest).count()),
            None => None,
        };
        let rest = rest_noise(log, initial, &opts.stillness)?;
        let mut accel = Activity {
            sigma: activity_series(&log.accel, half, &gaps),
            // Noise-free data has no rest noise, but ς is kept in f32 and its rounding in a
            // rest reaches a few f32 epsilons of (1 g)²: below that floor, rounding would be
            // taken for motion and the rests lost.
            reference: rest
                .accel_sd
                .component_mul(&rest.accel_sd)
                .norm()
                .max(ROUNDING_FLOOR * rest.one_g * rest.one_g),
        };
        // A window that turns faster than GYRO_K rest deviations is not quiet at any k. An
        // infinite limit (the pipeline's accelerometer detection, which leaves that test to
        // the gyroscope's fit) marks none: the pass over the log is skipped.
        if let (Some(g), Some(bias), Some(sd)) = (&log.gyro, &rest.gyro_bias, &rest.gyro_sd)
            && opts.stillness.gyro_k.is_finite()
        {
            sliding(g, half, &gaps, |i, sums| {
                if turning(sums, bias, sd, opts.stillness.gyro_k) {
                    accel.sigma[i] = f32::INFINITY;
                }
            });
        }
        let min_rest = opts.min_rest_s.unwrap_or(MIN_REST_S);
        if !(min_rest > 0.0) {
            return Err(Error::Data(format!(
                "the shortest rest must be a positive number of seconds, not {min_rest}"
            )));
        }
        // The gyroscope's levels and the short window's are independent passes over the log:
        // on two cores at once.
        let passes = Passes {
            log,
            gaps: &gaps,
            half,
            opts,
            rest: &rest,
        };
        let (gyro, short) = rayon::join(
            || passes.gyro_levels(&accel),
            || passes.short_levels(accel.reference, dt, min_rest),
        );
        let (gyro, short) = (gyro?, short?);
        let mut extremes = [(0.0, 0.0); 3];
        for (axis, e) in extremes.iter_mut().enumerate() {
            *e = log
                .accel
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), a| {
                    (lo.min(a[axis]), hi.max(a[axis]))
                });
        }
        let mut detector = Detector {
            log,
            t,
            half,
            min_samples: (opts.min_interval_s / dt).round() as usize,
            accel,
            gyro,
            short,
            extremes,
            warnings,
            rest,
            stillness: opts.stillness.clone(),
            window_s: (2 * half + 1) as f64 * dt,
            verdicts: RefCell::default(),
        };
        if opts.min_rest_s.is_none() && detector.short.is_some() {
            let short = detector.short.take();
            let found = opts
                .ks
                .iter()
                .map(|&k| positions_of(&detector.detect(k).kept).distinct_orientations())
                .max()
                .unwrap_or(0);
            if found < BRIEF_BELOW {
                detector.warnings.push(format!(
                    "{}: the {:.2} s window finds at most {found} distinct orientations: looking \
                     for pauses down to {min_rest} s too (--min-rest)",
                    log.file, detector.window_s
                ));
                detector.short = short;
            }
        }
        Ok(detector)
    }

    /// The rest noise the detector judges stillness by.
    pub fn rest(&self) -> &RestNoise {
        &self.rest
    }

    /// ς_ref of the accelerometer (sensor units²).
    pub fn reference(&self) -> f64 {
        self.accel.reference
    }

    /// ς_ref of the gyroscope (its units²), when the log has one.
    pub fn gyro_reference(&self) -> Option<f64> {
        self.gyro.as_ref().map(|g| g.reference)
    }

    /// Half the window, in samples.
    pub fn half_window(&self) -> usize {
        self.half
    }

    fn quiet(&self, i: usize, k: f64) -> bool {
        f64::from(self.accel.sigma[i]) < k * self.accel.reference
    }

    fn gyro_quiet(&self, i: usize, k: f64) -> bool {
        self.gyro.as_ref().is_none_or(|g| g.quiet(i, k))
    }

    /// Trims the run of centres a..b while the gyroscope is not quiet, by at most one window
    /// at each end.
    fn trim(&self, a: usize, b: usize, k: f64) -> (usize, usize) {
        let limit = 2 * self.half + 1;
        let (mut a, mut b) = (a, b);
        let a_max = (a + limit).min(b);
        while a < a_max && !self.gyro_quiet(a, k) {
            a += 1;
        }
        let b_min = b.saturating_sub(limit).max(a);
        while b > b_min && !self.gyro_quiet(b - 1, k) {
            b -= 1;
        }
        (a, b)
    }

    /// The static intervals at threshold factor `k`, split into those kept and those dropped
    /// because an axis is stuck at full scale (with the axis); see [`Detector::detect`] for
    /// those dropped as not still.
    pub fn intervals(&self, k: f64) -> (Vec<Interval>, Vec<(Interval, usize)>) {
        let d = self.detect(k);
        (d.kept, d.stuck)
    }

    /// Everything the detector finds at threshold factor `k`.
    pub fn detect(&self, k: f64) -> Detection {
        let n = self.log.len();
        let mut runs: Vec<(usize, usize)> = Vec::new();
        let mut i = 0;
        while i < n {
            if !self.quiet(i, k) {
                i += 1;
                continue;
            }
            let a = i;
            while i < n && self.quiet(i, k) {
                i += 1;
            }
            let (a, b) = self.trim(a, i, k);
            if b > a {
                runs.push((a, b));
            }
        }
        let mut found = Detection::default();
        let mut candidates: Vec<(Interval, bool)> = Vec::new();
        // The stretches the main window judged: the short one looks only outside them.
        let mut judged: Vec<(usize, usize)> = Vec::with_capacity(runs.len());
        for (r, &(a, b)) in runs.iter().enumerate() {
            // Widen by half a window, but never past the middle of the gap to a neighbour:
            // two runs that close are two poses a short jolt apart.
            let lo_limit = if r > 0 {
                (runs[r - 1].1 + a).div_ceil(2)
            } else {
                0
            };
            let hi_limit = runs.get(r + 1).map_or(n, |next| (b + next.0) / 2);
            let start = a.saturating_sub(self.half).max(lo_limit);
            let end = (b + self.half).min(hi_limit).min(n);
            let (lo, hi) = (start, end);
            let (start, end) = self.refine(start, end, a, b);
            if self.judge(start, end, false, &mut found, &mut candidates) {
                judged.push((lo, hi));
            }
        }
        if let Some(short) = &self.short {
            self.detect_short(short, k, &judged, &mut found, &mut candidates);
        }
        candidates.sort_by_key(|(iv, _)| iv.start);
        let mut pieces = Vec::new();
        for (iv, short) in candidates {
            self.keep(&mut found.kept, &mut pieces, iv, short);
        }
        found
    }

    /// The verdict on samples `start..end`, judged once for every k: a kept interval goes to
    /// `candidates` (with `short`: found by the short window), a stuck one to `found`, and one
    /// that moves to `found` unless `short` (brief candidates that move are the slow parts of
    /// turns, not rests the user made). False when the stretch is too short to judge.
    fn judge(
        &self,
        start: usize,
        end: usize,
        short: bool,
        found: &mut Detection,
        candidates: &mut Vec<(Interval, bool)>,
    ) -> bool {
        let min_samples = match (&self.short, short) {
            (Some(s), true) => s.min_samples,
            _ => self.min_samples,
        };
        if end - start < min_samples.max(2) {
            return false;
        }
        let verdict = self
            .verdicts
            .borrow_mut()
            .entry((start, end, min_samples))
            .or_insert_with(|| self.verdict(start, end, min_samples))
            .clone();
        match verdict {
            Verdict::Kept(i) => candidates.push((i, short)),
            Verdict::Stuck(i, axis) => found.stuck.push((i, axis)),
            Verdict::Moving(i, why) if !short => found.moving.push((i, why)),
            Verdict::Moving(..) => {}
        }
        true
    }

    /// Brief pauses at threshold factor `k`: runs of centres quiet over the short window,
    /// outside the stretches `judged` by the main one (in time order), widened by half the
    /// short window without entering them.
    fn detect_short(
        &self,
        short: &Short,
        k: f64,
        judged: &[(usize, usize)],
        found: &mut Detection,
        candidates: &mut Vec<(Interval, bool)>,
    ) {
        let n = self.log.len();
        let mut next = 0;
        let mut i = 0;
        while i < n {
            while next < judged.len() && judged[next].1 <= i {
                next += 1;
            }
            // Samples free of judged stretches from i: up to `bound`.
            let (lo, bound) = match judged.get(next) {
                Some(&(a, b)) if a <= i => {
                    i = b;
                    continue;
                }
                Some(&(a, _)) => (if next > 0 { judged[next - 1].1 } else { 0 }, a),
                None => (if next > 0 { judged[next - 1].1 } else { 0 }, n),
            };
            if !short.levels.quiet(i, k) {
                i += 1;
                continue;
            }
            let a = i;
            while i < bound && short.levels.quiet(i, k) {
                i += 1;
            }
            let start = a.saturating_sub(short.half).max(lo);
            let end = (i + short.half).min(bound);
            let (start, end) = self.refine(start, end, a, i);
            self.judge(start, end, true, found, candidates);
        }
    }

    /// Adds `next` to the intervals `kept` so far (`pieces`: the samples of each, and whether
    /// the short window found it), merged with the last of them when the two are one rest:
    /// back to back (less than a window apart, so no turn fits between them) and at the same
    /// orientation within their noise ([`same_orientation`]). A brief disturbance that lifts ς
    /// above the threshold must not make one pose count twice. The merged interval spans
    /// both; its mean and standard error are of their samples, not of those between them. A
    /// brief pause next to a rest the main window found is that rest's edge, which the main
    /// window's edge tests cut off on purpose (the sensor settling, a turn starting): it is
    /// dropped, not merged.
    fn keep(&self, kept: &mut Vec<Interval>, pieces: &mut Vec<Piece>, next: Interval, short: bool) {
        if let (Some(last), Some(own)) = (kept.last_mut(), pieces.last_mut())
            && self.t[next.start] - self.t[last.end - 1] <= self.window_s
            && same_orientation(&last.mean, &last.se, &next.mean, &next.se, self.rest.one_g)
        {
            match (own.short, short) {
                (false, true) => return,
                (true, false) => {
                    *last = next;
                    *own = Piece {
                        ranges: std::iter::once(next.start..next.end).collect(),
                        short,
                    };
                    return;
                }
                _ => {}
            }
            own.ranges.push(next.start..next.end);
            let accel = &self.log.accel;
            (last.mean, last.se) =
                mean_and_se_of(own.ranges.iter().flat_map(|r| accel[r.clone()].iter()));
            (last.end, last.t_end) = (next.end, next.t_end);
            return;
        }
        pieces.push(Piece {
            ranges: std::iter::once(next.start..next.end).collect(),
            short,
        });
        kept.push(next);
    }

    /// What becomes of the stretch of samples `start..end`, kept if at least `min_samples`
    /// of it are still.
    fn verdict(&self, start: usize, end: usize, min_samples: usize) -> Verdict {
        if let Some(axis) = self.stuck_axis(start, end) {
            return Verdict::Stuck(self.interval(start, end), axis);
        }
        match self.still_part(start, end, min_samples) {
            Ok((start, end)) => Verdict::Kept(self.interval(start, end)),
            Err(why) => Verdict::Moving(self.interval(start, end), why),
        }
    }

    /// The part of samples `start..end` that passes the absolute stillness test: a block that
    /// moves at an edge (the sensor settling, or the next turn starting) is cut off, up to a
    /// third of the interval; motion inside, or more than that, drops the interval (Err: why).
    fn still_part(
        &self,
        start: usize,
        end: usize,
        min_samples: usize,
    ) -> std::result::Result<(usize, usize), String> {
        let (mut a, mut b) = (start, end);
        loop {
            let verdict = check_static_at(self.log, a..b, &self.rest, &self.stillness)
                .map_err(|e| e.to_string())?;
            let not_still = match verdict {
                Ok(_) => return Ok((a, b)),
                Err(n) => n,
            };
            let at = not_still.at;
            let short = (b - a).saturating_sub(at.len()) < min_samples.max(2)
                || 3 * (at.len() + (a - start) + (end - b)) > end - start;
            if short || at.len() == b - a {
                return Err(not_still.message);
            }
            if at.start == a {
                a = at.end;
            } else if at.end == b || b - at.end < at.len() {
                b = at.start;
            } else {
                return Err(not_still.message);
            }
        }
    }

    /// Pulls the widened edges `start..end` back to where the samples still agree with the
    /// rest: while a block of EDGE_BLOCK samples at an edge has a mean more than EDGE_SE
    /// standard errors from the mean of the certified core `core_start..core_end` (on any
    /// axis), it is motion. Half a window of widening is right when a turn shows in ς at once;
    /// a turn that starts gently shows only after 0.2–0.3 s, and this puts the edge back.
    fn refine(
        &self,
        start: usize,
        end: usize,
        core_start: usize,
        core_end: usize,
    ) -> (usize, usize) {
        let core = &self.log.accel[core_start..core_end];
        if core.len() < 2 * EDGE_BLOCK {
            return (start, end);
        }
        let (mu, se) = mean_and_se(core);
        let sd = se * (core.len() as f64).sqrt();
        let limit = sd.map(|s| EDGE_SE * s.max(f64::MIN_POSITIVE) / (EDGE_BLOCK as f64).sqrt());
        let off = |block: &[Vector3<f64>]| {
            let m = block.iter().sum::<Vector3<f64>>() / block.len() as f64;
            (0..3).any(|axis| (m[axis] - mu[axis]).abs() > limit[axis])
        };
        let accel = &self.log.accel;
        let (mut start, mut end) = (start, end);
        while start < core_start && off(&accel[start..start + EDGE_BLOCK]) {
            start += 1;
        }
        while end > core_end && off(&accel[end - EDGE_BLOCK..end]) {
            end -= 1;
        }
        (start, end)
    }

    /// The interval of samples `start..end` with its mean and standard error.
    fn interval(&self, start: usize, end: usize) -> Interval {
        let (mean, se) = mean_and_se(&self.log.accel[start..end]);
        let step = if end < self.t.len() {
            self.t[end] - self.t[end - 1]
        } else {
            self.t[end - 1] - self.t[end - 2]
        };
        Interval {
            start,
            end,
            t_start: self.t[start],
            t_end: self.t[end - 1] + step,
            mean,
            se,
        }
    }

    /// The first axis stuck at the log's extreme over samples `start..end`, if any.
    fn stuck_axis(&self, start: usize, end: usize) -> Option<usize> {
        let samples = &self.log.accel[start..end];
        let need = ((STUCK_SHARE * samples.len() as f64).ceil() as usize).max(3);
        (0..3).find(|&axis| {
            let (lo, hi) = self.extremes[axis];
            let at_hi = samples.iter().filter(|s| s[axis] == hi).count();
            let at_lo = samples.iter().filter(|s| s[axis] == lo).count();
            at_hi >= need || at_lo >= need
        })
    }
}
