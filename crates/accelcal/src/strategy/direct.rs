//! Single deterministic fits (LM on the gravity norm, the turntable method) turned into a
//! [`Calibration`] with uncertainties and identifiability flags.

use crate::calibration::{Calibration, FitSummary};
use crate::coefficients::{Coefficients, Model};
use crate::error::Result;
use crate::positions::Positions;
use crate::solve::{fit_quality, lm, turntable};
use std::collections::BTreeMap;

pub use crate::calibration::{G_LOCAL, Units};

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
    let calibration = Calibration::new(
        model,
        units,
        fit.coefficients,
        std,
        FitSummary {
            method: "lm".into(),
            positions: positions.len(),
            sigma,
            residual_rms_g,
            evaluations: fit.evaluations as u64,
            seed: None,
            runs: 1,
            stopped_by: BTreeMap::from([("converged".to_string(), 1)]),
            accuracy: Some(fit.accuracy.clone()),
        },
    );
    Ok(Outcome {
        calibration,
        warnings: fit.warnings,
    })
}

/// The conventional turntable calibration (paper15 or linear12) from known orientations.
pub fn calibrate_turntable(positions: &Positions, model: Model, units: &Units) -> Result<Outcome> {
    let fit = turntable::fit(positions, model)?;
    let (sigma, residual_rms_g) = fit_quality(&fit.coefficients, &positions.readings())?;
    let calibration = Calibration::new(
        model,
        units,
        fit.coefficients,
        fit.std,
        FitSummary {
            method: "turntable".into(),
            positions: positions.len(),
            sigma,
            residual_rms_g,
            evaluations: 0,
            seed: None,
            runs: 1,
            stopped_by: BTreeMap::from([("solved".to_string(), 1)]),
            accuracy: None,
        },
    );
    Ok(Outcome {
        calibration,
        warnings: Vec::new(),
    })
}
