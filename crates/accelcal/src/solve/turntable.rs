//! The conventional turntable calibration (the paper's "conventional calibration"):
//! with known orientations every axis is linear in its unknowns and is solved by least squares.

use super::check_finite;
use crate::coefficients::{A0, COUNT, Coefficients, E_CELLS, K, K2, Model};
use crate::error::{Error, Result};
use crate::positions::Positions;
use nalgebra::{DMatrix, DVector};

/// A turntable fit: the coefficients and their 1σ.
#[derive(Clone, Debug)]
pub struct TurntableFit {
    /// All 15 coefficients in the turntable frame (K2 = 0 for linear12).
    pub coefficients: Coefficients,
    /// 1σ of each estimated coefficient, to first order (None for fixed ones).
    pub std: [Option<f64>; COUNT],
    /// Residual RMS per axis (output units).
    pub residual_rms: [f64; 3],
}

/// Below this ratio of |R_kk| to the largest, the orientations do not separate the unknowns.
const SPREAD_RATIO: f64 = 1e-8;

/// Solves axis by axis, e.g. for x: N_x = Kx·A_x + (Kx·Exz)·A_y + (Kx·Exy)·A_z + Kx·A0x +
/// K2x·A_x², so β = (Kx·E_x·, Kx·A0x, K2x) by QR, then K_x is divided out.
/// `model` is paper15 (five unknowns per axis), linear12 (four, K2 = 0) or scale-bias (two:
/// K and A0, E = identity, K2 = 0).
pub fn fit(positions: &Positions, model: Model) -> Result<TurntableFit> {
    let (quadratic, cross) = match model {
        Model::Paper15 => (true, true),
        Model::Linear12 => (false, true),
        Model::ScaleBias => (false, false),
        other => {
            return Err(Error::Data(format!(
                "the turntable method fits paper15, linear12 or scale-bias, not {other}"
            )));
        }
    };
    let known = positions.known().ok_or_else(|| {
        Error::Data(
            "the turntable method needs the known orientation (ux, uy, uz) of every position"
                .into(),
        )
    })?;
    // Regressors per axis: the known orientation's components (all three, or only the axis's
    // own without cross-axis terms), 1 for the bias, and the axis's square for K2.
    let unknowns = if cross { 4 } else { 2 } + usize::from(quadratic);
    let m = known.len();
    if m < unknowns + 1 {
        return Err(Error::Data(format!(
            "{m} known orientations are too few for the turntable method: it needs at least {} \
             well-spread ones",
            unknowns + 1
        )));
    }
    let mut c = Coefficients([0.0; COUNT]);
    let mut std = [None; COUNT];
    let mut residual_rms = [0.0; 3];
    for axis in 0..3 {
        // What each column of the regression is: Some(c) a component of the orientation, None
        // the bias; the quadratic column comes last.
        let components: Vec<Option<usize>> = if cross {
            vec![Some(0), Some(1), Some(2), None]
        } else {
            vec![Some(axis), None]
        };
        let x = DMatrix::from_fn(m, unknowns, |j, col| match components.get(col) {
            Some(Some(c)) => known[j][*c],
            Some(None) => 1.0,
            None => known[j][axis] * known[j][axis],
        });
        let y = DVector::from_fn(m, |j, _| positions.items[j].n[axis]);
        let qr = x.clone().qr();
        let r = qr.r();
        let diag_max = r.diagonal().amax();
        if r.diagonal()
            .iter()
            .any(|d| d.abs() <= SPREAD_RATIO * diag_max)
        {
            return Err(Error::Data(format!(
                "the known orientations do not separate the {} unknowns of the {} axis: \
                 they need to point along and against every axis",
                unknowns,
                ["x", "y", "z"][axis]
            )));
        }
        let qty = qr.q().transpose() * &y;
        let beta = r.solve_upper_triangular(&qty).ok_or_else(|| {
            Error::Computation(
                "the orientations do not separate the unknowns (singular regression)".into(),
            )
        })?;
        let resid = &y - &x * &beta;
        let dof = m - unknowns;
        let s2 = if dof > 0 {
            resid.norm_squared() / dof as f64
        } else {
            f64::NAN
        };
        residual_rms[axis] = (resid.norm_squared() / m as f64).sqrt();
        let r_inv = r.try_inverse().ok_or_else(|| {
            Error::Computation(
                "the orientations do not separate the unknowns (singular regression)".into(),
            )
        })?;
        let cov_diag = (&r_inv * r_inv.transpose()).diagonal() * s2;

        let col_of = |what: Option<usize>| components.iter().position(|c| *c == what);
        let (k_col, b_col) = (col_of(Some(axis)).unwrap_or(0), col_of(None).unwrap_or(1));
        let k = beta[k_col];
        c.0[K + axis] = k;
        c.0[A0 + axis] = beta[b_col] / k;
        std[K + axis] = finite(cov_diag[k_col].sqrt());
        std[A0 + axis] = finite(cov_diag[b_col].sqrt() / k.abs());
        for (e, &(row, col)) in E_CELLS.iter().enumerate() {
            if let (true, Some(at)) = (row == axis, col_of(Some(col))) {
                c.0[6 + e] = beta[at] / k;
                std[6 + e] = finite(cov_diag[at].sqrt() / k.abs());
            }
        }
        if quadratic {
            c.0[K2 + axis] = beta[unknowns - 1];
            std[K2 + axis] = finite(cov_diag[unknowns - 1].sqrt());
        }
    }
    check_finite(&c, "the turntable method")?;
    Ok(TurntableFit {
        coefficients: c,
        std,
        residual_rms,
    })
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}
