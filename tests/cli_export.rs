//! `accelcal export` as a user runs it: every output checked against the input and the
//! others before any work (issue 22, r05 and r12), the autopilots' ids, slots and ranges
//! (issue 23), on the real MPU-9150 log imu0 (accelerometer and gyroscope).

use std::fs;
use std::path::Path;

mod common;
use common::{accelcal, stderr, stdout};

/// A folder holding imu0's calibration `cal.json`.
fn calibrated() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let o = common::calibrate_imu0(dir.path(), &["--out", "cal.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    dir
}

fn refused(d: &Path, args: &[&str], words: &[&str]) {
    let o = accelcal(d, args);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    for w in words {
        assert!(
            stderr(&o).contains(w),
            "{args:?}: no '{w}' in {}",
            stderr(&o)
        );
    }
}

/// r05: `--gyro-out` onto the input calibration is refused, even with --force, and the
/// calibration is unchanged; `--out` = `--gyro-out` is refused before anything is written.
/// r12: only one output may go to standard output.
#[test]
fn gyro_out_is_checked_like_every_output() {
    let dir = calibrated();
    let d = dir.path();
    let before = fs::read(d.join("cal.json")).unwrap();
    let imutk = ["export", "cal.json", "--to", "imutk"];
    refused(
        d,
        &[
            &imutk[..],
            &["--out", "acc.calib", "--gyro-out", "cal.json", "--force"],
        ]
        .concat(),
        &["is also the input"],
    );
    assert_eq!(fs::read(d.join("cal.json")).unwrap(), before);
    assert!(!d.join("acc.calib").exists());
    refused(
        d,
        &[
            &imutk[..],
            &["--out", "same.calib", "--gyro-out", "same.calib", "--force"],
        ]
        .concat(),
        &["the same file"],
    );
    assert!(!d.join("same.calib").exists());
    refused(
        d,
        &[&imutk[..], &["--gyro-out", "-"]].concat(),
        &["only one output can go to standard output"],
    );
    refused(
        d,
        &[&imutk[..], &["--out", "-", "--gyro-out", "-"]].concat(),
        &["only one output"],
    );
    // One of the two on standard output is fine: the gyroscope's file alone there.
    let o = accelcal(
        d,
        &[&imutk[..], &["--out", "acc.calib", "--gyro-out", "-"]].concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o).split_whitespace().count(), 21);
    assert_eq!(
        fs::read_to_string(d.join("acc.calib"))
            .unwrap()
            .split_whitespace()
            .count(),
        21
    );
}

/// PX4: --device-id writes both ids, --instance the slot, --sysid the vehicle column; without
/// an id the warning says where to read it. The PX4 options are refused for other targets.
#[test]
fn px4_ids_slot_and_vehicle() {
    let dir = calibrated();
    let d = dir.path();
    let px4 = ["export", "cal.json", "--to", "px4"];
    let o = accelcal(
        d,
        &[
            &px4[..],
            &["--device-id", "2490378", "--instance", "1", "--sysid", "42"],
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    for line in [
        "42\t1\tCAL_ACC1_ID\t2490378\t6",
        "42\t1\tCAL_GYRO1_ID\t2490378\t6",
    ] {
        assert!(text.lines().any(|l| l == line), "no {line:?} in\n{text}");
    }
    assert!(text.contains("42\t1\tCAL_GYRO1_XOFF\t"), "{text}");
    assert!(!stderr(&o).contains("--device-id"), "{}", stderr(&o));
    // imu0's scales are within 0.01 of 1: the note for PX4 v1.12–v1.14.0-beta2 (the issue's
    // 9.19 mg instead of 6.05 mg, from the calibration before the model-error weights).
    assert!(
        stderr(&o).contains("up to 9.14 mg instead of 6.01 mg"),
        "{}",
        stderr(&o)
    );

    let o = accelcal(d, &px4);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stdout(&o).contains("_ID\t"), "{}", stdout(&o));
    assert!(
        stderr(&o).contains("listener sensor_accel"),
        "{}",
        stderr(&o)
    );
    assert!(stdout(&o).starts_with("# Onboard parameters for Vehicle 1\n"));

    refused(
        d,
        &[&px4[..], &["--instance", "4"]].concat(),
        &["--instance"],
    );
    refused(
        d,
        &[&px4[..], &["--device-id", "0"]].concat(),
        &["--device-id"],
    );
    refused(
        d,
        &[
            "export",
            "cal.json",
            "--to",
            "ardupilot",
            "--device-id",
            "7",
        ],
        &["are for --to px4"],
    );
}

/// ArduPilot: a calibration outside the documented ranges (the INS_ACCOFFS_X = 6.54,
/// INS_ACCSCAL_X = 0.75) is refused without --force, naming the limits and the values.
#[test]
fn ardupilot_out_of_range_is_refused_without_force() {
    use accelcal::coefficients::{COUNT, Coefficients, Model};
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut c = Coefficients([0.0; COUNT]);
    c.0[..3].copy_from_slice(&[9.81 / 0.75, 9.8, 9.83]);
    c.0[3] = 6.54 / c.0[0];
    common::write_calibration(&d.join("cal.json"), c, Model::Gauge9, "m/s^2", 9.81);
    let args = [
        "export",
        "cal.json",
        "--to",
        "ardupilot",
        "--out",
        "ap.parm",
    ];
    refused(
        d,
        &args,
        &[
            "INS_ACCOFFS_X = 6.5400 m/s² is outside ArduPilot's documented range -3.5 to 3.5",
            "INS_ACCSCAL_X = 0.7500 is outside ArduPilot's documented range 0.8 to 1.2",
            "--force",
        ],
    );
    assert!(!d.join("ap.parm").exists());
    let o = accelcal(d, &[&args[..], &["--force"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let written = fs::read_to_string(d.join("ap.parm")).unwrap();
    let offset: f64 = written
        .lines()
        .find_map(|l| l.strip_prefix("INS_ACCOFFS_X,"))
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no INS_ACCOFFS_X in\n{written}"));
    // Written as the 32-bit float ArduPilot stores.
    assert!((offset - 6.54).abs() < 1e-6, "{offset}");
}
