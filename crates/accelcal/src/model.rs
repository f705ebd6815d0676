//! The static error model (the paper's eq. 15; docs/model.md) and its inverse.

use crate::coefficients::Coefficients;
use nalgebra::{Matrix3, Vector3};

/// Raw output N (sensor units) of a sensor with coefficients `c` under specific force `a` (g):
/// N_i = K_i·((E·A)_i + A0_i) + K2_i·A_i².
pub fn forward(c: &Coefficients, a: &Vector3<f64>) -> Vector3<f64> {
    c.linear_matrix() * a + c.k().component_mul(&c.a0()) + c.k2().component_mul(&a.map(|v| v * v))
}

/// Why a reading could not be calibrated.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum InverseError {
    /// M = diag(K)·E is singular or not finite: these coefficients cannot calibrate anything.
    #[error("the linear part diag(K)·E of the coefficients is singular or not finite")]
    Singular,
    /// The fixed-point/Newton iteration did not reach 1e-15 g in 8 steps.
    #[error("the inverse model did not converge for raw reading {0:?}")]
    NoConvergence([f64; 3]),
}

/// Steps the inverse may take before it gives up.
const MAX_STEPS: usize = 8;
/// Above this contraction factor estimate the plain fixed point is too slow; Newton is used.
/// The paper switches at 0.1, but a factor of 0.1 needs about 15 fixed-point steps to reach
/// 1e-15 g, more than the 8 allowed, so readings would fail to calibrate; at 0.01 the fixed point
/// needs at most 8 and Newton (quadratic) takes over above it.
const NEWTON_ABOVE: f64 = 0.01;
/// Convergence threshold on the change of Â between steps (g).
const TOLERANCE: f64 = 1e-15;

/// The inverse of one coefficient set, prepared once (M⁻¹ and the bias term) and applied to
/// many readings without allocation.
#[derive(Clone, Copy, Debug)]
pub struct Inverse {
    m: Matrix3<f64>,
    m_inv: Matrix3<f64>,
    bias: Vector3<f64>,
    k2: Vector3<f64>,
    /// M⁻¹·diag(K2), the quadratic term's share of each fixed-point step.
    m_inv_k2: Matrix3<f64>,
    /// ‖M⁻¹·diag(2·K2)‖∞: times |A|∞ it bounds the fixed point's contraction factor.
    contraction: f64,
    /// Fixed-point steps of [`Inverse::sum_squared_residuals`].
    batch_steps: usize,
    newton: bool,
}

impl Inverse {
    /// Prepares the inverse of `c`.
    pub fn new(c: &Coefficients) -> Result<Self, InverseError> {
        let m = c.linear_matrix();
        let m_inv = m.try_inverse().ok_or(InverseError::Singular)?;
        if !m_inv.iter().all(|v| v.is_finite()) || !c.is_finite() {
            return Err(InverseError::Singular);
        }
        let k = c.k();
        let k2 = c.k2();
        let ratio = (0..3).map(|i| (k2[i] / k[i]).abs()).fold(0.0_f64, f64::max);
        let m_inv_k2 = m_inv * Matrix3::from_diagonal(&k2);
        let contraction = 2.0
            * m_inv_k2
                .row_iter()
                .map(|r| r.abs().sum())
                .fold(0.0_f64, f64::max);
        // Steps k ≥ 2 with ρᵏ·ρ ≤ tol/2 at |A| = 2 (ρ = 2c): the change after step k is then
        // small enough for apply's test; the first change is ≤ ρ·|A| ≤ 2ρ.
        let rho = 2.0 * contraction;
        let mut batch_steps = 2;
        while batch_steps < MAX_STEPS && rho.powi(batch_steps as i32 + 1) * 2.0 > 0.5 * TOLERANCE {
            batch_steps += 1;
        }
        Ok(Inverse {
            m,
            m_inv,
            bias: k.component_mul(&c.a0()),
            k2,
            m_inv_k2,
            contraction,
            batch_steps,
            newton: 2.0 * ratio > NEWTON_ABOVE,
        })
    }

    /// M = diag(K)·E.
    pub fn linear_matrix(&self) -> &Matrix3<f64> {
        &self.m
    }

    /// ∂F/∂A at `a`: M + 2·diag(K2⊙A), the Jacobian of the forward model.
    pub fn jacobian_at(&self, a: &Vector3<f64>) -> Matrix3<f64> {
        self.m + Matrix3::from_diagonal(&(2.0 * self.k2.component_mul(a)))
    }

    /// Specific force Â (g) that produces the raw reading `n`.
    pub fn apply(&self, n: &Vector3<f64>) -> Result<Vector3<f64>, InverseError> {
        let linear = n - self.bias;
        let a_lin = self.m_inv * linear;
        if self.contraction == 0.0 {
            // No quadratic term: the linear solve is exact.
            return Ok(a_lin);
        }
        if self.newton {
            return self.apply_newton(n, &linear, a_lin);
        }
        // A ← M⁻¹·(N − K⊙A0) − M⁻¹·diag(K2)·A², with the second product precomputed. Written
        // on plain floats: this loop is the hot path of every swarm evaluation.
        let p = &self.m_inv_k2;
        let (lx, ly, lz) = (a_lin.x, a_lin.y, a_lin.z);
        let step = |x: f64, y: f64, z: f64| {
            let (x2, y2, z2) = (x * x, y * y, z * z);
            (
                lx - (p.m11 * x2 + p.m12 * y2 + p.m13 * z2),
                ly - (p.m21 * x2 + p.m22 * y2 + p.m23 * z2),
                lz - (p.m31 * x2 + p.m32 * y2 + p.m33 * z2),
            )
        };
        // Two steps always: for any real sensor (ρ ≈ 1e-6) they reach 1e-15 g, and checking
        // only after the second keeps the loop short.
        let (mut x, mut y, mut z) = step(lx, ly, lz);
        for _ in 1..MAX_STEPS {
            let (nx, ny, nz) = step(x, y, z);
            let change = (nx - x).abs().max((ny - y).abs()).max((nz - z).abs());
            (x, y, z) = (nx, ny, nz);
            let scale = x.abs().max(y.abs()).max(z.abs()).max(1.0);
            // With contraction factor ρ ≤ ‖M⁻¹·diag(2K2)‖∞·|A|∞ (≈ 5e-7 for Table 2) the error
            // left after a step is at most ρ/(1 − ρ)·change.
            let rho = self.contraction * scale;
            if change <= TOLERANCE * scale || (rho < 0.5 && change * rho <= 0.5 * TOLERANCE * scale)
            {
                return Ok(Vector3::new(x, y, z));
            }
            if !change.is_finite() {
                break;
            }
        }
        Err(InverseError::NoConvergence([n.x, n.y, n.z]))
    }

    /// Σ_j (|Â_j|² − 1)² over `readings` without a branch per reading, so that readings
    /// overlap in the pipeline: every reading takes the same number of fixed-point steps
    /// (enough for the contraction bound to promise 1e-15 g at |A| ≤ 2, two for a real
    /// sensor, when the result equals [`Inverse::apply`]'s bit for bit), and `apply`'s
    /// step-size test is made once for all readings at the end. None when that test fails
    /// (strong nonlinearity, huge readings, non-finite values): the caller then takes
    /// `apply`'s path.
    pub fn sum_squared_residuals(&self, readings: &[Vector3<f64>]) -> Option<f64> {
        if self.newton {
            return None;
        }
        let steps = self.batch_steps;
        let m = &self.m_inv;
        let p = &self.m_inv_k2;
        let (mut sum, mut max_change, mut max_abs) = (0.0_f64, 0.0_f64, 0.0_f64);
        for n in readings {
            let (lx, ly, lz) = (n.x - self.bias.x, n.y - self.bias.y, n.z - self.bias.z);
            let x0 = m.m11 * lx + m.m12 * ly + m.m13 * lz;
            let y0 = m.m21 * lx + m.m22 * ly + m.m23 * lz;
            let z0 = m.m31 * lx + m.m32 * ly + m.m33 * lz;
            let step = |(x, y, z): (f64, f64, f64)| {
                let (x2, y2, z2) = (x * x, y * y, z * z);
                (
                    x0 - (p.m11 * x2 + p.m12 * y2 + p.m13 * z2),
                    y0 - (p.m21 * x2 + p.m22 * y2 + p.m23 * z2),
                    z0 - (p.m31 * x2 + p.m32 * y2 + p.m33 * z2),
                )
            };
            let mut previous = step((x0, y0, z0));
            let mut a = step(previous);
            for _ in 2..steps {
                previous = a;
                a = step(a);
            }
            let (x, y, z) = a;
            let change = (x - previous.0)
                .abs()
                .max((y - previous.1).abs())
                .max((z - previous.2).abs());
            max_change = max_change.max(change);
            max_abs = max_abs.max(x.abs()).max(y.abs()).max(z.abs());
            let d = x * x + y * y + z * z - 1.0;
            sum += d * d;
        }
        // `apply` stops when change·ρ ≤ ½·tol·scale with ρ = c·scale < ½; the scale cancels,
        // so one test on the largest change covers every reading.
        let rho = self.contraction * max_abs.max(1.0);
        let converged = rho < 0.5 && max_change * self.contraction <= 0.5 * TOLERANCE;
        (converged && sum.is_finite()).then_some(sum)
    }

    /// Newton steps with Jacobian M + 2·diag(K2⊙A), for strong nonlinearity (docs/model.md, the
    /// inverse).
    #[cold]
    fn apply_newton(
        &self,
        n: &Vector3<f64>,
        linear: &Vector3<f64>,
        mut a: Vector3<f64>,
    ) -> Result<Vector3<f64>, InverseError> {
        for _ in 0..MAX_STEPS {
            let f = self.m * a + self.k2.component_mul(&a.component_mul(&a)) - linear;
            let Some(j_inv) = self.jacobian_at(&a).try_inverse() else {
                break;
            };
            let next = a - j_inv * f;
            let change = (next - a).amax();
            a = next;
            if change <= TOLERANCE * a.amax().max(1.0) {
                return Ok(a);
            }
            if !change.is_finite() {
                break;
            }
        }
        Err(InverseError::NoConvergence([n.x, n.y, n.z]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coefficients::TABLE2;

    #[test]
    fn inverse_undoes_forward_to_1e14_g() {
        for a in [
            Vector3::new(0.0, 0.0, 1.0),
            Vector3::new(0.6, -0.48, 0.64),
            Vector3::new(-1.0, 0.0, 0.0),
            Vector3::new(2.5, -3.0, 1.5),
        ] {
            let n = forward(&TABLE2, &a);
            let back = Inverse::new(&TABLE2).unwrap().apply(&n).unwrap();
            assert!((back - a).amax() < 1e-14, "{a:?} -> {back:?}");
        }
    }

    #[test]
    fn strong_nonlinearity_switches_to_newton_and_still_inverts() {
        let mut c = TABLE2;
        c.0[12] = 200.0; // K2x/Kx ≈ 0.28: the plain fixed point would crawl or diverge
        let inv = Inverse::new(&c).unwrap();
        assert!(inv.newton);
        let a = Vector3::new(0.7, 0.1, -0.7);
        let back = inv.apply(&forward(&c, &a)).unwrap();
        assert!((back - a).amax() < 1e-13);
    }

    #[test]
    fn the_batch_sum_equals_the_sum_over_apply() {
        let readings: Vec<_> = crate::schedule::paper24()
            .iter()
            .map(|a| forward(&TABLE2, &(a * 1.001)))
            .collect();
        let inv = Inverse::new(&TABLE2).unwrap();
        let by_apply: f64 = readings
            .iter()
            .map(|n| (inv.apply(n).unwrap().norm_squared() - 1.0).powi(2))
            .sum();
        assert_eq!(inv.sum_squared_residuals(&readings), Some(by_apply));
        let mut strong = TABLE2;
        strong.0[12] = 200.0;
        assert_eq!(
            Inverse::new(&strong)
                .unwrap()
                .sum_squared_residuals(&readings),
            None
        );
    }

    #[test]
    fn moderate_nonlinearity_still_inverts_within_eight_steps() {
        // 2·K2/K = 0.03: the fixed point would need ~10 steps; Newton takes it.
        let mut c = TABLE2;
        c.0[12] = 0.015 * TABLE2.0[0];
        let inv = Inverse::new(&c).unwrap();
        let a = Vector3::new(0.9, -0.3, 0.3);
        assert!((inv.apply(&forward(&c, &a)).unwrap() - a).amax() < 1e-14);
    }

    #[test]
    fn singular_coefficients_are_an_error_not_nan() {
        let mut c = TABLE2;
        c.0[1] = 0.0;
        assert_eq!(Inverse::new(&c).unwrap_err(), InverseError::Singular);
        c = TABLE2;
        c.0[12] = f64::NAN;
        assert!(Inverse::new(&c).is_err());
    }

    #[test]
    fn a_reading_with_no_real_inverse_is_an_error() {
        // With K2x = -K/2 the x-axis output peaks at A = 1 g; a larger reading has no solution.
        let mut c = Coefficients::ideal(1.0);
        c.0[12] = -0.5;
        let inv = Inverse::new(&c).unwrap();
        assert!(inv.apply(&Vector3::new(5.0, 0.0, 0.0)).is_err());
    }
}
