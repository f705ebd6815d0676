//! Single deterministic fits (LM on the gravity norm, the turntable method) turned into a
//! [`Calibration`] with uncertainties and identifiability flags.

use crate::calibration::{Calibration, FitSummary};
use crate::coefficients::{Coefficients, Model};
use crate::error::Result;
use crate::gauge::not_identifiable;
use crate::positions::Positions;
use crate::solve::{fit_quality, lm, turntable};
use std::collections::BTreeMap;

/// What the sensor's output means: the unit of its raw readings and the local gravity (m/s²).
#[derive(Clone, Debug, PartialEq)]
pub struct Units {
    /// The raw output unit ("pulse", "count", "m/s^2", …).
    pub output_unit: String,
    /// Local gravity (m/s²) that one g stands for.
    pub g_local: f64,
}

/// The default local gravity of SPEC §1 (the paper's Tables 5–6), m/s².
pub const G_LOCAL: f64 = 9.80655;

impl Default for Units {
    fn default() -> Self {
        Units {
            output_unit: "pulse".into(),
            g_local: G_LOCAL,
        }
    }
}

/// A calibration and the warnings its fit produced.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// The calibration.
    pub calibration: Calibration,
    /// Things the user should be told (printed on stderr by the command line).
    pub warnings: Vec<String>,
}

/// Fits `model` by LM on the gravity norm; `fixed_values` supplies the coefficients the model
/// holds fixed (e.g. a known K2 for gauge9).
pub fn calibrate_lm(
    positions: &Positions,
    model: Model,
    fixed_values: &Coefficients,
    units: &Units,
) -> Result<Outcome> {
    let fit = lm::fit(positions, model, fixed_values)?;
    let std = fit.std();
    let readings = positions.readings();
    let (sigma, residual_rms_g) = fit_quality(&fit.coefficients, &readings)?;
    let calibration = Calibration {
        model,
        g_local: units.g_local,
        output_unit: units.output_unit.clone(),
        coefficients: fit.coefficients,
        std,
        fixed: model.fixed(),
        not_identifiable: not_identifiable(&fit.coefficients, &std, model.free()),
        fit: FitSummary {
            method: "lm".into(),
            positions: positions.len(),
            sigma,
            residual_rms_g,
            evaluations: fit.evaluations as u64,
            seed: None,
            runs: 1,
            stopped_by: BTreeMap::from([("converged".to_string(), 1)]),
        },
    };
    Ok(Outcome {
        calibration,
        warnings: fit.warnings,
    })
}

/// The conventional turntable calibration (paper15 or linear12) from known orientations.
pub fn calibrate_turntable(positions: &Positions, model: Model, units: &Units) -> Result<Outcome> {
    let fit = turntable::fit(positions, model)?;
    let (sigma, residual_rms_g) = fit_quality(&fit.coefficients, &positions.readings())?;
    let calibration = Calibration {
        model,
        g_local: units.g_local,
        output_unit: units.output_unit.clone(),
        coefficients: fit.coefficients,
        std: fit.std,
        fixed: model.fixed(),
        not_identifiable: not_identifiable(&fit.coefficients, &fit.std, model.free()),
        fit: FitSummary {
            method: "turntable".into(),
            positions: positions.len(),
            sigma,
            residual_rms_g,
            evaluations: 0,
            seed: None,
            runs: 1,
            stopped_by: BTreeMap::from([("solved".to_string(), 1)]),
        },
    };
    Ok(Outcome {
        calibration,
        warnings: Vec::new(),
    })
}
