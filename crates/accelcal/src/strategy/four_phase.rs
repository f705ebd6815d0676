//! The paper's category-wise identification (Algorithm 1; docs/swarms.md): scale factors, then
//! biases, misalignments and quadratic terms, each optimized by a swarm with the others
//! held, repeated in rounds.

use crate::coefficients::{Category, Coefficients};
use crate::residual::sigma_objective;
use afsa::{
    AfsaError, Algorithm, NafsaConfig, OafsaConfig, SafsaConfig, Stop, Termination, TraceRow,
};
use nalgebra::Vector3;
use rand_chacha::ChaCha8Rng;

/// The swarm optimizer run inside each phase.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SwarmKind {
    /// Standard AFSA (docs/swarms.md, SAFSA).
    Safsa,
    /// Optimal AFSA (docs/swarms.md, OAFSA).
    Oafsa,
    /// Novel AFSA (docs/swarms.md, NAFSA), the paper's method.
    Nafsa,
}

impl SwarmKind {
    /// All three, in the paper's order of introduction.
    pub const ALL: [SwarmKind; 3] = [SwarmKind::Safsa, SwarmKind::Oafsa, SwarmKind::Nafsa];

    /// The method name: safsa, oafsa or nafsa.
    pub fn name(self) -> &'static str {
        match self {
            SwarmKind::Safsa => "safsa",
            SwarmKind::Oafsa => "oafsa",
            SwarmKind::Nafsa => "nafsa",
        }
    }
}

/// Table 1's Visual₀ of each category, per coefficient in canonical order.
pub fn table1_visual(category: Category) -> &'static [f64] {
    match category {
        Category::Scale => &[5.0, 2.0, 0.1],
        Category::Bias => &[0.005, 0.002, 0.0001],
        Category::Misalignment => &[5e-4, 2e-4, 1e-5, 5e-6, 2e-6, 1e-6],
        Category::Quadratic => &[0.005, 0.002, 0.0001],
    }
}

/// Settings of the four-phase scheme.
#[derive(Clone, Debug, PartialEq)]
pub struct FourPhaseConfig {
    /// The optimizer of every phase.
    pub swarm: SwarmKind,
    /// Fish per swarm N (Table 1: 50).
    pub fish: usize,
    /// Iterations per phase G_max (Table 1: 60).
    pub g_max: u64,
    /// Rounds of four phases at most (default 5).
    pub max_rounds: usize,
    /// Stop when σ falls below this (the paper's 1e-8).
    pub target: f64,
    /// A round that improves σ by less than this (relative) ends the procedure.
    pub round_tol: f64,
    /// A phase's swarm stops after this many iterations without improvement (default 10;
    /// `u64::MAX` lets every phase run its G_max iterations, as the paper's Figure 5 does).
    pub patience: u64,
}

impl Default for FourPhaseConfig {
    fn default() -> Self {
        FourPhaseConfig {
            swarm: SwarmKind::Nafsa,
            fish: 50,
            g_max: 60,
            max_rounds: 5,
            target: 1e-8,
            round_tol: 1e-12,
            patience: Termination::default().patience,
        }
    }
}

impl FourPhaseConfig {
    /// The optimizer for one category, with Table 1's Visual₀ (SAFSA and OAFSA use
    /// Step₀ = Visual₀/2).
    pub fn algorithm(&self, category: Category) -> Algorithm {
        let visual = table1_visual(category).to_vec();
        let step: Vec<f64> = visual.iter().map(|v| v / 2.0).collect();
        match self.swarm {
            SwarmKind::Safsa => {
                let mut c = SafsaConfig::new(visual, step);
                c.fish = self.fish;
                Algorithm::Safsa(c)
            }
            SwarmKind::Oafsa => {
                let mut c = OafsaConfig::new(visual, step);
                c.base.fish = self.fish;
                Algorithm::Oafsa(c)
            }
            SwarmKind::Nafsa => {
                let mut c = NafsaConfig::new(visual);
                c.fish = self.fish;
                Algorithm::Nafsa(c)
            }
        }
    }

    fn termination(&self) -> Termination {
        Termination {
            g_max: self.g_max,
            target: self.target,
            patience: self.patience,
            ..Termination::default()
        }
    }
}

/// Why the whole procedure stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RoundStop {
    /// σ fell below the target.
    Target,
    /// `max_rounds` rounds were done.
    MaxRounds,
    /// A round improved σ by less than `round_tol`.
    Stall,
}

impl RoundStop {
    /// Stable snake_case name for result files.
    pub fn name(self) -> &'static str {
        match self {
            RoundStop::Target => "target",
            RoundStop::MaxRounds => "max_rounds",
            RoundStop::Stall => "stall",
        }
    }
}

/// One phase's record.
#[derive(Clone, Debug)]
pub struct PhaseRecord {
    /// Round number (from 0).
    pub round: usize,
    /// The category optimized.
    pub category: Category,
    /// σ at the phase's best (g²).
    pub best_f: f64,
    /// Why the phase's swarm stopped.
    pub stopped_by: Stop,
    /// The swarm's trace (row 0 = initial swarm).
    pub trace: Vec<TraceRow>,
}

/// The result of one four-phase run.
#[derive(Clone, Debug)]
pub struct FourPhaseRun {
    /// The identified coefficients.
    pub coefficients: Coefficients,
    /// σ at them (g²).
    pub sigma: f64,
    /// Objective evaluations over all phases and rounds.
    pub evaluations: u64,
    /// Rounds done.
    pub rounds: usize,
    /// Why it stopped.
    pub stopped_by: RoundStop,
    /// Every phase, in order.
    pub phases: Vec<PhaseRecord>,
}

/// Runs the four-phase scheme from `start` on raw readings `readings`, drawing every random
/// number from `rng` (one stream carried through every phase and round; docs/swarms.md,
/// Randomness).
pub fn four_phase(
    readings: &[Vector3<f64>],
    start: &Coefficients,
    config: &FourPhaseConfig,
    rng: &mut ChaCha8Rng,
) -> Result<FourPhaseRun, AfsaError> {
    let mut current = *start;
    let mut sigma = sigma_objective(&current, readings);
    let mut evaluations = 1;
    let mut phases = Vec::with_capacity(4 * config.max_rounds);
    let termination = config.termination();
    let mut stopped_by = RoundStop::MaxRounds;
    let mut rounds = 0;
    while rounds < config.max_rounds {
        let before = sigma;
        for category in Category::ALL {
            let indices = category.indices();
            let base = current;
            let objective = |x: &[f64]| {
                let mut c = base;
                c.0[indices.clone()].copy_from_slice(x);
                sigma_objective(&c, readings)
            };
            let start_x = &current.0[category.indices()];
            let result = afsa::minimize(
                &config.algorithm(category),
                objective,
                start_x,
                None,
                &termination,
                rng,
            )?;
            evaluations += result.evaluations;
            // The phase's best replaces the current values (Algorithm 1) even when it is worse
            // than the start: the start itself is not a fish (docs/swarms.md).
            current.0[category.indices()].copy_from_slice(&result.best_x);
            sigma = result.best_f;
            phases.push(PhaseRecord {
                round: rounds,
                category,
                best_f: result.best_f,
                stopped_by: result.stopped_by,
                trace: result.trace,
            });
        }
        rounds += 1;
        if sigma < config.target {
            stopped_by = RoundStop::Target;
            break;
        }
        if before - sigma <= config.round_tol * before {
            stopped_by = RoundStop::Stall;
            break;
        }
    }
    Ok(FourPhaseRun {
        coefficients: current,
        sigma,
        evaluations,
        rounds,
        stopped_by,
        phases,
    })
}
