//! Static records of one sensor axis with known white noise N, bias instability B and rate
//! random walk K, for testing the estimator.
//!
//! - White noise: σ = N·√rate per sample (AVAR = N²/τ exactly).
//! - Random walk: a bias whose increment per sample has σ = K/√rate (AVAR = K²·τ/3 plus
//!   K²·τ₀²/(6τ), below 1e-6 of the white part for any real sensor).
//! - Bias instability: a sum of first-order Gauss–Markov processes with equal variances and
//!   correlation times spaced by √10 from one sample period to ten times the record. Such a
//!   sum has a 1/f spectrum between its corner frequencies, so its Allan variance is flat at
//!   v·I/ln r there, with I = ∫₀^∞ f(x)/x dx for one process's shape
//!   f(x) = (2x − 3 + 4e^{−x} − e^{−2x})/x² (x = τ/T_c); v is chosen to put the floor at
//!   (2 ln 2/π)·B². The floor is within 2 % of that from 32 samples to a tenth of the record,
//!   and falls to 0.86 of it at one sample (the processes faster than a sample are missing);
//!   white noise dominates there in any real sensor.

use super::fit::FLICKER_FLOOR;
use rand::Rng;
use rand_distr::StandardNormal;

/// The noise of one simulated axis (SI units of y: m/s² or rad/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisNoise {
    /// Constant offset of the readings (y), e.g. gravity on an accelerometer axis.
    pub offset: f64,
    /// White noise density N (y/√Hz).
    pub noise_density: f64,
    /// Bias instability B (y).
    pub bias_instability: f64,
    /// Rate random walk K (y·√Hz).
    pub random_walk: f64,
}

/// Spacing factor of the Gauss–Markov correlation times.
const SPACING: f64 = 3.162_277_660_168_379_5;

/// ∫₀^∞ f(x)/x dx for one Gauss–Markov process (module doc), by the trapezoid rule in ln x.
fn shape_integral() -> f64 {
    let f = |x: f64| {
        if x < 1e-3 {
            // Series: 2x/3 − x²/2 + …, the closed form loses its digits here.
            2.0 * x / 3.0 - x * x / 2.0
        } else {
            (2.0 * x - 3.0 + 4.0 * (-x).exp() - (-2.0 * x).exp()) / (x * x)
        }
    };
    let (lo, hi, steps) = (-30.0f64, 30.0f64, 60_000);
    let h = (hi - lo) / steps as f64;
    (0..=steps)
        .map(|i| {
            let w = if i == 0 || i == steps { 0.5 } else { 1.0 };
            w * f((lo + i as f64 * h).exp())
        })
        .sum::<f64>()
        * h
}

/// The Gauss–Markov processes of the bias instability: (φ per sample, innovation σ).
fn gauss_markov(b: f64, rate: f64, samples: usize) -> Vec<(f64, f64)> {
    if b <= 0.0 {
        return Vec::new();
    }
    let dt = 1.0 / rate;
    let record = samples as f64 * dt;
    let variance = FLICKER_FLOOR * b * b * SPACING.ln() / shape_integral();
    let mut out = Vec::new();
    let mut tc = dt;
    while tc <= 10.0 * record {
        let phi = (-dt / tc).exp();
        out.push((phi, (variance * (1.0 - phi * phi)).sqrt()));
        tc *= SPACING;
    }
    out
}

/// `samples` readings at `rate` Hz of an axis with `noise`, from `rng`.
pub fn simulate_axis(noise: &AxisNoise, rate: f64, samples: usize, rng: &mut impl Rng) -> Vec<f64> {
    let white = noise.noise_density * rate.sqrt();
    let step = noise.random_walk / rate.sqrt();
    let processes = gauss_markov(noise.bias_instability, rate, samples);
    // Each process starts in its stationary distribution.
    let variance = processes
        .first()
        .map_or(0.0, |&(phi, s)| s * s / (1.0 - phi * phi));
    let mut state: Vec<f64> = processes
        .iter()
        .map(|_| variance.sqrt() * rng.sample::<f64, _>(StandardNormal))
        .collect();
    let mut walk = 0.0;
    (0..samples)
        .map(|_| {
            let mut y = noise.offset + walk + white * rng.sample::<f64, _>(StandardNormal);
            for (x, &(phi, s)) in state.iter_mut().zip(&processes) {
                y += *x;
                *x = phi * *x + s * rng.sample::<f64, _>(StandardNormal);
            }
            walk += step * rng.sample::<f64, _>(StandardNormal);
            y
        })
        .collect()
}

/// The exact expected Allan variance at cluster size m of the simulated process (white,
/// random walk and the sampled Gauss–Markov sum), from AVAR(m) = (4·V(m) − V(2m))/(2m²) with
/// V(m) the variance of a sum of m consecutive samples.
pub fn expected_avar(noise: &AxisNoise, rate: f64, samples: usize, m: usize) -> f64 {
    let mf = m as f64;
    let white = noise.noise_density * noise.noise_density * rate / mf;
    let q2 = noise.random_walk * noise.random_walk / rate;
    let walk = q2 * (2.0 * mf * mf + 1.0) / (6.0 * mf);
    let gm: f64 = gauss_markov(noise.bias_instability, rate, samples)
        .iter()
        .map(|&(phi, s)| {
            let v = s * s / (1.0 - phi * phi);
            let sum_var = |m: f64| {
                v * (m * (1.0 + phi) / (1.0 - phi)
                    - 2.0 * phi * (1.0 - phi.powf(m)) / ((1.0 - phi) * (1.0 - phi)))
            };
            (4.0 * sum_var(mf) - sum_var(2.0 * mf)) / (2.0 * mf * mf)
        })
        .sum();
    white + walk + gm
}

/// The noise of a MEMS accelerometer axis of the benchmark log (m/s²): 200 µg/√Hz white,
/// 40 µg bias instability, 3e-5 m/s³/√Hz random walk.
pub const MEMS_ACCEL: AxisNoise = AxisNoise {
    offset: 0.0,
    noise_density: 2e-3,
    bias_instability: 4e-4,
    random_walk: 3e-5,
};

/// The noise of a MEMS gyroscope axis of the benchmark log (rad/s): 0.34 °/√h white, 6 °/h
/// bias instability, 2e-6 rad/s²/√Hz random walk.
pub const MEMS_GYRO: AxisNoise = AxisNoise {
    offset: 0.0,
    noise_density: 1e-4,
    bias_instability: 3e-5,
    random_walk: 2e-6,
};

/// A static log as text, `t ax ay az wx wy wz` (s, m/s², rad/s), of a MEMS IMU
/// ([`MEMS_ACCEL`], [`MEMS_GYRO`]) lying level (gravity on z, small biases), `samples` rows
/// at `rate` Hz; each axis has its own stream of `seed`.
pub fn static_log_text(rate: f64, samples: usize, seed: u64) -> String {
    use rand::SeedableRng;
    use std::fmt::Write;
    let offsets = [0.05, -0.03, 9.81, 0.002, -0.001, 0.003];
    let axes: Vec<Vec<f64>> = (0..6)
        .map(|k| {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(k as u64);
            let base = if k < 3 { MEMS_ACCEL } else { MEMS_GYRO };
            let noise = AxisNoise {
                offset: offsets[k],
                ..base
            };
            simulate_axis(&noise, rate, samples, &mut rng)
        })
        .collect();
    let mut out = String::with_capacity(samples * 80);
    for j in 0..samples {
        let _ = write!(out, "{:.5}", j as f64 / rate);
        for (k, axis) in axes.iter().enumerate() {
            // Nine significant digits: the quantization (5e-10) is far below the noise.
            let _ = if k < 3 {
                write!(out, " {:.7}", axis[j])
            } else {
                write!(out, " {:.9}", axis[j])
            };
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gauss_markov_sum_is_flat_at_the_design_floor() {
        let noise = AxisNoise {
            offset: 0.0,
            noise_density: 0.0,
            bias_instability: 1.0,
            random_walk: 0.0,
        };
        let (rate, n) = (100.0, 1 << 16);
        let floor = FLICKER_FLOOR;
        // From 32 samples to a tenth of the record the floor is within 2 % (it falls to 0.86
        // at one sample, where the processes faster than a sample are missing: white noise
        // dominates there in any sensor).
        let mut m = 32;
        while m <= n / 10 {
            let r = expected_avar(&noise, rate, n, m) / floor;
            assert!((r - 1.0).abs() < 0.02, "m = {m}: {r}");
            m *= 2;
        }
    }

    #[test]
    fn white_and_random_walk_have_their_textbook_avar() {
        let noise = AxisNoise {
            offset: 0.0,
            noise_density: 2.0,
            bias_instability: 0.0,
            random_walk: 0.5,
        };
        let tau = 64.0 / 200.0;
        let expect = 4.0 / tau + 0.25 * tau / 3.0;
        let got = expected_avar(&noise, 200.0, 10_000, 64);
        assert!((got / expect - 1.0).abs() < 1e-4, "{got} vs {expect}");
    }
}
