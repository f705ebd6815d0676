//! SAFSA, the standard artificial fish swarm (paper §2): swarm, follow, prey and free move
//! with the crowd factor and the bulletin, one synchronous step per iteration.

use crate::core::{Core, objective};
use crate::error::AfsaError;
use crate::neighbours::Neighbours;
use crate::space::{Bounds, Fraction, clamp, jitter, per_dimension, toward};
use crate::state::SwarmState;
use crate::swarm::{Evaluator, Swarm};
use argmin::core::{CostFunction, Error, KV, Problem, Solver, TerminationStatus};
use rand::RngCore;
use rand_chacha::ChaCha8Rng;

/// SAFSA parameters. Visual and Step take one value (all dimensions) or one per
/// dimension.
#[derive(Debug, Clone, PartialEq)]
pub struct SafsaConfig {
    /// N, the number of fish (default 50).
    pub fish: usize,
    /// Visual: the sight radius, per dimension.
    pub visual: Vec<f64>,
    /// Step: the largest move, per dimension.
    pub step: Vec<f64>,
    /// Crowd factor δ ∈ (0, 1) (default 0.618).
    pub crowd: f64,
    /// try_number: prey attempts before a free move (default 5).
    pub try_number: usize,
}

impl SafsaConfig {
    /// Defaults around the caller's Visual and Step.
    pub fn new(visual: Vec<f64>, step: Vec<f64>) -> Self {
        SafsaConfig {
            fish: 50,
            visual,
            step,
            crowd: 0.618,
            try_number: 5,
        }
    }

    /// Validates against dimension `dim`; returns Visual and Step expanded to `dim`.
    pub(crate) fn resolve(&self, dim: usize) -> Result<(Vec<f64>, Vec<f64>), AfsaError> {
        if self.fish == 0 {
            return Err(AfsaError::NoFish);
        }
        if !(self.crowd > 0.0 && self.crowd < 1.0) {
            return Err(AfsaError::CrowdFactor(self.crowd));
        }
        Ok((
            per_dimension("visual", &self.visual, dim)?,
            per_dimension("step", &self.step, dim)?,
        ))
    }
}

/// Buffers of one SAFSA step, kept between iterations so that a step does not allocate.
#[derive(Debug, Clone, Default)]
pub(crate) struct SafsaWork {
    next_x: Vec<f64>,
    next_f: Vec<f64>,
    neighbours: Neighbours,
    centre: Vec<f64>,
    cand_swarm: Vec<f64>,
    cand_follow: Vec<f64>,
    trial: Vec<f64>,
    moved: Vec<f64>,
}

/// The constant parts of the SAFSA rules.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SafsaRules {
    pub(crate) crowd: f64,
    pub(crate) try_number: usize,
}

/// One synchronous SAFSA iteration: every fish decides from the snapshot in `swarm`, then
/// all moves are applied. Draw order per fish: swarm fraction, follow fraction, prey trials
/// (D each) and the prey fraction, or the free move (D).
#[allow(clippy::too_many_arguments)]
pub(crate) fn safsa_step<O, R>(
    op: &O,
    rng: &mut R,
    eval: &mut Evaluator,
    bounds: Option<&Bounds>,
    swarm: &mut Swarm,
    visual: &[f64],
    step: &[f64],
    rules: SafsaRules,
    w: &mut SafsaWork,
) -> Result<(), Error>
where
    O: CostFunction<Param = Vec<f64>, Output = f64>,
    R: RngCore + ?Sized,
{
    let (n, d) = (swarm.len(), swarm.dim());
    let nf = n as f64;
    w.next_x.resize(n * d, 0.0);
    w.next_f.resize(n, 0.0);
    for v in [
        &mut w.centre,
        &mut w.cand_swarm,
        &mut w.cand_follow,
        &mut w.trial,
        &mut w.moved,
    ] {
        v.resize(d, 0.0);
    }
    w.neighbours.rank(swarm, visual);

    // The centre of a swarm inside the box is inside the box: no clamping needed.
    swarm.centre_into(&mut w.centre);
    let f_centre = eval.eval(op, &w.centre)?;
    let n_centre = w.neighbours.count_within(&w.centre);
    let centre_uncrowded = (n_centre as f64) / nf < rules.crowd;

    for i in 0..n {
        let xi = swarm.position(i);
        let fi = swarm.value(i);
        let mut swarm_move = None;
        if f_centre < fi
            && centre_uncrowded
            && toward(
                rng,
                xi,
                &w.centre,
                step,
                Fraction::Scalar,
                &mut w.cand_swarm,
            )
        {
            clamp(bounds, &mut w.cand_swarm);
            swarm_move = Some(eval.eval(op, &w.cand_swarm)?);
        }
        let mut follow_move = None;
        if let Some((k, k_n)) = w.neighbours.best_better(xi, fi)
            && (k_n as f64) / nf < rules.crowd
            && toward(
                rng,
                xi,
                swarm.position(k),
                step,
                Fraction::Scalar,
                &mut w.cand_follow,
            )
        {
            clamp(bounds, &mut w.cand_follow);
            follow_move = Some(eval.eval(op, &w.cand_follow)?);
        }
        let row = &mut w.next_x[i * d..(i + 1) * d];
        let value = match (swarm_move, follow_move) {
            (Some(fs), Some(ff)) if ff < fs => {
                row.copy_from_slice(&w.cand_follow);
                ff
            }
            (Some(fs), _) => {
                row.copy_from_slice(&w.cand_swarm);
                fs
            }
            (None, Some(ff)) => {
                row.copy_from_slice(&w.cand_follow);
                ff
            }
            (None, None) => prey_or_free(
                op,
                rng,
                eval,
                bounds,
                xi,
                fi,
                visual,
                step,
                rules.try_number,
                &mut w.trial,
                &mut w.moved,
                row,
            )?,
        };
        w.next_f[i] = value;
    }
    let (x, f) = swarm.parts_mut();
    std::mem::swap(x, &mut w.next_x);
    std::mem::swap(f, &mut w.next_f);
    Ok(())
}

/// Prey (eqs. 1–2), falling back to the free move (eq. 6). Writes the new position into
/// `out` and returns its value.
#[allow(clippy::too_many_arguments)]
fn prey_or_free<O, R>(
    op: &O,
    rng: &mut R,
    eval: &mut Evaluator,
    bounds: Option<&Bounds>,
    xi: &[f64],
    fi: f64,
    visual: &[f64],
    step: &[f64],
    try_number: usize,
    trial: &mut Vec<f64>,
    moved: &mut Vec<f64>,
    out: &mut [f64],
) -> Result<f64, Error>
where
    O: CostFunction<Param = Vec<f64>, Output = f64>,
    R: RngCore + ?Sized,
{
    for _ in 0..try_number {
        jitter(rng, xi, visual, trial);
        clamp(bounds, trial);
        // A better trial point differs from X_i, so the direction always exists.
        if eval.eval(op, trial)? < fi && toward(rng, xi, trial, step, Fraction::Scalar, moved) {
            clamp(bounds, moved);
            let v = eval.eval(op, moved)?;
            out.copy_from_slice(moved);
            return Ok(v);
        }
    }
    jitter(rng, xi, step, moved);
    clamp(bounds, moved);
    let v = eval.eval(op, moved)?;
    out.copy_from_slice(moved);
    Ok(v)
}

/// The SAFSA solver for argmin's `Executor`. It owns its random stream `R`; pass
/// `&mut ChaCha8Rng` to keep using the caller's stream after the run.
#[derive(Debug, Clone)]
pub struct Safsa<R = ChaCha8Rng> {
    core: Core<R>,
    fish: usize,
    visual: Vec<f64>,
    step: Vec<f64>,
    rules: SafsaRules,
    work: SafsaWork,
}

impl<R: RngCore> Safsa<R> {
    /// A solver that starts the swarm at `start ± Visual` inside optional `bounds`.
    pub fn new(
        config: &SafsaConfig,
        start: &[f64],
        bounds: Option<Bounds>,
        rng: R,
    ) -> Result<Self, AfsaError> {
        let core = Core::new(start, bounds, rng)?;
        let (visual, step) = config.resolve(core.dim())?;
        Ok(Safsa {
            core,
            fish: config.fish,
            visual,
            step,
            rules: SafsaRules {
                crowd: config.crowd,
                try_number: config.try_number,
            },
            work: SafsaWork::default(),
        })
    }

    /// Gives the random stream back, advanced by the run.
    pub fn into_rng(self) -> R {
        self.core.rng
    }

    /// The Visual in force (per dimension); SAFSA keeps it fixed.
    pub fn visual(&self) -> &[f64] {
        &self.visual
    }
}

impl<O, R> Solver<O, SwarmState> for Safsa<R>
where
    O: CostFunction<Param = Vec<f64>, Output = f64>,
    R: RngCore,
{
    fn name(&self) -> &str {
        "SAFSA"
    }

    fn init(
        &mut self,
        problem: &mut Problem<O>,
        mut state: SwarmState,
    ) -> Result<(SwarmState, Option<KV>), Error> {
        self.core.init(
            problem,
            &mut state,
            self.fish,
            &self.visual,
            Some(&self.step),
        )?;
        Ok((state, None))
    }

    fn next_iter(
        &mut self,
        problem: &mut Problem<O>,
        mut state: SwarmState,
    ) -> Result<(SwarmState, Option<KV>), Error> {
        let prev_best = state.best_f;
        let core = &mut self.core;
        safsa_step(
            objective(problem)?,
            &mut core.rng,
            &mut core.eval,
            core.bounds.as_ref(),
            &mut state.swarm,
            &self.visual,
            &self.step,
            self.rules,
            &mut self.work,
        )?;
        core.finish(
            problem,
            &mut state,
            prev_best,
            &self.visual,
            Some(&self.step),
            false,
        );
        Ok((state, None))
    }

    fn terminate(&mut self, state: &SwarmState) -> TerminationStatus {
        state.own_termination()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::FnObjective;
    use crate::testing::Scripted;

    fn square(x: &[f64]) -> f64 {
        x.iter().map(|v| v * v).sum()
    }

    /// Runs one SAFSA step on a 1-D swarm at `xs` with scripted draws.
    fn step_1d(
        xs: &[f64],
        visual: f64,
        step: f64,
        crowd: f64,
        us: &[f64],
    ) -> (Swarm, Evaluator, usize) {
        let op = FnObjective(square);
        let mut swarm = Swarm::from_parts(1, xs.to_vec(), xs.iter().map(|x| x * x).collect());
        let mut rng = Scripted::new(us);
        let mut eval = Evaluator::default();
        let rules = SafsaRules {
            crowd,
            try_number: 5,
        };
        safsa_step(
            &op,
            &mut rng,
            &mut eval,
            None,
            &mut swarm,
            &[visual],
            &[step],
            rules,
            &mut SafsaWork::default(),
        )
        .unwrap();
        (swarm, eval, rng.drawn())
    }

    #[test]
    fn prey_moves_one_step_fraction_towards_the_first_better_trial() {
        // One fish at 1: no centre gain, no neighbour. Trial 1: 1 + 0.5·(2·0.75 − 1) = 1.25
        // (worse); trial 2: 1 + 0.5·(2·0.25 − 1) = 0.75 (better); move 1 − 0.2·0.5 = 0.9.
        let (swarm, eval, drawn) = step_1d(&[1.0], 0.5, 0.2, 0.618, &[0.75, 0.25, 0.5]);
        assert_eq!(swarm.position(0), [0.9]);
        assert_eq!(swarm.value(0), 0.9 * 0.9);
        assert_eq!((eval.evaluations, drawn), (4, 3)); // centre, 2 trials, the move
    }

    #[test]
    fn swarm_follow_free_move_and_the_better_candidate() {
        // Visual 1.8, Step 1, δ = 0.9, fish at 0, 1, 2.6, 5; centre 2.15 (f = 4.6225) with
        // fish 1 and 2 near it (n_c/N = 0.5).
        // fish 0 (best): five failed trials at 0 + 1.8·0 and a free move 0 + 1·0 → 0.
        // fish 1: follows fish 0 (crowd 2/4): 1 − 1·0.5 = 0.5.
        // fish 2: swarm 2.6 − 0.25 = 2.35 (f 5.52), follow fish 1 (crowd 3/4): 2.6 − 0.75
        //         = 1.85 (f 3.42); the better one, follow, wins.
        // fish 3: swarm only: 5 − 0.5 = 4.5.
        let us = [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.25, 0.75, 0.5];
        let (swarm, eval, drawn) = step_1d(&[0.0, 1.0, 2.6, 5.0], 1.8, 1.0, 0.9, &us);
        let xs: Vec<f64> = (0..4).map(|i| swarm.position(i)[0]).collect();
        assert_eq!(xs, [0.0, 0.5, 2.6 - 0.75, 4.5]);
        assert_eq!(swarm.value(2), (2.6f64 - 0.75).powi(2));
        assert_eq!((eval.evaluations, drawn), (1 + 6 + 1 + 2 + 1, 10));
    }

    #[test]
    fn crowd_factor_blocks_following_a_crowded_neighbour() {
        // Fish at 0, 0.4, 3 with Visual 1, Step 0.2. Fish 1's best neighbour is fish 0 with 2
        // fish around it: 2/3 ≥ δ = 0.618 blocks the follow, so fish 1 preys (trial
        // 0.4 + 1·(2·0.25 − 1) = −0.1 is better; move 0.4 − 0.2·0.5 = 0.3). With δ = 0.9 it
        // follows: 0.4 − 0.2·0.25 = 0.35.
        let fish0 = [0.75; 6]; // trials at 0.5 (worse), free move to 0.1
        let mut crowded = fish0.to_vec();
        crowded.extend([0.25, 0.5, 0.5]); // fish 1 prey; fish 2 swarm: 3 − 0.1
        let (swarm, _, drawn) = step_1d(&[0.0, 0.4, 3.0], 1.0, 0.2, 0.618, &crowded);
        let xs: Vec<f64> = (0..3).map(|i| swarm.position(i)[0]).collect();
        assert_eq!(xs, [0.1, 0.4 - 0.1, 2.9]);
        assert_eq!(drawn, 9);
        let mut free = fish0.to_vec();
        free.extend([0.25, 0.5]);
        let (swarm, _, drawn) = step_1d(&[0.0, 0.4, 3.0], 1.0, 0.2, 0.9, &free);
        let xs: Vec<f64> = (0..3).map(|i| swarm.position(i)[0]).collect();
        assert_eq!(xs, [0.1, 0.4 - 0.05, 2.9]);
        assert_eq!(drawn, 8);
    }

    #[test]
    fn config_errors() {
        let c = SafsaConfig::new(vec![1.0], vec![0.5]);
        assert!(c.resolve(3).is_ok());
        assert_eq!(
            SafsaConfig {
                fish: 0,
                ..c.clone()
            }
            .resolve(3),
            Err(AfsaError::NoFish)
        );
        for crowd in [0.0, 1.0, f64::NAN] {
            assert!(matches!(
                SafsaConfig { crowd, ..c.clone() }.resolve(3),
                Err(AfsaError::CrowdFactor(_))
            ));
        }
        assert!(
            SafsaConfig {
                step: vec![-1.0],
                ..c.clone()
            }
            .resolve(3)
            .is_err()
        );
        assert!(
            SafsaConfig {
                visual: vec![1.0, 2.0],
                ..c
            }
            .resolve(3)
            .is_err()
        );
    }
}
