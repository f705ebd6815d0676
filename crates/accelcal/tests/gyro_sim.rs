//! The gyroscope calibration on simulated hand-held IMU logs with a known truth (issue 12):
//! noise-free recovery, 1σ that match the scatter over 200 seeds, and the rank error of a log
//! turned about one axis only; with a bias that walks (issue 28), the followed bias against the
//! constant one.

mod common;

use accelcal::coefficients::{Coefficients, Model};
use accelcal::detect::{Interval, mean_and_se};
use accelcal::gyro::model::{E_CELLS, NAMES};
use accelcal::gyro::{
    BiasKind, DEG_PER_H, GyroModel, GyroOptions, GyroOutcome, calibrate_gyro, calibrate_gyro_after,
};
use accelcal::model::Inverse;
use accelcal::simulate::noise_rng;
use accelcal::simulate_log::{GyroTruth, LogSpec, simulate_imu_log, simulate_imu_log_walking};
use nalgebra::Vector3;
use rand::Rng;
use rayon::prelude::*;

/// A MEMS-like accelerometer in m/s², in the gauge9 frame (so its calibrated frame is the
/// body frame in which the gyroscope's truth is given).
fn accel_truth() -> Coefficients {
    let mut c = accelcal::simulate_log::mems_accel();
    c.0[6] = 1e-3;
    c.0[7] = -2e-3;
    c.0[9] = 1.5e-3;
    c
}

/// A gyroscope in rad/s with scale errors of 0.5–3 % (either sign), misalignments up to 1°
/// and biases up to 0.02 rad/s, drawn from `seed`.
fn gyro_truth(seed: u64) -> GyroModel {
    let mut rng = noise_rng(seed, 2000);
    let mut model = GyroModel::ideal(1.0);
    for i in 0..3 {
        let err = rng.random_range(0.005..0.03) * if rng.random_bool(0.5) { 1.0 } else { -1.0 };
        model.scale[i] = 1.0 + err;
        model.bias[i] = rng.random_range(-0.02..0.02);
    }
    for &(r, c) in &E_CELLS {
        model.misalignment[(r, c)] = rng.random_range(-1.0f64..1.0).to_radians();
    }
    model
}

fn spec(seed: u64, rests: usize, noise: (f64, f64)) -> LogSpec {
    let mut rng = noise_rng(seed, 1000);
    LogSpec {
        rate: 100.0,
        static_s: (0..rests).map(|_| rng.random_range(2.0..3.5)).collect(),
        move_s: (1.0, 2.0),
        noise_g: noise.0,
        gyro_noise: Some(noise.1),
    }
}

fn true_intervals(sim: &accelcal::simulate_log::SimulatedLog) -> Vec<Interval> {
    let t = sim.log.t.as_ref().unwrap();
    sim.intervals
        .iter()
        .map(|&(a, b)| {
            let start = t.iter().position(|&x| x >= a - 1e-9).unwrap();
            let end = t.iter().position(|&x| x >= b - 1e-9).unwrap_or(t.len());
            let (mean, se) = mean_and_se(&sim.log.accel[start..end]);
            Interval {
                start,
                end,
                t_start: a,
                t_end: b,
                mean,
                se,
            }
        })
        .collect()
}

/// Detection, the accelerometer's gauge9 fit, then the gyroscope.
fn run(
    seed: u64,
    rests: usize,
    noise: (f64, f64),
    axis: Option<Vector3<f64>>,
) -> accelcal::Result<(GyroModel, GyroOutcome)> {
    run_walking(seed, rests, noise, axis, 0.0, &GyroOptions::default())
}

/// As [`run`], with the bias a random walk of strength `walk` (rad/s/√s) and options `opts`.
fn run_walking(
    seed: u64,
    rests: usize,
    noise: (f64, f64),
    axis: Option<Vector3<f64>>,
    walk: f64,
    opts: &GyroOptions,
) -> accelcal::Result<(GyroModel, GyroOutcome)> {
    let truth = GyroTruth {
        model: gyro_truth(seed),
        turn_axis: axis,
    };
    let sim = simulate_imu_log_walking(
        &accel_truth(),
        &truth,
        walk,
        &spec(seed, rests, noise),
        &mut noise_rng(seed, 0),
    );
    let acc = common::gauge9(&sim.log)?;
    let out = calibrate_gyro_after(&sim.log, &acc, Model::Gauge9, opts)?;
    Ok((truth.model, out))
}

/// The twelve coefficients (K, E's off-diagonals, b) of a model, and of a calibration's 1σ.
fn values(m: &GyroModel) -> [f64; 12] {
    let mut v = [0.0; 12];
    v[..9].copy_from_slice(&m.params());
    for i in 0..3 {
        v[9 + i] = m.bias[i];
    }
    v
}

fn sigmas(o: &GyroOutcome) -> [f64; 12] {
    let s = &o.calibration.std;
    let mut v = [0.0; 12];
    for i in 0..3 {
        v[i] = s.scale[i];
        v[9 + i] = s.bias[i];
    }
    for (p, &(r, c)) in E_CELLS.iter().enumerate() {
        v[3 + p] = s.misalignment[(r, c)];
    }
    v
}

fn label(k: usize) -> String {
    if k < 9 {
        NAMES[k].to_string()
    } else {
        format!("bg{}", ["x", "y", "z"][k - 9])
    }
}

#[test]
fn noise_free_logs_give_the_truth_to_1e_6() {
    let mut worst: f64 = 0.0;
    for seed in 1..=3 {
        let (truth, out) = run(seed, 14, (0.0, 0.0), None).unwrap();
        let got = values(&out.calibration.model);
        let want = values(&truth);
        for k in 0..12 {
            // Relative to the coefficient's scale: 1 for K, 1 rad for E, 1 rad/s for b.
            let err = (got[k] - want[k]).abs() / want[k].abs().max(1.0);
            worst = worst.max(err);
            assert!(
                err <= 1e-6,
                "seed {seed} {}: {} vs {} ({err:.1e})",
                label(k),
                got[k],
                want[k]
            );
        }
        let [before, after] = out.calibration.fit.rms_direction_error_deg;
        assert!(before > 0.1 && after < 1e-4, "{before} {after}");
    }
    println!("noise-free: largest relative error {worst:.1e}");
}

/// Typical MEMS noise: 3 mg per accelerometer sample, 1e-3 rad/s (0.057 °/s) per gyroscope
/// sample at 100 Hz. Over 200 seeds the RMS error of every coefficient over the RMS of its
/// reported 1σ must lie in [0.8, 1.25].
#[test]
fn reported_sigmas_match_the_scatter_over_200_seeds() {
    let runs: Vec<([f64; 12], [f64; 12])> = (0..200u64)
        .into_par_iter()
        .map(|seed| {
            let (truth, out) = run(100 + seed, 14, (3e-3, 1e-3), None).unwrap();
            let got = values(&out.calibration.model);
            let want = values(&truth);
            let err: Vec<f64> = (0..12).map(|k| got[k] - want[k]).collect();
            (err.try_into().unwrap(), sigmas(&out))
        })
        .collect();
    assert_sigmas_match(&runs);
}

/// Over `runs` of (error, 1σ) per coefficient, the RMS error of every coefficient over the RMS
/// of its 1σ must lie in [0.8, 1.25] (200 draws estimate an RMS to 5 %, 120 to 6.5 %).
fn assert_sigmas_match(runs: &[([f64; 12], [f64; 12])]) {
    let n = runs.len() as f64;
    let mut bad = Vec::new();
    for k in 0..12 {
        let rms_err = (runs.iter().map(|r| r.0[k].powi(2)).sum::<f64>() / n).sqrt();
        let rms_sig = (runs.iter().map(|r| r.1[k].powi(2)).sum::<f64>() / n).sqrt();
        let ratio = rms_err / rms_sig;
        println!(
            "{:<5} RMS error {rms_err:.3e}  RMS 1σ {rms_sig:.3e}  ratio {ratio:.3}",
            label(k)
        );
        if !(0.8..=1.25).contains(&ratio) {
            bad.push(format!("{} {ratio:.3}", label(k)));
        }
    }
    assert!(bad.is_empty(), "ratios outside [0.8, 1.25]: {bad:?}");
}

/// A log turned about the body z axis only: the accelerometer cannot be calibrated from it
/// either, so the truth stands in for it and the simulated rests for the detector's.
#[test]
fn turns_about_one_axis_are_refused_naming_what_they_cannot_see() {
    let seed = 7;
    let truth = GyroTruth {
        model: gyro_truth(seed),
        turn_axis: Some(Vector3::z()),
    };
    let sim = simulate_imu_log(
        &accel_truth(),
        &truth,
        &spec(seed, 14, (3e-3, 1e-3)),
        &mut noise_rng(seed, 0),
    );
    let intervals = true_intervals(&sim);
    let inv = Inverse::new(&accel_truth()).unwrap();
    let e = calibrate_gyro(&sim.log, &intervals, &inv, None, &GyroOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("cannot determine"), "{e}");
    for name in ["Kgx", "Kgy", "Egyx", "Egxy", "Egzx", "Egzy"] {
        assert!(e.contains(name), "{name} missing: {e}");
    }
    assert!(!e.contains("Kgz"), "{e}");
}

/// Per coefficient of K and E over `runs` (error, 1σ): RMS error and RMS 1σ.
fn rms_columns(runs: &[([f64; 9], [f64; 9])]) -> Vec<(f64, f64)> {
    let n = runs.len() as f64;
    (0..9)
        .map(|k| {
            let e = (runs.iter().map(|r| r.0[k].powi(2)).sum::<f64>() / n).sqrt();
            let s = (runs.iter().map(|r| r.1[k].powi(2)).sum::<f64>() / n).sqrt();
            (e, s)
        })
        .collect()
}

/// The K and E errors and 1σ of seeds 300.. with a bias walk whose RMS change over the log is
/// drawn from `walk_deg_h` (°/h), with the bias model chosen by the data and held constant.
fn walking_runs(
    seeds: u64,
    rests: usize,
    walk_deg_h: (f64, f64),
) -> Vec<[([f64; 9], [f64; 9]); 2]> {
    (0..seeds)
        .into_par_iter()
        .map(|s| {
            let seed = 300 + s;
            // Rests of 2–3.5 s, turns of 1–2 s: about 4.3 s per rest.
            let seconds = 4.3 * rests as f64;
            let total = noise_rng(seed, 3000).random_range(walk_deg_h.0..=walk_deg_h.1);
            let walk = total / DEG_PER_H / seconds.sqrt();
            let [chosen, constant] = [None, Some(BiasKind::Constant)].map(|bias_model| {
                let opts = GyroOptions {
                    bias_model,
                    ..GyroOptions::default()
                };
                let (truth, out) =
                    run_walking(seed, rests, (3e-3, 1e-3), None, walk, &opts).unwrap();
                let got = values(&out.calibration.model);
                let want = values(&truth);
                let err: [f64; 9] = std::array::from_fn(|k| got[k] - want[k]);
                let sig: [f64; 9] = std::array::from_fn(|k| sigmas(&out)[k]);
                (err, sig)
            });
            [chosen, constant]
        })
        .collect()
}

/// A bias that walks by 100–1000 °/h over the log: followed, the scale and misalignment
/// errors are at most half the constant bias's, and within their reported 1σ over 100 seeds.
#[test]
fn a_walking_bias_followed_halves_the_errors_with_honest_sigmas() {
    let runs = walking_runs(100, 24, (100.0, 1000.0));
    let chosen: Vec<_> = runs.iter().map(|r| r[0]).collect();
    let constant: Vec<_> = runs.iter().map(|r| r[1]).collect();
    let (a, b) = (rms_columns(&chosen), rms_columns(&constant));
    let mut bad = Vec::new();
    for k in 0..9 {
        let (gain, ratio) = (a[k].0 / b[k].0, a[k].0 / a[k].1);
        println!(
            "{:<5} followed: RMS error {:.3e}, RMS 1σ {:.3e}, ratio {ratio:.3}; constant: RMS \
             error {:.3e}; followed / constant {gain:.3}",
            NAMES[k], a[k].0, a[k].1, b[k].0
        );
        if !(gain <= 0.5) || !(0.8..=1.25).contains(&ratio) {
            bad.push(format!("{} gain {gain:.3} ratio {ratio:.3}", NAMES[k]));
        }
    }
    assert!(bad.is_empty(), "{bad:?}");
}

/// With a constant bias the chosen model loses nothing against the constant bias (today's
/// fit): RMS errors within 5 % over 100 seeds.
#[test]
fn a_constant_bias_loses_nothing() {
    let runs = walking_runs(100, 24, (0.0, 0.0));
    let chosen: Vec<_> = runs.iter().map(|r| r[0]).collect();
    let constant: Vec<_> = runs.iter().map(|r| r[1]).collect();
    let (a, b) = (rms_columns(&chosen), rms_columns(&constant));
    for k in 0..9 {
        println!(
            "{:<5} chosen {:.3e}, constant {:.3e}, ratio {:.3}",
            NAMES[k],
            a[k].0,
            b[k].0,
            a[k].0 / b[k].0
        );
        assert!(
            a[k].0 <= 1.05 * b[k].0,
            "{}: {} vs {}",
            NAMES[k],
            a[k].0,
            b[k].0
        );
    }
}

/// A hand-held log whose accelerometer rests each carry an error of `pose_error_g` per axis
/// beyond their noise (the same over the rest, so that it does not average down), added to
/// the specific force: it tilts each rest's gravity direction, which the gyroscope fit compares
/// its integrated turns with. Returns the truth, the accelerometer's calibration and the log.
fn posed_log(
    seed: u64,
    rests: usize,
    pose_error_g: f64,
) -> (
    GyroModel,
    accelcal::detect::LogCalibration,
    accelcal::io::log::Log,
) {
    let truth = GyroTruth {
        model: gyro_truth(seed),
        turn_axis: None,
    };
    let accel = accel_truth();
    let mut rng = noise_rng(seed, 0);
    let mut sim = simulate_imu_log(&accel, &truth, &spec(seed, rests, (3e-3, 1e-3)), &mut rng);
    common::add_pose_errors(&mut sim, &accel, pose_error_g, 0.0, &mut rng);
    let acc = common::gauge9(&sim.log).unwrap();
    (truth.model, acc, sim.log)
}

#[test]
fn with_a_per_pose_error_the_gyroscopes_sigmas_still_match_the_scatter() {
    // 1 mg per axis tilts each rest by about 1 mrad per component, some five times the noise
    // of a 2–3.5 s rest's mean direction. The pairs take the accelerometer's τ² at both rests
    // (issue 27) in their weights; the 1σ scale with the residuals, so they must stay honest.
    let seeds = 120u64;
    let runs: Vec<([f64; 12], [f64; 12], f64)> = (0..seeds)
        .into_par_iter()
        .map(|seed| {
            let (truth, acc, log) = posed_log(500 + seed, 24, 1e-3);
            let out =
                calibrate_gyro_after(&log, &acc, Model::Gauge9, &GyroOptions::default()).unwrap();
            let tau_g = acc.outcome.calibration.fit.accuracy.as_ref().unwrap().tau_g;
            let (got, want) = (values(&out.calibration.model), values(&truth));
            let err: Vec<f64> = (0..12).map(|k| got[k] - want[k]).collect();
            (err.try_into().unwrap(), sigmas(&out), tau_g)
        })
        .collect();
    let mean_tau = runs.iter().map(|r| r.2).sum::<f64>() / seeds as f64;
    println!("accelerometer τ: mean {:.3} mg", mean_tau * 1e3);
    // The accelerometer sees the 1 mg error as its τ (the radial part of 1 mg per axis).
    assert!((mean_tau - 1e-3).abs() < 0.2e-3, "{mean_tau}");
    let pairs: Vec<([f64; 12], [f64; 12])> = runs.iter().map(|r| (r.0, r.1)).collect();
    assert_sigmas_match(&pairs);
}
