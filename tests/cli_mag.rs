//! The magnetometer through the command line (issue 24): `calibrate` of a simulated 9-DoF log
//! writes the `magnetometer` object with the simulated hard and soft iron and the rotation to
//! the accelerometer's frame, `--no-mag` leaves it out, `--mag-log` reads a second file, a
//! disturbed field is refused in words with the way out, and `apply` writes calibrated
//! `mx, my, mz`.

mod common;
use accelcal::gyro::GyroModel;
use accelcal::simulate_log::{GyroTruth, LogSpec, MagTruth, SimulatedLog, simulate_mag_log};
use common::{accelcal, stderr};
use nalgebra::{Matrix3, Vector3};
use std::fmt::Write;

const FIELD_UT: f64 = 50.0;

/// The tests' magnetometer in µT (`simulate_log::mems_mag`).
fn mag_truth(noise: f64) -> MagTruth {
    accelcal::simulate_log::mems_mag(noise)
}

/// 40 rests of 2 s at 100 Hz (accelerometer in m/s², gauge form).
fn session(mag: &MagTruth, seed: u64) -> SimulatedLog {
    let c = accelcal::simulate_log::mems_accel();
    let spec = LogSpec {
        rate: 100.0,
        static_s: (0..40).map(|i| 2.0 + 0.02 * i as f64).collect(),
        move_s: (1.0, 2.0),
        noise_g: 2e-3,
        gyro_noise: Some(1e-3),
    };
    let gyro = GyroTruth {
        model: GyroModel::ideal(1.0),
        turn_axis: None,
    };
    simulate_mag_log(
        &c,
        &gyro,
        mag,
        &spec,
        &mut accelcal::simulate::noise_rng(seed, 24),
    )
}

fn calibrate(dir: &std::path::Path, log: &str, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "calibrate",
        log,
        "--unit",
        "m/s^2",
        "--g",
        "9.81",
        "--out",
        "c.json",
        "--force",
    ];
    args.extend_from_slice(extra);
    accelcal(dir, &args)
}

fn read_json(dir: &std::path::Path, name: &str) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join(name)).unwrap()).unwrap()
}

fn matrix(v: &serde_json::Value) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| v[r][c].as_f64().unwrap())
}

#[test]
fn calibrate_writes_the_magnetometer_and_apply_uses_it() {
    let truth = mag_truth(0.3);
    let sim = session(&truth, 1);
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("imu.txt"),
        accelcal::simulate_motion::log_text(&sim.log),
    )
    .unwrap();
    let o = calibrate(
        dir.path(),
        "imu.txt",
        &["--mag-unit", "uT", "--field-strength", "50"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("magnetometer: "), "{}", stderr(&o));
    let cal = read_json(dir.path(), "c.json");
    let m = &cal["magnetometer"];
    assert_eq!(m["unit"], "uT");
    assert_eq!(m["field_unit"], "uT");
    assert_eq!(m["fit"]["method"], "hand-held");
    let got = matrix(&m["matrix"]);
    let sd = matrix(&m["std"]["matrix"]);
    // Within 5σ, or 2e-3 for what the accelerometer's own calibration error adds to the
    // rotation (its misalignment is fitted, not known).
    for k in 0..9 {
        let (r, c) = (k / 3, k % 3);
        let err = (got[(r, c)] - truth.model.matrix[(r, c)]).abs();
        assert!(
            err < (5.0 * sd[(r, c)]).max(2e-3),
            "M[{r}][{c}]: {} vs {} (1σ {})",
            got[(r, c)],
            truth.model.matrix[(r, c)],
            sd[(r, c)]
        );
    }
    for k in 0..3 {
        let b = m["offset"][k].as_f64().unwrap();
        let s = m["std"]["offset"][k].as_f64().unwrap();
        assert!(
            (b - truth.model.offset[k]).abs() < 5.0 * s + 1e-3,
            "b[{k}] {b}"
        );
    }
    let dip = m["fit"]["dip_deg"].as_f64().unwrap();
    assert!((dip - 62.0).abs() < 0.2, "dip {dip}");

    // apply: mx, my, mz in µT in the accelerometer's frame, |m| = 50 µT at every sample.
    let o = accelcal(
        dir.path(),
        &[
            "apply",
            "c.json",
            "imu.txt",
            "--columns=t,ax,ay,az,wx,wy,wz,mx,my,mz",
            "--out",
            "a.csv",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = std::fs::read_to_string(dir.path().join("a.csv")).unwrap();
    let mut lines = out.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (mx, my, mz) = (col("mx"), col("my"), col("mz"));
    let mut worst: f64 = 0.0;
    for line in lines {
        let v: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        let n = Vector3::new(v[mx], v[my], v[mz]).norm();
        worst = worst.max((n - FIELD_UT).abs());
    }
    // The readings' noise is 0.3 µT per axis: |m| within 6σ.
    assert!(worst < 1.8, "|m| off by up to {worst} µT");

    // --no-mag: no magnetometer object.
    let o = calibrate(dir.path(), "imu.txt", &["--no-mag"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(read_json(dir.path(), "c.json")["magnetometer"].is_null());
}

#[test]
fn a_second_magnetometer_file_gives_the_same_calibration() {
    let truth = mag_truth(0.3);
    let sim = session(&truth, 2);
    let dir = tempfile::tempdir().unwrap();
    let mut imu = sim.log.clone();
    imu.mag = None;
    std::fs::write(
        dir.path().join("imu.txt"),
        accelcal::simulate_motion::log_text(&imu),
    )
    .unwrap();
    let t = sim.log.t.as_ref().unwrap();
    let mut mag = String::from("t,mx,my,mz\n");
    for (j, m) in sim.log.mag.as_ref().unwrap().iter().enumerate() {
        let _ = writeln!(mag, "{:.3},{:.6},{:.6},{:.6}", t[j], m.x, m.y, m.z);
    }
    std::fs::write(dir.path().join("mag.csv"), mag).unwrap();
    let o = calibrate(
        dir.path(),
        "imu.txt",
        &["--mag-log", "mag.csv", "--mag-unit", "uT"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let separate = read_json(dir.path(), "c.json");
    std::fs::write(
        dir.path().join("both.txt"),
        accelcal::simulate_motion::log_text(&sim.log),
    )
    .unwrap();
    let o = calibrate(dir.path(), "both.txt", &["--mag-unit", "uT"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let together = read_json(dir.path(), "c.json");
    assert_eq!(separate["magnetometer"], together["magnetometer"]);
    // Without a field strength the field is unit length: M is 50 times the µT one.
    let got = matrix(&together["magnetometer"]["matrix"]);
    assert!(
        ((got / FIELD_UT) - truth.model.matrix).amax() < 5e-3,
        "{got}"
    );
}

#[test]
fn a_disturbed_field_is_refused_with_the_way_out() {
    let truth = mag_truth(0.3);
    let mut sim = session(&truth, 3);
    // A magnet near the sensor during the 12th rest: 6 µT added to its readings.
    let (t0, t1) = sim.intervals[11];
    let t = sim.log.t.clone().unwrap();
    for (j, m) in sim.log.mag.as_mut().unwrap().iter_mut().enumerate() {
        if t[j] >= t0 && t[j] < t1 {
            *m += Vector3::new(4.0, -3.0, 3.0);
        }
    }
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("imu.txt"),
        accelcal::simulate_motion::log_text(&sim.log),
    )
    .unwrap();
    let o = calibrate(dir.path(), "imu.txt", &["--mag-unit", "uT"]);
    assert!(!o.status.success());
    let err = stderr(&o);
    assert!(
        err.contains("magnetic field changed between rests"),
        "{err}"
    );
    assert!(err.contains("magnet or iron"), "{err}");
    assert!(err.contains("--no-mag"), "{err}");
    assert!(!dir.path().join("c.json").exists());
}

/// A magnetometer whose x axis is reversed against the accelerometer's (det M < 0, as on the
/// LSM9DS1): no rotation aligns it, and the dip invariant cannot tell its field from the
/// opposite one. With --lat the hemisphere decides and M comes out as it is; without, the
/// right-handed reading (the field reversed, pointing up) is written with a warning.
#[test]
fn a_mirrored_magnetometer_is_decided_by_the_latitude() {
    let mut truth = mag_truth(0.3);
    truth.model.matrix = Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, 1.0)) * truth.model.matrix;
    let sim = session(&truth, 4);
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("imu.txt"),
        accelcal::simulate_motion::log_text(&sim.log),
    )
    .unwrap();
    let with_lat = [
        "calibrate",
        "imu.txt",
        "--unit",
        "m/s^2",
        "--lat",
        "45",
        "--mag-unit",
        "uT",
        "--field-strength",
        "50",
        "--out",
        "c.json",
    ];
    let o = accelcal(dir.path(), &with_lat);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("mirror image"), "{}", stderr(&o));
    let m = &read_json(dir.path(), "c.json")["magnetometer"];
    let got = matrix(&m["matrix"]);
    assert!(
        (got - truth.model.matrix).amax() < 3e-3,
        "{got} vs {}",
        truth.model.matrix
    );
    assert!((m["fit"]["dip_deg"].as_f64().unwrap() - 62.0).abs() < 0.2);

    let o = calibrate(
        dir.path(),
        "imu.txt",
        &["--mag-unit", "uT", "--field-strength", "50"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("above the horizon") && err.contains("--lat"),
        "{err}"
    );
    let m = &read_json(dir.path(), "c.json")["magnetometer"];
    assert!((matrix(&m["matrix"]) + truth.model.matrix).amax() < 3e-3);
    assert!((m["fit"]["dip_deg"].as_f64().unwrap() + 62.0).abs() < 0.2);
}
