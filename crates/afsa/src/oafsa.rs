//! OAFSA (paper §3): SAFSA with Visual and Step attenuated by eq. 7 and an automated
//! secondary initialization when the run stagnates or diverges.

use crate::core::{Core, objective};
use crate::error::AfsaError;
use crate::safsa::{SafsaConfig, SafsaRules, SafsaWork, safsa_step};
use crate::space::Bounds;
use crate::state::SwarmState;
use crate::swarm::spawn;
use argmin::core::{CostFunction, Error, KV, Problem, Solver, State, TerminationStatus};
use rand::RngCore;
use rand_chacha::ChaCha8Rng;

/// OAFSA parameters: SAFSA's (with Visual₀ and Step₀ as `base.visual`, `base.step`) plus the
/// attenuation floor and the re-initialization rule.
#[derive(Debug, Clone, PartialEq)]
pub struct OafsaConfig {
    /// N, Visual₀, Step₀, δ, try_number.
    pub base: SafsaConfig,
    /// Visual_min = factor · Visual₀ (default 1e-3).
    pub visual_min_factor: f64,
    /// Step_min = factor · Step₀ (default 1e-3).
    pub step_min_factor: f64,
    /// Re-initialize when the best has not improved for this many iterations (default 5).
    pub reinit_patience: u64,
    /// … or when the swarm's own best rose this many iterations in a row (default 3).
    pub divergence_iterations: u64,
    /// Earliest iteration G at which a re-initialization may happen (default 10).
    pub reinit_from: u64,
    /// At most this many re-initializations per run (default 1; 0 disables them).
    pub max_reinit: u32,
}

impl OafsaConfig {
    /// Defaults around the caller's Visual₀ and Step₀.
    pub fn new(visual: Vec<f64>, step: Vec<f64>) -> Self {
        OafsaConfig {
            base: SafsaConfig::new(visual, step),
            visual_min_factor: 1e-3,
            step_min_factor: 1e-3,
            reinit_patience: 5,
            divergence_iterations: 3,
            reinit_from: 10,
            max_reinit: 1,
        }
    }

    fn validate(&self) -> Result<(), AfsaError> {
        for (name, v) in [
            ("visual_min_factor", self.visual_min_factor),
            ("step_min_factor", self.step_min_factor),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(AfsaError::Parameter {
                    name,
                    value: v.to_string(),
                    rule: "must be finite and >= 0",
                });
            }
        }
        for (name, v) in [
            ("reinit_patience", self.reinit_patience),
            ("divergence_iterations", self.divergence_iterations),
        ] {
            if v == 0 {
                return Err(AfsaError::Parameter {
                    name,
                    value: "0".into(),
                    rule: "must be >= 1",
                });
            }
        }
        Ok(())
    }
}

/// The attenuation schedule of eq. 7 in its non-recursive form, restartable at G_r.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Schedule {
    visual0: Vec<f64>,
    step0: Vec<f64>,
    visual_min: Vec<f64>,
    step_min: Vec<f64>,
    /// G_r: the iteration the current schedule started at.
    origin: u64,
}

impl Schedule {
    /// λ = exp(−3·(G − G_r)/(G_max − G_r)); Visual = Visual₀·λ + Visual_min, same for Step.
    pub(crate) fn at(&self, g: u64, g_max: u64, visual: &mut [f64], step: &mut [f64]) {
        let span = g_max.saturating_sub(self.origin).max(1) as f64;
        let lambda = (-3.0 * g.saturating_sub(self.origin) as f64 / span).exp();
        for ((v, &v0), &vm) in visual.iter_mut().zip(&self.visual0).zip(&self.visual_min) {
            *v = v0 * lambda + vm;
        }
        for ((s, &s0), &sm) in step.iter_mut().zip(&self.step0).zip(&self.step_min) {
            *s = s0 * lambda + sm;
        }
    }
}

/// The signals of the re-initialization rule.
#[derive(Debug, Clone, Default)]
struct Watch {
    since_improvement: u64,
    rises: u64,
    last_iteration_best: Option<f64>,
    reinits: u32,
}

/// The OAFSA solver for argmin's `Executor`; see [`crate::Safsa`] for the random stream.
#[derive(Debug, Clone)]
pub struct Oafsa<R = ChaCha8Rng> {
    core: Core<R>,
    config: OafsaConfig,
    schedule: Schedule,
    visual: Vec<f64>,
    step: Vec<f64>,
    watch: Watch,
    work: SafsaWork,
}

impl<R: RngCore> Oafsa<R> {
    /// A solver that starts the swarm at `start ± Visual₀` inside optional `bounds`.
    pub fn new(
        config: &OafsaConfig,
        start: &[f64],
        bounds: Option<Bounds>,
        rng: R,
    ) -> Result<Self, AfsaError> {
        let core = Core::new(start, bounds, rng)?;
        let (visual0, step0) = config.base.resolve(core.dim())?;
        config.validate()?;
        let scale = |v: &[f64], k: f64| v.iter().map(|x| x * k).collect::<Vec<_>>();
        let schedule = Schedule {
            visual_min: scale(&visual0, config.visual_min_factor),
            step_min: scale(&step0, config.step_min_factor),
            visual0: visual0.clone(),
            step0: step0.clone(),
            origin: 0,
        };
        Ok(Oafsa {
            core,
            config: config.clone(),
            schedule,
            visual: visual0,
            step: step0,
            watch: Watch::default(),
            work: SafsaWork::default(),
        })
    }

    /// Gives the random stream back, advanced by the run.
    pub fn into_rng(self) -> R {
        self.core.rng
    }

    /// The Visual of the latest iteration (per dimension).
    pub fn visual(&self) -> &[f64] {
        &self.visual
    }

    /// How many secondary initializations happened.
    pub fn reinits(&self) -> u32 {
        self.watch.reinits
    }

    fn wants_reinit(&self, g: u64) -> bool {
        let w = &self.watch;
        g >= self.config.reinit_from
            && w.reinits < self.config.max_reinit
            && (w.since_improvement >= self.config.reinit_patience
                || w.rises >= self.config.divergence_iterations)
    }
}

impl<O, R> Solver<O, SwarmState> for Oafsa<R>
where
    O: CostFunction<Param = Vec<f64>, Output = f64>,
    R: RngCore,
{
    fn name(&self) -> &str {
        "OAFSA"
    }

    fn init(
        &mut self,
        problem: &mut Problem<O>,
        mut state: SwarmState,
    ) -> Result<(SwarmState, Option<KV>), Error> {
        if state.get_max_iters() == u64::MAX {
            return Err(AfsaError::Parameter {
                name: "g_max",
                value: u64::MAX.to_string(),
                rule: "OAFSA's attenuation needs a finite G_max",
            }
            .into());
        }
        self.core.init(
            problem,
            &mut state,
            self.config.base.fish,
            &self.schedule.visual0,
            Some(&self.schedule.step0),
        )?;
        Ok((state, None))
    }

    fn next_iter(
        &mut self,
        problem: &mut Problem<O>,
        mut state: SwarmState,
    ) -> Result<(SwarmState, Option<KV>), Error> {
        // G counts the iterations already done, so the first iteration uses λ = 1.
        let (g, g_max) = (state.get_iter(), state.get_max_iters());
        let prev_best = state.best_f;
        let reinit = self.wants_reinit(g);
        let core = &mut self.core;
        self.schedule.at(g, g_max, &mut self.visual, &mut self.step);
        if reinit {
            let op = objective(problem)?;
            let centre = state.best_x.clone().unwrap_or_else(|| core.start.clone());
            spawn(
                &mut state.swarm,
                self.config.base.fish,
                &centre,
                &self.visual,
                core.bounds.as_ref(),
                &mut core.rng,
                &mut core.eval,
                op,
                &mut core.buf,
            )?;
            core.commit(&mut state);
            self.schedule.visual0.clone_from(&self.visual);
            self.schedule.step0.clone_from(&self.step);
            self.schedule.origin = g;
            self.schedule.at(g, g_max, &mut self.visual, &mut self.step);
            let reinits = self.watch.reinits + 1;
            self.watch = Watch {
                reinits,
                ..Watch::default()
            };
        }
        safsa_step(
            objective(problem)?,
            &mut core.rng,
            &mut core.eval,
            core.bounds.as_ref(),
            &mut state.swarm,
            &self.visual,
            &self.step,
            SafsaRules {
                crowd: self.config.base.crowd,
                try_number: self.config.base.try_number,
            },
            &mut self.work,
        )?;
        core.finish(
            problem,
            &mut state,
            prev_best,
            &self.visual,
            Some(&self.step),
            reinit,
        );

        let w = &mut self.watch;
        if state.best_f < prev_best {
            w.since_improvement = 0;
        } else {
            w.since_improvement += 1;
        }
        let iteration_best = state.cost;
        w.rises = match w.last_iteration_best {
            Some(last) if iteration_best > last => w.rises + 1,
            _ => 0,
        };
        w.last_iteration_best = Some(iteration_best);
        Ok((state, None))
    }

    fn terminate(&mut self, state: &SwarmState) -> TerminationStatus {
        state.own_termination()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn schedule_follows_eq7_and_restarts_at_the_reinit_iteration() {
        let mut s = Schedule {
            visual0: vec![2.0],
            step0: vec![1.0],
            visual_min: vec![2e-3],
            step_min: vec![1e-3],
            origin: 0,
        };
        let (mut v, mut st) = ([0.0], [0.0]);
        s.at(0, 60, &mut v, &mut st);
        assert_eq!((v[0], st[0]), (2.002, 1.001));
        s.at(20, 60, &mut v, &mut st);
        assert_abs_diff_eq!(v[0], 2.0 * (-1.0f64).exp() + 2e-3, epsilon = 1e-15);
        s.origin = 10;
        s.at(35, 60, &mut v, &mut st);
        assert_abs_diff_eq!(st[0], (-1.5f64).exp() + 1e-3, epsilon = 1e-15);
    }

    #[test]
    fn reinit_needs_g_10_a_trigger_and_budget() {
        let c = OafsaConfig::new(vec![1.0], vec![0.5]);
        let mut o = Oafsa::new(&c, &[0.0], None, crate::run_rng(1, 0)).unwrap();
        assert!(!o.wants_reinit(12));
        o.watch.rises = 3; // divergence
        assert!(!o.wants_reinit(9));
        assert!(o.wants_reinit(10));
        o.watch = Watch {
            since_improvement: 5,
            ..Watch::default()
        }; // stagnation
        assert!(o.wants_reinit(10));
        o.watch.reinits = 1; // max_reinit reached
        assert!(!o.wants_reinit(30));
    }
}
