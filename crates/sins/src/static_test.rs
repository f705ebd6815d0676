//! The static navigation test of the paper's §7.2 (docs/navigation.md).
//!
//! A unit sits at rest at a known place. Its gyros see the Earth rate plus a bias and angle random
//! walk; its accelerometers see the reaction to gravity passed through an error function that the
//! caller supplies (typically the true coefficients' forward model followed by the identified
//! coefficients' inverse). The navigator runs for the given duration and the eq. 19 position error
//! is recorded every second.

use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::alignment::coarse_align;
use crate::earth::{Geodetic, NAUTICAL_MILE_M, earth_rate_ned, gravity_ned, position_error_m};
use crate::error::SinsError;
use crate::frames::{Attitude, BodyVector};
use crate::mechanization::{MAX_NAV_RATE_HZ, MIN_NAV_RATE_HZ, NavState, Navigator};

/// One degree per hour in rad/s.
pub const RAD_S_PER_DEG_H: f64 = std::f64::consts::PI / 180.0 / 3600.0;
/// One degree per root hour in rad/√s.
pub const RAD_SQRT_S_PER_DEG_SQRT_H: f64 = std::f64::consts::PI / 180.0 / 60.0;
/// Longest accepted navigation or alignment duration, s (about 116 days).
pub const MAX_DURATION_S: f64 = 1e7;
/// Default alignment duration of [`Alignment::Coarse`], s (the first 60 s).
pub const DEFAULT_ALIGNMENT_S: f64 = 60.0;

/// The gyro triad's errors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GyroErrors {
    /// Constant bias (drift) on each body axis, rad/s.
    pub bias_rad_s: BodyVector,
    /// Angle random walk, the same on each axis, rad/√s: the angle increment over an interval `T`
    /// gets white noise of standard deviation `arw · √T` (rate noise `arw/√T`).
    pub arw_rad_sqrt_s: f64,
}

impl GyroErrors {
    /// Perfect gyros.
    pub const fn none() -> Self {
        Self {
            bias_rad_s: BodyVector::zeros(),
            arw_rad_sqrt_s: 0.0,
        }
    }

    /// From a bias per body axis in °/h and an angle random walk in °/√h.
    pub fn from_deg_per_hour(bias_deg_h: [f64; 3], arw_deg_sqrt_h: f64) -> Self {
        Self {
            bias_rad_s: BodyVector::new(bias_deg_h[0], bias_deg_h[1], bias_deg_h[2])
                * RAD_S_PER_DEG_H,
            arw_rad_sqrt_s: arw_deg_sqrt_h * RAD_SQRT_S_PER_DEG_SQRT_H,
        }
    }

    /// The FOG-grade default: 0.01 °/h bias on each axis, 0.001 °/√h angle random walk.
    pub fn fog_default() -> Self {
        Self::from_deg_per_hour([0.01; 3], 0.001)
    }

    fn validate(&self) -> Result<(), SinsError> {
        for (what, v) in [
            ("gyro bias x (rad/s)", self.bias_rad_s.x()),
            ("gyro bias y (rad/s)", self.bias_rad_s.y()),
            ("gyro bias z (rad/s)", self.bias_rad_s.z()),
        ] {
            if !v.is_finite() {
                return Err(SinsError::InvalidSensorParameter {
                    what,
                    extra: "",
                    value: v,
                });
            }
        }
        if !self.arw_rad_sqrt_s.is_finite() || self.arw_rad_sqrt_s < 0.0 {
            return Err(SinsError::InvalidSensorParameter {
                what: "gyro angle random walk (rad/√s)",
                extra: " and ≥ 0",
                value: self.arw_rad_sqrt_s,
            });
        }
        Ok(())
    }
}

impl Default for GyroErrors {
    fn default() -> Self {
        Self::fog_default()
    }
}

/// How the navigator gets its initial attitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Alignment {
    /// Start from the true attitude (the default).
    TrueAttitude,
    /// Analytic coarse alignment ([`coarse_align`]) from the mean of the first `duration_s` (s)
    /// of samples. Those samples are simulated before navigation starts; the navigation clock
    /// and the error series start after them, from the true position at rest.
    Coarse {
        /// Length of the alignment interval, s.
        duration_s: f64,
    },
}

impl Alignment {
    /// Coarse alignment over the first 60 s.
    pub const fn coarse_60s() -> Self {
        Self::Coarse {
            duration_s: DEFAULT_ALIGNMENT_S,
        }
    }
}

/// The static test's configuration. [`Default`] gives the paper's case: 45.78° N, 126.68° E,
/// 150 m, level, heading 0, FOG-grade gyros, true initial attitude, 100 Hz, 24 h, seed 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticTestConfig {
    /// Where the unit sits.
    pub position: Geodetic,
    /// The unit's true attitude `C_b^n` (use [`Attitude::from_euler`]; level, heading 0 by
    /// default).
    pub attitude: Attitude,
    /// Sample and navigation rate, Hz (≥ 1, so the error can be recorded every second).
    pub rate_hz: f64,
    /// Navigation duration, hours (after any alignment).
    pub hours: f64,
    /// Gyro errors.
    pub gyro: GyroErrors,
    /// How the initial attitude is obtained.
    pub alignment: Alignment,
    /// Seed of the ChaCha8 generator of the angle random walk (`seed_from_u64`). Draws are three
    /// standard normals per sample (x, y, z), alignment samples first, so a seed fixes the run.
    pub seed: u64,
}

impl Default for StaticTestConfig {
    fn default() -> Self {
        Self {
            position: Geodetic::harbin(),
            attitude: Attitude::identity(),
            rate_hz: 100.0,
            hours: 24.0,
            gyro: GyroErrors::fog_default(),
            alignment: Alignment::TrueAttitude,
            seed: 0,
        }
    }
}

impl StaticTestConfig {
    /// Checks every field; [`run_static_test`] calls this first.
    pub fn validate(&self) -> Result<(), SinsError> {
        if !self.rate_hz.is_finite() || !(MIN_NAV_RATE_HZ..=MAX_NAV_RATE_HZ).contains(&self.rate_hz)
        {
            return Err(SinsError::InvalidRate {
                rate_hz: self.rate_hz,
                min_hz: MIN_NAV_RATE_HZ,
            });
        }
        let nav_s = self.hours * 3600.0;
        if !nav_s.is_finite() || nav_s <= 0.0 || nav_s > MAX_DURATION_S {
            return Err(SinsError::InvalidDuration {
                what: "navigation duration",
                value_s: nav_s,
                max_s: MAX_DURATION_S,
            });
        }
        if let Alignment::Coarse { duration_s } = self.alignment
            && (!duration_s.is_finite() || duration_s <= 0.0 || duration_s > MAX_DURATION_S)
        {
            return Err(SinsError::InvalidDuration {
                what: "alignment duration",
                value_s: duration_s,
                max_s: MAX_DURATION_S,
            });
        }
        let q = self.attitude.raw();
        if !q.coords.iter().all(|c| c.is_finite()) {
            return Err(SinsError::InvalidAttitude {
                what: "attitude quaternion",
                value: q.angle(),
            });
        }
        self.gyro.validate()
    }
}

/// A simulated IMU at rest: it produces the gyro samples (truth + bias + ARW) and the true
/// specific force. The noise is drawn from a ChaCha8 stream, three normals per sample in the
/// order x, y, z, so a seed reproduces a run exactly.
#[derive(Debug, Clone)]
pub struct StaticImu {
    true_rate: BodyVector,
    true_specific_force: BodyVector,
    bias: BodyVector,
    rate_noise_std: f64,
    rng: ChaCha8Rng,
}

impl StaticImu {
    /// The IMU of `config` (position, attitude, gyro errors, rate, seed). Errors on invalid
    /// configuration.
    pub fn new(config: &StaticTestConfig) -> Result<Self, SinsError> {
        config.validate()?;
        let lat = config.position.latitude_rad();
        let c_nb = config.attitude.inverse();
        Ok(Self {
            true_rate: c_nb.transform(earth_rate_ned(lat)),
            true_specific_force: c_nb.transform(-gravity_ned(lat, config.position.height_m())),
            bias: config.gyro.bias_rad_s,
            rate_noise_std: config.gyro.arw_rad_sqrt_s * config.rate_hz.sqrt(),
            rng: ChaCha8Rng::seed_from_u64(config.seed),
        })
    }

    /// The true angular rate `ω_ib^b = C_n^b ω_ie^n`, rad/s.
    pub fn true_angular_rate(&self) -> BodyVector {
        self.true_rate
    }

    /// The true specific force `f^b = −C_n^b g^n`, m/s².
    pub fn true_specific_force(&self) -> BodyVector {
        self.true_specific_force
    }

    /// The next gyro sample (mean rate over one interval), rad/s.
    #[inline]
    pub fn next_gyro(&mut self) -> BodyVector {
        if self.rate_noise_std == 0.0 {
            return self.true_rate + self.bias;
        }
        let mut n = [0.0f64; 3];
        for c in &mut n {
            *c = StandardNormal.sample(&mut self.rng);
        }
        self.true_rate + self.bias + BodyVector::new(n[0], n[1], n[2]) * self.rate_noise_std
    }
}

/// The outcome of a static test. Series are sampled every second from t = 0 (error 0) to the end.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticTestResult {
    /// Navigation duration, hours.
    pub hours: f64,
    /// Sample rate, Hz.
    pub rate_hz: f64,
    /// Times of the series, s since navigation start (whole seconds).
    pub times_s: Vec<f64>,
    /// Eq. 19 position error at `times_s`, nautical miles (1852 m).
    pub error_nmi: Vec<f64>,
    /// North component of the error (computed − true latitude, times a), m.
    pub north_error_m: Vec<f64>,
    /// East component of the error (computed − true longitude, times a cos L), m.
    pub east_error_m: Vec<f64>,
    /// Error at the end of the run, nautical miles.
    pub final_error_nmi: f64,
    /// Largest error of the 1 Hz series, nautical miles.
    pub max_error_nmi: f64,
    /// Time of `max_error_nmi`, s.
    pub max_error_time_s: f64,
    /// The attitude the navigator started from (true or coarse-aligned).
    pub initial_attitude: Attitude,
    /// Angle between the initial and the true attitude, rad (0 without alignment).
    pub initial_attitude_error_rad: f64,
    /// The navigation solution at the end.
    pub final_state: NavState,
    /// Number of navigation steps (excluding alignment samples).
    pub steps: u64,
}

impl StaticTestResult {
    /// The 1 Hz error series as `(t_s, error_nmi)` pairs.
    pub fn series(&self) -> Vec<(f64, f64)> {
        self.times_s
            .iter()
            .copied()
            .zip(self.error_nmi.iter().copied())
            .collect()
    }
}

/// Runs the static test of `config`.
///
/// `accel_error` maps the true specific force in the body frame (m/s²) to what the navigator
/// receives (m/s²); it is called once per sample. Pass `|f| f` for perfect accelerometers. Its
/// output is checked for finiteness. Errors on invalid configuration, a degenerate coarse
/// alignment, or a non-finite accelerometer output.
pub fn run_static_test<A>(
    config: &StaticTestConfig,
    accel_error: A,
) -> Result<StaticTestResult, SinsError>
where
    A: Fn(Vector3<f64>) -> Vector3<f64>,
{
    let mut imu = StaticImu::new(config)?;
    let f_true = imu.true_specific_force().raw();
    let accel = |imu_f: Vector3<f64>| -> Result<BodyVector, SinsError> {
        let f = BodyVector::from_raw(accel_error(imu_f));
        if f.is_finite() {
            Ok(f)
        } else {
            Err(SinsError::NonFiniteAccelerometer)
        }
    };

    let rate = config.rate_hz;
    let initial_attitude = match config.alignment {
        Alignment::TrueAttitude => config.attitude,
        Alignment::Coarse { duration_s } => {
            let n = ((duration_s * rate).round() as u64).max(1);
            let (mut sum_w, mut sum_f) = (BodyVector::zeros(), BodyVector::zeros());
            for _ in 0..n {
                sum_w += imu.next_gyro();
                sum_f += accel(f_true)?;
            }
            let inv = 1.0 / n as f64;
            coarse_align(sum_f * inv, sum_w * inv)?
        }
    };

    let truth = config.position;
    let mut nav = Navigator::new(NavState::at_rest(initial_attitude, truth), rate)?;
    let total_steps = (config.hours * 3600.0 * rate).round().max(1.0) as u64;
    let whole_seconds = (total_steps as f64 / rate).floor() as usize;

    let mut times_s = Vec::with_capacity(whole_seconds + 1);
    let mut error_nmi = Vec::with_capacity(whole_seconds + 1);
    let mut north_error_m = Vec::with_capacity(whole_seconds + 1);
    let mut east_error_m = Vec::with_capacity(whole_seconds + 1);
    let mut record = |t: f64, p: &Geodetic| {
        let (n, e) = position_error_m(&truth, p);
        times_s.push(t);
        north_error_m.push(n);
        east_error_m.push(e);
        error_nmi.push(n.hypot(e) / NAUTICAL_MILE_M);
    };
    record(0.0, &truth);

    let mut next_second: u64 = 1;
    // Recording at the step nearest each whole second keeps the series on whole seconds for any
    // rate ≥ 1 Hz, integer or not.
    let mut next_record_step = (rate).round() as u64;
    for k in 1..=total_steps {
        let w = imu.next_gyro();
        let f = accel(f_true)?;
        nav.step(w, f);
        if k == next_record_step {
            record(next_second as f64, &nav.state().position);
            next_second += 1;
            next_record_step = (next_second as f64 * rate).round() as u64;
        }
    }

    let final_state = *nav.state();
    let (n, e) = position_error_m(&truth, &final_state.position);
    let final_error_nmi = n.hypot(e) / NAUTICAL_MILE_M;
    if !final_error_nmi.is_finite() {
        return Err(SinsError::Diverged);
    }
    let (imax, mut max_error_nmi) =
        error_nmi
            .iter()
            .copied()
            .enumerate()
            .fold(
                (0, f64::NEG_INFINITY),
                |acc, (i, v)| if v > acc.1 { (i, v) } else { acc },
            );
    let mut max_error_time_s = times_s[imax];
    // A run that ends between two whole seconds ends after the last record: its final error
    // counts for the largest too (else a 3.6 s run reports a largest error below its final).
    if final_error_nmi > max_error_nmi {
        max_error_nmi = final_error_nmi;
        max_error_time_s = total_steps as f64 / rate;
    }
    Ok(StaticTestResult {
        hours: config.hours,
        rate_hz: rate,
        max_error_time_s,
        times_s,
        error_nmi,
        north_error_m,
        east_error_m,
        final_error_nmi,
        max_error_nmi,
        initial_attitude,
        initial_attitude_error_rad: initial_attitude.angle_to(&config.attitude),
        final_state,
        steps: total_steps,
    })
}
