//! The recorders' files end to end: `noise` and `calibrate` take a bag, an MCAP file, a
//! sqlite bag or a PX4 ULog by its content, and say what they read.

mod common;

use common::stderr;
use std::path::{Path, PathBuf};

fn data(rel: &str) -> String {
    let p: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR")).join("data").join(rel);
    p.display().to_string()
}

#[test]
fn noise_of_one_recording_in_three_formats_writes_the_same_file() {
    let dir = tempfile::tempdir().unwrap();
    let mut written = Vec::new();
    for (k, file) in [
        "rosbag1/plotjuggler_tilt_laser_xsens.bag",
        "ros2/xsens_tilt_laser_imu.mcap",
        "ros2/xsens_tilt_laser_imu.db3",
    ]
    .iter()
    .enumerate()
    {
        let out = format!("imu{k}.yaml");
        let input = data(file);
        let o = common::accelcal(
            dir.path(),
            &[
                "noise",
                &input,
                "--unit",
                "m/s^2",
                "--gyro-unit",
                "rad/s",
                "--out",
                &out,
            ],
        );
        let err = stderr(&o);
        assert!(o.status.success(), "{file}: {err}");
        assert!(err.contains("topic /imu_data (the only IMU topic"), "{err}");
        let text = std::fs::read_to_string(dir.path().join(out)).unwrap();
        // All but the first line, which names the input file.
        written.push(text.split_once('\n').unwrap().1.to_string());
    }
    assert!(
        written[0].contains("accelerometer_noise_density"),
        "{}",
        written[0]
    );
    assert_eq!(written[0], written[1]);
    assert_eq!(written[0], written[2]);
}

#[test]
fn calibrate_says_it_reads_a_ulog_and_refuses_its_single_pose() {
    let dir = tempfile::tempdir().unwrap();
    let input = data("ulog/pyulog_sample.ulg");
    let o = common::accelcal(
        dir.path(),
        &["calibrate", &input, "--unit", "m/s^2", "--out", "cal.json"],
    );
    let err = stderr(&o);
    assert!(err.contains("as a raw log (it is a PX4 ULog)"), "{err}");
    assert!(
        err.contains("sensor_combined (17070 samples, 247.8 Hz, 68.9 s)"),
        "{err}"
    );
    // One static pose cannot calibrate: refused (exit 1), nothing written.
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!dir.path().join("cal.json").exists());
}

#[test]
fn topic_options_on_a_text_log_and_text_options_on_a_bag_are_usage_errors() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("l.txt"), "0 1 2 3\n0.01 1 2 3\n").unwrap();
    let o = common::accelcal(
        dir.path(),
        &[
            "noise", "l.txt", "--unit", "g", "--topic", "/imu", "--out", "n.yaml",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--topic and --instance are for bags"),
        "{}",
        stderr(&o)
    );
    let input = data("rosbag1/plotjuggler_tilt_laser_xsens.bag");
    let o = common::accelcal(
        dir.path(),
        &[
            "noise", &input, "--unit", "m/s^2", "--rate", "20", "--out", "n.yaml",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--rate was given"), "{}", stderr(&o));
}
