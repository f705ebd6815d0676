//! What the autopilot exports share: PX4 ([`super::px4`]) and ArduPilot ([`super::ardupilot`]).
//!
//! Both autopilots correct an accelerometer per axis, on readings their drivers already give
//! in m/s²: a = (raw − off) ⊙ scale; and a gyroscope by an offset only: ω = raw − off, rad/s.
//!
//! accelcal's inverse is a = g·M⁻¹·(N − b) (+ K2 terms). The per-axis model keeps the
//! diagonal D of g·M⁻¹ as the scale and b as the offset, so it drops the misalignment (the
//! off-diagonal part of M⁻¹) and K2; the export warns with the worst-case error that this
//! makes over all directions of a 1 g specific force. Raw units must be m/s² (or g, which the
//! drivers convert with the standard 9.80665 m/s²): the parameters live in the driver's units.
//! The gyroscope keeps b (in rad/s) and drops its scale and misalignment, warned in °/h.

use super::{gyro_error_deg_h, plain, worst_case_error_mg};
use crate::calibration::Calibration;
use crate::error::{Error, Result};
use crate::gyro::{GyroCalibration, unit_scale};
use nalgebra::{Matrix3, Vector3};
use std::fmt::Write;

/// The standard gravity both autopilots' drivers use to turn a reading in g into m/s².
pub const STANDARD_G: f64 = 9.80665;

/// Per-axis offset (m/s², in the driver's units) and scale of a calibration, the gyroscope's
/// offset (rad/s) when it can be written, and the warnings for what they cannot hold.
#[derive(Debug)]
pub(crate) struct PerAxis {
    /// The accelerometer's offset, m/s².
    pub offset: Vector3<f64>,
    /// The accelerometer's scale.
    pub scale: Vector3<f64>,
    /// The gyroscope's offset, rad/s.
    pub gyro_offset: Option<Vector3<f64>>,
    /// What was dropped, with the error it leaves.
    pub warnings: Vec<String>,
}

/// The raw unit's size in m/s², for the units the autopilots' drivers give.
pub(crate) fn to_ms2(cal: &Calibration, tool: &str) -> Result<f64> {
    match cal.output_unit.as_str() {
        "m/s^2" | "m/s2" | "m/s²" => Ok(1.0),
        "g" => Ok(STANDARD_G),
        _ => Err(Error::Data(format!(
            "{tool} corrects readings that its driver already gives in m/s², but this \
             calibration's raw unit is '{}': calibrate a log recorded in m/s² (or g) and give \
             --unit m/s^2 (or --unit g)",
            plain(&cal.output_unit)
        ))),
    }
}

/// The per-axis parts of `cal` (and of `gyro`) for `tool`.
pub(crate) fn per_axis(
    cal: &Calibration,
    gyro: Option<&GyroCalibration>,
    tool: &str,
) -> Result<PerAxis> {
    let to_ms2 = to_ms2(cal, tool)?;
    let c = &cal.coefficients;
    let (_, m_inv) = super::inverses(cal)?;
    let bias = c.k().component_mul(&c.a0());
    let d = Matrix3::from_diagonal(&m_inv.diagonal());
    let error_mg = worst_case_error_mg(cal, |n| d * (n - bias));
    let mut dropped = Vec::new();
    if (m_inv - d).iter().any(|&v| v != 0.0) {
        dropped.push("the misalignment");
    }
    if c.k2().iter().any(|&v| v != 0.0) {
        dropped.push("the quadratic terms K2");
    }
    let mut warnings = Vec::new();
    if !dropped.is_empty() {
        warnings.push(format!(
            "{tool} corrects each axis by an offset and a scale only: {} of this calibration \
             {} dropped, an error of up to {error_mg:.3} mg over all directions of a 1 g \
             specific force",
            dropped.join(" and "),
            if dropped.len() == 1 { "is" } else { "are" }
        ));
    }
    let gyro_offset = match gyro {
        None => None,
        Some(g) => gyro_offset(g, tool, &mut warnings)?,
    };
    Ok(PerAxis {
        offset: bias * to_ms2,
        scale: d.diagonal() * (cal.g_local / to_ms2),
        gyro_offset,
        warnings,
    })
}

/// The gyroscope's offset in rad/s, with the warning for its dropped scale and misalignment;
/// None (and a warning) when its raw unit is not a rate unit the driver gives.
fn gyro_offset(
    g: &GyroCalibration,
    tool: &str,
    warnings: &mut Vec<String>,
) -> Result<Option<Vector3<f64>>> {
    super::gyro_inverse(g)?;
    let Some(per_rad) = unit_scale(&g.unit) else {
        warnings.push(format!(
            "{tool}'s gyroscope offsets are in rad/s, but this gyroscope's raw unit is '{}': \
             the gyroscope is not exported (calibrate it from a log in rad/s or deg/s)",
            plain(&g.unit)
        ));
        return Ok(None);
    };
    let error = gyro_error_deg_h(g, &Matrix3::from_diagonal_element(1.0 / per_rad));
    warnings.push(format!(
        "{tool} corrects the gyroscope by an offset only: its scale and misalignment are \
         dropped, an error of up to {error:.1} °/h at a rate of 1 °/s (in proportion to the \
         rate)"
    ));
    Ok(Some(g.model.bias / per_rad))
}

/// A float parameter value, as the 32-bit float the autopilot stores (9 significant digits).
pub(crate) fn value(v: f64) -> String {
    format!("{:.9}", v as f32)
}

/// The file's first comment lines: what was fitted, and `model`.
pub(crate) fn header(cal: &Calibration, out: &mut String, model: &str) {
    let _ = writeln!(
        out,
        "# Accelerometer calibration exported by accelcal ({} fit of the {} model on {} \
         positions, g = {} m/s^2).",
        plain(&cal.fit.method),
        cal.model,
        cal.fit.positions,
        cal.g_local
    );
    let _ = writeln!(out, "# Model: {model}");
}

/// Parses `NAME<sep>VALUE` pairs out of a parameter file's text (for the tests: the values
/// as an autopilot would load them).
#[cfg(test)]
pub(crate) fn parse_params(text: &str) -> std::collections::BTreeMap<String, f64> {
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .filter_map(|l| {
            let cells: Vec<&str> = l.split(['\t', ',']).collect();
            let (name, v) = match cells.len() {
                5 => (cells[2], cells[3]),
                2 => (cells[0], cells[1]),
                _ => return None,
            };
            Some((name.to_string(), v.parse().ok()?))
        })
        .collect()
}

#[cfg(test)]
pub(crate) mod tests {
    use super::super::testing::{calibration, gyro};
    use super::*;
    use crate::coefficients::{COUNT, Coefficients};
    use crate::model::Inverse;

    /// A MEMS sensor in m/s²: K ≈ 9.8, biases of 10–35 mg, misalignments of 0.3–5.5 mrad.
    pub fn sample(misaligned: bool) -> Coefficients {
        let mut c = Coefficients([0.0; COUNT]);
        c.0[..6].copy_from_slice(&[9.846, 9.741, 9.873, 0.0105, -0.0099, 0.0349]);
        if misaligned {
            c.0[6] = 3.5e-4;
            c.0[7] = 5.5e-3;
            c.0[9] = 2.1e-3;
        }
        c
    }

    /// The per-axis formula on the offsets and scales gives accelcal's calibrated reading
    /// to rounding when the calibration has no misalignment.
    #[test]
    fn the_per_axis_formula_reproduces_accelcal_on_an_aligned_sensor() {
        let cal = calibration(sample(false), "m/s^2");
        let p = per_axis(&cal, None, "PX4").unwrap();
        assert!(p.warnings.is_empty(), "{:?}", p.warnings);
        let inv = Inverse::new(&cal.coefficients).unwrap();
        for raw in [
            Vector3::new(9.9, 0.1, -0.3),
            Vector3::new(-9.7, 0.2, 0.5),
            Vector3::new(0.3, 5.0, -8.1),
        ] {
            let ours = inv.apply(&raw).unwrap() * 9.81;
            let theirs = (raw - p.offset).component_mul(&p.scale);
            assert!((ours - theirs).amax() < 1e-12, "{ours} vs {theirs}");
        }
    }

    /// The warning's figure is the true worst case: for a pure Exy misalignment the per-axis
    /// error at direction A is |(E⁻¹ − I)·A| up to the scale, so about |Exy| at A = ±z.
    #[test]
    fn misalignment_is_warned_with_its_worst_case_error() {
        let mut c = sample(false);
        c.0[7] = 5e-3; // Exy
        let p = per_axis(&calibration(c, "m/s^2"), None, "PX4").unwrap();
        let text = &p.warnings[0];
        assert!(text.contains("the misalignment"), "{text}");
        assert!((figure(text, "up to ") - 5.0).abs() < 0.05, "{text}");
    }

    /// The number after `before` in `text`.
    pub fn figure(text: &str, before: &str) -> f64 {
        text.split(before)
            .nth(1)
            .and_then(|s| s.split(' ').next())
            .and_then(|s| s.parse().ok())
            .unwrap_or_else(|| panic!("no number after '{before}' in {text}"))
    }

    /// The gyroscope keeps its offset (converted to rad/s) and warns for its scale and
    /// misalignment with the worst-case error, here computed on a grid of directions.
    #[test]
    fn the_gyroscope_offset_is_kept_and_the_rest_warned_in_degrees_per_hour() {
        let cal = calibration(sample(false), "m/s^2");
        let per_rad = 180.0 / std::f64::consts::PI;
        let g = gyro("deg/s", per_rad);
        let p = per_axis(&cal, Some(&g), "ArduPilot").unwrap();
        assert!((p.gyro_offset.unwrap() - g.model.bias / per_rad).amax() < 1e-15);
        let text = p.warnings.iter().find(|w| w.contains("gyroscope")).unwrap();
        let said = figure(text, "up to ");
        // At 1 °/s along d, the offset-only correction reads raw − b = K·E·d (deg/s).
        let mut worst = 0.0_f64;
        for i in 0..200 {
            for j in 0..100 {
                let (phi, theta) = (i as f64 * 0.0314159, j as f64 * 0.0314159);
                let d = Vector3::new(
                    theta.sin() * phi.cos(),
                    theta.sin() * phi.sin(),
                    theta.cos(),
                );
                let w = d / per_rad;
                let read = (g.model.forward(&w) - g.model.bias) / per_rad;
                worst = worst.max((read - w).norm() * per_rad * 3600.0);
            }
        }
        assert!(
            said >= worst - 0.05 && said < worst * 1.01 + 0.05,
            "{said} vs {worst}"
        );
        let counts = per_axis(&cal, Some(&gyro("count", 16.4)), "PX4").unwrap();
        assert!(counts.gyro_offset.is_none());
        assert!(
            counts.warnings[0].contains("not exported"),
            "{:?}",
            counts.warnings
        );
    }

    #[test]
    fn raw_counts_are_refused_and_g_is_converted() {
        let e = per_axis(&calibration(sample(true), "pulse"), None, "ArduPilot").unwrap_err();
        assert!(e.to_string().contains("m/s²"), "{e}");
        let mut c = sample(false);
        c.0[..3].copy_from_slice(&[1.01, 0.99, 1.0]);
        let p = per_axis(&calibration(c, "g"), None, "PX4").unwrap();
        // raw_ms2 = raw_g·9.80665; a = g_local·(raw_g − b)/K = (raw_ms2 − 9.80665·b)·s.
        assert!((p.offset.x - 1.01 * 0.0105 * STANDARD_G).abs() < 1e-12);
        assert!((p.scale.x - 9.81 / (1.01 * STANDARD_G)).abs() < 1e-12);
    }
}
