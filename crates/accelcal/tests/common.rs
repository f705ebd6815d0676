//! Shared helpers of the integration tests: the independent reference values and the
//! recordings.
#![allow(dead_code)]

use std::collections::HashMap;

/// A section of `data/paper/reference_values.toml` as name → values.
pub fn reference(section: &str, names_key: &str, values_key: &str) -> HashMap<String, f64> {
    let doc = toml_doc("reference_values.toml");
    let sec = &doc[section];
    let names = sec[names_key].as_array().unwrap();
    let values = sec[values_key].as_array().unwrap();
    names
        .iter()
        .zip(values)
        .map(|(n, v)| (n.as_str().unwrap().to_string(), as_f64(v)))
        .collect()
}

/// A parsed TOML file of `data/paper/`.
pub fn toml_doc(file: &str) -> toml::Table {
    let path = format!("{}/../../data/paper/{file}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{path}: {e}"))
        .parse()
        .unwrap()
}

/// A TOML number as f64.
pub fn as_f64(v: &toml::Value) -> f64 {
    v.as_float().or(v.as_integer().map(|i| i as f64)).unwrap()
}

/// Sampling rate of imucal's Ferraris session (Hz).
pub const FERRARIS_RATE: f64 = 204.8;

/// imucal's annotated Ferraris session (data/ferraris): the log and each sample's section
/// label.
pub fn ferraris_session() -> (accelcal::io::log::Log, Vec<String>) {
    use accelcal::io::log::{LogFormat, log_from_table};
    use accelcal::io::{Format, Table};
    let mut table = Table::read(
        std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../data/ferraris/annotated_session.csv"
        )),
        Format::Csv,
    )
    .unwrap();
    let how = LogFormat {
        columns: ["part", "-", "ax", "ay", "az", "wx", "wy", "wz"]
            .map(String::from)
            .to_vec(),
        rate: Some(FERRARIS_RATE),
        ..LogFormat::default()
    };
    let log = log_from_table(&mut table, &how).unwrap();
    let labels = table
        .text("part")
        .unwrap()
        .iter()
        .map(|s| s.to_string())
        .collect();
    (log, labels)
}

/// data/mpu9150/imu`i`.log (100 Hz, m/s²) and its accelerometer's gauge9 log calibration
/// (local gravity 9.81 m/s², the authors' value).
pub fn mpu9150_calibrated(i: usize) -> (accelcal::io::log::Log, accelcal::detect::LogCalibration) {
    use accelcal::coefficients::{COUNT, Coefficients, Model};
    use accelcal::io::log::{LogFormat, read_log};
    let path = format!(
        "{}/../../data/mpu9150/imu{i}.log",
        env!("CARGO_MANIFEST_DIR")
    );
    let how = LogFormat {
        rate: Some(100.0),
        ..LogFormat::default()
    };
    let log = read_log(std::path::Path::new(&path), &how).unwrap();
    let units = accelcal::strategy::direct::Units {
        output_unit: "m/s^2".into(),
        g_local: 9.81,
    };
    let got = accelcal::detect::calibrate_log(
        &log,
        &accelcal::detect::DetectOptions::default(),
        Model::Gauge9,
        &Coefficients([0.0; COUNT]),
        &units,
    )
    .unwrap();
    (log, got)
}

/// Adds to every sample of each simulated rest (widened by `widen_s` each side) an error drawn
/// once per rest, `pose_error_g` per axis, to the specific force: through `truth`'s inverse and
/// back, the same as adding it before the model. The same over a rest, it does not average
/// down (issue 27's per-pose error).
pub fn add_pose_errors(
    sim: &mut accelcal::simulate_log::SimulatedLog,
    truth: &accelcal::coefficients::Coefficients,
    pose_error_g: f64,
    widen_s: f64,
    rng: &mut rand_chacha::ChaCha8Rng,
) {
    use rand_distr::Distribution;
    let inv = accelcal::model::Inverse::new(truth).unwrap();
    let t = sim.log.t.clone().unwrap();
    let error = rand_distr::Normal::new(0.0, pose_error_g).unwrap();
    for &(start, end) in &sim.intervals {
        let e = nalgebra::Vector3::from_fn(|_, _| error.sample(rng));
        for (n, &tj) in sim.log.accel.iter_mut().zip(&t) {
            if tj >= start - widen_s && tj < end + widen_s {
                *n = accelcal::model::forward(truth, &(inv.apply(n).unwrap() + e));
            }
        }
    }
}

/// Units of the simulated logs in m/s² at g = 9.81 m/s².
pub fn units() -> accelcal::calibration::Units {
    accelcal::calibration::Units {
        output_unit: "m/s^2".into(),
        g_local: 9.81,
    }
}

/// gauge9 fitted to `log` with the default detector, in [`units`] (the frame a simulated
/// gyroscope's truth is given in).
pub fn gauge9(log: &accelcal::io::log::Log) -> accelcal::Result<accelcal::detect::LogCalibration> {
    accelcal::detect::calibrate_log(
        log,
        &accelcal::detect::DetectOptions::default(),
        accelcal::coefficients::Model::Gauge9,
        &accelcal::coefficients::Coefficients([0.0; accelcal::coefficients::COUNT]),
        &units(),
    )
}
