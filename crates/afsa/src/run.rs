//! The convenience entry points: one run through argmin's `Executor` with the caller's
//! random stream, and many independent runs in parallel.

use crate::error::AfsaError;
use crate::nafsa::{Nafsa, NafsaConfig};
use crate::oafsa::{Oafsa, OafsaConfig};
use crate::safsa::{Safsa, SafsaConfig};
use crate::space::Bounds;
use crate::state::{SwarmState, TraceRow};
use crate::termination::{Stop, Termination};
use argmin::core::{CostFunction, Error, Executor, Solver, State};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// Which algorithm to run, with its parameters.
#[derive(Debug, Clone, PartialEq)]
pub enum Algorithm {
    /// Standard AFSA (paper §2).
    Safsa(SafsaConfig),
    /// AFSA with attenuated Visual/Step and secondary initialization (paper §3).
    Oafsa(OafsaConfig),
    /// Novel AFSA with contraction factor (paper §4).
    Nafsa(NafsaConfig),
}

impl Algorithm {
    /// Stable lower-case name: "safsa", "oafsa" or "nafsa".
    pub fn name(&self) -> &'static str {
        match self {
            Algorithm::Safsa(_) => "safsa",
            Algorithm::Oafsa(_) => "oafsa",
            Algorithm::Nafsa(_) => "nafsa",
        }
    }
}

/// The outcome of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// The best position ever evaluated.
    pub best_x: Vec<f64>,
    /// Its value (+∞ if every evaluation returned NaN or +∞).
    pub best_f: f64,
    /// Objective evaluations, NaN ones included.
    pub evaluations: u64,
    /// Evaluations that returned NaN (treated as the worst value, +∞).
    pub nan_evaluations: u64,
    /// Iterations done (initialization not counted).
    pub iterations: u64,
    /// The rule that ended the run.
    pub stopped_by: Stop,
    /// Row 0 for the initial swarm, then one row per iteration.
    pub trace: Vec<TraceRow>,
    /// The solver's Visual at the end: for NAFSA the one the next iteration would use (after
    /// the last contraction); for SAFSA and OAFSA the one the last iteration used.
    pub final_visual: Vec<f64>,
}

/// Adapts a closure to argmin's `CostFunction` over `Vec<f64>`.
#[derive(Debug, Clone, Copy)]
pub struct FnObjective<F>(pub F);

impl<F: Fn(&[f64]) -> f64> CostFunction for FnObjective<F> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Vec<f64>) -> Result<f64, Error> {
        Ok((self.0)(x))
    }
}

/// Minimizes `f` from `start` with one algorithm, drawing every random number from `rng`
/// (which ends advanced past the run, ready for the next phase). The run goes through
/// argmin's `Executor`.
///
/// `bounds` is `(lo, hi)`, one entry per dimension. Errors: bad configuration, bounds or
/// termination rules (before any evaluation).
pub fn minimize<F: Fn(&[f64]) -> f64>(
    algo: &Algorithm,
    f: F,
    start: &[f64],
    bounds: Option<(&[f64], &[f64])>,
    termination: &Termination,
    rng: &mut ChaCha8Rng,
) -> Result<RunResult, AfsaError> {
    termination.validate()?;
    let bounds = bounds
        .map(|(lo, hi)| Bounds::new(lo.to_vec(), hi.to_vec()))
        .transpose()?;
    let objective = FnObjective(f);
    match algo {
        Algorithm::Safsa(c) => {
            let solver = Safsa::new(c, start, bounds, &mut *rng)?;
            execute(objective, solver, termination, |s| s.visual().to_vec())
        }
        Algorithm::Oafsa(c) => {
            let solver = Oafsa::new(c, start, bounds, &mut *rng)?;
            execute(objective, solver, termination, |s| s.visual().to_vec())
        }
        Algorithm::Nafsa(c) => {
            let solver = Nafsa::new(c, start, bounds, &mut *rng)?;
            execute(objective, solver, termination, |s| s.visual().to_vec())
        }
    }
}

/// Runs any of the three solvers through argmin's `Executor` and collects a [`RunResult`].
fn execute<O, S>(
    objective: O,
    solver: S,
    termination: &Termination,
    final_visual: impl FnOnce(&S) -> Vec<f64>,
) -> Result<RunResult, AfsaError>
where
    S: Solver<O, SwarmState>,
{
    let result = Executor::new(objective, solver)
        .configure(|s| s.termination(termination))
        .run()
        .map_err(AfsaError::from_argmin)?;
    let final_visual = final_visual(&result.solver);
    Ok(RunResult::from_state(result.state, final_visual))
}

impl RunResult {
    /// Collects the result of an argmin run of one of the swarm solvers.
    pub fn from_state(mut state: SwarmState, final_visual: Vec<f64>) -> Self {
        RunResult {
            best_x: state.get_best_param().cloned().unwrap_or_default(),
            best_f: state.get_best_cost(),
            evaluations: state.evaluations(),
            nan_evaluations: state.nan_evaluations(),
            iterations: state.get_iter(),
            stopped_by: Stop::from_reason(state.get_termination_reason()),
            trace: state.take_trace(),
            final_visual,
        }
    }
}

/// The random stream of Monte Carlo run `run` (docs/swarms.md, Randomness).
pub fn run_rng(seed: u64, run: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(run);
    rng
}

/// Runs `job(run, rng)` for run = 0..runs in parallel on rayon's current pool, each with its
/// own stream [`run_rng`]`(seed, run)`, and returns the results in run order. Because no
/// stream is shared, the results do not depend on the number of threads.
pub fn run_many<T, F>(runs: u64, seed: u64, job: F) -> Vec<T>
where
    T: Send,
    F: Fn(u64, &mut ChaCha8Rng) -> T + Sync,
{
    (0..runs)
        .into_par_iter()
        .map(|run| job(run, &mut run_rng(seed, run)))
        .collect()
}
