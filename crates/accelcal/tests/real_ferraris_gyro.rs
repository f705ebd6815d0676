//! imucal's Ferraris session 1: the gyroscope from the three labelled turns against imucal's
//! published K_g, R_g, b_g (data/ferraris/ref_annotated_session_cal.json).
//!
//! imucal's model is w = R_g⁻¹·K_g⁻¹·(raw − K_ga·a − b_g), w in deg/s, each turn assumed to be
//! −360° about its nominal box axis. Ours is raw = diag(K)·E·ω + b, ω in rad/s, the turn's
//! direction taken from the gyroscope and its axis from the calibrated accelerometer. So
//! diag(K)·E = −(180/π)·K_g·R_g up to three differences, each checked here: (1) the turns'
//! axes (accelerometer vs nominal), (2) imucal's g-sensitivity K_ga·a, subtracted during the
//! turns, (3) the bias (imucal's removes K_ga·a too).

mod common;

use accelcal::Model;
use accelcal::gyro::GyroOutcome;
use accelcal::gyro::ferraris::{TurnAxes, calibrate_ferraris};
use accelcal::io::log::Log;
use accelcal::model::Inverse;
use accelcal::sections::positions_from_sections;
use accelcal::strategy::direct::{Units, calibrate_turntable};
use nalgebra::Matrix3;

const DEG: f64 = 180.0 / std::f64::consts::PI;

fn reference() -> serde_json::Value {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/ferraris/ref_annotated_session_cal.json"
    ))
    .unwrap();
    serde_json::from_str(&text).unwrap()
}

fn matrix(v: &serde_json::Value, key: &str) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| v[key][r][c].as_f64().unwrap())
}

fn session() -> (Log, Vec<String>) {
    common::ferraris_session()
}

fn ferraris(axes: TurnAxes) -> (GyroOutcome, Log, Vec<String>, Inverse) {
    let (log, labels) = session();
    let l: Vec<&str> = labels.iter().map(String::as_str).collect();
    let positions = positions_from_sections(&log, &l, 700).unwrap();
    let units = Units {
        output_unit: "count".into(),
        g_local: 9.81,
    };
    let cal = calibrate_turntable(&positions, Model::Linear12, &units)
        .unwrap()
        .calibration;
    let inv = Inverse::new(&cal.coefficients).unwrap();
    let out = calibrate_ferraris(&log, &l, &inv, "count", axes).unwrap();
    (out, log, labels, inv)
}

/// imucal's diag(K)·E in our convention (counts per rad/s, turn direction from the gyroscope).
fn imucal_linear() -> Matrix3<f64> {
    let v = reference();
    -matrix(&v, "K_g") * matrix(&v, "R_g") * DEG
}

#[test]
fn scale_matches_imucal_and_misalignment_differs_by_the_turns_tilt() {
    let (ours, ..) = ferraris(TurnAxes::Accelerometer);
    let (nominal, ..) = ferraris(TurnAxes::Nominal);
    let theirs = imucal_linear();
    let m = &ours.calibration.model;
    let n = &nominal.calibration.model;
    for i in 0..3 {
        let k = theirs[(i, i)];
        println!(
            "Kg{i}: ours {:.4}, nominal axes {:.4}, imucal {k:.4} counts/(rad/s) ({:+.2e}, {:+.2e})",
            m.scale[i],
            n.scale[i],
            m.scale[i] / k - 1.0,
            n.scale[i] / k - 1.0
        );
        // With imucal's nominal axes only K_ga·a and the bias separate us (measured ≤ 5e-5);
        // the accelerometer's axes move K by the cosine of the turn's tilt (≤ 8e-4 here).
        assert!((n.scale[i] / k - 1.0).abs() < 1e-4);
        assert!((m.scale[i] / k - 1.0).abs() < 1e-3);
        for j in 0..3 {
            if i != j {
                let e = theirs[(i, j)] / theirs[(i, i)];
                println!(
                    "  E{i}{j}: ours {:+.5}, nominal axes {:+.5}, imucal {e:+.5}",
                    m.misalignment[(i, j)],
                    n.misalignment[(i, j)]
                );
                // K_ga·a over a turn is ~0.1 count·s per (m/s²): ≤ 2e-4 rad of E (measured
                // 1.4e-4).
                assert!((n.misalignment[(i, j)] - e).abs() < 2.5e-4);
            }
        }
    }
    // The hand-held turns were up to ~1° off the box axes: the accelerometer saw it, and
    // our E (relative to the accelerometer's frame) differs from the nominal-axis one by
    // about that tilt, far more than imucal's and the nominal-axis one differ.
    let shift = (m.misalignment - n.misalignment).amax();
    println!("largest E difference accelerometer vs nominal axes: {shift:.4} rad");
    assert!(shift > 5e-3 && shift < 0.035);
}

/// The bias: imucal's b_g is within 0.005 counts of ours (the weighted mean over the six
/// static sections); both are 1.5–4.5 counts, and the K_ga·a that imucal removes averages
/// out over the ±g pairs but not exactly (the sections differ in length).
#[test]
fn bias_matches_imucal() {
    let (ours, ..) = ferraris(TurnAxes::Accelerometer);
    let v = reference();
    for i in 0..3 {
        let theirs = v["b_g"][i].as_f64().unwrap();
        let b = ours.calibration.model.bias[i];
        println!(
            "bg{i}: ours {b:.4} ± {:.4}, imucal {theirs:.4} counts",
            ours.calibration.std.bias[i]
        );
        assert!((b - theirs).abs() < 0.005);
    }
}
