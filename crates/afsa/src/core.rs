//! Plumbing shared by the three solvers: validation of the search space, the initial swarm,
//! the bulletin, and the end-of-iteration bookkeeping (trace, stall counter, argmin counts).

use crate::error::AfsaError;
use crate::space::Bounds;
use crate::state::{SwarmState, TraceRow};
use crate::swarm::{Evaluator, spawn};
use argmin::core::{CostFunction, Error, Problem};
use rand::RngCore;

/// The key under which argmin's `Problem` counts objective calls (as argmin's own solvers do).
pub const COST_COUNT: &str = "cost_count";

/// The parts of a solver that do not depend on the algorithm.
#[derive(Debug, Clone)]
pub(crate) struct Core<R> {
    pub(crate) rng: R,
    pub(crate) start: Vec<f64>,
    pub(crate) bounds: Option<Bounds>,
    pub(crate) eval: Evaluator,
    /// Scratch position for evaluations, so that no evaluation allocates.
    pub(crate) buf: Vec<f64>,
}

impl<R: RngCore> Core<R> {
    /// Checks the start point and the bounds against each other.
    pub(crate) fn new(start: &[f64], bounds: Option<Bounds>, rng: R) -> Result<Self, AfsaError> {
        if start.is_empty() {
            return Err(AfsaError::EmptyStart);
        }
        if let Some((index, &value)) = start.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(AfsaError::NonFiniteStart { index, value });
        }
        if let Some(b) = &bounds
            && b.dim() != start.len()
        {
            return Err(AfsaError::DimensionMismatch {
                name: "bounds",
                expected: start.len(),
                got: b.dim(),
            });
        }
        Ok(Core {
            rng,
            start: start.to_vec(),
            bounds,
            eval: Evaluator::default(),
            buf: vec![0.0; start.len()],
        })
    }

    /// Problem dimension D.
    pub(crate) fn dim(&self) -> usize {
        self.start.len()
    }

    /// Draws and evaluates the initial swarm (docs/swarms.md) and writes trace row 0.
    pub(crate) fn init<O>(
        &mut self,
        problem: &mut Problem<O>,
        state: &mut SwarmState,
        fish: usize,
        visual: &[f64],
        step: Option<&[f64]>,
    ) -> Result<(), Error>
    where
        O: CostFunction<Param = Vec<f64>, Output = f64>,
    {
        let op = objective(problem)?;
        spawn(
            &mut state.swarm,
            fish,
            &self.start,
            visual,
            self.bounds.as_ref(),
            &mut self.rng,
            &mut self.eval,
            op,
            &mut self.buf,
        )?;
        self.finish(problem, state, f64::INFINITY, visual, step, false);
        Ok(())
    }

    /// Hands the best point of the behaviour loop that just ended to the bulletin.
    pub(crate) fn commit(&mut self, state: &mut SwarmState) {
        if let Some((x, f)) = self.eval.take_best() {
            state.offer_best(x, f);
        }
    }

    /// End of initialization or of an iteration: bulletin, stall counter, trace, counts.
    /// `prev_best` is the bulletin's value before the iteration.
    pub(crate) fn finish<O>(
        &mut self,
        problem: &mut Problem<O>,
        state: &mut SwarmState,
        prev_best: f64,
        visual: &[f64],
        step: Option<&[f64]>,
        reinit: bool,
    ) {
        self.commit(state);
        let (min, mean) = state.swarm.min_mean();
        state.cost = min;
        if !state.trace.is_empty() {
            state.record_stall(prev_best);
        }
        state.evaluations = self.eval.evaluations;
        state.nan_evaluations = self.eval.nan_evaluations;
        // One update of argmin's counter per iteration instead of one hash-map lookup per
        // evaluation keeps the bookkeeping out of the hot loop.
        *problem.counts.entry(COST_COUNT).or_insert(0) +=
            self.eval.evaluations - self.eval.reported;
        self.eval.reported = self.eval.evaluations;
        state.trace.push(TraceRow {
            iteration: state.trace.len() as u64,
            best_f: state.best_f,
            mean_f: mean,
            evaluations: self.eval.evaluations,
            visual: visual.to_vec(),
            step: step.map(<[f64]>::to_vec),
            reinit,
        });
    }
}

/// The user's cost function inside argmin's `Problem`.
pub(crate) fn objective<O>(problem: &Problem<O>) -> Result<&O, Error> {
    problem
        .problem
        .as_ref()
        .ok_or_else(|| Error::msg("argmin's Problem holds no objective"))
}
