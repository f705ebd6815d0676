//! Levenberg–Marquardt on the gravity-norm residuals δ (docs/model.md, The residual), with the
//! analytic Jacobian, over the free coefficients of a model.

use super::{accuracy, check_finite, data_start, get_free, set_free};
use crate::calibration::Accuracy;
use crate::coefficients::{Coefficients, Model};
use crate::error::{Error, Result};
use crate::gauge::{Information, from_gauge, rq};
use crate::model::Inverse;
use crate::positions::Positions;
use crate::residual::{gradient_row, noise_gain};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Matrix3, Owned, Vector3};

/// What an LM fit returns.
#[derive(Clone, Debug)]
pub struct LmFit {
    /// The coefficients at the solution (all 15; the fixed ones as given).
    pub coefficients: Coefficients,
    /// The model whose coefficients were free.
    pub model: Model,
    /// (JᵀJ)⁻¹ and the rank analysis at the solution, over the model's free coefficients, on
    /// the (weighted) residuals.
    pub info: Information,
    /// The factor of (JᵀJ)⁻¹ in the covariance: 1 when the positions' variances are modelled
    /// (their noise plus τ²), else the residual variance Σr²/(m − p) of the (weighted)
    /// residuals.
    pub s2: f64,
    /// Residual evaluations LM made.
    pub evaluations: usize,
    /// Why LM stopped, in words.
    pub termination: String,
    /// Things the user should know (paper15's unobservable rotations).
    pub warnings: Vec<String>,
    /// The model error τ, the leave-one-out predictions and the directions without a pose.
    pub accuracy: Accuracy,
}

impl LmFit {
    /// 1σ per coefficient from the residual variance (None for fixed or unobservable).
    pub fn std(&self) -> [Option<f64>; crate::coefficients::COUNT] {
        self.info.std(self.s2)
    }
}

/// The warning (docs/model.md, Gauges) for a gravity-norm fit of all 15 coefficients.
pub const PAPER15_WARNING: &str = "paper15 with the gravity norm: three rotation combinations \
    of the misalignments are unobservable (about x: Eyx with -Ezx; about y: Exy with -Ezy; \
    about z: Exz with -Eyz). The fit is solved in gauge12 and expressed in the start's frame; \
    those six coefficients are not identifiable.";

/// The residual vector r_j = δ_j·w_j for LM, over a model's free coefficients.
struct NormProblem<'a> {
    readings: &'a [Vector3<f64>],
    weights: Option<Vec<f64>>,
    free: &'a [usize],
    current: Coefficients,
}

impl NormProblem<'_> {
    fn weight(&self, j: usize) -> f64 {
        self.weights.as_ref().map_or(1.0, |w| w[j])
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for NormProblem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        set_free(&mut self.current, self.free, x.as_slice());
    }

    fn params(&self) -> DVector<f64> {
        DVector::from_vec(get_free(&self.current, self.free))
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        let inv = Inverse::new(&self.current).ok()?;
        let mut r = DVector::zeros(self.readings.len());
        for (j, n) in self.readings.iter().enumerate() {
            r[j] = (inv.apply(n).ok()?.norm_squared() - 1.0) * self.weight(j);
        }
        Some(r)
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let inv = Inverse::new(&self.current).ok()?;
        let mut jac = DMatrix::zeros(self.readings.len(), self.free.len());
        for (j, n) in self.readings.iter().enumerate() {
            let a = inv.apply(n).ok()?;
            let row = gradient_row(&self.current, &inv, &a)?;
            let w = self.weight(j);
            for (col, &k) in self.free.iter().enumerate() {
                jac[(j, col)] = row[k] * w;
            }
        }
        Some(jac)
    }
}

/// The variance sd_j² (g⁴) of each δ_j from the position's standard errors, evaluated at `c`
/// (it changes negligibly over the fit). None unless every position has them.
fn noise_variances(positions: &Positions, c: &Coefficients) -> Result<Option<Vec<f64>>> {
    let Some(se) = positions.standard_errors() else {
        return Ok(None);
    };
    let inv = Inverse::new(c)?;
    let mut out = Vec::with_capacity(se.len());
    for (p, s) in positions.items.iter().zip(&se) {
        let a = inv.apply(&p.n)?;
        let gain = noise_gain(&inv, &a).ok_or(Error::Computation(
            "the model is singular at the start: a scale factor is zero".into(),
        ))?;
        let sd = gain.component_mul(s).norm();
        if !(sd > 0.0) || !sd.is_finite() {
            return Ok(None);
        }
        out.push(sd * sd);
    }
    Ok(Some(out))
}

/// How the positions are weighted.
enum Variances {
    /// Equal weights; τ² is the residual variance.
    Equal,
    /// The noise variances sd_j² of δ_j, plus the model error τ² estimated with the fit.
    Model(Vec<f64>),
    /// These weights as given, no model error (a baseline to compare with).
    Given(Vec<f64>),
}

/// One LM run from `start`, or the error that says why it failed.
fn minimize<'a>(
    readings: &'a [Vector3<f64>],
    free: &'a [usize],
    start: Coefficients,
    weights: Option<Vec<f64>>,
) -> Result<(NormProblem<'a>, usize, String)> {
    let problem = NormProblem {
        readings,
        weights,
        free,
        current: start,
    };
    let (problem, report) = LevenbergMarquardt::new().minimize(problem);
    if !report.termination.was_successful() {
        // Degenerate positions are the usual cause: name the coefficients they cannot fix.
        let start_info = information_at(&start, readings, free, None)?;
        if start_info.is_rank_deficient() {
            return Err(Error::RankDeficient {
                names: start_info.unobservable_names(),
                ratio: start_info.ratio,
            });
        }
        return Err(Error::Computation(format!(
            "the fit did not converge ({}). With static poses this usually means the sensor \
             moved during a rest, the readings are in other units than the file says, or there \
             are too few or too similar poses",
            termination_words(&report.termination)
        )));
    }
    let words = termination_words(&report.termination);
    Ok((problem, report.number_of_evaluations, words))
}

/// Fits `model` to `positions` by LM from the data-derived start of [`data_start`] (never the
/// truth), each position weighted by its variance: the noise of its mean (when the positions
/// have standard errors) plus the model error τ² common to all, estimated with the fit
/// ([`super::accuracy`]). Coefficients the model holds fixed take their values from
/// `fixed_values` (normally zero; a known K2 for gauge9). paper15 is solved in gauge12 and
/// expressed in the start's frame, with a warning.
pub fn fit(positions: &Positions, model: Model, fixed_values: &Coefficients) -> Result<LmFit> {
    fit_with(positions, model, fixed_values, None)
}

/// As [`fit`] with the given weights (one per position, 1/σ of its δ) and no model error: the
/// baseline a test compares the variance model with.
pub fn fit_weighted(
    positions: &Positions,
    model: Model,
    fixed_values: &Coefficients,
    weights: &[f64],
) -> Result<LmFit> {
    if weights.len() != positions.len() {
        return Err(Error::Data(format!(
            "{} weights for {} positions",
            weights.len(),
            positions.len()
        )));
    }
    fit_with(positions, model, fixed_values, Some(weights.to_vec()))
}

fn fit_with(
    positions: &Positions,
    model: Model,
    fixed_values: &Coefficients,
    given: Option<Vec<f64>>,
) -> Result<LmFit> {
    if model == Model::Linear12 {
        return Err(Error::Data(
            "linear12 is the turntable model: the gravity norm cannot fix all six \
             misalignments; use --method turntable or a gauge model"
                .into(),
        ));
    }
    let solve_model = if model == Model::Paper15 {
        Model::Gauge12
    } else {
        model
    };
    let readings = positions.readings();
    let p = model.dim().min(solve_model.dim());
    if readings.len() < p {
        // Fewer residuals than unknowns: say which coefficients the data cannot fix.
        let start = data_start(&readings, fixed_values)?;
        let info = information_at(&start, &readings, solve_model.free(), None)?;
        return Err(Error::RankDeficient {
            names: info.unobservable_names(),
            ratio: info.ratio,
        });
    }
    // p + 1 residuals at least: one left to estimate the noise by (the margin of p + 3 is
    // `--model auto`'s rule, strategy::direct::MARGIN).
    if readings.len() == p {
        return Err(Error::Data(format!(
            "{p} positions are too few for {p} free coefficients: at least {} are needed",
            p + 1
        )));
    }
    let mut base = *fixed_values;
    if solve_model == Model::Gauge12 {
        for k in 12..15 {
            base.0[k] = 0.0;
        }
    }
    let start = data_start(&readings, &base)?;
    let free = solve_model.free();
    let m = readings.len();
    let dof = m - free.len();
    let variances = match given {
        Some(w) => Variances::Given(w),
        None => match noise_variances(positions, &start)? {
            Some(sd2) => Variances::Model(sd2),
            None => Variances::Equal,
        },
    };
    let model_weights =
        |sd2: &[f64], tau2: f64| Some(sd2.iter().map(|s| 1.0 / (s + tau2).sqrt()).collect());
    let first = match &variances {
        Variances::Equal => None,
        Variances::Model(sd2) => model_weights(sd2, 0.0),
        Variances::Given(w) => Some(w.clone()),
    };
    let (mut problem, mut evaluations, mut termination) = minimize(&readings, free, start, first)?;
    let deltas_at = |c: &Coefficients| -> Result<Vec<f64>> {
        let mut d = vec![0.0; m];
        crate::residual::deltas(c, &readings, &mut d)?;
        Ok(d)
    };
    // τ² and the fit depend on each other: refit with the new weights until τ² settles.
    // The noise's variances too are re-evaluated at the solution: the data-derived start can
    // be far from it when a direction has no pose.
    let mut tau2 = 0.0;
    let mut variances = variances;
    let mut warnings = Vec::new();
    if let Variances::Model(sd2) = &mut variances {
        for refit in 0..=accuracy::MAX_REFITS {
            let next_sd2 = noise_variances(positions, &problem.current)?.ok_or(
                Error::Computation("a position's noise vanished at the solution".into()),
            )?;
            let next = accuracy::paule_mandel(&deltas_at(&problem.current)?, &next_sd2, dof);
            let scale = next_sd2.iter().sum::<f64>() / m as f64 + next;
            let settled = (next - tau2).abs() <= 1e-6 * scale
                && sd2
                    .iter()
                    .zip(&next_sd2)
                    .all(|(a, b)| (a - b).abs() <= 1e-6 * b);
            (tau2, *sd2) = (next, next_sd2);
            if settled {
                break;
            }
            if refit == accuracy::MAX_REFITS {
                warnings.push(format!(
                    "the model error τ did not settle in {} refits; its last value, {:.3} mg, \
                     weights the fit",
                    accuracy::MAX_REFITS,
                    tau2.sqrt() / 2.0 * 1e3
                ));
                break;
            }
            let (refit, more, words) =
                minimize(&readings, free, problem.current, model_weights(sd2, tau2))?;
            (problem, termination) = (refit, words);
            evaluations += more;
        }
    }
    let mut solution = problem.current;
    check_finite(&solution, "Levenberg–Marquardt")?;
    let r = problem
        .residuals()
        .ok_or(Error::Computation("the calibrated readings cannot be computed at the solution (a scale factor is zero or the model is singular)".into()))?;
    let delta = deltas_at(&solution)?;
    // With the noise's variances the model's χ²/dof is 1 (or below, when τ = 0 and the noise
    // explains the residuals by chance): the 1σ are the model's. Otherwise they scale with
    // the residuals.
    let s2 = match &variances {
        Variances::Model(_) => 1.0,
        _ => r.norm_squared() / dof as f64,
    };
    let (noise_chi2, sd2) = match &variances {
        Variances::Model(sd2) => (
            Some(delta.iter().zip(sd2).map(|(d, s)| d * d / s).sum::<f64>() / dof as f64),
            sd2.clone(),
        ),
        // Given weights are 1/sd: no model error beyond them.
        Variances::Given(w) => (
            Some(r.norm_squared() / dof as f64),
            w.iter().map(|v| v.powi(-2)).collect(),
        ),
        Variances::Equal => {
            tau2 = delta.iter().map(|d| d * d).sum::<f64>() / dof as f64;
            (None, vec![0.0; m])
        }
    };
    let jw = weighted_jacobian(&solution, &readings, free, problem.weights.as_deref())?;
    let solve_info = Information::new(&jw, free);

    let info;
    if model == Model::Paper15 {
        let q_start = rq(&start.linear_matrix())
            .map(|(_, q)| q)
            .unwrap_or_else(Matrix3::identity);
        solution = from_gauge(&solution, &q_start);
        info = information_at(
            &solution,
            &readings,
            Model::Paper15.free(),
            problem.weights.as_deref(),
        )?;
        warnings.push(PAPER15_WARNING.to_string());
    } else {
        if solve_info.is_rank_deficient() {
            return Err(Error::RankDeficient {
                names: solve_info.unobservable_names(),
                ratio: solve_info.ratio,
            });
        }
        info = solve_info.clone();
    }
    let (tau_g, tau_sd_g) = accuracy::tau_g(tau2, accuracy::tau2_sd(&sd2, tau2, free.len()));
    let accuracy = Accuracy {
        tau_g,
        tau_sd_g,
        noise_chi2,
        loo_g: accuracy::leave_one_out(&jw, &solve_info.inverse, &delta),
        uncovered: accuracy::uncovered_directions(
            &solution,
            &readings,
            &info.free,
            &(&info.inverse * s2),
        )?,
    };
    Ok(LmFit {
        coefficients: solution,
        model,
        info,
        s2,
        evaluations,
        termination,
        warnings,
        accuracy,
    })
}

/// Why Levenberg–Marquardt stopped, in words.
pub fn termination_words(reason: &levenberg_marquardt::TerminationReason) -> String {
    use levenberg_marquardt::TerminationReason as T;
    match reason {
        T::User(_) => "the model could not be evaluated at a trial point".into(),
        T::Numerical(what) => format!("a number became invalid in the {what}"),
        T::ResidualsZero => "the residuals are zero".into(),
        T::Orthogonal => "the residuals are orthogonal to the Jacobian".into(),
        T::Converged { .. } => "converged".into(),
        T::NoImprovementPossible(what) => format!("no further improvement possible ({what})"),
        T::LostPatience => "it ran out of iterations without settling".into(),
        T::NoParameters => "there is no coefficient to fit".into(),
        T::NoResiduals => "there is no reading to fit".into(),
        T::WrongDimensions(what) => format!("inconsistent sizes ({what})"),
    }
}

/// The rank analysis of the (weighted) Jacobian of δ at `c`.
pub fn information_at(
    c: &Coefficients,
    readings: &[Vector3<f64>],
    free: &[usize],
    weights: Option<&[f64]>,
) -> Result<Information> {
    Ok(Information::new(
        &weighted_jacobian(c, readings, free, weights)?,
        free,
    ))
}

/// The Jacobian of δ at `c` over `free`, each row times its weight.
fn weighted_jacobian(
    c: &Coefficients,
    readings: &[Vector3<f64>],
    free: &[usize],
    weights: Option<&[f64]>,
) -> Result<DMatrix<f64>> {
    let mut j = crate::residual::jacobian(c, readings, free)?;
    if let Some(w) = weights {
        for (row, &wj) in w.iter().enumerate() {
            j.row_mut(row).scale_mut(wj);
        }
    }
    Ok(j)
}
