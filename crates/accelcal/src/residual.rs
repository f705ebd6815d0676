//! The gravity-norm residuals δ_j = |Â_j|² − 1, the indicator σ (docs/model.md, The residual), and
//! the analytic Jacobian of δ with respect to the coefficients.
//!
//! The Jacobian follows from the implicit function theorem: Â solves F(Â, θ) = 0 with
//! F = K⊙(E·A + A0) + K2⊙A² − N, so ∂Â/∂θ = −J_A⁻¹·∂F/∂θ with J_A = M + 2·diag(K2⊙Â), and
//! ∂δ/∂θ = 2·Âᵀ·∂Â/∂θ = −2·wᵀ·∂F/∂θ with w = J_A⁻ᵀ·Â. Every ∂F/∂θ_k touches one row of F only,
//! so a Jacobian row costs one 3×3 solve.

use crate::coefficients::{A0, COUNT, Coefficients, E, E_CELLS, K, K2};
use crate::model::{Inverse, InverseError};
use nalgebra::{DMatrix, Vector3};

/// σ = sqrt(Σ δ_j² / (m − 1)) of raw readings `readings` calibrated with `c` (g²). Allocates
/// nothing. Needs m ≥ 2.
pub fn sigma(c: &Coefficients, readings: &[Vector3<f64>]) -> Result<f64, InverseError> {
    let inv = Inverse::new(c)?;
    let sum = match inv.sum_squared_residuals(readings) {
        Some(sum) => sum,
        None => {
            let mut sum = 0.0;
            for n in readings {
                let d = inv.apply(n)?.norm_squared() - 1.0;
                sum += d * d;
            }
            sum
        }
    };
    Ok((sum / (readings.len() as f64 - 1.0)).sqrt())
}

/// σ as an optimizer objective: an uncalibratable coefficient set is the worst value, +∞.
pub fn sigma_objective(c: &Coefficients, readings: &[Vector3<f64>]) -> f64 {
    sigma(c, readings).unwrap_or(f64::INFINITY)
}

/// Writes δ_j for every reading into `out` (same length as `readings`).
pub fn deltas(
    c: &Coefficients,
    readings: &[Vector3<f64>],
    out: &mut [f64],
) -> Result<(), InverseError> {
    let inv = Inverse::new(c)?;
    for (n, d) in readings.iter().zip(out.iter_mut()) {
        *d = inv.apply(n)?.norm_squared() - 1.0;
    }
    Ok(())
}

/// w = J_A⁻ᵀ·Â at a calibrated reading: the sensitivity of δ to the model equations.
fn sensitivity(inv: &Inverse, a: &Vector3<f64>) -> Option<Vector3<f64>> {
    inv.jacobian_at(a)
        .try_inverse()
        .map(|j_inv| j_inv.transpose() * a)
}

/// ∂δ/∂θ_k for every canonical coefficient k at one calibrated reading `a` (g).
pub fn gradient_row(c: &Coefficients, inv: &Inverse, a: &Vector3<f64>) -> Option<[f64; COUNT]> {
    let w = sensitivity(inv, a)?;
    let ea = c.e_matrix() * a;
    let k = c.k();
    let a0 = c.a0();
    let mut row = [0.0; COUNT];
    for i in 0..3 {
        row[K + i] = -2.0 * w[i] * (ea[i] + a0[i]);
        row[A0 + i] = -2.0 * w[i] * k[i];
        row[K2 + i] = -2.0 * w[i] * a[i] * a[i];
    }
    for (j, &(r, col)) in E_CELLS.iter().enumerate() {
        row[E + j] = -2.0 * w[r] * k[r] * a[col];
    }
    Some(row)
}

/// ∂δ_j/∂N_j: how the noise of a raw reading reaches its residual (2·wᵀ).
pub fn noise_gain(inv: &Inverse, a: &Vector3<f64>) -> Option<Vector3<f64>> {
    sensitivity(inv, a).map(|w| 2.0 * w)
}

/// The m × p Jacobian ∂δ/∂θ over the coefficients `free` (canonical indices).
pub fn jacobian(
    c: &Coefficients,
    readings: &[Vector3<f64>],
    free: &[usize],
) -> Result<DMatrix<f64>, InverseError> {
    let inv = Inverse::new(c)?;
    let mut j = DMatrix::zeros(readings.len(), free.len());
    for (r, n) in readings.iter().enumerate() {
        let a = inv.apply(n)?;
        let row = gradient_row(c, &inv, &a).ok_or(InverseError::Singular)?;
        for (col, &k) in free.iter().enumerate() {
            j[(r, col)] = row[k];
        }
    }
    Ok(j)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coefficients::TABLE2;
    use crate::model::forward;
    use crate::schedule::paper24;

    fn readings(c: &Coefficients, scale: f64) -> Vec<Vector3<f64>> {
        // Off the unit sphere, so that δ ≠ 0 and the derivatives are not degenerate.
        paper24().iter().map(|a| forward(c, &(a * scale))).collect()
    }

    #[test]
    fn sigma_is_zero_for_the_truth_and_grows_with_a_scale_error() {
        let n = readings(&TABLE2, 1.0);
        assert!(sigma(&TABLE2, &n).unwrap() < 1e-14);
        let mut wrong = TABLE2;
        wrong.0[0] *= 1.0 + 1e-4; // Kx 100 ppm high: δ = (1/(1+1e-4))² − 1 on the 8 x-positions
        let expected_delta: f64 = 1.0 / (1.0 + 1e-4f64).powi(2) - 1.0;
        // Ax² takes 1 (4×), 0.5 (8×) and 0 over paper24; δ ≈ expected·Ax² to first order.
        let sum_sq = expected_delta.powi(2) * (4.0 + 8.0 * 0.25);
        let s = sigma(&wrong, &n).unwrap();
        assert!((s / (sum_sq / 23.0).sqrt() - 1.0).abs() < 1e-3, "{s}");
    }

    #[test]
    fn analytic_jacobian_matches_central_differences() {
        let n = readings(&TABLE2, 1.01);
        let free: Vec<usize> = (0..COUNT).collect();
        let j = jacobian(&TABLE2, &n, &free).unwrap();
        let mut d_plus = vec![0.0; n.len()];
        let mut d_minus = vec![0.0; n.len()];
        for k in 0..COUNT {
            // Steps that move Â by about 1e-7 g: small for truncation (O(h²)), large against
            // the 1e-16 rounding of δ.
            let h = match k {
                0..3 | 12..15 => 1e-4,
                _ => 1e-7,
            };
            let (mut p, mut m) = (TABLE2, TABLE2);
            p.0[k] += h;
            m.0[k] -= h;
            deltas(&p, &n, &mut d_plus).unwrap();
            deltas(&m, &n, &mut d_minus).unwrap();
            for r in 0..n.len() {
                let fd = (d_plus[r] - d_minus[r]) / (2.0 * h);
                let scale = j.column(k).amax();
                assert!(
                    (fd - j[(r, k)]).abs() <= 1e-6 * scale,
                    "coefficient {k} row {r}: fd {fd} analytic {}",
                    j[(r, k)]
                );
            }
        }
    }

    #[test]
    fn noise_gain_matches_a_perturbed_reading() {
        let n = readings(&TABLE2, 1.02);
        let inv = Inverse::new(&TABLE2).unwrap();
        let a = inv.apply(&n[5]).unwrap();
        let gain = noise_gain(&inv, &a).unwrap();
        for axis in 0..3 {
            let mut p = n[5];
            p[axis] += 1e-3;
            let dp = inv.apply(&p).unwrap().norm_squared();
            p[axis] -= 2e-3;
            let dm = inv.apply(&p).unwrap().norm_squared();
            assert!(((dp - dm) / 2e-3 - gain[axis]).abs() < 1e-9);
        }
    }
}
