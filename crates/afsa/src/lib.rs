//! Artificial fish swarm optimizers: SAFSA, OAFSA and NAFSA (docs/swarms.md), generic over the
//! objective, as argmin 0.11 solvers.
//!
//! Each solver ([`Safsa`], [`Oafsa`], [`Nafsa`]) implements `argmin::core::Solver` over
//! [`SwarmState`]; argmin's `Executor` owns the loop, the observers and the counting. The
//! solvers own their random stream, so the caller's `ChaCha8Rng` (or `&mut` to it) drives
//! every draw, in a fixed order (fish by fish, dimension by dimension).
//!
//! [`minimize`] is the short way: one run with the caller's stream, returning a
//! [`RunResult`] with the trace. [`run_many`] runs independent streams in parallel.
//!
//! ```
//! use afsa::*;
//! let algo = Algorithm::Nafsa(NafsaConfig::new(vec![2.0]).with_contraction(0.9, 1.0));
//! let mut rng = run_rng(7, 0);
//! let sphere = |x: &[f64]| x.iter().map(|v| v * v).sum::<f64>();
//! let res = minimize(&algo, sphere, &[1.0, -1.0], None, &Termination::default(), &mut rng)?;
//! assert!(res.best_f < 1e-3);
//! println!("{} after {} evaluations ({})", res.best_f, res.evaluations, res.stopped_by);
//! # Ok::<(), AfsaError>(())
//! ```

#![warn(missing_docs)]

mod core;
mod error;
mod nafsa;
mod neighbours;
mod oafsa;
mod progress;
mod run;
mod safsa;
mod space;
mod state;
mod swarm;
mod termination;
#[cfg(test)]
mod testing;

pub use crate::core::COST_COUNT;
pub use error::AfsaError;
pub use nafsa::{Nafsa, NafsaConfig};
pub use oafsa::{Oafsa, OafsaConfig};
pub use progress::ProgressObserver;
pub use run::{Algorithm, FnObjective, RunResult, minimize, run_many, run_rng};
pub use safsa::{Safsa, SafsaConfig};
pub use space::Bounds;
pub use state::{SwarmState, TraceRow};
pub use swarm::Swarm;
pub use termination::{Stop, Termination};
