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
use crate::gauge::to_gauge12;
use crate::positions::Positions;
use crate::solve::lm::{PAPER15_WARNING, information_at};
use crate::solve::{check_count, data_start, fit_quality};

/// Canonical indices of the six misalignments.
const MISALIGNMENTS: std::ops::Range<usize> = 6..12;

/// What the 1σ of a four-phase swarm calibration are.
pub const SWARM_STD_NOTE: &str = "1σ are the data's uncertainty from the gauge12 information at \
    the mean (the spread over the runs is only the optimizer's, on the same data); the six \
    misalignments carry the start's frame rotation and have none.";

/// Which swarm scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SwarmMethod {
    /// The paper's four-phase scheme with this optimizer in every phase (paper15).
    FourPhase(SwarmKind),
    /// One NAFSA over all free coefficients of `model`, whitened (docs/swarms.md).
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
/// averages. The start is the data-derived guess (never a truth). The 1σ are the data's
/// uncertainty from the Jacobian at the mean, as for LM; the spread over runs is only the
/// optimizer's own (the runs share the data) and is not reported as an uncertainty. For the
/// four-phase scheme (paper15) the 1σ come from gauge12, where the information is regular: the
/// paper15 JᵀJ is nearly singular along the three frame rotations, and its inverse would blow
/// every coefficient's 1σ up. Scale factors, biases and quadratic terms are the same in both
/// frames to second order in the small rotation; the six misalignments carry the start's
/// rotation and get no 1σ.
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
    let (sigma, residual_rms_g) = fit_quality(&mean, &readings)?;
    let m = readings.len() as f64;
    let mut warnings = Vec::new();
    let std = if model == Model::Paper15 {
        let gauged = to_gauge12(&mean).ok_or_else(|| {
            Error::Computation("the mean calibration has no gauge12 form (singular K·E)".into())
        })?;
        let info = information_at(&gauged.coefficients, &readings, Model::Gauge12.free(), None)?;
        let s2 = sigma * sigma * (m - 1.0) / (m - Model::Gauge12.dim() as f64);
        let gauge_std = info.std(s2);
        warnings.push(PAPER15_WARNING.replace(
            "The fit is solved in gauge12 and expressed in the start's frame",
            "The swarm leaves that part near the start",
        ));
        warnings.push(SWARM_STD_NOTE.to_string());
        std::array::from_fn(|k| {
            if MISALIGNMENTS.contains(&k) {
                None
            } else {
                gauge_std[k]
            }
        })
    } else {
        let info = information_at(&mean, &readings, model.free(), None)?;
        let s2 = sigma * sigma * (m - 1.0) / (m - model.dim() as f64);
        if info.is_rank_deficient() {
            return Err(Error::RankDeficient {
                names: info.unobservable_names(),
                ratio: info.ratio,
            });
        }
        info.std(s2)
    };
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
            accuracy: None,
        },
    );
    Ok(Outcome {
        calibration,
        warnings,
    })
}
