//! When a run stops (docs/swarms.md, Termination) and how the reason is reported.

use crate::error::AfsaError;
use argmin::core::TerminationReason;
use std::fmt;

/// The stopping rules of one run; whichever fires first ends it.
#[derive(Debug, Clone, PartialEq)]
pub struct Termination {
    /// G_max: the largest number of iterations (also the horizon of OAFSA's attenuation).
    pub g_max: u64,
    /// Stop as soon as the best value is at or below this (−∞ disables the rule).
    pub target: f64,
    /// Relative improvement of the best value below which an iteration counts as stalled.
    pub tol: f64,
    /// Stop after this many consecutive stalled iterations (`u64::MAX` disables the rule).
    pub patience: u64,
    /// Optional limit on objective evaluations, checked between iterations (so a run may
    /// overshoot by one iteration's evaluations). Not one of the paper's rules; used for fixed
    /// budgets.
    pub max_evaluations: Option<u64>,
}

impl Default for Termination {
    /// Defaults: G_max = 60, target 1e-8, tol 1e-12 (relative), patience 10.
    fn default() -> Self {
        Termination {
            g_max: 60,
            target: 1e-8,
            tol: 1e-12,
            patience: 10,
            max_evaluations: None,
        }
    }
}

impl Termination {
    /// Exactly `g_max` iterations: target and stall rules disabled.
    pub fn iterations(g_max: u64) -> Self {
        Termination {
            g_max,
            target: f64::NEG_INFINITY,
            tol: 0.0,
            patience: u64::MAX,
            max_evaluations: None,
        }
    }

    /// Checks that every rule is well formed.
    pub fn validate(&self) -> Result<(), AfsaError> {
        if self.target.is_nan() {
            return Err(AfsaError::Parameter {
                name: "target",
                value: "NaN".into(),
                rule: "must be a number (use -inf to disable)",
            });
        }
        if !(self.tol >= 0.0 && self.tol.is_finite()) {
            return Err(AfsaError::Parameter {
                name: "tol",
                value: self.tol.to_string(),
                rule: "must be finite and >= 0",
            });
        }
        if self.patience == 0 {
            return Err(AfsaError::Parameter {
                name: "patience",
                value: "0".into(),
                rule: "must be >= 1 (use u64::MAX to disable the stall rule)",
            });
        }
        Ok(())
    }
}

/// Why a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Stop {
    /// G_max iterations were done.
    MaxIterations,
    /// The best value reached the target.
    Target,
    /// The best value stopped improving for `patience` iterations.
    Stall,
    /// The evaluation budget was used up.
    MaxEvaluations,
    /// argmin stopped the run from outside these rules (Ctrl-C, an observer, a timeout).
    Interrupted,
}

impl Stop {
    /// Every reason, in a fixed order (for counting tables).
    pub const ALL: [Stop; 5] = [
        Stop::MaxIterations,
        Stop::Target,
        Stop::Stall,
        Stop::MaxEvaluations,
        Stop::Interrupted,
    ];

    /// Stable snake_case name, used as a key in result files.
    pub fn name(self) -> &'static str {
        match self {
            Stop::MaxIterations => "max_iterations",
            Stop::Target => "target",
            Stop::Stall => "stall",
            Stop::MaxEvaluations => "max_evaluations",
            Stop::Interrupted => "interrupted",
        }
    }

    /// Maps argmin's reason back. Stall is reported to argmin as `SolverConverged` and the
    /// evaluation budget as `SolverExit("max_evaluations")`.
    pub fn from_reason(reason: Option<&TerminationReason>) -> Stop {
        match reason {
            Some(TerminationReason::MaxItersReached) => Stop::MaxIterations,
            Some(TerminationReason::TargetCostReached) => Stop::Target,
            Some(TerminationReason::SolverConverged) => Stop::Stall,
            Some(TerminationReason::SolverExit(s)) if s == Stop::MaxEvaluations.name() => {
                Stop::MaxEvaluations
            }
            _ => Stop::Interrupted,
        }
    }
}

impl fmt::Display for Stop {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// True when going from `prev` to `best` is an improvement by more than `tol` relative.
pub(crate) fn improved(prev: f64, best: f64, tol: f64) -> bool {
    if prev.is_infinite() || best.is_infinite() {
        // Relative change is undefined at ±∞; any strict decrease counts.
        return best < prev;
    }
    prev - best > tol * prev.abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_stable_and_round_trip() {
        let names: Vec<_> = Stop::ALL.iter().map(|s| s.to_string()).collect();
        assert_eq!(
            names,
            [
                "max_iterations",
                "target",
                "stall",
                "max_evaluations",
                "interrupted"
            ]
        );
        assert_eq!(
            Stop::from_reason(Some(&TerminationReason::SolverExit(
                "max_evaluations".into()
            ))),
            Stop::MaxEvaluations
        );
        assert_eq!(
            Stop::from_reason(Some(&TerminationReason::SolverConverged)),
            Stop::Stall
        );
        assert_eq!(Stop::from_reason(None), Stop::Interrupted);
    }

    #[test]
    fn improvement_is_relative() {
        assert!(improved(1.0, 1.0 - 2e-12, 1e-12));
        assert!(!improved(1.0, 1.0 - 0.5e-12, 1e-12));
        assert!(!improved(0.0, 0.0, 1e-12));
        assert!(improved(f64::INFINITY, 3.0, 1e-12));
        assert!(!improved(f64::INFINITY, f64::INFINITY, 1e-12));
    }

    #[test]
    fn validation_rejects_bad_rules() {
        assert!(Termination::default().validate().is_ok());
        let bad = Termination {
            patience: 0,
            ..Termination::default()
        };
        assert!(bad.validate().is_err());
        let bad = Termination {
            tol: -1.0,
            ..Termination::default()
        };
        assert!(bad.validate().is_err());
        let bad = Termination {
            target: f64::NAN,
            ..Termination::default()
        };
        assert!(bad.validate().is_err());
    }
}
