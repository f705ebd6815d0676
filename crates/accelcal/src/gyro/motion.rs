//! What the fit needs from a log, prepared once: per static interval a core (the interval
//! without its edges) with the calibrated gravity direction and the gyroscope's mean, and per
//! pair of consecutive intervals the motion between their cores as steps (raw − b)·dt.

use crate::detect::{Interval, mean_and_se};
use crate::error::{Error, Result};
use crate::model::Inverse;
use nalgebra::Vector3;

/// One static interval's core.
#[derive(Clone, Debug, PartialEq)]
pub struct Rest {
    /// First sample of the core.
    pub start: usize,
    /// One past the last sample of the core.
    pub end: usize,
    /// Time of the core's middle (s).
    pub t_mid: f64,
    /// Mean raw accelerometer reading over the core.
    pub accel_mean: Vector3<f64>,
    /// The calibrated specific force's direction (unit vector, accelerometer frame).
    pub up: Vector3<f64>,
    /// 1σ of each tangent component of `up` from the accelerometer's standard errors (rad).
    pub up_sigma: f64,
    /// Mean raw gyroscope reading over the core.
    pub gyro_mean: Vector3<f64>,
    /// Its standard error per axis (raw units).
    pub gyro_se: Vector3<f64>,
    /// The gyroscope's sample variance per axis over the core (raw units²).
    pub gyro_var: Vector3<f64>,
}

/// The motion between two consecutive rests, as slices of the log (a day-long log turns for
/// hours: copying its turns would double its memory).
#[derive(Clone, Debug, PartialEq)]
pub struct Motion<'a> {
    /// Index of the rest it starts from.
    pub from: usize,
    /// Raw gyroscope readings of the steps (raw units), one per step.
    pub raw: &'a [Vector3<f64>],
    /// The times bounding the steps (s): one more than the readings.
    pub t: &'a [f64],
    /// Σ dt² (s²): the integrated white noise's variance per unit rate variance.
    pub dt2: f64,
}

impl Motion<'_> {
    /// Each step's raw reading and length (s).
    pub fn steps(&self) -> impl Iterator<Item = (&Vector3<f64>, f64)> + '_ {
        self.raw.iter().zip(self.t.windows(2).map(|w| w[1] - w[0]))
    }

    /// Each step's rotation vector (raw − `bias`)·dt, in raw units times seconds.
    pub fn increments<'b>(
        &'b self,
        bias: &'b Vector3<f64>,
    ) -> impl Iterator<Item = Vector3<f64>> + 'b {
        self.steps().map(move |(w, dt)| (w - bias) * dt)
    }

    /// Each step's (raw − b(t))·dt, dt and u, with the bias b(t) linear in time from `bias[0]`
    /// at `t_bias[0]` to `bias[1]` at `t_bias[1]` (the rests on either side), taken at the
    /// step's middle, whose place between the two is u.
    pub fn followed<'b>(
        &'b self,
        bias: &'b [Vector3<f64>; 2],
        t_bias: [f64; 2],
    ) -> impl Iterator<Item = (Vector3<f64>, f64, f64)> + 'b {
        let span = t_bias[1] - t_bias[0];
        self.raw.iter().zip(self.t.windows(2)).map(move |(w, t)| {
            let dt = t[1] - t[0];
            let u = if span > 0.0 {
                (0.5 * (t[0] + t[1]) - t_bias[0]) / span
            } else {
                0.5
            };
            ((w - bias[0] * (1.0 - u) - bias[1] * u) * dt, dt, u)
        })
    }
}

/// Cuts `margin_s` from each end of every interval (at most a quarter of its length): the
/// detector's edges may lie a little inside a turn, and a turn's first degree seen as rest
/// would bias the integrated angle; the integration then starts and ends inside true rests.
pub fn rests(
    t: &[f64],
    accel: &[Vector3<f64>],
    gyro: &[Vector3<f64>],
    intervals: &[Interval],
    accel_inverse: &Inverse,
    margin_s: f64,
) -> Result<Vec<Rest>> {
    let mut out = Vec::with_capacity(intervals.len());
    for iv in intervals {
        let (mut start, mut end) = (iv.start, iv.end);
        let quarter = (iv.duration() / 4.0).max(0.0);
        let margin = margin_s.min(quarter);
        while start + 2 < end && t[start] - iv.t_start < margin {
            start += 1;
        }
        while end > start + 2 && iv.t_end - t[end - 1] <= margin {
            end -= 1;
        }
        let (a_mean, a_se) = mean_and_se(&accel[start..end]);
        let a = accel_inverse.apply(&a_mean)?;
        let norm = a.norm();
        if !(norm > 0.0) {
            return Err(Error::Data(format!(
                "the static interval at {:.2}–{:.2} s calibrates to zero specific force",
                iv.t_start, iv.t_end
            )));
        }
        // Standard errors in g through the linear part (the quadratic part changes them by
        // K2/K, far below their own uncertainty).
        let m_inv = accel_inverse
            .linear_matrix()
            .try_inverse()
            .ok_or(crate::model::InverseError::Singular)?;
        let se_g = (m_inv * nalgebra::Matrix3::from_diagonal(&a_se)).norm();
        let (g_mean, g_se) = mean_and_se(&gyro[start..end]);
        let n = (end - start) as f64;
        let gyro_var = g_se.map(|s| s * s * n);
        out.push(Rest {
            start,
            end,
            t_mid: 0.5 * (t[start] + t[end - 1]),
            accel_mean: a_mean,
            up: a / norm,
            up_sigma: se_g / norm / 3f64.sqrt(),
            gyro_mean: g_mean,
            gyro_se: g_se,
            gyro_var,
        });
    }
    Ok(out)
}

/// Steps longer than this many median steps are lost samples: the integration cannot span
/// them.
pub const GAP_STEPS: f64 = 3.0;

/// The motions between consecutive rests: step k runs from sample k to k + 1 and uses
/// reading k, from the last sample of one core to the first of the next. A motion with a time
/// gap is left out, with a warning.
pub fn motions<'a>(
    t: &'a [f64],
    gyro: &'a [Vector3<f64>],
    rests: &[Rest],
    median_dt: f64,
    warnings: &mut Vec<String>,
) -> Vec<Motion<'a>> {
    let mut out = Vec::with_capacity(rests.len().saturating_sub(1));
    for (j, pair) in rests.windows(2).enumerate() {
        let (a, b) = (pair[0].end - 1, pair[1].start);
        let motion = Motion {
            from: j,
            raw: &gyro[a..b],
            t: &t[a..=b],
            dt2: 0.0,
        };
        if let Some((k, (_, dt))) = motion
            .steps()
            .enumerate()
            .find(|(_, (_, dt))| *dt > GAP_STEPS * median_dt)
        {
            warnings.push(format!(
                "the turn between the rests at {:.2} s and {:.2} s has a time gap of {:.3} s at \
                 {:.3} s: it is left out of the gyroscope fit",
                pair[0].t_mid,
                pair[1].t_mid,
                dt,
                t[a + k]
            ));
            continue;
        }
        let dt2 = motion.steps().map(|(_, dt)| dt * dt).sum();
        out.push(Motion { dt2, ..motion });
    }
    out
}
