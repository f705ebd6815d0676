//! The gyroscope through the command line (issue 12): `calibrate` of an MPU-9150 log writes the
//! `gyroscope` object (version 2), `--no-gyro` leaves it out, `--gyro-log` reads a second file
//! with the same timestamps, `apply` writes calibrated rates, `export` writes imu_tk's
//! gyro.calib and Kalibr's gyroscopes block.

mod common;
use common::{accelcal, json, stderr};
use std::fmt::Write;

use common::IMU0 as LOG;

fn calibrate(dir: &std::path::Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["--json"];
    args.extend_from_slice(extra);
    common::calibrate_imu0(dir, &args)
}

#[test]
fn calibrate_apply_and_export_the_gyroscope() {
    let dir = tempfile::tempdir().unwrap();
    let o = calibrate(dir.path(), &["--out", "c.json", "--plot", "p.svg"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let cal = json(&o);
    assert_eq!(cal["version"], 2);
    let g = &cal["gyroscope"];
    assert_eq!(g["unit"], "rad/s");
    assert_eq!(g["fit"]["method"], "rotations");
    assert!(g["fit"]["pairs"].as_u64().unwrap() >= 19);
    let after = g["fit"]["rms_direction_error_deg"]["after"]
        .as_f64()
        .unwrap();
    let before = g["fit"]["rms_direction_error_deg"]["before"]
        .as_f64()
        .unwrap();
    assert!(before > 3.0 && after < 0.12, "{before} {after}");
    // The published bias of this sensor's x gyroscope: 1.146 deg/s.
    let bx = g["bias"][0].as_f64().unwrap().to_degrees();
    assert!((bx - 1.146).abs() < 0.06, "{bx}");
    assert!(dir.path().join("p-gyro.svg").exists());

    // apply: the first rest's calibrated rate is a few mrad/s at most (the raw one reads the
    // bias, 20 mrad/s on x and z).
    let o = accelcal(
        dir.path(),
        &["apply", "c.json", LOG, "--rate", "100", "--out", "a.csv"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(dir.path().join("a.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,ax,ay,az,wx,wy,wz"));
    let rest: Vec<Vec<f64>> = lines
        .take(200)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    for axis in 4..7 {
        let mean = rest.iter().map(|r| r[axis]).sum::<f64>() / rest.len() as f64;
        assert!(mean.abs() < 5e-3, "axis {axis}: {mean}");
    }

    // export: imu_tk's two files, Kalibr's one YAML with both sensors.
    let o = accelcal(
        dir.path(),
        &[
            "export",
            "c.json",
            "--to",
            "imutk",
            "--out",
            "acc.calib",
            "--gyro-out",
            "gyro.calib",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let gyro = std::fs::read_to_string(dir.path().join("gyro.calib")).unwrap();
    assert_eq!(gyro.split_whitespace().count(), 21);
    let o = accelcal(dir.path(), &["export", "c.json", "--to", "kalibr"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let yaml = String::from_utf8(o.stdout).unwrap();
    assert!(
        yaml.contains("  gyroscopes:") && yaml.contains("C_gyro_i"),
        "{yaml}"
    );
}

#[test]
fn no_gyro_and_a_second_gyroscope_file() {
    let dir = tempfile::tempdir().unwrap();
    let o = calibrate(dir.path(), &["--out", "a.json", "--no-gyro"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(json(&o).get("gyroscope").is_none());
    let o = accelcal(
        dir.path(),
        &["export", "a.json", "--to", "imutk", "--gyro-out", "g.calib"],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));

    // imu_tk's layout: the same log split into t ax ay az and t wx wy wz.
    let text = std::fs::read_to_string(LOG).unwrap();
    let (mut acc, mut gyr) = (String::new(), String::new());
    for (j, line) in text.lines().enumerate() {
        let v: Vec<&str> = line.split_whitespace().collect();
        let t = j as f64 / 100.0;
        let _ = writeln!(acc, "{t:.2} {} {} {}", v[0], v[1], v[2]);
        let _ = writeln!(gyr, "{t:.2} {} {} {}", v[3], v[4], v[5]);
    }
    std::fs::write(dir.path().join("acc.txt"), &acc).unwrap();
    std::fs::write(dir.path().join("gyr.txt"), &gyr).unwrap();
    let args = [
        "calibrate",
        "acc.txt",
        "--gyro-log",
        "gyr.txt",
        "--unit",
        "m/s^2",
        "--g",
        "9.81",
    ];
    let o = accelcal(
        dir.path(),
        &[&args[..], &["--out", "b.json", "--json"]].concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let both = calibrate(dir.path(), &["--out", "c.json"]);
    let (two, one) = (json(&o), json(&both));
    for i in 0..3 {
        let (a, b) = (
            two["gyroscope"]["scale"][i].as_f64().unwrap(),
            one["gyroscope"]["scale"][i].as_f64().unwrap(),
        );
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    }
    // A gyroscope file whose times differ is refused naming its line.
    let shifted: String = gyr
        .lines()
        .enumerate()
        .map(|(j, l)| {
            if j == 500 {
                "5.001 0 0 0\n".to_string()
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    std::fs::write(dir.path().join("bad.txt"), shifted).unwrap();
    let o = accelcal(
        dir.path(),
        &[
            "calibrate",
            "acc.txt",
            "--gyro-log",
            "bad.txt",
            "--out",
            "d.json",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("bad.txt:501"), "{}", stderr(&o));
}

/// imu0 (100 Hz, no time column) written with a time column made by `time(j)`.
fn imu0_timed(dir: &std::path::Path, name: &str, time: impl Fn(usize) -> String) {
    let text = std::fs::read_to_string(LOG).unwrap();
    let mut out = String::new();
    for (j, line) in text.lines().enumerate() {
        let _ = writeln!(out, "{} {line}", time(j));
    }
    std::fs::write(dir.join(name), out).unwrap();
}

#[test]
fn a_time_column_in_ms_or_in_host_bursts_calibrates_as_the_even_log() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = calibrate(d, &["--out", "even.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let even = json(&o);
    let same = |file: &str, tol: f64| {
        let o = accelcal(
            d,
            &[
                "calibrate",
                file,
                "--unit",
                "m/s^2",
                "--g",
                "9.81",
                "--out",
                "c.json",
                "--json",
                "--force",
            ],
        );
        assert!(o.status.success(), "{file}: {}", stderr(&o));
        let cal = json(&o);
        for name in ["Kx", "Ky", "Kz", "A0x", "A0y", "A0z"] {
            let (a, b) = (
                cal["coefficients"][name].as_f64(),
                even["coefficients"][name].as_f64(),
            );
            assert!(
                (a.unwrap() / b.unwrap() - 1.0).abs() < tol,
                "{file} {name}: {a:?} {b:?}"
            );
        }
        for axis in 0..3 {
            let (a, b) = (
                cal["gyroscope"]["scale"][axis].as_f64().unwrap(),
                even["gyroscope"]["scale"][axis].as_f64().unwrap(),
            );
            assert!(
                (a / b - 1.0).abs() < tol,
                "{file} gyro scale {axis}: {a} {b}"
            );
        }
        stderr(&o)
    };
    imu0_timed(d, "ms.txt", |j| format!("{}", 10 * j));
    assert!(same("ms.txt", 1e-9).contains("the time column is in ms"));
    // A PC's arrival stamps: packets of 4 samples 1 ms apart every 40 ms, late by up to 6 ms.
    imu0_timed(d, "burst.txt", |j| {
        let late = [0.0, 6e-3, 2e-3, 4e-3][(j / 4) % 4];
        format!(
            "{:.4}",
            0.04 * (j / 4) as f64 + late + 1e-3 * (j % 4) as f64
        )
    });
    assert!(same("burst.txt", 1e-3).contains("bursts"));
}
