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

/// One ULog message: `u16 size, u8 type, payload`.
fn ulog_message(out: &mut Vec<u8>, kind: u8, payload: &[u8]) {
    out.extend_from_slice(&(payload.len() as u16).to_le_bytes());
    out.push(kind);
    out.extend_from_slice(payload);
}

/// A PX4 ULog of a simulated hand-held session (20 rests at 100 Hz), written here from the
/// format's documentation: `sensor_accel` (m/s², device id 2490378, the temperature of the
/// rest nearest in time: 30 °C at the first, 49 °C at the last) and `sensor_gyro` (rad/s,
/// device id 2490122), instance 0; with `mag`, `sensor_mag` too (its readings in gauss,
/// device id 396825) and 40 rests.
fn write_session_ulog(path: &Path, mag: Option<&accelcal::simulate_log::MagTruth>) {
    use accelcal::gyro::GyroModel;
    use accelcal::simulate_log::{GyroTruth, LogSpec, simulate_imu_log};
    let acc = accelcal::simulate_log::mems_accel();
    let gyro = GyroTruth {
        model: GyroModel {
            scale: nalgebra::Vector3::new(1.01, 0.99, 1.0),
            bias: nalgebra::Vector3::new(0.01, -0.02, 0.005),
            misalignment: nalgebra::Matrix3::identity(),
        },
        turn_axis: None,
    };
    let spec = LogSpec {
        rate: 100.0,
        static_s: vec![4.0; if mag.is_some() { 40 } else { 20 }],
        move_s: (1.0, 2.0),
        noise_g: 2e-3,
        gyro_noise: Some(1e-3),
    };
    let mut rng = accelcal::simulate::noise_rng(7, 0);
    let sim = match mag {
        Some(m) => accelcal::simulate_log::simulate_mag_log(&acc, &gyro, m, &spec, &mut rng),
        None => simulate_imu_log(&acc, &gyro, &spec, &mut rng),
    };
    let t = sim.log.t.as_ref().unwrap();
    let w = sim.log.gyro.as_ref().unwrap();
    // The temperature of the rest whose middle is nearest: it changes in the middle of moves.
    let middles: Vec<f64> = sim.intervals.iter().map(|(a, b)| 0.5 * (a + b)).collect();
    let temp = |s: f64| {
        let p = (0..middles.len())
            .min_by(|&i, &j| (middles[i] - s).abs().total_cmp(&(middles[j] - s).abs()))
            .unwrap();
        30.0 + p as f32
    };
    let mut f = b"ULog\x01\x12\x35\x01".to_vec();
    f.extend_from_slice(&0u64.to_le_bytes());
    let fields = "uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;float x;\
                  float y;float z;float temperature;";
    let topics: &[(u16, &str)] = match mag {
        Some(_) => &[(0, "sensor_accel"), (1, "sensor_gyro"), (2, "sensor_mag")],
        None => &[(0, "sensor_accel"), (1, "sensor_gyro")],
    };
    for &(id, name) in topics {
        ulog_message(&mut f, b'F', format!("{name}:{fields}").as_bytes());
        let mut a = vec![0u8];
        a.extend_from_slice(&id.to_le_bytes());
        a.extend_from_slice(name.as_bytes());
        ulog_message(&mut f, b'A', &a);
    }
    for j in 0..sim.log.len() {
        let us = 1_000_000 + (t[j] * 1e6).round() as u64;
        let mut samples = vec![(0u16, 2_490_378u32, sim.log.accel[j]), (1, 2_490_122, w[j])];
        if let Some(m) = &sim.log.mag {
            samples.push((2, 396_825, m[j]));
        }
        for (id, device, v) in samples {
            let mut d = id.to_le_bytes().to_vec();
            d.extend_from_slice(&us.to_le_bytes());
            d.extend_from_slice(&us.to_le_bytes());
            d.extend_from_slice(&device.to_le_bytes());
            for x in [v.x as f32, v.y as f32, v.z as f32, temp(t[j])] {
                d.extend_from_slice(&x.to_le_bytes());
            }
            ulog_message(&mut f, b'D', &d);
        }
    }
    std::fs::write(path, f).unwrap();
}

/// A PX4 log's device ids and temperature go into the calibration file's provenance, and the
/// PX4 export writes each sensor's id without --device-id.
#[test]
fn a_ulogs_device_ids_and_temperature_reach_the_file_and_the_px4_export() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_session_ulog(&d.join("s.ulg"), None);
    let o = common::accelcal(
        d,
        &[
            "calibrate",
            "s.ulg",
            "--instance",
            "0",
            "--unit",
            "m/s^2",
            "--gyro-unit",
            "rad/s",
            "--out",
            "cal.json",
            "--json",
        ],
    );
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("device_id 2490378"), "{err}");
    let cal: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("cal.json")).unwrap()).unwrap();
    assert_eq!(common::json(&o), cal);
    let p = &cal["provenance"];
    assert_eq!(p["recorder"], "PX4 ULog");
    assert_eq!(p["device_ids"]["accel"], 2_490_378);
    assert_eq!(p["device_ids"]["gyro"], 2_490_122);
    let t = &p["temperature_c"];
    assert_eq!(t["from"], "sensor_accel.temperature");
    // Every rest at its own temperature, none of a move's: the lowest and highest are the
    // first and last rests' when they were used, and the mean lies between.
    let rests = t["rests"].as_u64().unwrap();
    assert!(rests >= 18, "{t}");
    let (lo, hi, mean) = (
        t["min"].as_f64().unwrap(),
        t["max"].as_f64().unwrap(),
        t["mean"].as_f64().unwrap(),
    );
    assert!(
        lo.fract() == 0.0 && hi.fract() == 0.0 && (30.0..=49.0).contains(&lo),
        "{t}"
    );
    assert!((30.0..=49.0).contains(&hi) && hi - lo >= 17.0, "{t}");
    assert_eq!(t["span"].as_f64().unwrap(), hi - lo);
    assert!((mean - 39.5).abs() < 1.0, "{t}");
    assert!(err.contains("°C over the"), "{err}");

    let o = common::accelcal(d, &["export", "cal.json", "--to", "px4"]);
    let text = common::stdout(&o);
    assert!(o.status.success(), "{}", stderr(&o));
    let id = |name: &str| {
        text.lines()
            .find(|l| l.split('\t').nth(2) == Some(name))
            .and_then(|l| l.split('\t').nth(3))
            .map(str::to_string)
    };
    assert_eq!(id("CAL_ACC0_ID").as_deref(), Some("2490378"), "{text}");
    assert_eq!(id("CAL_GYRO0_ID").as_deref(), Some("2490122"), "{text}");
    assert!(!stderr(&o).contains("--device-id"), "{}", stderr(&o));
    // The user's id stands for both.
    let o = common::accelcal(
        d,
        &["export", "cal.json", "--to", "px4", "--device-id", "99"],
    );
    let text = common::stdout(&o);
    assert!(
        text.contains("\tCAL_ACC0_ID\t99\t") && text.contains("\tCAL_GYRO0_ID\t99\t"),
        "{text}"
    );
}

/// A PX4 log's `sensor_mag` is calibrated beside the IMU in the file's unit (gauss), with no
/// magnetometer option given: the simulated hard and soft iron come back.
#[test]
fn a_ulogs_magnetometer_is_calibrated_in_gauss() {
    use accelcal::mag::MagModel;
    use accelcal::simulate_log::MagTruth;
    use nalgebra::{Matrix3, Rotation3, Vector3};
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let s = Matrix3::new(1.04, 0.02, -0.01, 0.02, 0.95, 0.03, -0.01, 0.03, 1.02);
    let truth = MagTruth {
        model: MagModel {
            matrix: s * Rotation3::from_euler_angles(0.1, -0.2, 0.3).into_inner(),
            offset: Vector3::new(0.12, -0.31, 0.05),
        },
        field: MagTruth::field_of(0.5, 60.0),
        noise: 2e-3,
    };
    write_session_ulog(&d.join("s.ulg"), Some(&truth));
    let args = ["calibrate", "s.ulg", "--instance", "0", "--unit", "m/s^2"];
    let o = common::accelcal(d, &[&args[..], &["--out", "cal.json"]].concat());
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("calibrated too, in gauss"), "{err}");
    let cal: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("cal.json")).unwrap()).unwrap();
    let m = &cal["magnetometer"];
    assert_eq!(m["unit"], "gauss");
    for k in 0..3 {
        let (b, sd) = (
            m["offset"][k].as_f64().unwrap(),
            m["std"]["offset"][k].as_f64().unwrap(),
        );
        assert!(
            (b - truth.model.offset[k]).abs() < 5.0 * sd,
            "offset {k}: {b} ± {sd}"
        );
    }
    // M up to the field's length, which no option gave: its rows' ratios are the truth's.
    let got = Matrix3::from_fn(|r, c| m["matrix"][r][c].as_f64().unwrap());
    let scale = got.norm() / truth.model.matrix.norm();
    assert!((got / scale - truth.model.matrix).amax() < 5e-3, "{got}");
    assert_eq!(cal["provenance"]["device_ids"]["mag"], 396_825);

    // apply reads the ULog as calibrate does, and gives what it gives on the same readings
    // written as text (the file's f32 values, widened, in full): all three sensors calibrated.
    let o = common::accelcal(
        d,
        &[
            "apply",
            "cal.json",
            "s.ulg",
            "--instance",
            "0",
            "--out",
            "u.csv",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("sensor_mag"), "{}", stderr(&o));
    let ours = accelcal::io::log::read_log_noted(
        &d.join("s.ulg"),
        &accelcal::io::log::LogFormat {
            instance: Some(0),
            ..Default::default()
        },
    )
    .unwrap();
    let (log, source) = (ours.0, ours.1.source.unwrap());
    let m_col = |n: &str| source.column(n).unwrap().values.clone();
    let (mx, my, mz) = (m_col("mx"), m_col("my"), m_col("mz"));
    let mut text = String::from("t,ax,ay,az,wx,wy,wz,mx,my,mz\n");
    let (t, w) = (log.t.as_ref().unwrap(), log.gyro.as_ref().unwrap());
    for j in 0..log.len() {
        let (a, g) = (log.accel[j], w[j]);
        text += &format!(
            "{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?}\n",
            t[j], a.x, a.y, a.z, g.x, g.y, g.z, mx[j], my[j], mz[j]
        );
    }
    std::fs::write(d.join("s.csv"), text).unwrap();
    let o = common::accelcal(d, &["apply", "cal.json", "s.csv", "--out", "v.csv"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (u, v) = (
        std::fs::read_to_string(d.join("u.csv")).unwrap(),
        std::fs::read_to_string(d.join("v.csv")).unwrap(),
    );
    assert_eq!(u.lines().next(), Some("t,ax,ay,az,wx,wy,wz,mx,my,mz"));
    assert_eq!(u, v);
    // The field comes out of unit length everywhere (no strength was given).
    for line in u.lines().skip(1).step_by(97) {
        let c: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let norm = (c[7] * c[7] + c[8] * c[8] + c[9] * c[9]).sqrt();
        assert!((norm - 1.0).abs() < 0.02, "{line}: |m| {norm}");
    }

    // A unit that contradicts the file's is refused, naming both; --no-mag leaves it out.
    let o = common::accelcal(
        d,
        &[&args[..], &["--mag-unit", "uT", "--out", "x.json"]].concat(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--mag-unit uT contradicts"),
        "{}",
        stderr(&o)
    );
    assert!(!d.join("x.json").exists());
    let o = common::accelcal(d, &[&args[..], &["--no-mag", "--out", "n.json"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let n: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("n.json")).unwrap()).unwrap();
    assert!(n.get("magnetometer").is_none());
}
