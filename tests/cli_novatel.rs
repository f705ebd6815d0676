//! NovAtel ASCII logs end to end (issue 25): six static poses of a SPAN receiver's ISA-100C,
//! written here as `%RAWIMUSXA` lines from the documented format (OEM7 manual, RAWIMUSX:
//! counts of 2e-8 m/s and 1e-9 rad per 5 ms sample, axes as z, −y, x) with CRC-32s computed
//! bit by bit, are calibrated by the turntable method with the orientations from the file
//! names, to the truth and to what the same poses give as text.

mod common;

use accelcal::coefficients::{COUNT, Coefficients, NAMES};
use accelcal::simulate_log::{LogSpec, simulate_log_with};
use common::{accelcal, json, stderr};
use nalgebra::{UnitQuaternion, Vector3};
use std::path::Path;

/// The IMU's rate (Hz) and counts per m/s and per rad (ISA-100C, IMU type 26).
const RATE: f64 = 200.0;
const ACCEL_COUNT: f64 = 2e-8;
const GYRO_COUNT: f64 = 1e-9;

/// NovAtel's CRC-32 (OEM7 manual, "32-bit CRC"), bit by bit as the manual's C code does it.
fn crc(bytes: &[u8]) -> u32 {
    let mut crc = 0u32;
    for &b in bytes {
        let mut c = (crc ^ u32::from(b)) & 0xff;
        for _ in 0..8 {
            c = if c & 1 == 1 {
                (c >> 1) ^ 0xEDB8_8320
            } else {
                c >> 1
            };
        }
        crc = (crc >> 8) ^ c;
    }
    crc
}

/// A line `sync + body + *crc`.
fn framed(sync: char, body: &str) -> String {
    format!("{sync}{body}*{:08x}\r\n", crc(body.as_bytes()))
}

/// An accelerometer in m/s² with scale, bias and misalignment errors.
fn truth() -> Coefficients {
    let mut c = Coefficients([0.0; COUNT]);
    c.0[..6].copy_from_slice(&[9.83, 9.79, 9.81, 0.004, -0.006, 0.009]);
    c.0[6..12].copy_from_slice(&[2e-3, -1e-3, 1.5e-3, 3e-3, -2.5e-3, 1e-3]);
    c
}

const NAMED: [&str; 6] = [
    "x_up.asc",
    "x_down.asc",
    "y_up.asc",
    "y_down.asc",
    "z_up.asc",
    "z_down.asc",
];

/// The six poses (4 s each at 200 Hz) as RAWIMUSXA files and as `t,ax,ay,az` CSV files, the
/// CSV holding the values the NovAtel counts stand for.
fn six_poses(dir: &Path) {
    let ups = [
        Vector3::x(),
        -Vector3::x(),
        Vector3::y(),
        -Vector3::y(),
        Vector3::z(),
        -Vector3::z(),
    ];
    let spec = LogSpec {
        rate: RATE,
        static_s: vec![4.0],
        move_s: (1.0, 1.0),
        noise_g: 1e-3,
        gyro_noise: None,
    };
    let dt = 1.0 / RATE;
    for (j, up) in ups.iter().enumerate() {
        let q = UnitQuaternion::rotation_between(up, &Vector3::z()).unwrap_or_else(|| {
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
        });
        let sim = simulate_log_with(
            &truth(),
            &spec,
            &mut accelcal::simulate::noise_rng(j as u64, 0),
            |_, _| q,
        );
        let (mut asc, mut csv) = (String::new(), String::from("t,ax,ay,az\n"));
        for (k, a) in sim.log.accel.iter().enumerate() {
            // GPS week 2300, from 345600 s; the log's order z, −y, x.
            let seconds = 345_600.0 + j as f64 * 10.0 + k as f64 * dt;
            let c = a.map(|v| (v * dt / ACCEL_COUNT).round());
            let w = Vector3::new(150.0, -80.0, 40.0 + (k % 7) as f64);
            let body = format!(
                "RAWIMUSXA,2300,{seconds:.3};04,26,2300,{seconds:.9},00000077,{},{},{},{},{},{}",
                c.z, -c.y, c.x, w.z, -w.y, w.x
            );
            asc += &framed('%', &body);
            let v = c * ACCEL_COUNT / dt;
            csv += &format!("{seconds:.9},{:e},{:e},{:e}\n", v.x, v.y, v.z);
            if j == 2 && k == 100 {
                // Another log between, as a SPAN receiver writes them.
                asc += &framed(
                    '#',
                    "BESTPOSA,COM1,0,80.0,FINESTEERING,2300,345620.500,02000020,cdba,32768;SOL_COMPUTED,SINGLE,51.1,-114.0,1097.2",
                );
            }
        }
        std::fs::write(dir.join(NAMED[j]), asc).unwrap();
        std::fs::write(dir.join(NAMED[j].replace(".asc", ".csv")), csv).unwrap();
    }
}

fn calibrate(dir: &Path, ext: &str, out: &str) -> std::process::Output {
    let mut args = vec!["calibrate".to_string(), "--input".into(), "poses".into()];
    args.extend(NAMED.iter().map(|n| n.replace(".asc", ext)));
    args.extend(["--unit", "m/s^2", "--out", out, "--json"].map(String::from));
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    accelcal(dir, &args)
}

#[test]
fn six_novatel_poses_calibrate_by_the_turntable_method_as_their_text_does() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    six_poses(d);
    let o = calibrate(d, ".asc", "nov.json");
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("known orientations from the file names"),
        "{err}"
    );
    assert!(err.contains("--method turntable"), "{err}");
    let nov = json(&o);
    assert_eq!(nov["fit"]["method"], "turntable", "{nov}");
    let text = json(&calibrate(d, ".csv", "text.json"));
    let t = truth();
    for (k, name) in NAMES[..12].iter().enumerate() {
        let got = nov["coefficients"][name].as_f64().unwrap();
        // Six poses of 800 samples at 1 mg: a few 1e-4 of scale, bias and misalignment.
        let tol = if k < 3 { 5e-4 * t.0[k] } else { 5e-4 };
        assert!((got - t.0[k]).abs() < tol, "{name}: {got} vs {}", t.0[k]);
        // The same counts as text: the same fit to the last digits the text keeps.
        let same = text["coefficients"][name].as_f64().unwrap();
        // (The reader's step is the median of the times' steps, 1e-8 from 5 ms.)
        assert!(
            (got - same).abs() <= 1e-7 * t.0[k].abs().max(1.0),
            "{name}: {got} vs {same}"
        );
    }
}

/// 400 short-header lines, 2 s at 200 Hz from 345600 s of GPS week 2300, each the body
/// `body(k, seconds)` framed with its CRC.
fn still_lines(body: impl Fn(usize, f64) -> String) -> Vec<String> {
    (0..400)
        .map(|k| framed('%', &body(k, 345_600.0 + k as f64 / RATE)))
        .collect()
}

/// 400 RAWIMUSXA lines of a still ISA100C, line 11's last value changed after its CRC was
/// computed.
fn isa100c_still_with_a_bad_crc() -> Vec<String> {
    let mut lines = still_lines(|k, s| {
        let z = 490_000 + k % 5;
        format!("RAWIMUSXA,2300,{s:.3};04,26,2300,{s:.9},00000077,{z},-20,30,5,6,7")
    });
    lines[10] = lines[10].replace(",5,6,7*", ",5,6,8*");
    lines
}

#[test]
fn a_bad_crc_is_skipped_and_said_and_many_refuse_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut lines = isa100c_still_with_a_bad_crc();
    std::fs::write(d.join("still.asc"), lines.concat()).unwrap();
    let args = [
        "noise",
        "still.asc",
        "--unit",
        "m/s^2",
        "--gyro-unit",
        "rad/s",
        "--out",
        "n.yaml",
    ];
    let o = accelcal(d, &args);
    let err = stderr(&o);
    assert!(
        err.contains("still.asc: 1 line failed the CRC-32 and was skipped (the first: line 11)"),
        "{err}"
    );
    assert!(
        err.contains("an ISA100C (IMU type 26; 399 samples"),
        "{err}"
    );
    // Five in a hundred: the file is refused, naming the first bad line.
    for k in [20, 40, 60, 80, 100] {
        lines[k] = lines[k].replace(",5,6,7*", ",5,6,9*");
    }
    std::fs::write(d.join("still.asc"), lines.concat()).unwrap();
    let o = accelcal(d, &args);
    let err = stderr(&o);
    // A file that cannot be read as it is: bad input (exit 2).
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("6 of 400 lines fail their CRC-32 (the first: line 11)"),
        "{err}"
    );
}

#[test]
fn rawimusa_lines_need_the_imu_type_and_rates_come_out_in_si() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let dt = 1.0 / RATE;
    let text = still_lines(|k, s| {
        // 9.8 m/s² on z and 0.01 rad/s about x, plus one count of noise.
        let z = (9.8 * dt / ACCEL_COUNT).round() + (k % 2) as f64;
        let wx = (0.01 * dt / GYRO_COUNT).round();
        format!("RAWIMUSA,2300,{s:.3};2300,{s:.9},00000077,{z},0,0,0,0,{wx}")
    });
    std::fs::write(d.join("s.asc"), text.concat()).unwrap();
    let noise = |extra: &[&str]| {
        let mut args = vec![
            "noise",
            "s.asc",
            "--unit",
            "m/s^2",
            "--gyro-unit",
            "rad/s",
            "--out",
            "n.yaml",
        ];
        args.extend(extra);
        accelcal(d, &args)
    };
    let o = noise(&[]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("give --imu-type NAME"), "{err}");
    let o = noise(&["--imu-type", "ISA100C"]);
    let err = stderr(&o);
    assert!(err.contains("NovAtel RAWIMU lines of an ISA100C"), "{err}");
    // The counts over the 5 ms step: m/s² and rad/s, y and z of the gyroscope zero.
    let how = accelcal::io::log::LogFormat {
        imu_type: Some("26".into()),
        ..Default::default()
    };
    let (log, _) = accelcal::io::log::read_log_noted(&d.join("s.asc"), &how).unwrap();
    assert_eq!(log.len(), 400);
    assert!((log.accel[0].z - 9.8).abs() < 1e-6, "{}", log.accel[0]);
    assert!(
        (log.accel[1].z - 9.8 - ACCEL_COUNT / dt).abs() < 1e-6,
        "{}",
        log.accel[1]
    );
    let w = log.gyro.as_ref().unwrap()[0];
    assert!((w.x - 0.01).abs() < 1e-6 && w.y == 0.0 && w.z == 0.0, "{w}");
    let o = noise(&["--imu-type", "HG1234"]);
    assert!(
        stderr(&o).contains("not a NovAtel IMU type"),
        "{}",
        stderr(&o)
    );
    // A text log refuses the option.
    std::fs::write(d.join("t.txt"), "0 1 2 3\n0.01 1 2 3\n").unwrap();
    let o = accelcal(
        d,
        &[
            "noise",
            "t.txt",
            "--unit",
            "g",
            "--imu-type",
            "26",
            "--rate",
            "100",
            "--out",
            "n.yaml",
        ],
    );
    assert!(
        stderr(&o).contains("--imu-type is for NovAtel"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn an_error_names_the_file_line_past_skipped_lines() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut lines = isa100c_still_with_a_bad_crc();
    // Line 11 fails its CRC and is skipped, another log comes after it, and the sample of
    // line 302 goes back a second in time: the error names line 302, not sample 300.
    lines.insert(
        20,
        framed('#', "BESTPOSA,COM1,0,80.0,FINESTEERING;SOL_COMPUTED,SINGLE"),
    );
    let back = 345_600.0 + 100.0 / RATE;
    lines[301] = framed(
        '%',
        &format!("RAWIMUSXA,2300,{back:.3};04,26,2300,{back:.9},00000077,490000,-20,30,5,6,7"),
    );
    std::fs::write(d.join("still.asc"), lines.concat()).unwrap();
    let o = accelcal(
        d,
        &[
            "noise",
            "still.asc",
            "--gyro-unit",
            "rad/s",
            "--out",
            "n.yaml",
        ],
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("still.asc:302: column 't'"), "{err}");
    assert!(err.contains("does not increase"), "{err}");
}
