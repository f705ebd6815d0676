//! A progress bar for long runs, as an argmin observer.

use crate::state::SwarmState;
use argmin::core::observers::Observe;
use argmin::core::{Error, KV, State};
use indicatif::{ProgressBar, ProgressStyle};

/// Shows iterations done, best value and evaluations on an indicatif bar. The bar hides
/// itself when stderr is not a terminal (indicatif's default draw target).
///
/// ```no_run
/// # use afsa::*; use argmin::core::{Executor, observers::ObserverMode};
/// # let solver = Nafsa::new(&NafsaConfig::new(vec![1.0]), &[0.0], None, run_rng(1, 0)).unwrap();
/// let res = Executor::new(FnObjective(|x: &[f64]| x[0] * x[0]), solver)
///     .configure(|s| s.termination(&Termination::default()))
///     .add_observer(ProgressObserver::new(), ObserverMode::Always)
///     .run();
/// ```
#[derive(Debug, Clone)]
pub struct ProgressObserver {
    bar: ProgressBar,
}

impl ProgressObserver {
    /// A new bar on stderr.
    pub fn new() -> Self {
        Self::with_bar(ProgressBar::new(0))
    }

    /// Uses a given bar (e.g. one of an indicatif `MultiProgress`, or a hidden one).
    pub fn with_bar(bar: ProgressBar) -> Self {
        // The template is a constant known to parse; fall back to the default style anyway.
        if let Ok(style) = ProgressStyle::with_template(
            "{prefix} {bar:30} {pos}/{len} it  {msg}  [{elapsed_precise}]",
        ) {
            bar.set_style(style);
        }
        ProgressObserver { bar }
    }

    /// The underlying bar.
    pub fn bar(&self) -> &ProgressBar {
        &self.bar
    }
}

impl Default for ProgressObserver {
    fn default() -> Self {
        Self::new()
    }
}

impl Observe<SwarmState> for ProgressObserver {
    fn observe_init(&mut self, name: &str, state: &SwarmState, _kv: &KV) -> Result<(), Error> {
        self.bar.set_prefix(name.to_string());
        self.bar.set_length(state.get_max_iters());
        self.bar.set_position(0);
        Ok(())
    }

    fn observe_iter(&mut self, state: &SwarmState, _kv: &KV) -> Result<(), Error> {
        // The executor increments the counter after observing, so this iteration is iter + 1.
        self.bar.set_position(state.get_iter() + 1);
        self.bar.set_message(format!(
            "best {:.3e}  evals {}",
            state.get_best_cost(),
            state.evaluations()
        ));
        Ok(())
    }

    fn observe_final(&mut self, state: &SwarmState) -> Result<(), Error> {
        self.bar.finish_with_message(format!(
            "best {:.3e}  evals {}  ({})",
            state.get_best_cost(),
            state.evaluations(),
            crate::Stop::from_reason(state.get_termination_reason())
        ));
        Ok(())
    }
}
