//! Solvers: Levenberg–Marquardt on the gravity norm, and the conventional turntable
//! calibration when orientations are known.

pub mod accuracy;
pub mod lm;
pub mod turntable;

use crate::coefficients::{A0, COUNT, Coefficients, K, Model};
use crate::error::{Error, Result};
use crate::model::Inverse;
use nalgebra::Vector3;

/// The data-derived start (never the truth): per axis K_i = (max − min)/2 and
/// A0_i = (max + min)/(2·K_i), from the ±1 g extremes; E = 0. The quadratic terms (and any
/// other coefficient the start does not set) come from `base`, normally zero.
pub fn data_start(readings: &[Vector3<f64>], base: &Coefficients) -> Result<Coefficients> {
    let mut c = *base;
    for e in 6..12 {
        c.0[e] = 0.0;
    }
    for axis in 0..3 {
        let (lo, hi) = readings
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), n| {
                (lo.min(n[axis]), hi.max(n[axis]))
            });
        let k = (hi - lo) / 2.0;
        if !(k > 0.0) || !k.is_finite() {
            return Err(Error::Data(format!(
                "axis {} never changes over the positions: no scale factor can be estimated",
                ["x", "y", "z"][axis]
            )));
        }
        c.0[K + axis] = k;
        c.0[A0 + axis] = (hi + lo) / (2.0 * k);
    }
    Ok(c)
}

/// An error unless there are at least p + 3 positions for p free coefficients, so that Σδ²/(m − p)
/// is an estimate.
pub fn check_count(m: usize, p: usize) -> Result<()> {
    if m < p + 3 {
        return Err(Error::Data(format!(
            "{m} positions are too few for {p} free coefficients: at least {} are needed \
             (p + 3, so that the residuals estimate the noise)",
            p + 3
        )));
    }
    Ok(())
}

/// σ (g², docs/model.md, The residual) and the RMS of |Â_j| − 1 (g) of `readings` calibrated with
/// `c`.
pub fn fit_quality(c: &Coefficients, readings: &[Vector3<f64>]) -> Result<(f64, f64)> {
    let inv = Inverse::new(c)?;
    let (mut sum_delta, mut sum_norm) = (0.0, 0.0);
    for n in readings {
        let a = inv.apply(n)?;
        sum_delta += (a.norm_squared() - 1.0).powi(2);
        sum_norm += (a.norm() - 1.0).powi(2);
    }
    let m = readings.len() as f64;
    Ok(((sum_delta / (m - 1.0)).sqrt(), (sum_norm / m).sqrt()))
}

/// Overwrites the coefficients of `target` at `free` with `values`.
pub fn set_free(target: &mut Coefficients, free: &[usize], values: &[f64]) {
    for (&k, &v) in free.iter().zip(values) {
        target.0[k] = v;
    }
}

/// The values of `c` at `free`.
pub fn get_free(c: &Coefficients, free: &[usize]) -> Vec<f64> {
    free.iter().map(|&k| c.0[k]).collect()
}

/// An error unless every coefficient and every given standard deviation is finite.
pub fn check_finite(c: &Coefficients, what: &str) -> Result<()> {
    if let Some(k) = (0..COUNT).find(|&k| !c.0[k].is_finite()) {
        return Err(Error::Computation(format!(
            "{what} produced a non-finite {}",
            crate::coefficients::NAMES[k]
        )));
    }
    Ok(())
}

/// Fewest positions for gauge12, gauge9 and scale-bias by LM: p + 3, so that the residual
/// variance has a few degrees of freedom.
const GAUGE12_POSITIONS: usize = 15;
const GAUGE9_POSITIONS: usize = 12;
const SCALE_BIAS_POSITIONS: usize = 9;

/// The model `m` positions (`what`: "positions", "poses", …) can carry by LM: gauge12 from
/// 15, gauge9 from 12, scale-bias from 9, else a refusal; with the warning to print when it is
/// not gauge12.
pub fn auto_positions_model(m: usize, what: &str) -> Result<(Model, Option<String>)> {
    let (model, why) = if m >= GAUGE12_POSITIONS {
        return Ok((Model::Gauge12, None));
    } else if m >= GAUGE9_POSITIONS {
        (Model::Gauge9, "the quadratic terms K2 held at zero")
    } else if m >= SCALE_BIAS_POSITIONS {
        (
            Model::ScaleBias,
            "scale factors and biases only, misalignments taken as zero",
        )
    } else {
        return Err(Error::Refused(format!(
            "{m} {what} are too few for a gravity-norm fit: scale-bias needs \
             {SCALE_BIAS_POSITIONS}, gauge9 {GAUGE9_POSITIONS}, gauge12 {GAUGE12_POSITIONS}. Add \
             poses in other orientations, or give known orientations (ux, uy, uz) for \
             --method turntable"
        )));
    };
    let warning = format!(
        "{m} {what}: fitting {model} ({why}); gauge12 needs {GAUGE12_POSITIONS}, so {} more \
         poses",
        GAUGE12_POSITIONS - m
    );
    Ok((model, Some(warning)))
}
