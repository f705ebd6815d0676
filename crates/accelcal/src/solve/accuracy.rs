//! The variance model of the positions and what it predicts (issue 27; docs/model.md, Model
//! error and predictive accuracy).
//!
//! Each position's residual δ_j = |Â_j|² − 1 has the variance sd_j² + τ_δ²: sd_j from the
//! standard errors of its mean, τ_δ² a model error common to the positions (hand placement,
//! temperature, the model's own limits) that does not average down with a rest's length. τ_δ²
//! is the value that brings χ²/dof to 1 (Paule–Mandel), or zero when the noise alone explains
//! the residuals, as for white noise. Without standard errors every position has the variance
//! τ_δ² alone, the residual variance Σδ²/(m − p). Since δ ≈ 2·(|Â| − 1), the error per position
//! in |a| is τ = τ_δ/2 (g).

use crate::coefficients::Coefficients;
use crate::error::Result;
use crate::model::{Inverse, forward};
use crate::residual::gradient_row;
use nalgebra::{DMatrix, Vector3};

/// Most re-weighted refits while τ settles.
pub const MAX_REFITS: usize = 20;

/// A pose whose 1 − h_jj is below this alone fixes a combination of the coefficients: its own
/// residual, amplified a thousandfold, would be its prediction, and a refit without it is all
/// but singular (imucal's example session has a single −x pose at 1 − h = 4·10⁻⁶).
const LEVERAGE_MIN: f64 = 1e-3;

/// Cosine of 30°: a pose this close to a direction covers it.
const COVERS: f64 = 0.866_025_403_784_438_6;

/// τ_δ² (g⁴) at which Σ δ_j²/(sd2_j + τ²) = dof, or zero when the sum is at most dof at τ = 0.
pub fn paule_mandel(delta: &[f64], sd2: &[f64], dof: usize) -> f64 {
    let dof = dof as f64;
    let q = |t2: f64| -> f64 { delta.iter().zip(sd2).map(|(d, s)| d * d / (s + t2)).sum() };
    if q(0.0) <= dof {
        return 0.0;
    }
    // q falls monotonically in τ²: bracket the root, then bisect to rounding.
    let (mut lo, mut hi) = (0.0, delta.iter().map(|d| d * d).sum::<f64>() / dof);
    while q(hi) > dof {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if q(mid) > dof { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi)
}

/// 1σ of τ_δ² from its restricted-likelihood information, ½·(m − p)/m·Σ(sd2_j + τ²)⁻²: with
/// equal variances v it is v·√(2/(m − p)), the spread of a residual variance.
pub fn tau2_sd(sd2: &[f64], tau2: f64, p: usize) -> f64 {
    let m = sd2.len() as f64;
    let info: f64 = sd2.iter().map(|s| (s + tau2).powi(-2)).sum::<f64>() * (m - p as f64) / m;
    (2.0 / info).sqrt()
}

/// τ (g) and its 1σ from τ_δ² and its 1σ: τ = √τ_δ²/2, and the 1σ as the step to
/// √(τ_δ² + 1σ), which for a well-determined τ is the usual 1σ/(2τ_δ) and at τ = 0 the model
/// error the data cannot tell from none.
pub fn tau_g(tau2: f64, tau2_sd: f64) -> (f64, f64) {
    let tau = tau2.sqrt();
    (tau / 2.0, ((tau2 + tau2_sd).sqrt() - tau) / 2.0)
}

/// The leave-one-position-out prediction of each position's |Â_j| − 1 (g): δ_j/(1 − h_jj) with
/// h_jj the leverage of row j of the weighted Jacobian `jw` (whose (JᵀJ)⁻¹ is `inverse`), the
/// least-squares formula for a refit without position j. None for a position that alone
/// fixes a combination of the coefficients.
pub fn leave_one_out(jw: &DMatrix<f64>, inverse: &DMatrix<f64>, delta: &[f64]) -> Vec<Option<f64>> {
    (0..jw.nrows())
        .map(|j| {
            let row = jw.row(j);
            let h = (row * inverse * row.transpose())[(0, 0)];
            let kept = 1.0 - h;
            if !(kept > LEVERAGE_MIN) {
                return None;
            }
            let d = delta[j] / kept;
            (d > -1.0).then(|| (1.0 + d).sqrt() - 1.0)
        })
        .collect()
}

/// The axis directions (±x, ±y, ±z) that no calibrated position points within 30° of, each
/// with the 1σ (g) of |Â| − 1 that the calibration predicts for a pose there: the coefficients'
/// covariance `cov` (over `free`) carried through the Jacobian of δ at that pose.
pub fn uncovered_directions(
    c: &Coefficients,
    readings: &[Vector3<f64>],
    free: &[usize],
    cov: &DMatrix<f64>,
) -> Result<Vec<(String, f64)>> {
    let inv = Inverse::new(c)?;
    let ups: Vec<Vector3<f64>> = readings
        .iter()
        .map(|n| inv.apply(n).map(|a| a.normalize()))
        .collect::<std::result::Result<_, _>>()?;
    let mut out = Vec::new();
    for (axis, name) in ["x", "y", "z"].iter().enumerate() {
        for (sign, s) in [(1.0, '+'), (-1.0, '-')] {
            let mut d = Vector3::zeros();
            d[axis] = sign;
            if ups.iter().any(|u| u.dot(&d) >= COVERS) {
                continue;
            }
            // The reading of a pose there, calibrated back to d: δ's gradient at d.
            let a = inv.apply(&forward(c, &d))?;
            let row = gradient_row(c, &inv, &a).ok_or(crate::error::Error::Computation(
                "the model is singular at an uncovered direction".into(),
            ))?;
            let g = DMatrix::from_fn(1, free.len(), |_, col| row[free[col]]);
            let var = (&g * cov * g.transpose())[(0, 0)].max(0.0);
            out.push((format!("{s}{name}"), var.sqrt() / 2.0));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paule_mandel_brings_chi2_to_the_degrees_of_freedom() {
        let delta = [3.0, -2.0, 1.0, 4.0, -3.0];
        let sd2 = [1.0, 2.0, 1.0, 0.5, 1.0];
        let t2 = paule_mandel(&delta, &sd2, 3);
        let q: f64 = delta.iter().zip(&sd2).map(|(d, s)| d * d / (s + t2)).sum();
        assert!((q - 3.0).abs() < 1e-9, "{q}");
        // Residuals the noise explains: no model error.
        assert_eq!(paule_mandel(&[0.5, -0.5, 0.5], &[1.0; 3], 2), 0.0);
    }

    #[test]
    fn equal_variances_give_the_spread_of_a_variance() {
        let sd = tau2_sd(&[0.0; 12], 4.0, 4);
        assert!((sd - 4.0 * (2.0f64 / 8.0).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn the_leave_one_out_formula_of_a_line_matches_its_refits() {
        // y = a + b·x on five points, the middle one off the line.
        let x = [0.0, 1.0, 2.0, 3.0, 4.0];
        let y = [0.0, 1.0, 2.5, 3.0, 4.0];
        let j = DMatrix::from_fn(5, 2, |r, c| if c == 0 { 1.0 } else { x[r] });
        let inverse = (j.transpose() * &j).try_inverse().unwrap();
        let beta = &inverse * j.transpose() * nalgebra::DVector::from_column_slice(&y);
        let resid: Vec<f64> = (0..5)
            .map(|r| 1e-3 * (y[r] - beta[0] - beta[1] * x[r]))
            .collect();
        let loo = leave_one_out(&j, &inverse, &resid);
        for k in 0..5 {
            // Independent: the line through the other four, by the normal equations.
            let keep: Vec<usize> = (0..5).filter(|&r| r != k).collect();
            let jk = DMatrix::from_fn(4, 2, |r, c| if c == 0 { 1.0 } else { x[keep[r]] });
            let yk = nalgebra::DVector::from_iterator(4, keep.iter().map(|&r| y[r]));
            let bk = (jk.transpose() * &jk).try_inverse().unwrap() * jk.transpose() * yk;
            let d = 1e-3 * (y[k] - bk[0] - bk[1] * x[k]);
            let want = (1.0 + d).sqrt() - 1.0;
            assert!((loo[k].unwrap() - want).abs() < 1e-12, "{k}");
        }
    }
}
