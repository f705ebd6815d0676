//! The gyroscopes of the five MPU-9150 logs (data/mpu9150): direction error per pair of rests
//! before and after calibration, the drift check, and the authors' published gyroscope scale
//! errors and biases (data/mpu9150/README.txt, table columns #1..#5 = imu0..imu4).

mod common;

use accelcal::Model;
use accelcal::gyro::{GyroOptions, calibrate_gyro_after};

/// The authors' table: gyroscope s_x, s_y, s_z (%) and b_x, b_y, b_z (deg/s) per sensor.
const PUBLISHED: [([f64; 3], [f64; 3]); 5] = [
    ([0.041, 0.457, 0.826], [1.146, -0.401, 1.261]),
    ([0.007, 0.26, -0.179], [-0.573, 1.089, 0.286]),
    ([-0.058, 0.277, 0.242], [0.573, -0.344, 1.261]),
    ([0.227, 0.599, 0.308], [-1.261, 1.031, 4.813]),
    ([0.226, 0.57, 0.853], [-1.031, 0.401, 1.432]),
];

#[test]
fn five_mpu9150_gyroscopes_against_the_published_table() {
    for (i, (s_pub, b_pub)) in PUBLISHED.iter().enumerate() {
        let (log, acc) = common::mpu9150_calibrated(i);
        let out = calibrate_gyro_after(&log, &acc, Model::Gauge9, &GyroOptions::default()).unwrap();
        let c = &out.calibration;
        let [before, after] = c.fit.rms_direction_error_deg;
        let d = c.fit.drift.unwrap();
        println!(
            "imu{i}: {} pairs, RMS direction error {before:.3}° → {after:.4}°; drift {}",
            c.fit.pairs,
            d.describe()
        );
        assert!(c.fit.pairs >= 19);
        assert!(before > 3.0 && after < 0.12, "{before} {after}");
        for a in 0..3 {
            let s = 100.0 * (c.model.scale[a] - 1.0);
            let s_sigma = 100.0 * c.std.scale[a];
            let b = c.model.bias[a].to_degrees();
            println!(
                "  axis {a}: scale error {s:+.3} ± {s_sigma:.3} % (published {:+.3}), bias {b:+.3} \
                 deg/s (published {:+.3})",
                s_pub[a], b_pub[a]
            );
            // Their table and notebook differ by up to 0.1 % between runs; the biases are
            // from the same rests up to their rest selection.
            assert!(
                (s - s_pub[a]).abs() < 0.45,
                "imu{i} axis {a}: {s} vs {}",
                s_pub[a]
            );
            assert!(
                (b - b_pub[a]).abs() < 0.06,
                "imu{i} axis {a}: {b} vs {}",
                b_pub[a]
            );
        }
    }
}
