//! Simulated static positions (docs/reproduction.md, The data): N = model(A + n) with white
//! Gaussian noise n.

use crate::coefficients::Coefficients;
use crate::model::forward;
use crate::positions::{Position, Positions};
use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// The noise of the standard case: Table 4's bias stability, 1e-5 g per axis on each mean.
pub const STANDARD_NOISE_G: f64 = 1e-5;

/// The random stream of simulated noise for Monte Carlo run `run` (docs/swarms.md, Randomness):
/// stream 2³² + run, apart from the optimizer streams 0, 1, ….
pub fn noise_rng(seed: u64, run: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream((1u64 << 32) + run);
    rng
}

/// Static positions of a sensor with coefficients `truth` held at `orientations` (g), with
/// white noise of standard deviation `noise_g` (g, per axis) added to A before the model.
/// Each position records its orientation and, when noisy, the standard error in output units.
pub fn simulate_positions(
    truth: &Coefficients,
    orientations: &[Vector3<f64>],
    noise_g: f64,
    rng: &mut ChaCha8Rng,
) -> Positions {
    let normal = Normal::new(0.0, noise_g.max(0.0)).expect("a non-negative standard deviation");
    let se = truth.k().abs() * noise_g;
    Positions {
        items: orientations
            .iter()
            .map(|a| {
                let noise = if noise_g > 0.0 {
                    Vector3::new(normal.sample(rng), normal.sample(rng), normal.sample(rng))
                } else {
                    Vector3::zeros()
                };
                Position {
                    n: forward(truth, &(a + noise)),
                    se: (noise_g > 0.0).then_some(se),
                    known: Some(*a),
                }
            })
            .collect(),
    }
}
