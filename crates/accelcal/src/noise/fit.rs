//! The weighted fit of white noise N, bias instability B and rate random walk K to an Allan
//! variance curve.
//!
//! The model is linear in its parameters θ = (N², (2 ln 2/π)·B², K²/3):
//! AVAR(τ) = N²/τ + (2 ln 2/π)·B² + K²·τ/3, so that on the Allan deviation N is the −½ slope
//! line read at τ = 1 s, K the +½ slope line read at τ = 3 s and 0.664·B the flat floor. It is
//! fitted by generalized least squares with the full covariance of the estimates under the
//! fitted mixture ([`super::covariance`]): the best linear unbiased estimate when that
//! covariance is right, and its (XᵀΣ⁻¹X)⁻¹ is the parameters' covariance. Σ is computed from
//! the model, not from the observed points (weights from observed values bias a fit
//! downwards), so the fit is iterated from a start weighted by the observed values until θ
//! settles. Octave points share data (neighbours correlate by about 0.5): weighting them as
//! independent would report a 1σ too small by about √2. A bias instability or random walk
//! that comes out negative is removed from the model and the rest refitted (the physical
//! constraint); its upper limit comes from the fit with all three.

use super::covariance::{Basis, NOISES};
use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector};

/// (2 ln 2/π): the Allan variance of flicker rate noise of bias instability B is this × B².
pub const FLICKER_FLOOR: f64 = 2.0 * std::f64::consts::LN_2 / std::f64::consts::PI;

/// Iterations of the reweighting at most; it settles in three or four.
const MAX_ITERATIONS: usize = 12;

/// A parameter counts as seen in the data when its estimate exceeds this many 1σ.
pub const RESOLVED_SIGMAS: f64 = 2.0;

/// The fit of one axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    /// θ = (N², (2 ln 2/π)·B², K²/3) in units of y², y² and y²/s.
    pub theta: [f64; NOISES],
    /// The covariance of θ (zero for the components removed because they came out
    /// negative).
    pub theta_cov: [[f64; NOISES]; NOISES],
    /// The 1σ of each component of θ in the fit with all three: the upper limits of removed
    /// or unresolved components use it.
    pub free_std: [f64; NOISES],
    /// The model's Allan variance at each point.
    pub model: Vec<f64>,
    /// The equivalent degrees of freedom of each point: 2·AVAR²/Var(AVAR) under the model.
    pub edf: Vec<f64>,
    /// The first point the fit uses (shorter τ left out: see [`fit`]).
    pub first: usize,
    /// The goodness-of-fit statistic, about χ² with (points used − 3) degrees.
    pub misfit: f64,
    /// False when the model is rejected (p < 0.001) from every start: the values are then
    /// those of the fit over all points and should not be trusted.
    pub consistent: bool,
}

/// Kernel coefficients of [`Basis::covariance`] for θ (negative components count as absent).
fn alpha(theta: &[f64; NOISES], rate: f64) -> [f64; NOISES] {
    [
        theta[0].max(0.0) * rate,
        theta[1].max(0.0) / (4.0 * std::f64::consts::LN_2),
        3.0 * theta[2].max(0.0) / rate,
    ]
}

/// The design row of the model at τ.
fn row(tau: f64) -> [f64; NOISES] {
    [1.0 / tau, 1.0, tau]
}

/// Generalized least squares of `q` on the design at `tau` with covariance `sigma`.
fn gls(
    tau: &[f64],
    q: &[f64],
    sigma: &DMatrix<f64>,
    active: [bool; NOISES],
) -> Result<([f64; NOISES], [[f64; NOISES]; NOISES])> {
    let k = tau.len();
    let cols: Vec<usize> = (0..NOISES).filter(|&j| active[j]).collect();
    let p = cols.len();
    // Row scaling by the standard deviations, column scaling by the columns' norms: the
    // design spans τ from milliseconds to hours.
    let sd: Vec<f64> = (0..k).map(|i| sigma[(i, i)].sqrt()).collect();
    let corr = DMatrix::from_fn(k, k, |i, j| {
        sigma[(i, j)] / (sd[i] * sd[j]) + if i == j { 1e-10 } else { 0.0 }
    });
    let mut x = DMatrix::from_fn(k, p, |i, j| row(tau[i])[cols[j]] / sd[i]);
    let scale: Vec<f64> = (0..p).map(|j| x.column(j).norm()).collect();
    for j in 0..p {
        x.column_mut(j).scale_mut(1.0 / scale[j]);
    }
    let y = DVector::from_fn(k, |i, _| q[i] / sd[i]);
    let chol = corr
        .cholesky()
        .ok_or_else(|| Error::Computation("the Allan variance covariance is singular".into()))?;
    let z = chol
        .l()
        .solve_lower_triangular(&x)
        .expect("a Cholesky factor");
    let w = chol
        .l()
        .solve_lower_triangular(&y)
        .expect("a Cholesky factor");
    let info = z.transpose() * &z;
    let cov = info
        .try_inverse()
        .ok_or_else(|| Error::Computation("the noise model is not determined".into()))?;
    let est = &cov * (z.transpose() * w);
    let mut theta = [0.0; NOISES];
    let mut theta_cov = [[0.0; NOISES]; NOISES];
    for (a, &i) in cols.iter().enumerate() {
        theta[i] = est[a] / scale[a];
        for (b, &j) in cols.iter().enumerate() {
            theta_cov[i][j] = cov[(a, b)] / (scale[a] * scale[b]);
        }
    }
    Ok((theta, theta_cov))
}

/// The iterated GLS fit to the points `first..` of `q`: θ, its covariance and the model
/// covariance matrix of those points at the final θ.
fn fit_from(
    q: &[f64],
    basis: &Basis,
    rate: f64,
    first: usize,
    active: [bool; NOISES],
) -> Result<Solved> {
    let k = q.len() - first;
    let tau: Vec<f64> = basis.clusters[first..]
        .iter()
        .map(|&m| m as f64 / rate)
        .collect();
    let q = &q[first..];
    let matrix = |theta: &[f64; NOISES]| {
        let a = alpha(theta, rate);
        DMatrix::from_fn(k, k, |i, j| basis.covariance(first + i, first + j, &a))
    };
    // Start: weights from the observed values, as if the points were independent.
    let diag = DMatrix::from_fn(k, k, |i, j| if i == j { q[i] * q[i] } else { 0.0 });
    let (mut theta, mut theta_cov) = gls(&tau, q, &diag, active)?;
    if !(theta[0] > 0.0) {
        // White noise is in every sensor; start from the shortest τ.
        theta = [q[0] * tau[0], 0.0, 0.0];
    }
    for _ in 0..MAX_ITERATIONS {
        let (next, cov) = gls(&tau, q, &matrix(&theta), active)?;
        let change = (0..NOISES)
            .map(|i| (next[i] - theta[i]).abs() / cov[i][i].sqrt().max(f64::MIN_POSITIVE))
            .fold(0.0, f64::max);
        theta = next;
        theta_cov = cov;
        if change < 1e-4 {
            break;
        }
    }
    if !theta.iter().all(|v| v.is_finite()) {
        return Err(Error::Computation("the noise fit did not converge".into()));
    }
    let sigma = matrix(&theta);
    Ok(Solved {
        theta,
        cov: theta_cov,
        sigma,
    })
}

/// θ = (N², flicker floor, K²/3), its covariance, and the covariance matrix of the points the
/// fit used, under the model at θ.
struct Solved {
    theta: [f64; NOISES],
    cov: [[f64; NOISES]; NOISES],
    sigma: DMatrix<f64>,
}

/// A fit with the components that come out negative (not physical) removed in turn, and the
/// unconstrained fit's 1σ of each component, kept for their upper limits.
fn fit_nonnegative(
    q: &[f64],
    basis: &Basis,
    rate: f64,
    first: usize,
) -> Result<(Solved, [f64; NOISES])> {
    let mut active = [true; NOISES];
    let mut solved = fit_from(q, basis, rate, first, active)?;
    let free_std: [f64; NOISES] = std::array::from_fn(|i| solved.cov[i][i].sqrt());
    // White noise stays: every sensor has it, and the fit needs one component.
    while let Some(j) = (1..NOISES)
        .filter(|&j| active[j] && solved.theta[j] < 0.0)
        .min_by(|&a, &b| {
            (solved.theta[a] / free_std[a]).total_cmp(&(solved.theta[b] / free_std[b]))
        })
    {
        active[j] = false;
        solved = fit_from(q, basis, rate, first, active)?;
    }
    Ok((solved, free_std))
}

/// The model's Allan variance at τ for θ (absent components count as zero).
fn model_at(theta: &[f64; NOISES], tau: f64) -> f64 {
    let r = row(tau);
    (0..NOISES).map(|j| r[j] * theta[j].max(0.0)).sum()
}

/// The goodness of fit of points `first..`: the Wilson–Hilferty normal scores of Q/Q̂
/// (χ²-distributed with edf degrees), decorrelated by the points' correlation matrix, summed
/// in square; about χ² with (points − 3) degrees when the model holds.
fn misfit(q: &[f64], model: &[f64], sigma: &DMatrix<f64>) -> f64 {
    let k = q.len();
    let sd: Vec<f64> = (0..k).map(|i| sigma[(i, i)].sqrt()).collect();
    let mut z = DVector::zeros(k);
    for i in 0..k {
        if !(model[i] > 0.0) {
            return f64::INFINITY;
        }
        let edf = 2.0 * model[i] * model[i] / sigma[(i, i)];
        let h = 2.0 / (9.0 * edf);
        z[i] = ((q[i] / model[i]).cbrt() - (1.0 - h)) / h.sqrt();
    }
    let corr = DMatrix::from_fn(k, k, |i, j| {
        sigma[(i, j)] / (sd[i] * sd[j]) + if i == j { 1e-10 } else { 0.0 }
    });
    match corr.cholesky() {
        Some(c) => c
            .l()
            .solve_lower_triangular(&z)
            .map_or(f64::INFINITY, |e| e.norm_squared()),
        None => f64::INFINITY,
    }
}

/// The χ² quantile with `dof` degrees at 3.09 standard deviations (p = 0.999), by
/// Wilson–Hilferty.
fn chi2_999(dof: f64) -> f64 {
    let h = 2.0 / (9.0 * dof);
    dof * (1.0 - h + 3.09 * h.sqrt()).powi(3)
}

/// Fits the model to the Allan variances `q` at the cluster sizes of `basis`, for samples at
/// `rate` Hz.
///
/// Real sensors filter their output before sampling (an MPU-9150's low-pass filter
/// correlates neighbouring samples), which pulls the shortest-τ points below the white-noise
/// line. When the fit over all points is rejected by its goodness of fit (p < 0.001), the
/// shortest τ is left out and the fit repeated, until it is accepted; [`Fit::first`] says
/// where the fit starts. When no start is accepted, the fit over all points is returned with
/// [`Fit::consistent`] false.
pub fn fit(q: &[f64], basis: &Basis, rate: f64) -> Result<Fit> {
    let k = basis.clusters.len();
    if k < NOISES || q.len() != k {
        return Err(Error::Data(format!(
            "{k} Allan variance points cannot determine white noise, bias instability and \
             random walk: the record needs at least {} samples",
            10 << (NOISES - 1)
        )));
    }
    if q.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
        return Err(Error::Data(
            "the Allan variance is zero or not finite at some τ: the data are constant or \
             quantized to a single level"
                .into(),
        ));
    }
    let tau: Vec<f64> = basis.clusters.iter().map(|&m| m as f64 / rate).collect();
    let mut chosen = None;
    let mut all = None;
    for first in 0..k.saturating_sub(NOISES) {
        let (Solved { theta, cov, sigma }, free) = fit_nonnegative(q, basis, rate, first)?;
        let model: Vec<f64> = tau[first..].iter().map(|&t| model_at(&theta, t)).collect();
        let t = misfit(&q[first..], &model, &sigma);
        let accepted = t <= chi2_999((k - first - NOISES) as f64);
        if first == 0 {
            all = Some((theta, cov, free, first, t));
        }
        if accepted {
            chosen = Some((theta, cov, free, first, t));
            break;
        }
    }
    let consistent = chosen.is_some();
    let (theta, theta_cov, free_std, first, chi2) = match chosen.or(all) {
        Some(c) => c,
        // Three points: no degree of freedom to test.
        None => {
            let (solved, free) = fit_nonnegative(q, basis, rate, 0)?;
            (solved.theta, solved.cov, free, 0, 0.0)
        }
    };
    let a = alpha(&theta, rate);
    let model: Vec<f64> = tau.iter().map(|&t| model_at(&theta, t)).collect();
    let edf = (0..k)
        .map(|i| 2.0 * model[i] * model[i] / basis.covariance(i, i, &a))
        .collect();
    Ok(Fit {
        theta,
        theta_cov,
        free_std,
        model,
        edf,
        first,
        misfit: chi2,
        consistent: consistent || k <= NOISES,
    })
}

/// One noise parameter with its 1σ, or, when the data do not show it, an upper bound.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// The value (SI), None when the fit does not resolve it (estimate below 2σ).
    pub value: Option<f64>,
    /// Its 1σ (SI) by the delta method; None with the value.
    pub std: Option<f64>,
    /// The 2σ upper limit (SI): the value a longer or quieter record would have to be under.
    pub upper: f64,
}

impl Fit {
    /// Maps θ_i = scale·p² to p with its 1σ, or an upper bound when θ_i < 2σ.
    fn estimate(&self, i: usize, scale: f64) -> Estimate {
        let (t, s) = (self.theta[i], self.theta_cov[i][i].sqrt());
        let upper = ((t.max(0.0) + RESOLVED_SIGMAS * s.max(self.free_std[i])) / scale).sqrt();
        if t > RESOLVED_SIGMAS * s {
            let p = (t / scale).sqrt();
            Estimate {
                value: Some(p),
                std: Some(s / (2.0 * scale * p)),
                upper,
            }
        } else {
            Estimate {
                value: None,
                std: None,
                upper,
            }
        }
    }

    /// White noise density N (y/√Hz): the −½ slope read at τ = 1 s.
    pub fn noise_density(&self) -> Estimate {
        self.estimate(0, 1.0)
    }

    /// Bias instability B (y): the flat floor of the Allan deviation over 0.664.
    pub fn bias_instability(&self) -> Estimate {
        self.estimate(1, FLICKER_FLOOR)
    }

    /// Rate random walk K (y·√Hz, i.e. y/s/√Hz): the +½ slope read at τ = 3 s.
    pub fn random_walk(&self) -> Estimate {
        self.estimate(2, 1.0 / 3.0)
    }
}
