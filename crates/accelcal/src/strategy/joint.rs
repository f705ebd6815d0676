//! accelcal's improvement on the paper's scheme (docs/swarms.md): one NAFSA over every free
//! coefficient of a gauge model at once, in coordinates whitened by the Cramér–Rao bound at
//! the start, so that one Visual fits every dimension.

use crate::coefficients::{Coefficients, Model};
use crate::error::{Error, Result};
use crate::residual::sigma_objective;
use crate::solve::lm::information_at;
use crate::solve::{data_start, get_free};
use afsa::{Algorithm, NafsaConfig, Stop, Termination, TraceRow};
use nalgebra::Vector3;
use rand_chacha::ChaCha8Rng;

/// Settings of the joint whitened swarm.
#[derive(Clone, Debug, PartialEq)]
pub struct JointConfig {
    /// gauge12 or gauge9.
    pub model: Model,
    /// Fish N.
    pub fish: usize,
    /// Visual₀ in every whitened dimension (units of the reference CRLB).
    pub visual: f64,
    /// Contraction factor range.
    pub cf: (f64, f64),
    /// Iterations G_max.
    pub g_max: u64,
    /// Stall patience (iterations without relative improvement above 1e-12).
    pub patience: u64,
    /// Attempts of the individual behaviour.
    pub try_number: usize,
    /// The reference noise σ_ref (g) of the whitening scale s_k = 2σ_ref·sqrt([(JᵀJ)⁻¹]_kk).
    pub sigma_ref: f64,
}

impl Default for JointConfig {
    /// Measured on the standard case (100 noise draws, paper24, 1e-5 g): with Visual₀ = 300,
    /// CF ∈ [0.94, 1] and 250 iterations (≈ 65 000 evaluations) the RMS error is within
    /// 1.05× LM's for every coefficient; the first design's point (1000, [0.97, 1], 500
    /// iterations, ≈ 130 000 evaluations) is no better (1.06×); 200 iterations at CF ≥ 0.93
    /// drift to 1.16×. The data-derived start lies within about 30 whitened units of the
    /// truth, so Visual₀ = 300 keeps a tenfold margin.
    fn default() -> Self {
        JointConfig {
            model: Model::Gauge12,
            fish: 50,
            visual: 300.0,
            cf: (0.94, 1.0),
            g_max: 250,
            patience: 250,
            try_number: 5,
            sigma_ref: 1e-5,
        }
    }
}

/// One joint run.
#[derive(Clone, Debug)]
pub struct JointRun {
    /// The identified coefficients (the model's fixed ones as given).
    pub coefficients: Coefficients,
    /// σ at them (g²).
    pub sigma: f64,
    /// Objective evaluations.
    pub evaluations: u64,
    /// Why the swarm stopped.
    pub stopped_by: Stop,
    /// The swarm's trace.
    pub trace: Vec<TraceRow>,
}

/// Runs the joint swarm on `readings` from the data-derived start; coefficients the model
/// fixes come from `fixed_values`.
pub fn joint(
    readings: &[Vector3<f64>],
    fixed_values: &Coefficients,
    config: &JointConfig,
    rng: &mut ChaCha8Rng,
) -> Result<JointRun> {
    if !config.model.is_gauge_fixed() {
        return Err(Error::Data(format!(
            "the joint swarm needs a gauge-fixed model (gauge12 or gauge9), not {}",
            config.model
        )));
    }
    let free = config.model.free();
    let mut base = *fixed_values;
    if config.model == Model::Gauge12 {
        base.0[12..].fill(0.0);
    }
    let start = data_start(readings, &base)?;
    let info = information_at(&start, readings, free, None)?;
    if info.is_rank_deficient() {
        return Err(Error::RankDeficient {
            names: info.unobservable_names(),
            ratio: info.ratio,
        });
    }
    let scale: Vec<f64> = (0..free.len())
        .map(|c| 2.0 * config.sigma_ref * info.inverse[(c, c)].sqrt())
        .collect();
    let theta0 = get_free(&start, free);
    let to_coefficients = |x: &[f64], out: &mut Coefficients| {
        for (c, &k) in free.iter().enumerate() {
            out.0[k] = theta0[c] + scale[c] * x[c];
        }
    };
    let objective = |x: &[f64]| {
        let mut c = start;
        to_coefficients(x, &mut c);
        sigma_objective(&c, readings)
    };
    let mut nafsa =
        NafsaConfig::new(vec![config.visual]).with_contraction(config.cf.0, config.cf.1);
    nafsa.fish = config.fish;
    nafsa.try_number = config.try_number;
    let termination = Termination {
        g_max: config.g_max,
        patience: config.patience,
        ..Termination::default()
    };
    let origin = vec![0.0; free.len()];
    let result = afsa::minimize(
        &Algorithm::Nafsa(nafsa),
        objective,
        &origin,
        None,
        &termination,
        rng,
    )
    .map_err(|e| Error::Computation(e.to_string()))?;
    let mut coefficients = start;
    to_coefficients(&result.best_x, &mut coefficients);
    Ok(JointRun {
        coefficients,
        sigma: result.best_f,
        evaluations: result.evaluations,
        stopped_by: result.stopped_by,
        trace: result.trace,
    })
}
