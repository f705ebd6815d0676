//! NAFSA (paper §4): per-dimension Visual shrunk by a random contraction factor, individual
//! behaviour (prey + random move) and group behaviour (towards the centre or the best).

use crate::core::{Core, objective};
use crate::error::AfsaError;
use crate::space::{Bounds, Fraction, clamp, jitter, per_dimension, toward, u01};
use crate::state::SwarmState;
use crate::swarm::{Evaluator, Swarm};
use argmin::core::{CostFunction, Error, KV, Problem, Solver, TerminationStatus};
use rand::RngCore;
use rand_chacha::ChaCha8Rng;

/// NAFSA parameters (the paper's Table 1).
#[derive(Debug, Clone, PartialEq)]
pub struct NafsaConfig {
    /// N, the number of fish (default 50).
    pub fish: usize,
    /// Visual₀, one value (all dimensions) or one per dimension.
    pub visual: Vec<f64>,
    /// CF_min (default 1e-6).
    pub cf_min: f64,
    /// CF_max (default 0.999999).
    pub cf_max: f64,
    /// try_number: individual attempts before the random move (default 5).
    pub try_number: usize,
}

impl NafsaConfig {
    /// Table 1 defaults around the caller's Visual₀.
    pub fn new(visual: Vec<f64>) -> Self {
        NafsaConfig {
            fish: 50,
            visual,
            cf_min: 1e-6,
            cf_max: 0.999999,
            try_number: 5,
        }
    }

    /// The same with the contraction range `[cf_min, cf_max]`.
    #[must_use]
    pub fn with_contraction(mut self, cf_min: f64, cf_max: f64) -> Self {
        self.cf_min = cf_min;
        self.cf_max = cf_max;
        self
    }

    fn resolve(&self, dim: usize) -> Result<Vec<f64>, AfsaError> {
        if self.fish == 0 {
            return Err(AfsaError::NoFish);
        }
        if !(self.cf_min > 0.0 && self.cf_min <= self.cf_max && self.cf_max <= 1.0) {
            return Err(AfsaError::ContractionRange {
                min: self.cf_min,
                max: self.cf_max,
            });
        }
        per_dimension("visual", &self.visual, dim)
    }
}

/// Individual behaviour (eqs. 1, 10, 11), fish by fish: the first of `try_number` trials
/// X_i + Visual ⊙ U(−1,1)^D with f ≤ f(X_i) is taken, otherwise one more such draw is taken
/// whatever its value.
#[allow(clippy::too_many_arguments)]
pub(crate) fn individual<O, R>(
    op: &O,
    rng: &mut R,
    eval: &mut Evaluator,
    bounds: Option<&Bounds>,
    swarm: &mut Swarm,
    visual: &[f64],
    try_number: usize,
    trial: &mut Vec<f64>,
) -> Result<(), Error>
where
    O: CostFunction<Param = Vec<f64>, Output = f64>,
    R: RngCore + ?Sized,
{
    trial.resize(swarm.dim(), 0.0);
    for i in 0..swarm.len() {
        let fi = swarm.value(i);
        let mut accepted = None;
        for _ in 0..try_number {
            jitter(rng, swarm.position(i), visual, trial);
            clamp(bounds, trial);
            let fj = eval.eval(op, trial)?;
            if fj <= fi {
                accepted = Some(fj);
                break;
            }
        }
        let value = match accepted {
            Some(v) => v,
            None => {
                jitter(rng, swarm.position(i), visual, trial);
                clamp(bounds, trial);
                eval.eval(op, trial)?
            }
        };
        swarm.set(i, trial, value);
    }
    Ok(())
}

/// Group behaviour (eqs. 3, 12–14): every fish moves towards the centre when the centre is
/// better than the fish, otherwise towards `best`, by (target − X)/|target − X| ⊙ Visual ⊙
/// U(0,1)^D. `best` stays fixed during the loop (it is updated after it). A fish already at
/// its target does not move and is not re-evaluated.
#[allow(clippy::too_many_arguments)]
pub(crate) fn group<O, R>(
    op: &O,
    rng: &mut R,
    eval: &mut Evaluator,
    bounds: Option<&Bounds>,
    swarm: &mut Swarm,
    visual: &[f64],
    best: &[f64],
    centre: &mut Vec<f64>,
    moved: &mut Vec<f64>,
) -> Result<(), Error>
where
    O: CostFunction<Param = Vec<f64>, Output = f64>,
    R: RngCore + ?Sized,
{
    centre.resize(swarm.dim(), 0.0);
    moved.resize(swarm.dim(), 0.0);
    swarm.centre_into(centre);
    let f_centre = eval.eval(op, centre)?;
    for i in 0..swarm.len() {
        let target: &[f64] = if f_centre < swarm.value(i) {
            centre
        } else {
            best
        };
        if toward(
            rng,
            swarm.position(i),
            target,
            visual,
            Fraction::PerDimension,
            moved,
        ) {
            clamp(bounds, moved);
            let v = eval.eval(op, moved)?;
            swarm.set(i, moved, v);
        }
    }
    Ok(())
}

/// The NAFSA solver for argmin's `Executor`; see [`crate::Safsa`] for the random stream.
#[derive(Debug, Clone)]
pub struct Nafsa<R = ChaCha8Rng> {
    core: Core<R>,
    fish: usize,
    visual: Vec<f64>,
    cf_min: f64,
    cf_max: f64,
    try_number: usize,
    used: Vec<f64>,
    centre: Vec<f64>,
}

impl<R: RngCore> Nafsa<R> {
    /// A solver that starts the swarm at `start ± Visual₀` inside optional `bounds`.
    pub fn new(
        config: &NafsaConfig,
        start: &[f64],
        bounds: Option<Bounds>,
        rng: R,
    ) -> Result<Self, AfsaError> {
        let core = Core::new(start, bounds, rng)?;
        let visual = config.resolve(core.dim())?;
        Ok(Nafsa {
            core,
            fish: config.fish,
            used: visual.clone(),
            visual,
            cf_min: config.cf_min,
            cf_max: config.cf_max,
            try_number: config.try_number,
            centre: Vec::new(),
        })
    }

    /// Gives the random stream back, advanced by the run.
    pub fn into_rng(self) -> R {
        self.core.rng
    }

    /// The Visual the next iteration will use (after the latest contraction).
    pub fn visual(&self) -> &[f64] {
        &self.visual
    }
}

impl<O, R> Solver<O, SwarmState> for Nafsa<R>
where
    O: CostFunction<Param = Vec<f64>, Output = f64>,
    R: RngCore,
{
    fn name(&self) -> &str {
        "NAFSA"
    }

    fn init(
        &mut self,
        problem: &mut Problem<O>,
        mut state: SwarmState,
    ) -> Result<(SwarmState, Option<KV>), Error> {
        self.core
            .init(problem, &mut state, self.fish, &self.visual, None)?;
        Ok((state, None))
    }

    fn next_iter(
        &mut self,
        problem: &mut Problem<O>,
        mut state: SwarmState,
    ) -> Result<(SwarmState, Option<KV>), Error> {
        let prev_best = state.best_f;
        self.used.clone_from(&self.visual);
        let op = objective(problem)?;
        let core = &mut self.core;
        individual(
            op,
            &mut core.rng,
            &mut core.eval,
            core.bounds.as_ref(),
            &mut state.swarm,
            &self.visual,
            self.try_number,
            &mut core.buf,
        )?;
        core.commit(&mut state);
        // The bulletin always exists after initialization; the fallback only avoids a panic.
        let best = state.best_x.as_deref().unwrap_or(&core.start);
        group(
            op,
            &mut core.rng,
            &mut core.eval,
            core.bounds.as_ref(),
            &mut state.swarm,
            &self.visual,
            best,
            &mut self.centre,
            &mut core.buf,
        )?;
        core.commit(&mut state);
        let cf = self.cf_min + (self.cf_max - self.cf_min) * u01(&mut core.rng);
        self.visual.iter_mut().for_each(|v| *v *= cf);
        core.finish(problem, &mut state, prev_best, &self.used, None, false);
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
    use approx::assert_abs_diff_eq;

    fn square(x: &[f64]) -> f64 {
        x.iter().map(|v| v * v).sum()
    }

    fn swarm_of(dim: usize, rows: &[&[f64]]) -> Swarm {
        let x: Vec<f64> = rows.concat();
        let f = rows.iter().map(|r| square(r)).collect();
        Swarm::from_parts(dim, x, f)
    }

    #[test]
    fn individual_takes_first_trial_not_worse_else_a_random_move() {
        // Visual 0.5. Fish at 1: trial 1.25 (worse), trial 0.75 (better) → 0.75.
        // Fish at 0: five trials at 0.25 (worse), then the random move to 0.25 is kept anyway.
        // Then a fish at 1 with Visual 2: trial 1 + 2·(2·0 − 1) = −1 is as good, so taken (≤).
        let op = FnObjective(square);
        let mut swarm = swarm_of(1, &[&[1.0], &[0.0]]);
        let mut rng = Scripted::new(&[0.75, 0.25, 0.75]);
        let (mut eval, mut buf) = (Evaluator::default(), Vec::new());
        individual(
            &op,
            &mut rng,
            &mut eval,
            None,
            &mut swarm,
            &[0.5],
            5,
            &mut buf,
        )
        .unwrap();
        assert_eq!((swarm.position(0)[0], swarm.position(1)[0]), (0.75, 0.25));
        assert_eq!(swarm.values(), [0.5625, 0.0625]);
        assert_eq!((eval.evaluations, rng.drawn()), (2 + 6, 8));
        // The loop's best is the best evaluated point, worse than the old fish at 0.
        assert_eq!(eval.take_best().unwrap(), (&[0.25][..], 0.0625));

        let mut swarm = swarm_of(1, &[&[1.0]]);
        let mut rng = Scripted::new(&[0.0]);
        individual(
            &op,
            &mut rng,
            &mut eval,
            None,
            &mut swarm,
            &[2.0],
            5,
            &mut buf,
        )
        .unwrap();
        assert_eq!((swarm.position(0)[0], rng.drawn()), (-1.0, 1));
    }

    #[test]
    fn group_move_is_unit_direction_times_visual_times_u() {
        // Fish (4,0), (0,4), (1,1), (1,0); centre (1.5, 1.25), f = 3.8125. best = (1, 0).
        // Fish 0, 1 (f = 16) go to the centre; fish 2 (f = 2) goes to best; fish 3 is at best:
        // no draw, no evaluation. Visual (1, 2), u = (0.5, 0.25) for every moving fish.
        let op = FnObjective(square);
        let mut swarm = swarm_of(2, &[&[4.0, 0.0], &[0.0, 4.0], &[1.0, 1.0], &[1.0, 0.0]]);
        let mut rng = Scripted::new(&[0.5, 0.25, 0.5, 0.25, 0.5, 0.25]);
        let (mut eval, mut centre, mut moved) = (Evaluator::default(), Vec::new(), Vec::new());
        let best = [1.0, 0.0];
        group(
            &op,
            &mut rng,
            &mut eval,
            None,
            &mut swarm,
            &[1.0, 2.0],
            &best,
            &mut centre,
            &mut moved,
        )
        .unwrap();
        assert_eq!(centre, [1.5, 1.25]);
        let expect = |x: [f64; 2], t: [f64; 2]| {
            let (dx, dy) = (t[0] - x[0], t[1] - x[1]);
            let n = (dx * dx + dy * dy).sqrt();
            [x[0] + dx / n * 1.0 * 0.5, x[1] + dy / n * 2.0 * 0.25]
        };
        // (−2.5, 1.25)/√7.8125 and (1.5, −2.75)/√9.8125, written out by hand:
        let hand0 = [
            4.0 - 2.5 / 7.8125f64.sqrt() * 0.5,
            1.25 / 7.8125f64.sqrt() * 0.5,
        ];
        assert_abs_diff_eq!(swarm.position(0), &hand0[..], epsilon = 1e-15);
        assert_abs_diff_eq!(
            swarm.position(0),
            &expect([4.0, 0.0], [1.5, 1.25])[..],
            epsilon = 1e-15
        );
        assert_abs_diff_eq!(
            swarm.position(1),
            &expect([0.0, 4.0], [1.5, 1.25])[..],
            epsilon = 1e-15
        );
        assert_abs_diff_eq!(
            swarm.position(2),
            &[1.0, 1.0 - 2.0 * 0.25][..],
            epsilon = 1e-15
        );
        assert_eq!(swarm.position(3), [1.0, 0.0]);
        assert_eq!((eval.evaluations, rng.drawn()), (1 + 3, 6));
    }

    #[test]
    fn contraction_range_is_validated() {
        let c = NafsaConfig::new(vec![1.0]);
        assert!(c.resolve(2).is_ok());
        for (lo, hi) in [(0.5, 0.4), (0.0, 0.5), (0.5, 1.5), (f64::NAN, 0.5)] {
            assert!(matches!(
                c.clone().with_contraction(lo, hi).resolve(2),
                Err(AfsaError::ContractionRange { .. })
            ));
        }
        assert!(c.clone().with_contraction(0.97, 1.0).resolve(2).is_ok());
        assert_eq!(
            NafsaConfig { fish: 0, ..c }.resolve(2),
            Err(AfsaError::NoFish)
        );
    }
}
