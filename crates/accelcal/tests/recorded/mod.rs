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

/// The longest time span (s) of consecutive samples whose |ω| is below `limit`.
pub fn longest_still_span(t: &[f64], gyro: &[Vector3<f64>], limit: f64) -> f64 {
    let mut best: f64 = 0.0;
    let mut from = None;
    for j in 0..t.len() {
        if gyro[j].norm() < limit {
            let f = *from.get_or_insert(j);
            best = best.max(t[j] - t[f]);
        } else {
            from = None;
        }
    }
    best
}
