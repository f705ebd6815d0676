//! Monte Carlo repetition (the paper's "MCS"; docs/swarms.md): the same identification run many
//! times with independent random streams, on the same data (`seeds`) or on fresh noise (`noise`),
//! in parallel with results that do not depend on the thread count.

use crate::coefficients::{COUNT, Coefficients};
use std::collections::BTreeMap;

/// What changes between Monte Carlo runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum McsMode {
    /// Same data, different optimizer streams.
    Seeds,
    /// Simulation only: each run also draws a fresh noise realization.
    Noise,
}

impl McsMode {
    /// `seeds` or `noise`.
    pub fn name(self) -> &'static str {
        match self {
            McsMode::Seeds => "seeds",
            McsMode::Noise => "noise",
        }
    }
}

/// Runs `job(run, rng)` for every run with the optimizer stream of that run (docs/swarms.md,
/// Randomness: `seed_from_u64(seed)`, `set_stream(run)`), in parallel, results in run order.
pub fn repeat<T: Send>(
    runs: u64,
    seed: u64,
    job: impl Fn(u64, &mut rand_chacha::ChaCha8Rng) -> T + Sync,
) -> Vec<T> {
    afsa::run_many(runs, seed, job)
}

/// Mean and sample standard deviation over runs of each coefficient (Table 3's columns).
#[derive(Clone, Debug, PartialEq)]
pub struct Spread {
    /// Mean over runs.
    pub mean: Coefficients,
    /// Sample standard deviation over runs (n − 1; zero for one run).
    pub std: [f64; COUNT],
}

impl Spread {
    /// The spread of `estimates`.
    pub fn of(estimates: &[Coefficients]) -> Spread {
        let n = estimates.len().max(1) as f64;
        let mut mean = [0.0; COUNT];
        for e in estimates {
            for k in 0..COUNT {
                mean[k] += e.0[k] / n;
            }
        }
        let mut std = [0.0; COUNT];
        if estimates.len() > 1 {
            for e in estimates {
                for k in 0..COUNT {
                    std[k] += (e.0[k] - mean[k]).powi(2) / (n - 1.0);
                }
            }
            std = std.map(f64::sqrt);
        }
        Spread {
            mean: Coefficients(mean),
            std,
        }
    }
}

/// How many runs each termination reason ended.
pub fn count_reasons<'a>(reasons: impl IntoIterator<Item = &'a str>) -> BTreeMap<String, usize> {
    let mut counts = BTreeMap::new();
    for r in reasons {
        *counts.entry(r.to_string()).or_insert(0) += 1;
    }
    counts
}
