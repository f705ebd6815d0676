//! Simulated raw logs for the detector: static intervals of given lengths with
//! per-sample noise, joined by smooth rotations (slerp over 1–3 s with a smoothstep speed
//! profile, so that the motion starts and ends at rest as a hand's does).

use crate::coefficients::Coefficients;
use crate::gyro::GyroModel;
use crate::io::log::Log;
use crate::mag::MagModel;
use crate::model::forward;
use nalgebra::{UnitQuaternion, Vector3, Vector4};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use std::f64::consts::PI;

/// What to simulate.
#[derive(Clone, Debug, PartialEq)]
pub struct LogSpec {
    /// Sampling rate (Hz).
    pub rate: f64,
    /// Length of each static interval (s), in order.
    pub static_s: Vec<f64>,
    /// Shortest and longest rotation between two intervals (s); each is drawn uniformly.
    pub move_s: (f64, f64),
    /// White noise per axis on every accelerometer sample (g), added to A before the model.
    pub noise_g: f64,
    /// White noise per axis on every gyroscope sample (rad/s); None: no gyroscope.
    pub gyro_noise: Option<f64>,
}

impl LogSpec {
    /// A hand-held session as the tests simulate it: `rests` rests of 4 s at 100 Hz joined by
    /// turns of 1–2 s, 2 mg of accelerometer noise, and a gyroscope with `gyro_noise` (rad/s)
    /// if given.
    pub fn hand_held(rests: usize, gyro_noise: Option<f64>) -> LogSpec {
        LogSpec {
            rate: 100.0,
            static_s: vec![4.0; rests],
            move_s: (1.0, 2.0),
            noise_g: 2e-3,
            gyro_noise,
        }
    }
}

/// A simulated log with its truth.
#[derive(Clone, Debug)]
pub struct SimulatedLog {
    /// The log (times from 0 s, raw accelerometer readings, gyroscope in rad/s if asked).
    pub log: Log,
    /// The true static intervals (start, end) in s.
    pub intervals: Vec<(f64, f64)>,
    /// The true specific force of each interval (g).
    pub orientations: Vec<Vector3<f64>>,
}

/// A uniformly distributed attitude.
fn random_attitude(rng: &mut ChaCha8Rng) -> UnitQuaternion<f64> {
    let normal = Normal::new(0.0, 1.0).expect("unit normal");
    loop {
        let v = Vector4::from_fn(|_, _| normal.sample(rng));
        if v.norm() > 1e-6 {
            return UnitQuaternion::from_quaternion(nalgebra::Quaternion::from(v));
        }
    }
}

/// The speed profile of a hand's turn: position s(u) = 3u² − 2u³ and its derivative.
fn smoothstep(u: f64) -> (f64, f64) {
    (u * u * (3.0 - 2.0 * u), 6.0 * u * (1.0 - u))
}

/// The gyroscope of a simulated IMU and how it is turned.
#[derive(Clone, Debug, PartialEq)]
pub struct GyroTruth {
    /// The gyroscope's coefficients (raw = K ⊙ (E·ω) + b, ω in rad/s in the body frame, which
    /// is the accelerometer's calibrated frame when its truth is in the gauge form).
    pub model: GyroModel,
    /// None: each rest is a new uniformly random attitude. Some(axis): every turn is about this
    /// body axis, by an angle drawn from 45° to 180° (a log the gyroscope cannot be calibrated
    /// from).
    pub turn_axis: Option<Vector3<f64>>,
}

/// Simulates a log of a sensor with coefficients `truth` (raw output in its units) held in
/// random attitudes for the lengths of `spec.static_s`, turned between them by slerp.
pub fn simulate_log(truth: &Coefficients, spec: &LogSpec, rng: &mut ChaCha8Rng) -> SimulatedLog {
    simulate_log_with(truth, spec, rng, |_, rng| random_attitude(rng))
}

/// As [`simulate_log`], with the attitude of static interval p (body to world) given by
/// `attitude(p, rng)` instead of drawn at random: a scripted session, such as a person
/// following a guide.
pub fn simulate_log_with(
    truth: &Coefficients,
    spec: &LogSpec,
    rng: &mut ChaCha8Rng,
    attitude: impl FnMut(usize, &mut ChaCha8Rng) -> UnitQuaternion<f64>,
) -> SimulatedLog {
    simulate(truth, None, None, spec, rng, attitude)
}

/// Simulates an IMU: the accelerometer as [`simulate_log`] and the gyroscope `gyro` with the
/// white noise `spec.gyro_noise` (rad/s per sample, before the model; zero when None). Each
/// gyroscope sample is the mean rate over the step to the next sample (what an integrating
/// gyroscope outputs), so that the steps' exponentials give the simulated attitudes exactly.
pub fn simulate_imu_log(
    truth: &Coefficients,
    gyro: &GyroTruth,
    spec: &LogSpec,
    rng: &mut ChaCha8Rng,
) -> SimulatedLog {
    simulate_imu_log_walking(truth, gyro, 0.0, spec, rng)
}

/// As [`simulate_imu_log`], with the gyroscope's bias a random walk from `gyro.model.bias`:
/// each axis moves by `walk`·√dt (raw units) at every sample, independently, so that its
/// change over t seconds has the standard deviation `walk`·√t.
pub fn simulate_imu_log_walking(
    truth: &Coefficients,
    gyro: &GyroTruth,
    walk: f64,
    spec: &LogSpec,
    rng: &mut ChaCha8Rng,
) -> SimulatedLog {
    let spec = with_gyro(spec);
    match gyro.turn_axis {
        None => simulate(truth, Some((gyro, walk)), None, &spec, rng, |_, rng| {
            random_attitude(rng)
        }),
        Some(axis) => {
            // Each rest turned from the previous one about the same body axis.
            let mut previous: Option<UnitQuaternion<f64>> = None;
            let one_axis = move |_: usize, rng: &mut ChaCha8Rng| {
                let q = match previous {
                    None => random_attitude(rng),
                    Some(q) => {
                        let angle = rng.random_range(0.25 * PI..=PI);
                        q * UnitQuaternion::from_scaled_axis(axis.normalize() * angle)
                    }
                };
                previous = Some(q);
                q
            };
            simulate(truth, Some((gyro, walk)), None, &spec, rng, one_axis)
        }
    }
}

/// The magnetometer of a simulated IMU and the field it is turned in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MagTruth {
    /// raw = M·m + b, m the field in the body frame (the accelerometer's calibrated frame
    /// when its truth is in the gauge form).
    pub model: MagModel,
    /// The field in the world frame (z up): (cos dip, 0, −sin dip) times its strength.
    pub field: Vector3<f64>,
    /// White noise per axis on every reading (raw units), after the model.
    pub noise: f64,
}

impl MagTruth {
    /// The world field of strength `strength` (field units) and dip `dip_deg` (positive: the
    /// field points below the horizon, as in the northern hemisphere).
    pub fn field_of(strength: f64, dip_deg: f64) -> Vector3<f64> {
        let dip = dip_deg.to_radians();
        Vector3::new(dip.cos(), 0.0, -dip.sin()) * strength
    }
}

/// Simulates a 9-DoF IMU: the accelerometer and gyroscope as [`simulate_imu_log`], and the
/// magnetometer `mag` in the log's `mag` (its noise drawn from the same stream, after the
/// other sensors' at each sample).
pub fn simulate_mag_log(
    truth: &Coefficients,
    gyro: &GyroTruth,
    mag: &MagTruth,
    spec: &LogSpec,
    rng: &mut ChaCha8Rng,
) -> SimulatedLog {
    simulate_mag_log_with(truth, gyro, mag, spec, rng, |_, rng| random_attitude(rng))
}

/// As [`simulate_mag_log`], the attitude of rest `p` from `attitude(p, rng)` (a person
/// following the live guide, say) instead of a random one.
pub fn simulate_mag_log_with(
    truth: &Coefficients,
    gyro: &GyroTruth,
    mag: &MagTruth,
    spec: &LogSpec,
    rng: &mut ChaCha8Rng,
    attitude: impl FnMut(usize, &mut ChaCha8Rng) -> UnitQuaternion<f64>,
) -> SimulatedLog {
    simulate(
        truth,
        Some((gyro, 0.0)),
        Some(mag),
        &with_gyro(spec),
        rng,
        attitude,
    )
}

/// `spec` with a gyroscope (noise-free when it had none).
fn with_gyro(spec: &LogSpec) -> LogSpec {
    LogSpec {
        gyro_noise: Some(spec.gyro_noise.unwrap_or(0.0)),
        ..spec.clone()
    }
}

fn simulate(
    truth: &Coefficients,
    gyro_truth: Option<(&GyroTruth, f64)>,
    mag_truth: Option<&MagTruth>,
    spec: &LogSpec,
    rng: &mut ChaCha8Rng,
    mut attitude: impl FnMut(usize, &mut ChaCha8Rng) -> UnitQuaternion<f64>,
) -> SimulatedLog {
    let mag_noise = Normal::new(0.0, mag_truth.map_or(0.0, |m| m.noise.max(0.0))).expect("noise");
    let mut mag = Vec::new();
    let noise = Normal::new(0.0, spec.noise_g.max(0.0)).expect("non-negative noise");
    let gyro_noise = Normal::new(0.0, spec.gyro_noise.unwrap_or(0.0).max(0.0)).expect("noise");
    let dt = 1.0 / spec.rate;
    let walk = Normal::new(0.0, gyro_truth.map_or(0.0, |g| g.1.max(0.0)) * dt.sqrt())
        .expect("non-negative walk");
    let mut wandered = Vector3::zeros();
    let up = Vector3::new(0.0, 0.0, 1.0);
    let mut t = Vec::new();
    let mut accel = Vec::new();
    let mut gyro = Vec::new();
    let mut intervals = Vec::new();
    let mut orientations = Vec::new();
    let mut sample =
        |t_now: f64, q: &UnitQuaternion<f64>, w: Vector3<f64>, rng: &mut ChaCha8Rng| {
            // A static accelerometer measures +1 g upward, seen in the body frame.
            let a = q.inverse_transform_vector(&up);
            let n = Vector3::from_fn(|_, _| noise.sample(rng));
            t.push(t_now);
            accel.push(forward(truth, &(a + n)));
            let w = w + Vector3::from_fn(|_, _| gyro_noise.sample(rng));
            gyro.push(gyro_truth.map_or(w, |(g, _)| g.model.forward(&w) + wandered));
            if gyro_truth.is_some_and(|g| g.1 > 0.0) {
                wandered += Vector3::from_fn(|_, _| walk.sample(rng));
            }
            if let Some(m) = mag_truth {
                let field = q.inverse_transform_vector(&m.field);
                mag.push(m.model.raw(&field) + Vector3::from_fn(|_, _| mag_noise.sample(rng)));
            }
        };
    let mut q = attitude(0, rng);
    let mut j = 0usize;
    for (p, &length) in spec.static_s.iter().enumerate() {
        let start = j as f64 * dt;
        let count = (length * spec.rate).round() as usize;
        for _ in 0..count {
            sample(j as f64 * dt, &q, Vector3::zeros(), rng);
            j += 1;
        }
        intervals.push((start, j as f64 * dt));
        orientations.push(q.inverse_transform_vector(&up));
        if p + 1 == spec.static_s.len() {
            break;
        }
        let next = attitude(p + 1, rng);
        let duration = rng.random_range(spec.move_s.0..=spec.move_s.1);
        let relative = q.inverse() * next;
        let (axis, angle) = relative
            .axis_angle()
            .map_or((Vector3::z(), 0.0), |(a, angle)| (a.into_inner(), angle));
        let t0 = j as f64 * dt;
        while (j as f64 * dt) < t0 + duration {
            let u = (j as f64 * dt - t0) / duration;
            let (s, ds) = smoothstep(u);
            let q_now = q * UnitQuaternion::from_scaled_axis(axis * angle * s);
            let w = if gyro_truth.is_some() {
                // The mean rate over the step to the next sample (the last step ends at rest).
                let u_next = (((j + 1) as f64 * dt - t0) / duration).min(1.0);
                axis * angle * (smoothstep(u_next).0 - s) / dt
            } else {
                // Body rate of a rotation about a body-fixed axis.
                axis * angle * ds / duration
            };
            sample(j as f64 * dt, &q_now, w, rng);
            j += 1;
        }
        q = next;
    }
    let lines = crate::io::table::LineNumbers::consecutive(1, t.len());
    SimulatedLog {
        log: Log {
            file: "simulated log".into(),
            t: Some(t),
            timed: true,
            accel,
            gyro: spec.gyro_noise.map(|_| gyro),
            mag: mag_truth.map(|_| mag),
            lines,
            notes: Vec::new(),
        },
        intervals,
        orientations,
    }
}

/// Rows of [`benchmark_log_text`]: issue 7's benchmark size.
pub const BENCHMARK_ROWS: usize = 51_000;

/// The benchmark log: 51 000 rows of `t ax ay az` at 100 Hz (imu_tk's text layout) from a
/// MEMS-like sensor in m/s² (K ≈ 9.8, biases of 5–20 mg), 64 rests of 4–9 s joined by 1–3 s
/// turns, 5e-3 g noise per sample. Deterministic.
pub fn benchmark_log_text() -> String {
    use std::fmt::Write;
    let c = mems_accel();
    let mut rng = crate::simulate::noise_rng(51, 0);
    let spec = LogSpec {
        rate: 100.0,
        static_s: (0..64).map(|_| rng.random_range(4.0..9.0)).collect(),
        move_s: (1.0, 3.0),
        noise_g: 5e-3,
        gyro_noise: None,
    };
    let sim = simulate_log(&c, &spec, &mut rng);
    let t = sim.log.t.unwrap_or_default();
    let mut out = String::with_capacity(BENCHMARK_ROWS * 32);
    for (t, a) in t.iter().zip(&sim.log.accel).take(BENCHMARK_ROWS) {
        let _ = writeln!(out, "{t:.2} {:.5} {:.5} {:.5}", a.x, a.y, a.z);
    }
    out
}

/// The gyroscope benchmark log: 51 000 rows at 100 Hz of a MEMS-like IMU (accelerometer as in
/// [`benchmark_log_text`], in m/s²; gyroscope in rad/s with 1–2 % scale errors, misalignments
/// up to 0.8°, 1e-3 rad/s noise), 38 rests of 10.5–12.5 s (the last one cut at 51 000 rows) joined
/// by 1–3 s turns. Deterministic.
pub fn gyro_benchmark_log() -> SimulatedLog {
    use nalgebra::Matrix3;
    let mut rng = crate::simulate::noise_rng(38, 0);
    let spec = benchmark_imu_spec(&mut rng);
    let gyro = GyroTruth {
        model: GyroModel {
            scale: Vector3::new(1.012, 0.985, 1.021),
            bias: Vector3::new(0.012, -0.008, 0.004),
            misalignment: Matrix3::new(1.0, 0.010, -0.006, 0.004, 1.0, 0.014, -0.012, 0.007, 1.0),
        },
        turn_axis: None,
    };
    let sim = simulate_imu_log(&mems_accel(), &gyro, &spec, &mut rng);
    cut_to_benchmark(sim)
}

/// The magnetometer's benchmark log (issue 24): [`gyro_benchmark_log`]'s session (an ideal
/// gyroscope in rad/s) with a magnetometer in µT: hard iron of tens of µT, soft iron of a few
/// %, turned from the accelerometer by about 35°, 0.3 µT noise, in a 50 µT field with a dip of
/// 62°. Deterministic.
pub fn mag_benchmark_log() -> SimulatedLog {
    let mut rng = crate::simulate::noise_rng(24, 0);
    let spec = benchmark_imu_spec(&mut rng);
    let gyro = GyroTruth {
        model: GyroModel::ideal(1.0),
        turn_axis: None,
    };
    let mag = mems_mag(0.3);
    let sim = simulate_mag_log(&mems_accel(), &gyro, &mag, &spec, &mut rng);
    cut_to_benchmark(sim)
}

/// A MEMS-like accelerometer in m/s² (gauge form: K ≈ 9.8, biases of 5–20 mg, no
/// misalignment), the benchmarks' and the simulated sessions' of the tests.
pub fn mems_accel() -> Coefficients {
    let mut c = Coefficients([0.0; crate::coefficients::COUNT]);
    c.0[..6].copy_from_slice(&[9.85, 9.78, 9.87, 0.010, -0.005, 0.020]);
    c
}

/// A magnetometer in µT with `noise` µT per reading: soft iron near 1 (a symmetric matrix
/// turned from the accelerometer by ~35°), hard iron of tens of µT, in a field of 50 µT at a
/// dip of 62°: the benchmarks' and the simulated 9-DoF sessions' of the tests.
pub fn mems_mag(noise: f64) -> MagTruth {
    use nalgebra::{Matrix3, Rotation3};
    let soft = Matrix3::new(1.05, 0.03, -0.02, 0.03, 0.94, 0.04, -0.02, 0.04, 1.01);
    MagTruth {
        model: MagModel {
            matrix: soft * Rotation3::from_euler_angles(0.3, -0.4, 0.45).into_inner(),
            offset: Vector3::new(18.0, -35.0, 9.0),
        },
        field: MagTruth::field_of(50.0, 62.0),
        noise,
    }
}

/// The IMU benchmarks' session: 38 rests of 10.5–12.5 s joined by 1–3 s turns at 100 Hz.
fn benchmark_imu_spec(rng: &mut ChaCha8Rng) -> LogSpec {
    LogSpec {
        rate: 100.0,
        // The last rest is long so that the cut at 51 000 rows leaves it whole enough.
        static_s: (0..38)
            .map(|i| {
                if i == 37 {
                    30.0
                } else {
                    rng.random_range(10.5..12.5)
                }
            })
            .collect(),
        move_s: (1.0, 3.0),
        noise_g: 3e-3,
        gyro_noise: Some(1e-3),
    }
}

/// `sim` cut at [`BENCHMARK_ROWS`] rows.
fn cut_to_benchmark(mut sim: SimulatedLog) -> SimulatedLog {
    let n = BENCHMARK_ROWS.min(sim.log.len());
    sim.log.accel.truncate(n);
    sim.log.lines.truncate(n);
    if let Some(t) = &mut sim.log.t {
        t.truncate(n);
    }
    if let Some(g) = &mut sim.log.gyro {
        g.truncate(n);
    }
    if let Some(m) = &mut sim.log.mag {
        m.truncate(n);
    }
    sim
}

/// [`gyro_benchmark_log`] with its accelerometer calibrated (detection and the gauge9 fit, in
/// m/s² with g = 9.81): what the gyroscope's benchmark and timing start from.
pub fn gyro_benchmark_calibration() -> (SimulatedLog, crate::detect::LogCalibration) {
    let sim = gyro_benchmark_log();
    let units = crate::strategy::direct::Units {
        output_unit: "m/s^2".into(),
        g_local: 9.81,
    };
    let acc = crate::detect::calibrate_log(
        &sim.log,
        &crate::detect::DetectOptions::default(),
        crate::Model::Gauge9,
        &Coefficients([0.0; crate::coefficients::COUNT]),
        &units,
    )
    .expect("the benchmark log calibrates");
    (sim, acc)
}
