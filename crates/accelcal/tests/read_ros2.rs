//! ROS 2 bags (data/ros2/): the Xsens bag's topics converted by rosbags-convert to MCAP and
//! to sqlite, read against what mcap and rosbags printed (data/ros2/verify_output.txt), and
//! to the bit against the ROS 1 bag they came from.

mod recorded;

use accelcal::io::log::{Log, LogFormat, read_log_noted};
use accelcal::io::read::{Recorded, Source};
use recorded::{XSENS, assert_noise_matches_definition, assert_printed};

fn read(path: &str, topics: &[&str]) -> accelcal::error::Result<(Log, Source)> {
    let path = format!("{}/../../data/{path}", env!("CARGO_MANIFEST_DIR"));
    let how = LogFormat {
        topics: topics.iter().map(|t| t.to_string()).collect(),
        ..LogFormat::default()
    };
    let (log, pre) = read_log_noted(std::path::Path::new(&path), &how)?;
    Ok((log, pre.source.expect("a bag is read as a binary log")))
}

#[test]
fn mcap_and_db3_match_their_readers_and_the_ros1_bag_to_the_bit() {
    let (ros1, _) = read("rosbag1/plotjuggler_tilt_laser_xsens.bag", &[]).unwrap();
    for (file, format) in [
        ("ros2/xsens_tilt_laser_imu.mcap", Recorded::Mcap),
        ("ros2/xsens_tilt_laser_imu.db3", Recorded::Sqlite),
    ] {
        let (log, source) = read(file, &[]).unwrap();
        assert_eq!(source.format, format);
        assert!(
            source
                .said
                .contains("topic /imu_data (the only IMU topic, sensor_msgs/msg/Imu"),
            "{}",
            source.said
        );
        assert_printed(&log, &XSENS);
        assert_eq!(log.t, ros1.t, "{file}");
        assert_eq!(log.accel, ros1.accel, "{file}");
        assert_eq!(log.gyro, ros1.gyro, "{file}");
    }
}

#[test]
fn topics_of_other_types_are_refused_by_name() {
    for file in [
        "ros2/xsens_tilt_laser_imu.mcap",
        "ros2/xsens_tilt_laser_imu.db3",
    ] {
        let e = read(file, &["/temperature"]).unwrap_err().to_string();
        assert!(
            e.contains("xsens_mtig/msg/Thermistor, not sensor_msgs/Imu"),
            "{e}"
        );
        let e = read(file, &["/imu"]).unwrap_err().to_string();
        assert!(
            e.contains("/imu_data (sensor_msgs/msg/Imu, 356 messages)"),
            "the topics are listed: {e}"
        );
    }
}

#[test]
fn a_cut_mcap_and_a_cut_db3_are_errors_not_panics() {
    let dir = tempfile::tempdir().unwrap();
    for file in [
        "ros2/xsens_tilt_laser_imu.mcap",
        "ros2/xsens_tilt_laser_imu.db3",
    ] {
        let path = format!("{}/../../data/{file}", env!("CARGO_MANIFEST_DIR"));
        let bytes = std::fs::read(path).unwrap();
        for cut in [20, 4096, bytes.len() / 2] {
            let p = dir.path().join("cut");
            std::fs::write(&p, &bytes[..cut]).unwrap();
            match read_log_noted(&p, &LogFormat::default()) {
                Err(e) => assert!(e.to_string().starts_with(&p.display().to_string()), "{e}"),
                // An MCAP cut after its IMU messages still holds them.
                Ok((log, _)) => assert!(log.len() <= 356),
            }
        }
    }
}

/// `noise` on the MCAP file: the same Allan deviation as from its definition.
#[test]
fn noise_of_the_xsens_mcap() {
    let (log, _) = read("ros2/xsens_tilt_laser_imu.mcap", &[]).unwrap();
    assert_noise_matches_definition(&log, 0, log.len());
}
