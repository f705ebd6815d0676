//! `accelcal noise` end to end: a real static rest of the MPU-9150 logs, a moving log, a
//! short log, units, calibration and the refusals.

mod common;

use common::{json, stderr};
use std::path::{Path, PathBuf};
use std::process::Output;

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data").join(rel)
}

/// `accelcal` with the words of `line` (no word contains a space here) in `dir`.
fn run(dir: &Path, line: &str) -> Output {
    common::accelcal(dir, &line.split_whitespace().collect::<Vec<_>>())
}

/// Lines 14961–15875 of imu0.log: its last rest (9 s, found by the detector; see
/// crates/accelcal/tests/noise_real.rs), written to `dir`/rest.txt.
fn rest_segment(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(data("mpu9150/imu0.log")).unwrap();
    let seg: String = text
        .lines()
        .skip(14960)
        .take(915)
        .map(|l| format!("{l}\n"))
        .collect();
    let p = dir.join("rest.txt");
    std::fs::write(&p, seg).unwrap();
    p
}

fn column(path: &Path, k: usize) -> Vec<f64> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| l.split_whitespace().nth(k).unwrap().parse().unwrap())
        .collect()
}

fn sample_sd(v: &[f64]) -> f64 {
    let m = v.iter().sum::<f64>() / v.len() as f64;
    (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
}

const SI: &str = "--rate 100 --unit m/s^2 --gyro-unit rad/s";

#[test]
fn a_real_rest_gives_kalibr_keys_and_n_matching_its_sample_sigma() {
    let dir = tempfile::tempdir().unwrap();
    let seg = rest_segment(dir.path());
    let line = format!("noise rest.txt {SI} --out imu.yaml --json --plot allan.svg");
    let o = run(dir.path(), &line);
    assert!(o.status.success(), "{}", stderr(&o));
    let j = json(&o);
    for axis in 0..3 {
        let n = j["accelerometer"]["noise_density"][axis].as_f64().unwrap();
        let sd = sample_sd(&column(&seg, axis));
        // White noise sampled at 100 Hz: σ_sample = N·√rate (to the 5 % that a 9 s rest of
        // 915 samples allows).
        assert!(
            (n * 10.0 / sd - 1.0).abs() < 0.05,
            "accelerometer {axis}: {n} vs σ {sd}"
        );
        let std = j["accelerometer"]["std"]["noise_density"][axis]
            .as_f64()
            .unwrap();
        assert!(std < 0.05 * n);
        // The hand-held gyroscope is not white at the shortest τ (its curve is flat to 0.04 s,
        // then falls faster than −½): the fit starts later, and N·√rate is not its sample σ.
        let g = j["gyroscope"]["noise_density"][axis].as_f64().unwrap();
        let from = j["gyroscope"]["allan"][axis]["fit_from_tau_s"].as_f64();
        assert!(g > 0.0 && from > Some(0.01));
    }
    assert_eq!(
        j["accelerometer"]["allan"][0]["tau_s"][0].as_f64(),
        Some(0.01)
    );
    let yaml = std::fs::read_to_string(dir.path().join("imu.yaml")).unwrap();
    for key in [
        "accelerometer_noise_density:",
        "accelerometer_random_walk:",
        "gyroscope_noise_density:",
        "gyroscope_random_walk:",
        "update_rate: 100.000",
        "linear_acceleration_covariance:",
        "angular_velocity_covariance:",
    ] {
        assert!(yaml.contains(key), "{key} missing:\n{yaml}");
    }
    // 9 s cannot show a random walk: said in the file and on stderr.
    assert!(yaml.contains("upper limit"), "{yaml}");
    assert!(stderr(&o).contains("too short to show the random walk"));
    let svg = std::fs::read_to_string(dir.path().join("allan.svg")).unwrap();
    assert!(svg.contains("gyroscope Allan deviation") && svg.contains("averaging time"));
    // The same again refuses to overwrite; --force replaces.
    assert_eq!(run(dir.path(), &line).status.code(), Some(2));
    assert!(run(dir.path(), &format!("{line} --force")).status.success());
    // Degrees per second: the gyroscope values scale by π/180 exactly.
    let deg = run(
        dir.path(),
        "noise rest.txt --rate 100 --unit m/s^2 --gyro-unit deg/s --out deg.yaml --json",
    );
    let ratio = json(&deg)["gyroscope"]["noise_density"][1]
        .as_f64()
        .unwrap()
        / j["gyroscope"]["noise_density"][1].as_f64().unwrap();
    assert!(
        (ratio / (std::f64::consts::PI / 180.0) - 1.0).abs() < 1e-9,
        "{ratio}"
    );
}

#[test]
fn raw_readings_are_calibrated_first_with_cal() {
    let dir = tempfile::tempdir().unwrap();
    rest_segment(dir.path());
    let log = data("mpu9150/imu0.log");
    let line = format!("calibrate {} {SI} --g 9.81 --out cal.json", log.display());
    let cal = run(dir.path(), &line.replace(" --gyro-unit rad/s", ""));
    assert!(cal.status.success(), "{}", stderr(&cal));
    let noise = |extra: &str| {
        let o = run(
            dir.path(),
            &format!("noise rest.txt --rate 100 --gyro-unit rad/s --json {extra}"),
        );
        assert!(o.status.success(), "{}", stderr(&o));
        json(&o)
    };
    let raw = noise("--unit m/s^2 --out raw.yaml");
    let calibrated = noise("--cal cal.json --out cal.yaml");
    for axis in 0..3 {
        let r = raw["accelerometer"]["noise_density"][axis]
            .as_f64()
            .unwrap();
        let c = calibrated["accelerometer"]["noise_density"][axis]
            .as_f64()
            .unwrap();
        // The scale factors are within 1 % of 1 (the published table): so is the ratio, but
        // the calibration did change it.
        assert!(
            (c / r - 1.0).abs() < 0.01 && c != r,
            "axis {axis}: {c} vs {r}"
        );
    }
    let both = run(
        dir.path(),
        "noise rest.txt --rate 100 --cal cal.json --unit g --out x.yaml",
    );
    assert_eq!(both.status.code(), Some(2));
}

#[test]
fn moving_gapped_and_unitless_logs_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let log = data("mpu9150/imu0.log");
    let log = log.display();
    let moving = run(dir.path(), &format!("noise {log} {SI} --out m.yaml"));
    assert_eq!(moving.status.code(), Some(1), "{}", stderr(&moving));
    assert!(
        stderr(&moving).contains("the log moves"),
        "{}",
        stderr(&moving)
    );
    assert!(!dir.path().join("m.yaml").exists());
    let no_unit = run(dir.path(), &format!("noise {log} --rate 100 --out u.yaml"));
    assert_eq!(no_unit.status.code(), Some(2));
    assert!(stderr(&no_unit).contains("--unit"), "{}", stderr(&no_unit));
    let no_gyro_unit = run(
        dir.path(),
        &format!("noise {log} --rate 100 --unit g --out u.yaml"),
    );
    assert_eq!(no_gyro_unit.status.code(), Some(2));
    assert!(stderr(&no_gyro_unit).contains("--gyro-unit"));
    // g given for a log in m/s²: |a| is 9.8 g, not a static accelerometer in g.
    rest_segment(dir.path());
    let wrong = run(
        dir.path(),
        "noise rest.txt --rate 100 --unit g --gyro-unit rad/s --out w.yaml",
    );
    assert_eq!(wrong.status.code(), Some(2));
    assert!(stderr(&wrong).contains("mean |a|"), "{}", stderr(&wrong));
    // A time gap: the Allan variance needs an unbroken record.
    let text = accelcal::noise::simulate::static_log_text(100.0, 3000, 3);
    let gapped: String = text
        .lines()
        .enumerate()
        .filter(|(i, _)| !(1500..1510).contains(i))
        .map(|(_, l)| format!("{l}\n"))
        .collect();
    std::fs::write(dir.path().join("gap.txt"), gapped).unwrap();
    let gap = run(
        dir.path(),
        "noise gap.txt --unit m/s^2 --gyro-unit rad/s --out g.yaml",
    );
    assert_eq!(gap.status.code(), Some(1), "{}", stderr(&gap));
    assert!(
        stderr(&gap).contains("gap.txt:1501: time gap"),
        "{}",
        stderr(&gap)
    );
}

/// Writes the 3-hour, 200 Hz static log (2.16 million rows × 7 columns) of the noise
/// command's process timing to $ACCELCAL_NOISE_LOG: `ACCELCAL_NOISE_LOG=/tmp/still.txt cargo
/// test --release --test cli_noise -- --ignored write_noise_benchmark_log`.
#[test]
#[ignore]
fn write_noise_benchmark_log() {
    let path = std::env::var("ACCELCAL_NOISE_LOG").expect("ACCELCAL_NOISE_LOG");
    let text = accelcal::noise::simulate::static_log_text(200.0, 2_160_000, 1);
    std::fs::write(path, text).unwrap();
}
