//! The gyroscope through the command line (issue 12): `calibrate` of an MPU-9150 log writes the
//! `gyroscope` object (version 2), `--no-gyro` leaves it out, `--gyro-log` reads a second file
//! with the same timestamps, `apply` writes calibrated rates, `export` writes imu_tk's
//! gyro.calib and Kalibr's gyroscopes block.

mod common;
use common::{accelcal, json, stderr};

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
    common::split_imu0(dir.path());
    let gyr = std::fs::read_to_string(dir.path().join("gyr.txt")).unwrap();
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
