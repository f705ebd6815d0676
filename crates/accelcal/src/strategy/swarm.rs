//! Swarm calibrations of a user's data: the paper's four-phase scheme (paper15) or the joint
//! whitened swarm (gauge12/gauge9), repeated over Monte Carlo runs (mode `seeds`: the same
//! data, independent optimizer streams) and averaged.

use super::direct::{Outcome, Units};
use super::four_phase::{FourPhaseConfig, SwarmKind, four_phase};
use super::joint::{JointConfig, joint};
use super::monte_carlo::{Spread, count_reasons, repeat};
use crate::calibration::{Calibration, FitSummary};
use crate::coefficients::{COUNT, Coefficients, Model};
use crate::error::{Error, Result};
use crate::positions::Positions;
use crate::solve::lm::{PAPER15_WARNING, information_at};
use crate::solve::{check_count, data_start, fit_quality};

/// Which swarm scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SwarmMethod {
    /// The paper's four-phase scheme with this optimizer in every phase (paper15).
    FourPhase(SwarmKind),
    /// One NAFSA over all free coefficients of `model`, whitened (SPEC §6.2).
    Joint(Model),
}

impl SwarmMethod {
    /// The method name of the calibration file.
    pub fn name(self) -> &'static str {
        match self {
            SwarmMethod::FourPhase(k) => k.name(),
            SwarmMethod::Joint(_) => "nafsa-joint",
        }
    }

    /// The model whose coefficients the method moves.
    pub fn model(self) -> Model {
        match self {
            SwarmMethod::FourPhase(_) => Model::Paper15,
            SwarmMethod::Joint(m) => m,
        }
    }
}

/// Calibrates `positions` with `method`, `runs` times with the streams of `seed`, and
/// averages. The start is the data-derived guess of SPEC §5.4 (never a truth). The 1σ come
/// from the Jacobian at the mean (as for LM); the spread over runs is the optimizer's own.
pub fn calibrate_swarm(
    positions: &Positions,
    method: SwarmMethod,
    runs: u64,
    seed: u64,
    units: &Units,
) -> Result<Outcome> {
    if runs == 0 {
        return Err(Error::Data("--runs must be at least 1".into()));
    }
    let model = method.model();
    if model == Model::Linear12 {
        return Err(Error::Data(
            "linear12 is for the turntable method only".into(),
        ));
    }
    let readings = positions.readings();
    check_count(readings.len(), model.dim())?;
    let zero = Coefficients([0.0; COUNT]);
    let start = data_start(&readings, &zero)?;
    let results: Vec<Result<(Coefficients, u64, String)>> =
        repeat(runs, seed, |_, rng| match method {
            SwarmMethod::FourPhase(kind) => {
                let cfg = FourPhaseConfig {
                    swarm: kind,
                    ..FourPhaseConfig::default()
                };
                let run = four_phase(&readings, &start, &cfg, rng)
                    .map_err(|e| Error::Computation(e.to_string()))?;
                Ok((
                    run.coefficients,
                    run.evaluations,
                    run.stopped_by.name().to_string(),
                ))
            }
            SwarmMethod::Joint(model) => {
                let cfg = JointConfig {
                    model,
                    ..JointConfig::default()
                };
                let run = joint(&readings, &zero, &cfg, rng)?;
                Ok((
                    run.coefficients,
                    run.evaluations,
                    run.stopped_by.name().to_string(),
                ))
            }
        });
    let results: Vec<(Coefficients, u64, String)> = results.into_iter().collect::<Result<_>>()?;
    let estimates: Vec<Coefficients> = results.iter().map(|r| r.0).collect();
    let mean = Spread::of(&estimates).mean;
    let info = information_at(&mean, &readings, model.free(), None)?;
    let (sigma, residual_rms_g) = fit_quality(&mean, &readings)?;
    let m = readings.len() as f64;
    let s2 = sigma * sigma * (m - 1.0) / (m - model.dim() as f64);
    let std = info.std(s2);
    let mut warnings = Vec::new();
    if model == Model::Paper15 {
        warnings.push(PAPER15_WARNING.replace(
            "The fit is solved in gauge12 and expressed in the start's frame",
            "The swarm leaves that part near the start",
        ));
    } else if info.is_rank_deficient() {
        return Err(Error::RankDeficient {
            names: info.unobservable_names(),
            ratio: info.ratio,
        });
    }
    let calibration = Calibration::new(
        model,
        units,
        mean,
        std,
        FitSummary {
            method: method.name().to_string(),
            positions: positions.len(),
            sigma,
            residual_rms_g,
            evaluations: results.iter().map(|r| r.1).sum(),
            seed: Some(seed),
            runs: runs as usize,
            stopped_by: count_reasons(results.iter().map(|r| r.2.as_str())),
        },
    );
    Ok(Outcome {
        calibration,
        warnings,
    })
}
