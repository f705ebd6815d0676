//! Hand-held logs as people record them (issue 21): brief pauses, a long rest split by a
//! disturbance, the only pose near an axis, a named model on few orientations, and the
//! identifiability warning of a nearly perfect sensor.

mod common;
use accelcal::coefficients::{COUNT, Coefficients, Model, NAMES};
use accelcal::detect::{DetectOptions, Detector, calibrate_log, calibrate_log_auto};
use accelcal::model::forward;
use accelcal::simulate::noise_rng;
use accelcal::simulate_log::{LogSpec, SimulatedLog, simulate_log, simulate_log_with};
use common::{gauge9, units};
use nalgebra::{UnitQuaternion, Vector3};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// A MEMS-like accelerometer in m/s², in the gauge9 frame so that estimates compare with it.
fn truth() -> Coefficients {
    let mut c = accelcal::simulate_log::mems_accel();
    c.0[6] = 1e-3;
    c.0[7] = -2e-3;
    c.0[9] = 1.5e-3;
    c
}

fn zero() -> Coefficients {
    Coefficients([0.0; COUNT])
}

/// Asserts that every free coefficient of `model` is within `n` of its 1σ of the truth.
fn within_sigma(cal: &accelcal::Calibration, truth: &Coefficients, n: f64) {
    for &k in cal.model.free() {
        let err = (cal.coefficients.0[k] - truth.0[k]).abs();
        let s = cal.std[k].unwrap();
        assert!(
            err <= n * s,
            "{}: error {err:.3e} > {n}σ = {:.3e}",
            NAMES[k],
            n * s
        );
    }
}

/// A 6 s initial rest (the rest noise), then 24 pauses of 0.3–0.8 s joined by 0.8–1.5 s turns:
/// a hand-held session with brief pauses.
fn brief_pauses(seed: u64) -> SimulatedLog {
    let mut rng = noise_rng(seed, 1000);
    let mut static_s = vec![6.0];
    static_s.extend((0..24).map(|_| rng.random_range(0.3..0.8)));
    let spec = LogSpec {
        rate: 100.0,
        static_s,
        move_s: (0.8, 1.5),
        noise_g: 2e-3,
        gyro_noise: None,
    };
    simulate_log(&truth(), &spec, &mut noise_rng(seed, 0))
}

/// Pauses of 0.3–0.8 s are found (the 1 s window alone cannot see them) and calibrate gauge9
/// within 3σ of the truth, each weighted by its own standard error.
#[test]
fn pauses_of_a_third_of_a_second_are_found_and_calibrate_within_3_sigma() {
    for seed in [1, 2, 3] {
        let sim = brief_pauses(seed);
        let long_only = DetectOptions {
            min_rest_s: Some(1.0),
            ..DetectOptions::default()
        };
        let d = Detector::new(&sim.log, &long_only).unwrap();
        let before = (2..=10).map(|k| d.detect(f64::from(k)).kept.len()).max();
        assert!(
            before < Some(5),
            "seed {seed}: the 1 s window found {before:?}"
        );
        let got = calibrate_log_auto(&sim.log, &DetectOptions::default(), &zero(), &units())
            .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        assert!(
            got.intervals.len() >= 20,
            "seed {seed}: {} intervals",
            got.intervals.len()
        );
        // Every interval found overlaps one simulated rest and reads what that rest reads,
        // within the stillness tolerance (3 mg) or 4 standard errors: none is a turn.
        for iv in &got.intervals {
            let rest = sim
                .intervals
                .iter()
                .position(|&(a, b)| iv.t_start < b && iv.t_end > a)
                .unwrap_or_else(|| panic!("seed {seed}: {:.2} s is in no rest", iv.t_start));
            let want = forward(&truth(), &sim.orientations[rest]);
            let off = (iv.mean - want).norm();
            assert!(
                off < (3e-3 * 9.81f64).max(4.0 * iv.se.norm()),
                "seed {seed}: {:.2}–{:.2} s reads {off:.4} m/s² off rest {:?}",
                iv.t_start,
                iv.t_end,
                sim.intervals[rest]
            );
        }
        let cal = &got.outcome.calibration;
        assert_eq!(cal.model, Model::Gauge9);
        within_sigma(cal, &truth(), 3.0);
    }
}

/// A 24 s rest disturbed twice by a 0.2 s vibration, while the sensor drifts by 1 mg: the
/// pieces are one rest, counted once, with one mean over their samples.
#[test]
fn a_long_rest_split_by_a_disturbance_and_a_drift_counts_once() {
    let spec = LogSpec {
        rate: 100.0,
        static_s: vec![5.0, 4.0, 24.0, 4.0, 5.0, 4.0, 4.0],
        move_s: (1.0, 2.0),
        noise_g: 3e-3,
        gyro_noise: None,
    };
    let mut sim = simulate_log(&truth(), &spec, &mut noise_rng(7, 0));
    let (a, b) = sim.intervals[2];
    let t = sim.log.t.clone().unwrap();
    let mut rng = noise_rng(7, 1);
    let shake = Normal::new(0.0, 0.3).unwrap();
    for (j, &tj) in t.iter().enumerate() {
        if tj < a || tj >= b {
            continue;
        }
        // 1 mg of slow drift along x over the rest (in m/s²: K ≈ 9.85 per g).
        sim.log.accel[j].x += 9.85e-3 * (tj - a) / (b - a);
        let jolt = (tj - a - 8.0).abs() < 0.1 || (tj - a - 16.0).abs() < 0.1;
        if jolt {
            sim.log.accel[j] += Vector3::from_fn(|_, _| shake.sample(&mut rng));
        }
    }
    let d = Detector::new(&sim.log, &DetectOptions::default()).unwrap();
    for k in [2.0, 4.0, 6.0] {
        let found = d.detect(k);
        let spanning: Vec<_> = found
            .kept
            .iter()
            .filter(|iv| iv.t_end > a + 8.0 && iv.t_start < a + 16.0)
            .collect();
        assert_eq!(spanning.len(), 1, "k = {k}: {:?}", found.kept);
        let iv = spanning[0];
        assert!(
            iv.t_start < a + 7.9 && iv.t_end > a + 16.1,
            "k = {k}: {:.2}–{:.2} s",
            iv.t_start,
            iv.t_end
        );
        assert_eq!(found.kept.len(), spec.static_s.len(), "k = {k}");
        assert_eq!(
            accelcal::detect::choose::distinct_orientations(&found.kept),
            spec.static_s.len()
        );
        // Its mean is that of its pieces: within its standard error of the mean over the
        // rest's samples outside the jolts, computed here.
        let quiet: Vec<Vector3<f64>> = (iv.start..iv.end)
            .filter(|&j| {
                let u = t[j] - a;
                (u - 8.0).abs() > 0.6 && (u - 16.0).abs() > 0.6
            })
            .map(|j| sim.log.accel[j])
            .collect();
        let mean = quiet.iter().sum::<Vector3<f64>>() / quiet.len() as f64;
        assert!(
            (iv.mean - mean).norm() < 3.0 * iv.se.norm().max(1e-4),
            "k = {k}: {:?} vs {mean:?}",
            iv.mean
        );
    }
}

/// An attitude whose specific force is `g` (unit, in the body frame).
fn facing(g: Vector3<f64>, spin: f64) -> UnitQuaternion<f64> {
    // The body-to-world rotation that takes g (body) to +z (world), then a turn about z.
    let to_up = UnitQuaternion::rotation_between(&g, &Vector3::z()).unwrap_or_else(|| {
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
    });
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), spin) * to_up
}

/// Random unit vectors with x ≥ −0.3: no pose near −x.
fn without_minus_x(rng: &mut ChaCha8Rng, count: usize) -> Vec<Vector3<f64>> {
    let normal = Normal::new(0.0, 1.0).unwrap();
    let mut out = Vec::new();
    while out.len() < count {
        let v = Vector3::from_fn(|_, _| normal.sample(rng)).normalize();
        if v.x >= -0.3 {
            out.push(v);
        }
    }
    out
}

/// 16 poses, one of them −x, held with a shakier hand (noise 2.6× the others'): only the
/// larger k find it, and the normalized cost alone, which it raises, would drop it.
fn one_minus_x(seed: u64) -> (SimulatedLog, usize) {
    let mut rng = noise_rng(seed, 2000);
    let mut dirs = without_minus_x(&mut rng, 15);
    let at = 5 + (seed as usize % 8);
    dirs.insert(at, -Vector3::x());
    let static_s: Vec<f64> = (0..dirs.len())
        .map(|_| rng.random_range(3.0..5.0))
        .collect();
    let spec = LogSpec {
        rate: 100.0,
        static_s,
        move_s: (1.0, 2.0),
        noise_g: 2e-3,
        gyro_noise: None,
    };
    let spins: Vec<f64> = (0..dirs.len())
        .map(|_| rng.random_range(0.0..std::f64::consts::TAU))
        .collect();
    let mut sim = simulate_log_with(&truth(), &spec, &mut noise_rng(seed, 0), |p, _| {
        facing(dirs[p], spins[p])
    });
    let (a, b) = sim.intervals[at];
    let t = sim.log.t.clone().unwrap();
    let tremor = Normal::new(0.0, 2.4 * 2e-3 * 9.8).unwrap();
    let mut r = noise_rng(seed, 3000);
    for (j, &tj) in t.iter().enumerate() {
        if tj >= a && tj < b {
            sim.log.accel[j] += Vector3::from_fn(|_, _| tremor.sample(&mut r));
        }
    }
    (sim, at)
}

#[test]
fn the_choice_of_k_keeps_the_only_minus_x_pose_that_the_cost_alone_would_drop() {
    let mut shown = 0;
    for seed in 0..12 {
        let (sim, _) = one_minus_x(seed);
        let got = gauge9(&sim.log).unwrap();
        let minus_x =
            |ivs: &[accelcal::detect::Interval]| ivs.iter().any(|iv| iv.mean.normalize().x < -0.95);
        // The new rule always keeps it.
        assert!(minus_x(&got.intervals), "seed {seed}: the −x pose was lost");
        let chosen = got.trials.iter().find(|t| t.k == got.k).unwrap();
        let cheapest = got
            .trials
            .iter()
            .filter(|t| t.cost.is_some())
            .min_by(|a, b| a.cost.unwrap().total_cmp(&b.cost.unwrap()))
            .unwrap();
        let d = Detector::new(&sim.log, &DetectOptions::default()).unwrap();
        if !minus_x(&d.detect(cheapest.k).kept) {
            // Here the normalized cost alone would have chosen a k without the −x pose.
            assert!(cheapest.axes < chosen.axes, "seed {seed}: {:?}", got.trials);
            let cal = &got.outcome.calibration;
            for k in 0..3 {
                let err = (cal.coefficients.0[k] - truth().0[k]).abs();
                assert!(
                    err <= 3.0 * cal.std[k].unwrap(),
                    "seed {seed}: {}",
                    NAMES[k]
                );
            }
            shown += 1;
        }
    }
    assert!(
        shown > 0,
        "no log in which the cost alone drops the −x pose"
    );
}

/// A model the user names is fitted from p + 1 distinct orientations, with a warning; auto
/// keeps its margin and refuses the same log.
#[test]
fn a_named_model_is_fitted_from_p_plus_1_orientations_with_a_warning() {
    // scale-bias: p = 6, seven poses in spread directions.
    let dirs = [
        Vector3::new(1.0, 0.0, 0.0),
        Vector3::new(-1.0, 0.0, 0.0),
        Vector3::new(0.0, 1.0, 0.0),
        Vector3::new(0.0, -1.0, 0.0),
        Vector3::new(0.0, 0.0, 1.0),
        Vector3::new(0.0, 0.0, -1.0),
        Vector3::new(1.0, 1.0, 1.0).normalize(),
    ];
    let spec = LogSpec {
        rate: 100.0,
        static_s: vec![5.0; 7],
        move_s: (1.0, 2.0),
        noise_g: 2e-3,
        gyro_noise: None,
    };
    let mut t = truth();
    t.0[6..].fill(0.0);
    let sim = simulate_log_with(&t, &spec, &mut noise_rng(5, 0), |p, _| facing(dirs[p], 0.3));
    let got = calibrate_log(
        &sim.log,
        &DetectOptions::default(),
        Model::ScaleBias,
        &zero(),
        &units(),
    )
    .unwrap();
    assert_eq!(got.intervals.len(), 7);
    assert!(
        got.warnings
            .iter()
            .any(|w| w.contains("7 distinct orientations") && w.contains("only 1 degree")),
        "{:?}",
        got.warnings
    );
    let cal = &got.outcome.calibration;
    for k in 0..6 {
        let err = (cal.coefficients.0[k] - t.0[k]).abs();
        let tol = if k < 3 { 1e-3 * t.0[k] } else { 1e-3 };
        assert!(err < tol, "{}: {err:.2e}", NAMES[k]);
    }
    let auto = calibrate_log_auto(&sim.log, &DetectOptions::default(), &zero(), &units());
    let e = auto.unwrap_err().to_string();
    assert!(e.contains("too few distinct orientations"), "{e}");
}

/// A nearly perfect sensor (no bias, no misalignment) fitted with gauge9: its near-zero
/// coefficients have tiny 1σ, so nothing is "not identifiable" — though each 1σ is larger than
/// its value, which the old rule flagged.
#[test]
fn a_perfect_sensor_has_no_not_identifiable_warning() {
    let spec = LogSpec {
        rate: 100.0,
        static_s: (0..20).map(|j| 3.0 + (j % 3) as f64).collect(),
        move_s: (1.0, 2.0),
        noise_g: 2e-3,
        gyro_noise: None,
    };
    let sim = simulate_log(&Coefficients::ideal(9.81), &spec, &mut noise_rng(11, 0));
    let got = gauge9(&sim.log).unwrap();
    let cal = &got.outcome.calibration;
    assert!(
        cal.not_identifiable.is_empty(),
        "{:?}",
        cal.not_identifiable_names()
    );
    assert_eq!(cal.not_identifiable_warning(), None);
    let old: Vec<&str> = cal
        .model
        .free()
        .iter()
        .filter(|&&k| cal.std[k].unwrap() > cal.coefficients.0[k].abs())
        .map(|&k| NAMES[k])
        .collect();
    assert!(
        !old.is_empty(),
        "the old rule would flag nothing here either"
    );
    // And a coefficient the data cannot fix is still named, in physical terms: six poses in
    // the axis directions leave gauge9's misalignments to the noise.
    let mut few = cal.clone();
    few.std[7] = Some(0.05);
    few.not_identifiable =
        accelcal::gauge::not_identifiable(&few.coefficients, &few.std, few.model.free());
    let w = few.not_identifiable_warning().unwrap();
    assert!(w.contains("Exy ± 50.0 mrad"), "{w}");
}

/// The measurement behind the default shortest rest (docs/logs.md): logs of 24 pauses of one
/// length L (5 mg noise, 100 Hz, 0.8–1.5 s turns), searched with shortest rest d; per (d, L)
/// the share of pauses found, the intervals that read off their rest (a turn taken for a
/// pause) and the largest scale-factor error in σ. Run with
/// `cargo test -p accelcal --test detect_handheld -- --ignored --nocapture min_rest`.
#[test]
#[ignore]
fn min_rest_measurement() {
    println!("d (s)  L (s)  found  off  max |ΔK|/σ");
    for d in [0.1, 0.15, 0.2, 0.25, 0.3, 0.4] {
        for pause in [0.2, 0.25, 0.3, 0.4] {
            let (mut found, mut off, mut worst) = (0, 0, 0.0f64);
            for seed in 0..5 {
                let mut static_s = vec![6.0];
                static_s.extend(std::iter::repeat_n(pause, 24));
                let spec = LogSpec {
                    rate: 100.0,
                    static_s,
                    move_s: (0.8, 1.5),
                    noise_g: 5e-3,
                    gyro_noise: None,
                };
                let sim = simulate_log(&truth(), &spec, &mut noise_rng(seed, 0));
                let opts = DetectOptions {
                    min_rest_s: Some(d),
                    ..DetectOptions::default()
                };
                let Ok(got) = calibrate_log_auto(&sim.log, &opts, &zero(), &units()) else {
                    continue;
                };
                let mut hit = vec![false; sim.intervals.len()];
                for iv in &got.intervals {
                    let rest = sim
                        .intervals
                        .iter()
                        .position(|&(a, b)| iv.t_start < b && iv.t_end > a);
                    match rest {
                        Some(r) => {
                            let want = forward(&truth(), &sim.orientations[r]);
                            if (iv.mean - want).norm() > (3e-3 * 9.81f64).max(4.0 * iv.se.norm()) {
                                off += 1;
                            }
                            hit[r] = true;
                        }
                        None => off += 1,
                    }
                }
                found += hit[1..].iter().filter(|h| **h).count();
                let cal = &got.outcome.calibration;
                for k in 0..3 {
                    let z = (cal.coefficients.0[k] - truth().0[k]).abs() / cal.std[k].unwrap();
                    worst = worst.max(z);
                }
            }
            println!(
                "{d:5.2}  {pause:5.2}  {:4.0} %  {off:3}  {worst:.1}",
                100.0 * found as f64 / 120.0
            );
        }
    }
}
