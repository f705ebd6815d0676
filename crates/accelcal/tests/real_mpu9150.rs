//! The five MPU-9150 logs of Mikov et al. (data/mpu9150): detection and calibration
//! against the authors' published table.
//!
//! Mapping (their model a_raw = M·a_cal + b, M = [[1+Sx, NOy, NOz], [0, 1+Sy, NOx],
//! [0, 0, 1+Sz]], |a_cal| = g = 9.81 m/s²; ours N = diag(K)·E·A + K⊙A0 with A = a_cal/g):
//! M = diag(K)·E/g, so 1 + S_i = K_i/g; NOy = m_xy = (1+Sx)·Exz; NOz = m_xz = (1+Sx)·Exy;
//! NOx = m_yz = (1+Sy)·Eyx; b = K⊙A0 (m/s²). Both are upper-triangular, i.e. the same gauge,
//! so the numbers compare directly.

mod common;

use accelcal::coefficients::{Coefficients, Model};
use accelcal::model::Inverse;

const G: f64 = 9.81;

/// The published table, columns #1..#5 = imu0..imu4: s_x, s_y, s_z (%), m_yz, m_xy, m_xz (°),
/// b_x, b_y, b_z (m/s²).
const TABLE: [[f64; 9]; 5] = [
    [0.363, 0.315, 0.647, 0.123, 0.02, 0.317, 0.103, 0.097, 0.344],
    [0.471, 0.482, 0.932, -0.284, -0.01, 0.145, 0.09, 0.07, 0.338],
    [
        0.382, 0.355, 0.78, 0.26, -0.012, 0.282, 0.096, 0.008, -0.045,
    ],
    [
        0.263, 0.448, 0.721, -0.009, -0.028, -0.104, 0.065, 0.092, -0.009,
    ],
    [0.251, 0.286, 0.804, 0.056, 0.0, 0.191, 0.07, 0.036, 0.182],
];

/// Our coefficients in the authors' parameterization (same order as TABLE).
fn theirs(c: &Coefficients) -> [f64; 9] {
    let s = c.k().map(|k| k / G - 1.0);
    let deg = |rad: f64| rad.to_degrees();
    let b = c.k().component_mul(&c.a0());
    [
        100.0 * s.x,
        100.0 * s.y,
        100.0 * s.z,
        deg((1.0 + s.y) * c.0[9]), // m_yz = NOx = (1+Sy)·Eyx
        deg((1.0 + s.x) * c.0[6]), // m_xy = NOy = (1+Sx)·Exz
        deg((1.0 + s.x) * c.0[7]), // m_xz = NOz = (1+Sx)·Exy
        b.x,
        b.y,
        b.z,
    ]
}

#[test]
fn every_log_matches_the_published_table() {
    for i in 0..5 {
        let (_, got) = common::mpu9150_calibrated(i);
        let cal = &got.outcome.calibration;
        let ours = theirs(&cal.coefficients);
        let inv = Inverse::new(&cal.coefficients).unwrap();
        let rms = |f: &dyn Fn(&nalgebra::Vector3<f64>) -> f64| {
            (got.intervals
                .iter()
                .map(|iv| f(&iv.mean).powi(2))
                .sum::<f64>()
                / got.intervals.len() as f64)
                .sqrt()
        };
        let raw_rms = rms(&|n| n.norm() - G);
        let cal_rms = rms(&|n| inv.apply(n).unwrap().norm() * G - G);
        println!(
            "imu{i}: k = {}, {} intervals; ours {:?}; RMS(|a|-g) raw {raw_rms:.4} -> {cal_rms:.5} \
             m/s² ({:.0}x)",
            got.k,
            got.intervals.len(),
            ours.map(|v| (v * 1e4).round() / 1e4),
            raw_rms / cal_rms
        );
        // The README: a detector finds 22 intervals of >= 1 s; hand-made rests vary, so the
        // issue's band 20..=24.
        assert!(
            (20..=24).contains(&got.intervals.len()),
            "imu{i}: {}",
            got.intervals.len()
        );
        assert_eq!(cal.fit.positions, got.intervals.len());
        // The published values are rounded to 0.001 % / 0.001 ° / 0.001 m/s², far below the
        // issue's tolerances: 0.05 % scale, 0.05 ° misalignment, 0.005 m/s² bias. They come
        // from the authors' own interval detection and unweighted fit, so agreement is limited
        // by which samples either detector kept (~0.01–0.02 in each unit here).
        for (j, tol) in [0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.005, 0.005, 0.005]
            .iter()
            .enumerate()
        {
            assert!(
                (ours[j] - TABLE[i][j]).abs() <= *tol,
                "imu{i} parameter {j}: ours {} table {}",
                ours[j],
                TABLE[i][j]
            );
        }
        // The calibration must shrink the norm error of the rests at least 30× (issue 7).
        assert!(raw_rms / cal_rms >= 30.0, "imu{i}: {raw_rms} / {cal_rms}");
        // Every free coefficient has a finite 1σ; none of the 9 is below its own 1σ here
        // except possibly the tiny m_xy, which the table also gives as ~0.
        for &k in Model::Gauge9.free() {
            assert!(cal.std[k].is_some_and(|s| s.is_finite() && s > 0.0));
        }
    }
}
