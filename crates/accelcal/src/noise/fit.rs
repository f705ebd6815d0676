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
//! independent would report a 1σ too small by about √2.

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
    /// The covariance of θ.
    pub theta_cov: [[f64; NOISES]; NOISES],
    /// The model's Allan variance at each point.
    pub model: Vec<f64>,
    /// The equivalent degrees of freedom of each point: 2·AVAR²/Var(AVAR) under the model.
    pub edf: Vec<f64>,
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
) -> Result<([f64; NOISES], [[f64; NOISES]; NOISES])> {
    let k = tau.len();
    // Row scaling by the standard deviations, column scaling by the columns' norms: the
    // design spans τ from milliseconds to hours.
    let sd: Vec<f64> = (0..k).map(|i| sigma[(i, i)].sqrt()).collect();
    let corr = DMatrix::from_fn(k, k, |i, j| {
        sigma[(i, j)] / (sd[i] * sd[j]) + if i == j { 1e-10 } else { 0.0 }
    });
    let mut x = DMatrix::from_fn(k, NOISES, |i, j| row(tau[i])[j] / sd[i]);
    let scale: Vec<f64> = (0..NOISES).map(|j| x.column(j).norm()).collect();
    for j in 0..NOISES {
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
    let theta = std::array::from_fn(|i| est[i] / scale[i]);
    let theta_cov =
        std::array::from_fn(|i| std::array::from_fn(|j| cov[(i, j)] / (scale[i] * scale[j])));
    Ok((theta, theta_cov))
}

/// Fits the model to the Allan variances `q` at the cluster sizes of `basis`, for samples at
/// `rate` Hz.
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
    // Start: weights from the observed values, as if the points were independent.
    let diag = DMatrix::from_fn(k, k, |i, j| if i == j { q[i] * q[i] } else { 0.0 });
    let (mut theta, mut theta_cov) = gls(&tau, q, &diag)?;
    if !(theta[0] > 0.0) {
        // White noise is in every sensor; start from the shortest τ.
        theta = [q[0] * tau[0], 0.0, 0.0];
    }
    for _ in 0..MAX_ITERATIONS {
        let a = alpha(&theta, rate);
        let sigma = DMatrix::from_fn(k, k, |i, j| basis.covariance(i, j, &a));
        let (next, cov) = gls(&tau, q, &sigma)?;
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
    let a = alpha(&theta, rate);
    let model: Vec<f64> = tau
        .iter()
        .map(|&t| {
            let r = row(t);
            (0..NOISES).map(|j| r[j] * theta[j].max(0.0)).sum()
        })
        .collect();
    let edf = (0..k)
        .map(|i| 2.0 * model[i] * model[i] / basis.covariance(i, i, &a))
        .collect();
    Ok(Fit {
        theta,
        theta_cov,
        model,
        edf,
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
        let upper = ((t.max(0.0) + RESOLVED_SIGMAS * s) / scale).sqrt();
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
