//! The argmin state of a fish swarm run: the swarm, the bulletin (best ever evaluated), the
//! counters of the stopping rules and the per-iteration trace.

use crate::swarm::Swarm;
use crate::termination::{Termination, improved};
use argmin::core::{Problem, State, TerminationReason, TerminationStatus};
use std::collections::HashMap;
use std::time::Duration;

/// One row of the trace, written after initialization (iteration 0) and after every iteration.
#[derive(Debug, Clone, PartialEq)]
pub struct TraceRow {
    /// 0 for the initial swarm, then 1, 2, … for the iterations.
    pub iteration: u64,
    /// Best value ever evaluated (the bulletin) at the end of the iteration.
    pub best_f: f64,
    /// Mean value of the swarm at the end of the iteration (+∞ if any fish is at NaN/+∞).
    pub mean_f: f64,
    /// Objective evaluations so far, this iteration included.
    pub evaluations: u64,
    /// The Visual the iteration's moves used (per dimension); for row 0 the spread of the
    /// initial swarm.
    pub visual: Vec<f64>,
    /// The Step the iteration's moves used (SAFSA, OAFSA); `None` for NAFSA.
    pub step: Option<Vec<f64>>,
    /// True when OAFSA re-initialized the swarm at the start of this iteration.
    pub reinit: bool,
}

/// argmin `State` of the three swarm solvers.
///
/// Configure it through argmin's `Executor::configure`, e.g.
/// `.configure(|s| s.termination(&Termination::default()))`.
#[derive(Debug, Clone)]
pub struct SwarmState {
    pub(crate) swarm: Swarm,
    pub(crate) best_x: Option<Vec<f64>>,
    pub(crate) best_f: f64,
    /// Lowest value in the swarm at the end of the latest iteration.
    pub(crate) cost: f64,
    last_seen_best: f64,
    iter: u64,
    last_best_iter: u64,
    max_iters: u64,
    target: f64,
    tol: f64,
    patience: u64,
    pub(crate) stalled: u64,
    pub(crate) max_evaluations: Option<u64>,
    pub(crate) evaluations: u64,
    pub(crate) nan_evaluations: u64,
    pub(crate) trace: Vec<TraceRow>,
    counts: HashMap<String, u64>,
    time: Option<Duration>,
    status: TerminationStatus,
}

impl SwarmState {
    /// Sets all stopping rules at once.
    #[must_use]
    pub fn termination(mut self, t: &Termination) -> Self {
        self.max_iters = t.g_max;
        self.target = t.target;
        self.tol = t.tol;
        self.patience = t.patience;
        self.max_evaluations = t.max_evaluations;
        self
    }

    /// G_max.
    #[must_use]
    pub fn max_iters(mut self, g_max: u64) -> Self {
        self.max_iters = g_max;
        self
    }

    /// Stop at or below this value.
    #[must_use]
    pub fn target_cost(mut self, target: f64) -> Self {
        self.target = target;
        self
    }

    /// Stall rule: relative `tol`, `patience` iterations.
    #[must_use]
    pub fn stall(mut self, tol: f64, patience: u64) -> Self {
        self.tol = tol;
        self.patience = patience;
        self
    }

    /// The swarm as it stands.
    pub fn swarm(&self) -> &Swarm {
        &self.swarm
    }

    /// The trace so far: row 0 is the initial swarm.
    pub fn trace(&self) -> &[TraceRow] {
        &self.trace
    }

    /// Consumes the trace (avoids a copy when building a result).
    pub fn take_trace(&mut self) -> Vec<TraceRow> {
        std::mem::take(&mut self.trace)
    }

    /// Objective evaluations so far.
    pub fn evaluations(&self) -> u64 {
        self.evaluations
    }

    /// Evaluations that returned NaN (and were treated as +∞).
    pub fn nan_evaluations(&self) -> u64 {
        self.nan_evaluations
    }

    /// Consecutive stalled iterations at the end of the latest iteration.
    pub fn stalled_iterations(&self) -> u64 {
        self.stalled
    }

    /// Merges a candidate into the bulletin; true when it became the new best.
    pub(crate) fn offer_best(&mut self, x: &[f64], f: f64) -> bool {
        if self.best_x.is_none() || f < self.best_f {
            match &mut self.best_x {
                Some(b) => b.copy_from_slice(x),
                None => self.best_x = Some(x.to_vec()),
            }
            self.best_f = f;
            return true;
        }
        false
    }

    /// Stall bookkeeping after an iteration whose bulletin started at `prev_best`.
    pub(crate) fn record_stall(&mut self, prev_best: f64) {
        if improved(prev_best, self.best_f, self.tol) {
            self.stalled = 0;
        } else {
            self.stalled += 1;
        }
    }

    /// The stopping rules argmin does not know: target (checked first so that a run that
    /// reaches it on its last iteration reports `target`), stall, evaluation budget.
    pub(crate) fn own_termination(&self) -> TerminationStatus {
        if self.best_x.is_some() && self.best_f <= self.target {
            return TerminationStatus::Terminated(TerminationReason::TargetCostReached);
        }
        if self.stalled >= self.patience {
            return TerminationStatus::Terminated(TerminationReason::SolverConverged);
        }
        if let Some(limit) = self.max_evaluations
            && self.evaluations >= limit
        {
            return TerminationStatus::Terminated(TerminationReason::SolverExit(
                crate::Stop::MaxEvaluations.name().into(),
            ));
        }
        TerminationStatus::NotTerminated
    }
}

impl State for SwarmState {
    /// A position.
    type Param = Vec<f64>;
    type Float = f64;

    fn new() -> Self {
        let t = Termination::default();
        SwarmState {
            swarm: Swarm::default(),
            best_x: None,
            best_f: f64::INFINITY,
            cost: f64::INFINITY,
            last_seen_best: f64::INFINITY,
            iter: 0,
            last_best_iter: 0,
            max_iters: t.g_max,
            target: t.target,
            tol: t.tol,
            patience: t.patience,
            stalled: 0,
            max_evaluations: t.max_evaluations,
            evaluations: 0,
            nan_evaluations: 0,
            trace: Vec::new(),
            counts: HashMap::new(),
            time: Some(Duration::ZERO),
            status: TerminationStatus::NotTerminated,
        }
    }

    /// The solvers maintain the bulletin themselves; this only notes when it last improved.
    fn update(&mut self) {
        if self.best_f < self.last_seen_best {
            self.last_best_iter = self.iter;
            self.last_seen_best = self.best_f;
        }
    }

    /// A swarm has no single current iterate: this is the bulletin, as for `get_best_param`.
    fn get_param(&self) -> Option<&Vec<f64>> {
        self.best_x.as_ref()
    }

    fn get_best_param(&self) -> Option<&Vec<f64>> {
        self.best_x.as_ref()
    }

    fn get_max_iters(&self) -> u64 {
        self.max_iters
    }

    fn increment_iter(&mut self) {
        self.iter += 1;
    }

    fn get_iter(&self) -> u64 {
        self.iter
    }

    /// Lowest value of the swarm after the latest iteration.
    fn get_cost(&self) -> f64 {
        self.cost
    }

    fn get_best_cost(&self) -> f64 {
        self.best_f
    }

    fn get_target_cost(&self) -> f64 {
        self.target
    }

    fn func_counts<O>(&mut self, problem: &Problem<O>) {
        for (k, &v) in problem.counts.iter() {
            *self.counts.entry(k.to_string()).or_insert(0) = v;
        }
    }

    fn get_func_counts(&self) -> &HashMap<String, u64> {
        &self.counts
    }

    fn time(&mut self, time: Option<Duration>) -> &mut Self {
        self.time = time;
        self
    }

    fn get_time(&self) -> Option<Duration> {
        self.time
    }

    fn get_last_best_iter(&self) -> u64 {
        self.last_best_iter
    }

    fn is_best(&self) -> bool {
        self.last_best_iter == self.iter
    }

    fn terminate_with(mut self, reason: TerminationReason) -> Self {
        self.status = TerminationStatus::Terminated(reason);
        self
    }

    fn get_termination_status(&self) -> &TerminationStatus {
        &self.status
    }

    fn get_termination_reason(&self) -> Option<&TerminationReason> {
        match &self.status {
            TerminationStatus::Terminated(r) => Some(r),
            TerminationStatus::NotTerminated => None,
        }
    }
}
