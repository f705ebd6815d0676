//! The search space: box bounds, per-dimension parameters, and the elementary random moves
//! that all three algorithms are built from.
//!
//! Every random number comes from [`u01`], drawn dimension by dimension, so a move's draws
//! are fully determined by the order of the calls (docs/swarms.md, Randomness).

use crate::error::AfsaError;
use rand::RngCore;

/// A box `[lo, hi]` (per dimension, inclusive). Infinite limits are allowed.
#[derive(Debug, Clone, PartialEq)]
pub struct Bounds {
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl Bounds {
    /// Builds a box; fails when the lengths differ, a limit is NaN, or lo > hi.
    pub fn new(lo: Vec<f64>, hi: Vec<f64>) -> Result<Self, AfsaError> {
        if lo.len() != hi.len() {
            return Err(AfsaError::DimensionMismatch {
                name: "bounds (hi)",
                expected: lo.len(),
                got: hi.len(),
            });
        }
        for (index, (&l, &h)) in lo.iter().zip(&hi).enumerate() {
            // NaN on either side is rejected too.
            if l.is_nan() || h.is_nan() || l > h {
                return Err(AfsaError::Bounds {
                    index,
                    lo: l,
                    hi: h,
                });
            }
        }
        Ok(Bounds { lo, hi })
    }

    /// Lower limits.
    pub fn lo(&self) -> &[f64] {
        &self.lo
    }

    /// Upper limits.
    pub fn hi(&self) -> &[f64] {
        &self.hi
    }

    /// Number of dimensions.
    pub fn dim(&self) -> usize {
        self.lo.len()
    }

    /// Clamps `x` into the box in place.
    pub fn clamp(&self, x: &mut [f64]) {
        for ((v, &l), &h) in x.iter_mut().zip(&self.lo).zip(&self.hi) {
            // max/min rather than f64::clamp: clamp panics on NaN limits, and a NaN
            // coordinate (from an infinite Visual) must land inside the box too.
            *v = v.max(l).min(h);
        }
    }
}

/// Clamps into optional bounds.
pub(crate) fn clamp(bounds: Option<&Bounds>, x: &mut [f64]) {
    if let Some(b) = bounds {
        b.clamp(x);
    }
}

/// Expands a per-dimension parameter given as one value (broadcast) or D values, and checks
/// that every component is finite and positive.
pub(crate) fn per_dimension(
    name: &'static str,
    values: &[f64],
    dim: usize,
) -> Result<Vec<f64>, AfsaError> {
    let full = match values.len() {
        1 => vec![values[0]; dim],
        n if n == dim => values.to_vec(),
        got => {
            return Err(AfsaError::DimensionMismatch {
                name,
                expected: dim,
                got,
            });
        }
    };
    for (index, &value) in full.iter().enumerate() {
        if !(value.is_finite() && value > 0.0) {
            return Err(AfsaError::NonPositive { name, index, value });
        }
    }
    Ok(full)
}

/// U(0, 1): 53 random bits of one `u64`, so that tests can script exact values.
#[inline]
pub(crate) fn u01<R: RngCore + ?Sized>(rng: &mut R) -> f64 {
    const SCALE: f64 = 1.0 / (1u64 << 53) as f64;
    (rng.next_u64() >> 11) as f64 * SCALE
}

/// U(−1, 1) from one [`u01`] draw.
#[inline]
pub(crate) fn u_sym<R: RngCore + ?Sized>(rng: &mut R) -> f64 {
    2.0 * u01(rng) - 1.0
}

/// `out = base + scale ⊙ U(−1, 1)^D` (eqs. 1, 6, 11; the initial swarm).
pub(crate) fn jitter<R: RngCore + ?Sized>(
    rng: &mut R,
    base: &[f64],
    scale: &[f64],
    out: &mut [f64],
) {
    for ((o, &b), &s) in out.iter_mut().zip(base).zip(scale) {
        *o = b + s * u_sym(rng);
    }
}

/// How the random fraction of a directed move is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Fraction {
    /// One U(0, 1) for the whole move (SAFSA eqs. 2, 4, 5).
    Scalar,
    /// One U(0, 1) per dimension (NAFSA eqs. 12, 13).
    PerDimension,
}

/// `out = base + (target − base)/|target − base| ⊙ scale ⊙ u`.
///
/// Returns false, drawing nothing, when the direction is undefined (target = base, or a
/// non-finite distance); the caller then treats the move as not existing.
pub(crate) fn toward<R: RngCore + ?Sized>(
    rng: &mut R,
    base: &[f64],
    target: &[f64],
    scale: &[f64],
    fraction: Fraction,
    out: &mut [f64],
) -> bool {
    let norm = base
        .iter()
        .zip(target)
        .map(|(&b, &t)| (t - b) * (t - b))
        .sum::<f64>()
        .sqrt();
    if !(norm > 0.0 && norm.is_finite()) {
        return false;
    }
    let inv = 1.0 / norm;
    let shared = match fraction {
        Fraction::Scalar => u01(rng),
        Fraction::PerDimension => 0.0,
    };
    for (((o, &b), &t), &s) in out.iter_mut().zip(base).zip(target).zip(scale) {
        let u = match fraction {
            Fraction::Scalar => shared,
            Fraction::PerDimension => u01(rng),
        };
        *o = b + (t - b) * inv * s * u;
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::Scripted;

    #[test]
    fn bounds_reject_reversed_and_nan() {
        assert!(matches!(
            Bounds::new(vec![0.0, 2.0], vec![1.0, 1.0]),
            Err(AfsaError::Bounds { index: 1, .. })
        ));
        assert!(Bounds::new(vec![f64::NAN], vec![1.0]).is_err());
        assert!(Bounds::new(vec![0.0], vec![1.0, 2.0]).is_err());
        let b = Bounds::new(vec![-1.0, f64::NEG_INFINITY], vec![1.0, 0.0]).unwrap();
        let mut x = [5.0, 3.0];
        b.clamp(&mut x);
        assert_eq!(x, [1.0, 0.0]);
    }

    #[test]
    fn per_dimension_broadcasts_and_checks() {
        assert_eq!(per_dimension("visual", &[2.0], 3).unwrap(), vec![2.0; 3]);
        assert!(per_dimension("visual", &[1.0, 2.0], 3).is_err());
        assert!(matches!(
            per_dimension("visual", &[1.0, 0.0], 2),
            Err(AfsaError::NonPositive { index: 1, .. })
        ));
        assert!(per_dimension("visual", &[f64::INFINITY], 1).is_err());
    }

    #[test]
    fn u01_maps_the_top_53_bits() {
        let mut rng = Scripted::new(&[0.5, 0.25, 0.0]);
        assert_eq!(u01(&mut rng), 0.5);
        assert_eq!(u_sym(&mut rng), -0.5);
        assert_eq!(u01(&mut rng), 0.0);
    }

    #[test]
    fn toward_scalar_and_per_dimension() {
        // Direction (3, 4)/5; scale (1, 2).
        let mut rng = Scripted::new(&[0.5]);
        let mut out = [0.0; 2];
        assert!(toward(
            &mut rng,
            &[0.0, 0.0],
            &[3.0, 4.0],
            &[1.0, 2.0],
            Fraction::Scalar,
            &mut out
        ));
        // (3/5)·1·0.5 and (4/5)·2·0.5, up to rounding of the division by the norm.
        approx::assert_abs_diff_eq!(out[..], [0.3, 0.8][..], epsilon = 1e-15);
        let mut rng = Scripted::new(&[0.5, 0.25]);
        assert!(toward(
            &mut rng,
            &[1.0, 1.0],
            &[4.0, 5.0],
            &[1.0, 2.0],
            Fraction::PerDimension,
            &mut out
        ));
        approx::assert_abs_diff_eq!(out[..], [1.3, 1.4][..], epsilon = 1e-15);
        // No direction: nothing drawn, no move.
        assert!(!toward(
            &mut rng,
            &[1.0, 1.0],
            &[1.0, 1.0],
            &[1.0, 1.0],
            Fraction::Scalar,
            &mut out
        ));
    }
}
