//! The turn check out of sample (issue 28): each turn's direction error predicted by the fit
//! made without it, and the choice of bias model by that error.
//!
//! The refits need no new pass over the samples: at the solution the fit is linearized
//! ([`super::fit::Linearization`]), and removing one turn's two rows from the normal equations
//! moves the nine parameters by one Gauss–Newton step, exact to second order in that move (a
//! fraction of the coefficients' 1σ). A change of bias model moves each turn's residuals by its
//! ∂r/∂b times the change of the bias at its two rests, to first order, as visual-inertial
//! odometry corrects a preintegrated rotation for a new bias estimate.

use super::bias::BiasTrack;
use super::fit::Linearization;
use nalgebra::{DMatrix, DVector, SMatrix, SVector};

/// x solving A·x = b for a symmetric 9 × 9 A (Cholesky; the SVD's least-norm solution when A
/// is singular, which happens when one turn alone fixes a coefficient).
fn solve9(a: SMatrix<f64, 9, 9>, b: SVector<f64, 9>) -> SVector<f64, 9> {
    match a.cholesky() {
        Some(ch) => ch.solve(&b),
        None => a
            .svd(true, true)
            .solve(&b, 1e-14)
            .unwrap_or_else(|_| SVector::zeros()),
    }
}

/// Each pair's direction error (deg) predicted by the fit without it, from the weighted
/// residuals `r` and Jacobian `jac` (two rows per pair) and the pairs' weights.
pub fn leave_one_out(r: &DVector<f64>, jac: &DMatrix<f64>, weights: &[f64]) -> Vec<f64> {
    let j: SMatrix<f64, 9, 9> = {
        let a = jac.transpose() * jac;
        SMatrix::from_iterator(a.iter().copied())
    };
    let g: SVector<f64, 9> = SVector::from_iterator((jac.transpose() * r).iter().copied());
    weights
        .iter()
        .enumerate()
        .map(|(p, w)| {
            let jp = jac.rows(2 * p, 2).into_owned();
            let rp = r.rows(2 * p, 2).into_owned();
            let jtj = jp.transpose() * &jp;
            let a = j - SMatrix::<f64, 9, 9>::from_iterator(jtj.iter().copied());
            let gi = g - SVector::<f64, 9>::from_iterator((jp.transpose() * &rp).iter().copied());
            let delta = -solve9(a, gi);
            let pred = &rp + &jp * DVector::from_iterator(9, delta.iter().copied());
            // Weighted tangent components back to rad; small angles: |sin| = angle.
            (pred.norm() / w).min(1.0).asin().to_degrees()
        })
        .collect()
}

/// The fit's residuals and Jacobian moved to the bias model `to` from the model `from` it was
/// linearized with, to first order, and weighted by `weights` (the new model's).
pub fn shifted(
    lin: &Linearization,
    from: &BiasTrack,
    to: &BiasTrack,
    turns_from: &[usize],
    weights: &[f64],
) -> (DVector<f64>, DMatrix<f64>) {
    let mut r = lin.r.clone();
    let mut jac = lin.jac.clone();
    for (p, &j) in turns_from.iter().enumerate() {
        let change = [to.bias[j] - from.bias[j], to.bias[j + 1] - from.bias[j + 1]];
        let ratio = weights[p] / lin.weights[p];
        for row in 0..2 {
            let k = 2 * p + row;
            let moved: f64 = (0..2).map(|e| lin.dr_db[p][row][e].dot(&change[e])).sum();
            r[k] = (r[k] / lin.weights[p] + moved) * weights[p];
            for q in 0..9 {
                jac[(k, q)] *= ratio;
            }
        }
    }
    (r, jac)
}

/// The RMS of `v`.
pub fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On a linear problem the one-step refit is exact: against refitting without each pair
    /// by least squares written out here.
    #[test]
    fn leave_one_out_matches_refits_on_a_linear_problem() {
        let pairs = 8;
        let jac = DMatrix::from_fn(2 * pairs, 9, |i, k| {
            ((i * 7 + k * 3) as f64 * 0.37).sin() + if i / 2 == k { 2.0 } else { 0.0 }
        });
        let y = DVector::from_fn(2 * pairs, |i, _| (i as f64 * 1.3).cos() * 1e-3);
        let weights: Vec<f64> = (0..pairs).map(|p| 1.0 + p as f64 * 0.1).collect();
        // r at the full least-squares solution of jac·x ≈ y, as the fit would hand it over.
        let x = (jac.transpose() * &jac).try_inverse().unwrap() * jac.transpose() * &y;
        let r = &jac * &x - &y;
        let got = leave_one_out(&r, &jac, &weights);
        for p in 0..pairs {
            let keep: Vec<usize> = (0..2 * pairs).filter(|i| i / 2 != p).collect();
            let jk = jac.select_rows(&keep);
            let yk = y.select_rows(&keep);
            let xk = (jk.transpose() * &jk).try_inverse().unwrap() * jk.transpose() * yk;
            let pred = jac.rows(2 * p, 2) * xk - y.rows(2 * p, 2);
            let want = (pred.norm() / weights[p]).min(1.0).asin().to_degrees();
            assert!(
                (got[p] - want).abs() < 1e-9 * want.max(1e-12),
                "{p}: {} vs {want}",
                got[p]
            );
        }
    }
}
