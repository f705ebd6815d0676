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
    /// The model error and the predictive accuracy of an LM fit (None for the other methods).
    pub accuracy: Option<Accuracy>,
}

/// What an LM fit says of its own accuracy (docs/model.md, Model error and predictive
/// accuracy): the error per position beyond its noise, and the prediction of poses it did not
/// see.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Accuracy {
    /// τ: the error of each position's |Â| beyond its noise, common to the positions (g).
    pub tau_g: f64,
    /// 1σ of τ (g).
    pub tau_sd_g: f64,
    /// Σ(δ_j/sd_j)²/(m − p) with the noise alone (τ = 0): 1 when the standard errors explain
    /// the residuals. None without standard errors.
    pub noise_chi2: Option<f64>,
    /// The leave-one-position-out prediction of each position's |Â_j| − 1 (g), in order; None
    /// for a position that alone fixes a combination of the coefficients.
    pub loo_g: Vec<Option<f64>>,
    /// The axis directions (+x, −x, …) with no pose, each with the 1σ (g) of |Â| − 1 that the
    /// calibration predicts for a pose there.
    pub uncovered: Vec<(String, f64)>,
}

impl Accuracy {
    /// RMS (g) of the leave-one-position-out predictions; None when one is undefined.
    pub fn loo_rms_g(&self) -> Option<f64> {
        let v: Option<Vec<f64>> = self.loo_g.iter().copied().collect();
        let v = v.filter(|v| !v.is_empty())?;
        Some((v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt())
    }

    /// The summary's lines, for people: τ in mg and in the raw unit (`raw_per_g` raw units per
    /// g), the leave-one-out RMS beside the in-sample `residual_rms_g`, and each direction with
    /// no pose, in m/s² of `g_local`.
    pub fn summary_lines(
        &self,
        residual_rms_g: f64,
        unit: &str,
        raw_per_g: f64,
        g_local: f64,
    ) -> Vec<String> {
        let explained = match self.noise_chi2 {
            Some(c) if self.tau_g == 0.0 => {
                format!("the noise explains the residuals (χ²/dof {c:.2} with it alone)")
            }
            Some(c) => format!("beyond the noise, which alone gives χ²/dof {c:.2}"),
            None => "no standard errors given: all of the residual".to_string(),
        };
        let mut lines = vec![format!(
            "model error per position τ = {:.3} ± {:.3} mg ({:.3e} {unit}): {explained}",
            self.tau_g * 1e3,
            self.tau_sd_g * 1e3,
            self.tau_g * raw_per_g
        )];
        let undefined = self.loo_g.iter().filter(|v| v.is_none()).count();
        lines.push(match self.loo_rms_g() {
            Some(loo) => format!(
                "on poses the fit did not see (leave one position out): RMS of |a| − g \
                 {:.4e} m/s², in-sample {:.4e}",
                loo * g_local,
                residual_rms_g * g_local
            ),
            None => {
                let others: Vec<f64> = self.loo_g.iter().flatten().copied().collect();
                let rms =
                    (others.iter().map(|x| x * x).sum::<f64>() / others.len().max(1) as f64).sqrt();
                format!(
                    "leave one position out: {undefined} of the positions alone fix a \
                     combination of the coefficients, so the others cannot predict them (add \
                     poses near them); RMS of |a| − g over the other {}: {:.4e} m/s², \
                     in-sample {:.4e}",
                    others.len(),
                    rms * g_local,
                    residual_rms_g * g_local
                )
            }
        });
        for (direction, sd) in &self.uncovered {
            lines.push(format!(
                "no pose within 30° of {direction}: the calibration is extrapolated there, and \
                 a pose along {direction} may be off by {:.2e} m/s² (1σ of |a| − g predicted); \
                 add a pose there to check it",
                sd * g_local
            ));
        }
        lines
    }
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
