//! The static navigation test against inertial error theory (docs/navigation.md; issue 6).
//!
//! Reference values (WGS-84 a = 6378137 m, L = 45.78° N, ω_ie = 7.292115e-5 rad/s,
//! ω_s = √(g/R) ≈ 1.2405e-3 rad/s):
//! - accelerometer bias ∇ alone: Schuler oscillation of peak 2a∇/g = 127.56 m for ∇ = 1e-5 g,
//!   maxima 2π/ω_s ≈ 84.4 min apart;
//! - gyro drift ε about the polar axis: secular error a cos L ε t = 10.06 nmi in 24 h for
//!   0.01 °/h, all of it in longitude;
//! - east gyro drift ε_E: the 24-h (Earth-rate) mode δL = −(ε_E/ω_ie) sin ω_ie t,
//!   δλ cos L = (ε_E/ω_ie) sin L (1 − cos ω_ie t), peak 2a(ε_E/ω_ie) sin L = 3.281 nmi at 12 h,
//!   plus a Schuler ripple of amplitude a ε_E/ω_s = 0.135 nmi that Foucault rotation turns
//!   mostly eastward by 12 h, giving the 3.38 nmi peak.
//!
//! The 24-h cases run at 10 Hz: the unit is static, every input is constant, and the integration
//! error of the Schuler and Earth-rate loops scales with (ω T)² < 2e-8, so the rate barely
//! matters; `sample_rate_barely_matters_at_rest` checks that against 100 Hz. The perfect-sensor
//! and Schuler cases run at 100 Hz.

use nalgebra::Vector3;
use sins::earth::{EARTH_RATE_RAD_S, SEMI_MAJOR_AXIS_M, normal_gravity};
use sins::static_test::{RAD_S_PER_DEG_H, RAD_SQRT_S_PER_DEG_SQRT_H};
use sins::{
    Alignment, Attitude, BodyVector, Geodetic, GyroErrors, SinsError, StaticImu, StaticTestConfig,
    StaticTestResult, run_static_test,
};

const NMI: f64 = 1852.0;

fn lat() -> f64 {
    45.78f64.to_radians()
}

/// 0.01 °/h in rad/s.
fn eps() -> f64 {
    0.01 * RAD_S_PER_DEG_H
}

fn perfect(f: Vector3<f64>) -> Vector3<f64> {
    f
}

fn config(hours: f64, rate_hz: f64, gyro: GyroErrors) -> StaticTestConfig {
    StaticTestConfig {
        hours,
        rate_hz,
        gyro,
        ..StaticTestConfig::default()
    }
}

fn gyro_bias(x: f64, y: f64, z: f64) -> GyroErrors {
    GyroErrors {
        bias_rad_s: BodyVector::new(x, y, z),
        arw_rad_sqrt_s: 0.0,
    }
}

/// The local maxima `(t_s, value)` of a series, above `floor`.
fn maxima(t: &[f64], e: &[f64], floor: f64) -> Vec<(f64, f64)> {
    (1..e.len() - 1)
        .filter(|&i| e[i] > floor && e[i] > e[i - 1] && e[i] >= e[i + 1])
        .map(|i| (t[i], e[i]))
        .collect()
}

fn east_gyro_24h(alignment: Alignment) -> StaticTestResult {
    let c = StaticTestConfig {
        alignment,
        ..config(24.0, 10.0, gyro_bias(0.0, eps(), 0.0))
    };
    run_static_test(&c, perfect).unwrap()
}

#[test]
fn perfect_sensors_stay_within_one_metre_for_24_hours() {
    // Level at the default place, 100 Hz: the full 8.64 million steps of the real experiment.
    let r = run_static_test(&config(24.0, 100.0, GyroErrors::none()), perfect).unwrap();
    assert!(
        r.max_error_nmi * NMI <= 1.0,
        "max {} m",
        r.max_error_nmi * NMI
    );
    assert_eq!(r.steps, 8_640_000);
    assert_eq!(r.times_s.len(), 86_401);
    assert_eq!(r.times_s[0], 0.0);
    assert_eq!(r.times_s[86_400], 86_400.0);
    assert_eq!(r.error_nmi[0], 0.0);

    // Tilted and turned, so that every body axis sees gravity and Earth rate and rounding in the
    // attitude update is not hidden by symmetry. 10 Hz (see the module comment).
    let tilted = StaticTestConfig {
        attitude: Attitude::from_euler(5f64.to_radians(), -3f64.to_radians(), 123f64.to_radians()),
        ..config(24.0, 10.0, GyroErrors::none())
    };
    let r = run_static_test(&tilted, perfect).unwrap();
    assert!(
        r.max_error_nmi * NMI <= 1.0,
        "tilted: max {} m",
        r.max_error_nmi * NMI
    );
}

#[test]
fn north_accelerometer_bias_gives_the_schuler_oscillation() {
    // ∇ = 1e-5 g on the forward (= north, heading 0) axis, perfect gyros, 3 h at 100 Hz.
    let g = normal_gravity(lat(), 150.0);
    let r = run_static_test(&config(3.0, 100.0, GyroErrors::none()), |f| {
        f + Vector3::new(1e-5 * g, 0.0, 0.0)
    })
    .unwrap();
    // Peak 2a∇/g: ±3 % allows for R_M + h and the Foucault rotation of the oscillation (both
    // well under 1 % here) — the simulation gives 127.3 m.
    let peak_m = r.max_error_nmi * NMI;
    let theory_m = 2.0 * SEMI_MAJOR_AXIS_M * 1e-5;
    assert!((peak_m - 127.6).abs() < 0.03 * 127.6, "peak {peak_m} m");
    assert!((peak_m - theory_m).abs() < 0.03 * theory_m);
    // A positive forward bias looks like a northward acceleration: the first excursion is north.
    let i = r.times_s.iter().position(|&t| t == 2520.0).unwrap();
    assert!(
        r.north_error_m[i] > 100.0,
        "north error at 42 min: {}",
        r.north_error_m[i]
    );

    // Maxima of the magnitude at π/ω_s and 3π/ω_s: 84.3 min apart (±1 % = ±0.8 min, far more
    // than the 1 s sampling of the series).
    let m = maxima(&r.times_s, &r.error_nmi, 0.5 * r.max_error_nmi);
    assert!(m.len() >= 2, "maxima {m:?}");
    let gap_min = (m[1].0 - m[0].0) / 60.0;
    assert!((gap_min - 84.3).abs() < 0.01 * 84.3, "gap {gap_min} min");
}

#[test]
fn polar_axis_gyro_drift_grows_secularly() {
    // ε about the polar axis: x (north) = ε cos L, z (down) = −ε sin L, 24 h.
    let (l, e) = (lat(), eps());
    let r = run_static_test(
        &config(24.0, 10.0, gyro_bias(e * l.cos(), 0.0, -e * l.sin())),
        perfect,
    )
    .unwrap();
    let theory_nmi = SEMI_MAJOR_AXIS_M * l.cos() * e * 86_400.0 / NMI;
    assert!((theory_nmi - 10.06).abs() < 0.005);
    // ±5 %: the secular term is exact in the linear theory; what rides on it is the Schuler
    // ripple (≤ a ε/ω_s = 0.135 nmi, 1.3 %). The simulation gives 10.059 nmi.
    assert!(
        (r.final_error_nmi - theory_nmi).abs() < 0.05 * theory_nmi,
        "final {} nmi vs {theory_nmi}",
        r.final_error_nmi
    );
    // The gyros claim the Earth turns faster than it does: the computed longitude runs ahead
    // (east error positive) and the latitude stays put to within the Schuler ripple.
    let east = *r.east_error_m.last().unwrap();
    let north = *r.north_error_m.last().unwrap();
    assert!(east > 0.95 * theory_nmi * NMI, "east {east} m");
    assert!(north.abs() < 0.135 * NMI * 1.5, "north {north} m");
    // Secular: at 12 h the error is half the 24-h value (the ripple again bounds the gap).
    let half = r.error_nmi[43_200];
    assert!((half - theory_nmi / 2.0).abs() < 0.2, "12 h: {half} nmi");
}

#[test]
fn east_gyro_drift_gives_the_earth_rate_oscillation() {
    let r = east_gyro_24h(Alignment::TrueAttitude);
    let (l, e) = (lat(), eps());
    // The brief's reference 3.38 nmi ± 5 %.
    assert!(
        (r.max_error_nmi - 3.38).abs() < 0.05 * 3.38,
        "peak {} nmi",
        r.max_error_nmi
    );
    // Theory: the 24-h mode's peak 2a(ε/ω_ie) sin L = 3.281 nmi, ± the Schuler ripple bound
    // a ε/ω_s (0.135 nmi) — a band that a wrong sign of sin L or a missing Coriolis term misses.
    let mode = 2.0 * SEMI_MAJOR_AXIS_M * (e / EARTH_RATE_RAD_S) * l.sin() / NMI;
    let ripple = SEMI_MAJOR_AXIS_M * e / (9.806 / 6.37e6f64).sqrt() / NMI;
    assert!((mode - 3.281).abs() < 0.002 && (ripple - 0.135).abs() < 0.002);
    assert!(
        (r.max_error_nmi - mode).abs() <= ripple,
        "peak {} nmi, mode {mode}, ripple {ripple}",
        r.max_error_nmi
    );
    // The peak comes half an Earth period in (12 h, shifted by < one Schuler period, 84 min),
    // and after a full period the 24-h mode has closed: only the ripple is left.
    let t_h = r.max_error_time_s / 3600.0;
    assert!((t_h - 12.0).abs() < 1.4, "peak at {t_h} h");
    assert!(
        r.final_error_nmi < ripple * 1.2,
        "final {} nmi",
        r.final_error_nmi
    );
    // At 6 h the mode is δL = −(ε/ω_ie) sin(π/2): a southward error of a ε/ω_ie = 2.29 nmi.
    let n6 = r.north_error_m[21_600] / NMI;
    let want = -SEMI_MAJOR_AXIS_M * e / EARTH_RATE_RAD_S / NMI;
    assert!(
        (n6 - want).abs() <= ripple,
        "north at 6 h: {n6} nmi, want {want}"
    );
}

#[test]
fn sample_rate_barely_matters_at_rest() {
    // Justifies the 10 Hz runs: the east-gyro case over 3 h at 10 Hz and at 100 Hz. The errors
    // are ~0.5 nmi; differences of order (ω_s T)² relative are ~1e-8 nmi, and 1e-4 nmi (0.2 m)
    // leaves room for the different number of rounding steps.
    let c10 = config(3.0, 10.0, gyro_bias(0.0, eps(), 0.0));
    let c100 = StaticTestConfig {
        rate_hz: 100.0,
        ..c10
    };
    let (a, b) = (
        run_static_test(&c10, perfect).unwrap(),
        run_static_test(&c100, perfect).unwrap(),
    );
    assert_eq!(a.times_s, b.times_s);
    let worst = a
        .error_nmi
        .iter()
        .zip(&b.error_nmi)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(a.max_error_nmi > 0.3);
    assert!(worst < 1e-4, "max difference {worst} nmi");
}

#[test]
fn coarse_alignment_absorbs_east_gyro_and_level_accel_biases() {
    // Classical result: coarse alignment turns an east gyro bias into a heading error
    // ε_E/(ω_ie cos L) whose Earth-rate leakage cancels the bias exactly, so the 3.38 nmi of the
    // unaligned case disappear.
    let r = east_gyro_24h(Alignment::coarse_60s());
    let expected_heading = eps() / (EARTH_RATE_RAD_S * lat().cos());
    assert!(
        (r.initial_attitude_error_rad - expected_heading).abs() < 1e-3 * expected_heading,
        "alignment error {} rad",
        r.initial_attitude_error_rad
    );
    assert!(
        r.max_error_nmi < 0.01,
        "east gyro, aligned: {} nmi",
        r.max_error_nmi
    );

    // A level accelerometer bias ∇ becomes a tilt ∇/g that cancels it, so the 127.6 m Schuler
    // oscillation goes. The tilt leaks Earth rate instead: an apparent north drift
    // (∇/g)·ω_ie sin L = 5.2e-10 rad/s, whose error a·ε·(t − sin(ω_s t)/ω_s) is 34 m at 3 h.
    // That short-time formula ignores the Earth-rate coupling (ω_ie t = 0.79 rad at 3 h), so
    // only ±30 % is claimed.
    let g = normal_gravity(lat(), 150.0);
    let c = StaticTestConfig {
        alignment: Alignment::coarse_60s(),
        ..config(3.0, 10.0, GyroErrors::none())
    };
    let r = run_static_test(&c, |f| f + Vector3::new(1e-5 * g, 0.0, 0.0)).unwrap();
    let leak = 1e-5 * EARTH_RATE_RAD_S * lat().sin();
    let ws = (g / SEMI_MAJOR_AXIS_M).sqrt();
    let t = 10_800.0;
    let predicted_m = SEMI_MAJOR_AXIS_M * leak * (t - (ws * t).sin() / ws);
    let final_m = r.final_error_nmi * NMI;
    assert!(
        (final_m - predicted_m).abs() < 0.3 * predicted_m,
        "accel bias, aligned: {final_m} m at 3 h, predicted {predicted_m} m"
    );
    // Most of that error is east (a north-axis drift tilts about north, moving the solution
    // east–west; the Earth-rate coupling turns part of it north, 18 m of 35 m), unlike the
    // purely northward first excursion of the unaligned Schuler oscillation.
    let (n, e) = (
        *r.north_error_m.last().unwrap(),
        *r.east_error_m.last().unwrap(),
    );
    assert!(e.abs() > 1.3 * n.abs(), "north {n} m, east {e} m");
}

#[test]
fn angle_random_walk_is_reproducible_from_the_seed() {
    let c = StaticTestConfig {
        seed: 7,
        ..config(1.0, 10.0, GyroErrors::from_deg_per_hour([0.0; 3], 0.001))
    };
    let a = run_static_test(&c, perfect).unwrap();
    let b = run_static_test(&c, perfect).unwrap();
    assert_eq!(a, b);
    let other = run_static_test(&StaticTestConfig { seed: 8, ..c }, perfect).unwrap();
    assert_ne!(a.error_nmi, other.error_nmi);
    // ARW alone must move the solution, but only by a Schuler-bounded amount: a tilt random
    // walk of 0.001 °/√h·√1 h = 1.7e-5 rad is worth a·1.7e-5 ≈ 0.06 nmi, and the 1-h excursion
    // of a random walk through the Schuler loop is a few of those; 0.5 nmi would mean a units
    // error (°/√h taken as °/√s is 60 times larger).
    assert!(
        a.max_error_nmi > 0.01 && a.max_error_nmi < 0.5,
        "{}",
        a.max_error_nmi
    );
}

#[test]
fn gyro_noise_has_the_configured_density() {
    // ARW N gives rate samples with σ = N·√rate. With 3·40 000 draws the sample σ has a relative
    // standard error of 1/√(2·120 000) = 0.2 %; 1 % is five of those.
    let c = config(
        1.0,
        100.0,
        GyroErrors::from_deg_per_hour([0.5, -0.2, 0.1], 0.01),
    );
    let mut imu = StaticImu::new(&c).unwrap();
    let truth = imu.true_angular_rate() + c.gyro.bias_rad_s;
    let n = 40_000;
    let (mut s1, mut s2) = (0.0, 0.0);
    for _ in 0..n {
        let d = (imu.next_gyro() - truth).raw();
        s1 += d.sum();
        s2 += d.norm_squared();
    }
    let m = 3.0 * n as f64;
    let sigma = (s2 / m - (s1 / m).powi(2)).sqrt();
    let want = 0.01 * RAD_SQRT_S_PER_DEG_SQRT_H * 100f64.sqrt();
    assert!((sigma / want - 1.0).abs() < 0.01, "σ {sigma}, want {want}");
    // The mean is the bias: its standard error is σ/√n = 0.5 % of σ ≈ 1e-8 rad/s.
    assert!((s1 / m).abs() < 5.0 * want / (m).sqrt());
}

#[test]
fn bad_configuration_is_an_error_not_a_panic() {
    let ok = StaticTestConfig::default();
    for rate_hz in [0.0, -100.0, f64::NAN, f64::INFINITY, 0.5] {
        let c = StaticTestConfig { rate_hz, ..ok };
        assert!(matches!(
            run_static_test(&c, perfect),
            Err(SinsError::InvalidRate { .. })
        ));
    }
    for hours in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e6] {
        let c = StaticTestConfig { hours, ..ok };
        assert!(matches!(
            run_static_test(&c, perfect),
            Err(SinsError::InvalidDuration { .. })
        ));
    }
    let c = StaticTestConfig {
        alignment: Alignment::Coarse { duration_s: 0.0 },
        ..ok
    };
    assert!(run_static_test(&c, perfect).is_err());
    let c = StaticTestConfig {
        gyro: GyroErrors {
            arw_rad_sqrt_s: -1.0,
            ..GyroErrors::none()
        },
        ..ok
    };
    assert!(run_static_test(&c, perfect).is_err());
    let c = StaticTestConfig {
        gyro: gyro_bias(f64::NAN, 0.0, 0.0),
        ..ok
    };
    assert!(run_static_test(&c, perfect).is_err());
    let c = StaticTestConfig {
        attitude: Attitude::from_euler(f64::NAN, 0.0, 0.0),
        ..ok
    };
    assert!(matches!(
        run_static_test(&c, perfect),
        Err(SinsError::InvalidAttitude { .. })
    ));
    assert!(matches!(
        Geodetic::from_degrees(90.0, 0.0, 0.0),
        Err(SinsError::InvalidLatitude { .. })
    ));
    let short = config(0.01, 10.0, GyroErrors::none());
    assert_eq!(
        run_static_test(&short, |_| Vector3::new(f64::NAN, 0.0, 0.0)),
        Err(SinsError::NonFiniteAccelerometer)
    );
}
