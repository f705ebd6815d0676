//! The Ferraris gyroscope calibration from a labelled session (imucal's `x_rot`, `y_rot`,
//! `z_rot`: one full turn about each axis, held vertical): the integral of (raw − b) over a
//! turn is diag(K)·E·(2π·n), n the turn's axis. accelcal takes n from the calibrated
//! accelerometer (gravity is along the axis during the turn), not the nominal box axis, so E
//! is relative to the accelerometer's calibrated frame; and it takes each turn's direction
//! from the gyroscope's own sign (gravity cannot tell it), so K comes out positive.

use super::model::{E_CELLS, GyroModel};
use super::{
    GyroCalibration, GyroFitSummary, GyroOutcome, GyroStd, PairError, checked_drift, motion::Rest,
    weighted_bias,
};
use crate::detect::mean_and_se;
use crate::error::{Error, Result};
use crate::io::log::{Log, median_step};
use crate::model::Inverse;
use crate::sections::nominal_orientation;
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::PI;

/// Where the turns' axes come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TurnAxes {
    /// The calibrated accelerometer's mean direction during each turn (accelcal's default: E
    /// is then relative to the accelerometer's frame, whatever the turn's tilt).
    Accelerometer,
    /// The nominal box axes x, y, z (imucal's assumption).
    Nominal,
}

/// The label of the turn about `axis` (0, 1, 2).
const TURNS: [&str; 3] = ["x_rot", "y_rot", "z_rot"];

/// The samples of a label, in order (their indices).
fn indices(labels: &[&str], label: &str) -> Vec<usize> {
    labels
        .iter()
        .enumerate()
        .filter(|(_, l)| l.trim().eq_ignore_ascii_case(label))
        .map(|(i, _)| i)
        .collect()
}

/// Calibrates the gyroscope of `log` from its labelled static sections (bias) and its three
/// turn sections (scale and misalignment), with the accelerometer calibration `accel`. With
/// three turns for nine coefficients the fit is exact: the direction error after it is zero
/// by construction, and the 1σ come from the integrated white noise and the bias's 1σ.
pub fn calibrate_ferraris(
    log: &Log,
    labels: &[&str],
    accel: &Inverse,
    unit: &str,
    turn_axes: TurnAxes,
) -> Result<GyroOutcome> {
    let gyro = super::gyro_of(log)?;
    let t = log.times()?;
    let dt_median = median_step(t);
    let mut order: Vec<&str> = Vec::new();
    for l in labels {
        if nominal_orientation(l).is_some() && !order.contains(l) {
            order.push(l);
        }
    }
    let mut rests = Vec::new();
    for label in &order {
        let idx = indices(labels, label);
        let g: Vec<Vector3<f64>> = idx.iter().map(|&i| gyro[i]).collect();
        let (mean, se) = mean_and_se(&g);
        let n = g.len() as f64;
        let first = idx[0];
        let last = idx[idx.len() - 1];
        rests.push(Rest {
            start: first,
            end: last + 1,
            t_mid: 0.5 * (t[first] + t[last]),
            accel_mean: Vector3::zeros(),
            up: Vector3::zeros(),
            up_sigma: 0.0,
            gyro_mean: mean,
            gyro_se: se,
            gyro_var: se.map(|s| s * s * n),
        });
    }
    if rests.is_empty() {
        return Err(Error::Data(format!(
            "{}: no static section for the gyroscope's bias",
            log.file
        )));
    }
    rests.sort_by(|a, b| a.t_mid.total_cmp(&b.t_mid));
    let (bias, bias_sigma) = weighted_bias(&rests);
    let noise_var = rests.iter().map(|r| r.gyro_var).sum::<Vector3<f64>>() / rests.len() as f64;
    // Columns: ∫(raw − b)·dt / (±2π) and the turn axes n (unit, calibrated frame).
    let mut w = Matrix3::zeros();
    let mut w_sigma = Matrix3::zeros();
    let mut axes = Matrix3::zeros();
    let mut pairs = Vec::new();
    let mut raw_integrals = Vec::new();
    for (c, label) in TURNS.iter().enumerate() {
        let idx = indices(labels, label);
        if idx.len() < 10 {
            return Err(Error::Data(format!(
                "{}: the Ferraris gyroscope calibration needs the turn section '{label}' (one \
                 full turn about the {} axis); it has {} samples",
                log.file,
                ["x", "y", "z"][c],
                idx.len()
            )));
        }
        let mut integral = Vector3::zeros();
        let mut dt2 = 0.0;
        let mut duration = 0.0;
        let mut up = Vector3::zeros();
        for &i in &idx {
            let dt = if i + 1 < t.len() {
                t[i + 1] - t[i]
            } else {
                dt_median
            };
            integral += (gyro[i] - bias) * dt;
            dt2 += dt * dt;
            duration += dt;
            up += accel.apply(&log.accel[i])?;
        }
        let mut n = match turn_axes {
            TurnAxes::Accelerometer => up.normalize(),
            TurnAxes::Nominal => Vector3::ith(c, 1.0),
        };
        if n[c] < 0.0 {
            n = -n;
        }
        let angle = 2.0 * PI * integral[c].signum();
        w.set_column(c, &(integral / angle));
        axes.set_column(c, &n);
        let var = noise_var * dt2 + bias_sigma.component_mul(&bias_sigma) * duration * duration;
        w_sigma.set_column(c, &(var.map(f64::sqrt) / (2.0 * PI)));
        raw_integrals.push((integral, angle, idx[0], idx[idx.len() - 1]));
    }
    let a = w * axes
        .try_inverse()
        .ok_or_else(|| Error::Data("the three turns are not about three different axes".into()))?;
    let scale = a.diagonal();
    let e = Matrix3::from_diagonal(&scale.map(|k| 1.0 / k)) * a;
    let model = GyroModel {
        scale,
        bias,
        misalignment: e,
    };
    let mut e_sigma = Matrix3::zeros();
    for &(r, c) in &E_CELLS {
        e_sigma[(r, c)] = w_sigma[(r, c)] / scale[r].abs();
    }
    // Direction error of each turn: the angle between the integrated rotation vector and 2π·n,
    // before (nominal unit, no bias) and after.
    let m = model
        .inverse_matrix()
        .ok_or_else(|| Error::Data("the gyroscope's scale or misalignment is singular".into()))?;
    let nominal = super::unit_scale(unit).unwrap_or(scale.mean());
    for (c, (integral, angle, first, last)) in raw_integrals.iter().enumerate() {
        let raw_sum = integral + bias * (t[*last] - t[*first] + dt_median);
        let n = axes.column(c).into_owned();
        let target = n * *angle;
        let err = |v: Vector3<f64>| (v - target).norm().to_degrees();
        pairs.push(PairError {
            t_from: t[*first],
            t_to: t[*last],
            before_deg: err(raw_sum / nominal),
            after_deg: err(m * integral),
            loto_deg: None,
        });
    }
    let rms = |f: fn(&PairError) -> f64| {
        (pairs.iter().map(|p| f(p).powi(2)).sum::<f64>() / pairs.len() as f64).sqrt()
    };
    let mut warnings = Vec::new();
    let drift = checked_drift(&rests, &scale, &mut warnings);
    Ok(GyroOutcome {
        calibration: GyroCalibration {
            unit: unit.to_string(),
            model,
            std: GyroStd {
                scale: w_sigma.diagonal(),
                bias: bias_sigma,
                misalignment: e_sigma,
            },
            fit: GyroFitSummary {
                method: "ferraris".into(),
                pairs: 3,
                rms_direction_error_deg: [rms(|p| p.before_deg), rms(|p| p.after_deg)],
                drift,
                ..GyroFitSummary::default()
            },
        },
        pairs,
        s2: None,
        warnings,
    })
}
