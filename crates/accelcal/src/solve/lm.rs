//! Levenberg–Marquardt on the gravity-norm residuals δ (docs/model.md, The residual), with the
//! analytic Jacobian, over the free coefficients of a model.

use super::{check_finite, data_start, get_free, set_free};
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
    /// Residual variance estimate Σr²/(m − p) of the (weighted) residuals.
    pub s2: f64,
    /// Residual evaluations LM made.
    pub evaluations: usize,
    /// Why LM stopped, in words.
    pub termination: String,
    /// Things the user should know (paper15's unobservable rotations).
    pub warnings: Vec<String>,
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

/// Weights 1/s_j with s_j the standard deviation of δ_j from the position's standard errors,
/// evaluated at `c` (they change negligibly over the fit). None unless every position has them.
fn weights(positions: &Positions, c: &Coefficients) -> Result<Option<Vec<f64>>> {
    let Some(se) = positions.standard_errors() else {
        return Ok(None);
    };
    let inv = Inverse::new(c)?;
    let mut w = Vec::with_capacity(se.len());
    for (p, s) in positions.items.iter().zip(&se) {
        let a = inv.apply(&p.n)?;
        let gain = noise_gain(&inv, &a).ok_or(Error::Computation(
            "the model is singular at the start: a scale factor is zero".into(),
        ))?;
        let sd = gain.component_mul(s).norm();
        if !(sd > 0.0) || !sd.is_finite() {
            return Ok(None);
        }
        w.push(1.0 / sd);
    }
    // Normalize to a mean weight of one so that the residual variance stays in g² units for
    // equal weights; only ratios matter to the fit.
    let mean = w.iter().sum::<f64>() / w.len() as f64;
    Ok(Some(w.into_iter().map(|v| v / mean).collect()))
}

/// Fits `model` to `positions` by LM from the data-derived start of [`data_start`] (never the
/// truth). Coefficients the model holds fixed take their values from `fixed_values`
/// (normally zero; a known K2 for gauge9). paper15 is solved in gauge12 and expressed in the
/// start's frame, with a warning.
pub fn fit(positions: &Positions, model: Model, fixed_values: &Coefficients) -> Result<LmFit> {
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

    let problem = NormProblem {
        readings: &readings,
        weights: weights(positions, &start)?,
        free,
        current: start,
    };
    let (problem, report) = LevenbergMarquardt::new().minimize(problem);
    if !report.termination.was_successful() {
        // Degenerate positions are the usual cause: name the coefficients they cannot fix.
        let start_info = information_at(&start, &readings, free, None)?;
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
    let mut solution = problem.current;
    check_finite(&solution, "Levenberg–Marquardt")?;
    let m = readings.len();
    let r = problem
        .residuals()
        .ok_or(Error::Computation("the calibrated readings cannot be computed at the solution (a scale factor is zero or the model is singular)".into()))?;
    let s2 = r.norm_squared() / (m - free.len()) as f64;

    let mut warnings = Vec::new();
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
        info = information_at(&solution, &readings, free, problem.weights.as_deref())?;
        if info.is_rank_deficient() {
            return Err(Error::RankDeficient {
                names: info.unobservable_names(),
                ratio: info.ratio,
            });
        }
    }
    Ok(LmFit {
        coefficients: solution,
        model,
        info,
        s2,
        evaluations: report.number_of_evaluations,
        termination: termination_words(&report.termination),
        warnings,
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
    let mut j = crate::residual::jacobian(c, readings, free)?;
    if let Some(w) = weights {
        for (row, &wj) in w.iter().enumerate() {
            j.row_mut(row).scale_mut(wj);
        }
    }
    Ok(Information::new(&j, free))
}
