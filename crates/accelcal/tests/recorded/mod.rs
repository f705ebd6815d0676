//! Shared helpers of the tests of the binary readers: the statistics their fixtures'
//! verify_output.txt prints.
#![allow(dead_code)]

use nalgebra::Vector3;

/// Mean, standard deviation (population, as numpy's), minimum and maximum.
pub type Stats = [f64; 4];

/// [`Stats`] of the norms of `v`.
pub fn norm_stats(v: &[Vector3<f64>]) -> Stats {
    let n: Vec<f64> = v.iter().map(|x| x.norm()).collect();
    let mean = n.iter().sum::<f64>() / n.len() as f64;
    let var = n.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n.len() as f64;
    let min = n.iter().copied().fold(f64::INFINITY, f64::min);
    let max = n.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    [mean, var.sqrt(), min, max]
}

/// The longest time span (s) of consecutive samples whose |ω| is below `limit`, up to the
/// first sample that is not (or to the last sample).
pub fn longest_still_span(t: &[f64], gyro: &[Vector3<f64>], limit: f64) -> f64 {
    let mut best: f64 = 0.0;
    let mut from = None;
    for j in 0..t.len() {
        if gyro[j].norm() < limit {
            let f = *from.get_or_insert(j);
            best = best.max(t[j] - t[f]);
        } else if let Some(f) = from.take() {
            best = best.max(t[j] - t[f]);
        }
    }
    best
}

/// What a format's own reader printed for an IMU topic (verify_output.txt).
pub struct Printed {
    /// Messages.
    pub n: usize,
    /// Rate (Hz) and span (s), to one decimal.
    pub rate: f64,
    /// Span (s).
    pub span: f64,
    /// |a| mean, std, min, max (m/s², 3 / 3 / 2 / 2 decimals).
    pub accel: Stats,
    /// |ω| max and mean (rad/s, 3 and 4 decimals).
    pub gyro: [f64; 2],
    /// Longest stretch with |ω| < 0.05 rad/s (s, 1 decimal).
    pub still: f64,
    /// The first sample's a (3 decimals) and ω (4 decimals).
    pub first: [[f64; 3]; 2],
}

/// The Xsens MTi-G lying still: `/imu_data` of data/rosbag1/plotjuggler_tilt_laser_xsens.bag
/// (and of its MCAP and db3 conversions), as rosbags printed it.
pub const XSENS: Printed = Printed {
    n: 356,
    rate: 20.0,
    span: 17.7,
    accel: [9.797, 0.010, 9.77, 9.83],
    gyro: [0.032, 0.0147],
    still: 17.7,
    first: [[0.053, 0.039, 9.811], [-0.0038, -0.0112, 0.0035]],
};

/// The Husky driving: `/imu/data` of data/rosbag1/robot_localization_test1.bag.
pub const HUSKY: Printed = Printed {
    n: 11865,
    rate: 30.0,
    span: 395.3,
    accel: [9.840, 0.336, 6.82, 19.41],
    gyro: [0.702, 0.0667],
    still: 11.6,
    first: [[0.543, 9.608, 0.206], [0.0255, -0.0108, -0.0151]],
};

/// Asserts that `log` holds what `p` says, to the digits printed.
pub fn assert_printed(log: &accelcal::io::log::Log, p: &Printed) {
    let t = log.t.as_ref().unwrap();
    let span = t[t.len() - 1] - t[0];
    assert_eq!(log.len(), p.n, "{}", log.file);
    assert!(
        ((p.n - 1) as f64 / span - p.rate).abs() < 0.05,
        "rate of {}",
        log.file
    );
    assert!((span - p.span).abs() < 0.05, "span {span} of {}", log.file);
    let a = norm_stats(&log.accel);
    for k in 0..4 {
        let digits = if k < 2 { 5e-4 } else { 5e-3 };
        assert!(
            (a[k] - p.accel[k]).abs() <= digits,
            "|a| {a:?} vs {:?}",
            p.accel
        );
    }
    let gyro = log.gyro.as_ref().expect("the IMU topic has a gyroscope");
    let w = norm_stats(gyro);
    assert!(
        (w[3] - p.gyro[0]).abs() <= 5e-4 && (w[0] - p.gyro[1]).abs() <= 5e-5,
        "{w:?}"
    );
    let still = longest_still_span(t, gyro, 0.05);
    assert!(
        (still - p.still).abs() < 0.05,
        "still {still} vs {}",
        p.still
    );
    for k in 0..3 {
        assert!(
            (log.accel[0][k] - p.first[0][k]).abs() <= 5e-4,
            "{:?}",
            log.accel[0]
        );
        assert!((gyro[0][k] - p.first[1][k]).abs() <= 5e-5, "{:?}", gyro[0]);
    }
}

/// The overlapping Allan deviation of `x` at clusters of `m` samples, from its definition:
/// σ²(m) = Σ (x̄ₖ₊ₘ − x̄ₖ)² / (2 (n − 2m + 1)) over the overlapping means of m samples.
pub fn overlapping_adev(x: &[f64], m: usize) -> f64 {
    let mut sums = vec![0.0];
    for v in x {
        sums.push(sums[sums.len() - 1] + v);
    }
    let mean = |k: usize| (sums[k + m] - sums[k]) / m as f64;
    let count = x.len() + 1 - 2 * m;
    let s: f64 = (0..count).map(|k| (mean(k + m) - mean(k)).powi(2)).sum();
    (s / (2.0 * count as f64)).sqrt()
}

/// Runs the noise characterization of `noise` on samples `a..b` of `log` and checks every
/// Allan deviation against [`overlapping_adev`].
pub fn assert_noise_matches_definition(log: &accelcal::io::log::Log, a: usize, b: usize) {
    use accelcal::noise::{basis_for, characterize_axis};
    let t = log.t.as_ref().unwrap();
    let rate = (b - a - 1) as f64 / (t[b - 1] - t[a]);
    let basis = basis_for(b - a).unwrap();
    for (name, series) in [("accel", &log.accel), ("gyro", log.gyro.as_ref().unwrap())] {
        for axis in 0..3 {
            let x: Vec<f64> = series[a..b].iter().map(|v| v[axis]).collect();
            let got = characterize_axis(x.iter().copied(), rate, &basis).unwrap();
            let n = got.fit.noise_density().value.unwrap();
            eprintln!("{} {name} {axis}: N = {n:.3e}", log.file);
            assert!(n > 0.0 && n.is_finite());
            for (k, &tau) in got.tau.iter().enumerate() {
                let m = (tau * rate).round() as usize;
                let want = overlapping_adev(&x, m);
                let rel = (got.adev[k] - want).abs() / want;
                assert!(
                    rel < 1e-9,
                    "{name} {axis} m = {m}: {} vs {want}",
                    got.adev[k]
                );
            }
        }
    }
}
