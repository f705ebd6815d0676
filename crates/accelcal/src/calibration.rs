//! A finished calibration: coefficients, their uncertainty, and how the fit went.

use crate::coefficients::{COUNT, Coefficients, Model, NAMES};
use crate::gauge::not_identifiable;
use std::collections::BTreeMap;

/// How a calibration was obtained (the `fit` object of the calibration file, docs/formats.md).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FitSummary {
    /// The method: lm, turntable, nafsa, oafsa, safsa or nafsa-joint.
    pub method: String,
    /// Number of positions m.
    pub positions: usize,
    /// σ at the solution (g²; docs/model.md, The residual).
    pub sigma: f64,
    /// RMS over positions of |Â_j| − 1 (g).
    pub residual_rms_g: f64,
    /// Objective evaluations over all runs.
    pub evaluations: u64,
    /// The seed of a random method.
    pub seed: Option<u64>,
    /// Number of runs averaged.
    pub runs: usize,
    /// Termination reason → number of runs it ended.
    pub stopped_by: BTreeMap<String, usize>,
}

/// A calibration: what the calibration file holds.
#[derive(Clone, Debug, PartialEq)]
pub struct Calibration {
    /// The parameterization the fit used.
    pub model: Model,
    /// Local gravity (m/s²) that one g stands for.
    pub g_local: f64,
    /// The sensor's raw unit ("pulse", "count", "m/s^2", …).
    pub output_unit: String,
    /// All 15 coefficients.
    pub coefficients: Coefficients,
    /// 1σ of each coefficient; None for fixed or unobservable ones.
    pub std: [Option<f64>; COUNT],
    /// Canonical indices of the coefficients the model held fixed.
    pub fixed: Vec<usize>,
    /// Canonical indices of coefficients whose 1σ is large in physical terms
    /// ([`crate::gauge::loose_limit`]: 1 % of scale, 10 mg of bias, 10 mrad of misalignment).
    pub not_identifiable: Vec<usize>,
    /// How the fit went.
    pub fit: FitSummary,
}

/// What the sensor's output means: the unit of its raw readings and the local gravity (m/s²).
#[derive(Clone, Debug, PartialEq)]
pub struct Units {
    /// The raw output unit ("pulse", "count", "m/s^2", …).
    pub output_unit: String,
    /// Local gravity (m/s²) that one g stands for.
    pub g_local: f64,
}

/// The default local gravity (the paper's Tables 5–6), m/s².
pub const G_LOCAL: f64 = 9.80655;

impl Default for Units {
    fn default() -> Self {
        Units {
            output_unit: "pulse".into(),
            g_local: G_LOCAL,
        }
    }
}

impl Calibration {
    /// A calibration of `model` with coefficients `coefficients` and their 1σ `std`: the
    /// model's fixed coefficients and those whose 1σ exceeds their value are listed.
    pub fn new(
        model: Model,
        units: &Units,
        coefficients: Coefficients,
        std: [Option<f64>; COUNT],
        fit: FitSummary,
    ) -> Calibration {
        Calibration {
            model,
            g_local: units.g_local,
            output_unit: units.output_unit.clone(),
            coefficients,
            std,
            fixed: model.fixed(),
            not_identifiable: not_identifiable(&coefficients, &std, model.free()),
            fit,
        }
    }

    /// Names of the fixed coefficients.
    pub fn fixed_names(&self) -> Vec<&'static str> {
        self.fixed.iter().map(|&k| NAMES[k]).collect()
    }

    /// Names of the coefficients that are not identifiable.
    pub fn not_identifiable_names(&self) -> Vec<&'static str> {
        self.not_identifiable.iter().map(|&k| NAMES[k]).collect()
    }

    /// The warning to print when some coefficients are not identifiable: each with its 1σ in
    /// physical terms, against the limit, and what to do.
    pub fn not_identifiable_warning(&self) -> Option<String> {
        if self.not_identifiable.is_empty() {
            return None;
        }
        let each: Vec<String> = self
            .not_identifiable
            .iter()
            .map(|&k| {
                format!(
                    "{} ± {}",
                    NAMES[k],
                    crate::gauge::std_in_words(&self.coefficients, &self.std, k)
                )
            })
            .collect();
        Some(format!(
            "not identifiable from this data (1σ above 1 % of a scale factor, 10 mg of bias or \
             10 mrad of misalignment): {}. Add still poses in other directions, or fit a \
             smaller --model",
            each.join(", ")
        ))
    }
}
