//! What the autopilot exports share: PX4 ([`super::px4`]) and ArduPilot ([`super::ardupilot`]).
//!
//! Both autopilots correct an accelerometer per axis, on readings their drivers already give
//! in m/s²: a = (raw − off) ⊙ scale.
//!
//! accelcal's inverse is a = g·M⁻¹·(N − b) (+ K2 terms). The per-axis model keeps the
//! diagonal D of g·M⁻¹ as the scale and b as the offset, so it drops the misalignment (the
//! off-diagonal part of M⁻¹) and K2; the export warns with the worst-case error that this
//! makes over all directions of a 1 g specific force. Raw units must be m/s² (or g, which the
//! drivers convert with the standard 9.80665 m/s²): the parameters live in the driver's units.

use super::worst_case_error_mg;
use crate::calibration::Calibration;
use crate::error::{Error, Result};
use nalgebra::{Matrix3, Vector3};
use std::fmt::Write;

/// The standard gravity both autopilots' drivers use to turn a reading in g into m/s².
pub const STANDARD_G: f64 = 9.80665;

/// Per-axis offset (m/s², in the driver's units) and scale of a calibration, and the warning
/// for what they cannot hold.
pub(crate) struct PerAxis {
    pub offset: Vector3<f64>,
    pub scale: Vector3<f64>,
    pub warnings: Vec<String>,
}

impl PerAxis {
    /// One line per parameter, offsets first: `line(axis, "offset" | "scale", value)`.
    pub fn write(&self, out: &mut String, line: impl Fn(&str, &str, String) -> String) {
        for (kind, v) in [("offset", &self.offset), ("scale", &self.scale)] {
            for (i, axis) in ["X", "Y", "Z"].iter().enumerate() {
                let _ = writeln!(out, "{}", line(axis, kind, value(v[i])));
            }
        }
    }
}

/// The per-axis parts of `cal` for `tool`, whose device-id parameter is `id_param`.
pub(crate) fn per_axis(cal: &Calibration, tool: &str, id_param: &str) -> Result<PerAxis> {
    let to_ms2 = match cal.output_unit.as_str() {
        "m/s^2" | "m/s2" | "m/s²" => 1.0,
        "g" => STANDARD_G,
        unit => {
            return Err(Error::Data(format!(
                "{tool} corrects readings that its driver already gives in m/s², but this \
                 calibration's raw unit is '{unit}': calibrate a log recorded in m/s² (or g) \
                 and give --unit m/s^2 (or --unit g)"
            )));
        }
    };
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
    warnings.push(format!(
        "{tool} applies a calibration only to the sensor whose device id it was made for: set \
         {id_param} to your accelerometer's id (read it from the vehicle) when you load this \
         file"
    ));
    Ok(PerAxis {
        offset: bias * to_ms2,
        scale: d.diagonal() * (cal.g_local / to_ms2),
        warnings,
    })
}

/// A float parameter value, as the 32-bit float the autopilot stores (9 significant digits).
fn value(v: f64) -> String {
    format!("{:.9}", v as f32)
}

/// The file's first comment lines: what was fitted, and `model`.
pub(crate) fn header(cal: &Calibration, out: &mut String, model: &str) {
    let _ = writeln!(
        out,
        "# Accelerometer calibration exported by accelcal ({} fit of the {} model on {} \
         positions, g = {} m/s^2).",
        cal.fit.method, cal.model, cal.fit.positions, cal.g_local
    );
    let _ = writeln!(out, "# Model: {model}");
}

/// Parses `NAME<sep>VALUE` pairs out of a parameter file's text (for the tests: the values
/// as an autopilot would load them).
#[cfg(test)]
fn parse_params(text: &str) -> std::collections::BTreeMap<String, f64> {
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
mod tests {
    use super::super::Export;
    use super::super::{ardupilot::to_ardupilot, px4::to_px4};
    use super::*;
    use crate::calibration::Calibration;
    use crate::calibration::{FitSummary, Units};
    use crate::coefficients::{COUNT, Coefficients, Model};
    use crate::error::Result;
    use crate::model::Inverse;

    fn calibration(c: Coefficients, unit: &str) -> Calibration {
        let units = Units {
            output_unit: unit.into(),
            g_local: 9.81,
        };
        let fit = FitSummary {
            method: "lm".into(),
            positions: 24,
            runs: 1,
            ..FitSummary::default()
        };
        Calibration::new(Model::Gauge9, &units, c, [None; COUNT], fit)
    }

    /// A MEMS sensor in m/s²: K ≈ 9.8, biases of 10–35 mg, misalignments of 0.3–5.5 mrad.
    fn sample(misaligned: bool) -> Coefficients {
        let mut c = Coefficients([0.0; COUNT]);
        c.0[..6].copy_from_slice(&[9.846, 9.741, 9.873, 0.0105, -0.0099, 0.0349]);
        if misaligned {
            c.0[6] = 3.5e-4;
            c.0[7] = 5.5e-3;
            c.0[9] = 2.1e-3;
        }
        c
    }

    /// Each autopilot's own formula on the loaded parameters gives accelcal's calibrated
    /// reading to the float precision of the parameters when the calibration has no
    /// misalignment; with one, the worst error over directions is what the warning says.
    #[test]
    fn the_autopilots_formulas_reproduce_accelcal_on_an_aligned_sensor() {
        for (export, off, scale) in [
            (
                to_px4 as fn(&Calibration) -> Result<Export>,
                "CAL_ACC0_{}OFF",
                "CAL_ACC0_{}SCALE",
            ),
            (to_ardupilot, "INS_ACCOFFS_{}", "INS_ACCSCAL_{}"),
        ] {
            let cal = calibration(sample(false), "m/s^2");
            let e = export(&cal).unwrap();
            assert_eq!(e.warnings.len(), 1, "{:?}", e.warnings);
            let p = parse_params(&e.text);
            let get = |pat: &str, axis: &str| p[&pat.replace("{}", axis)];
            let o = Vector3::new(get(off, "X"), get(off, "Y"), get(off, "Z"));
            let s = Vector3::new(get(scale, "X"), get(scale, "Y"), get(scale, "Z"));
            let inv = Inverse::new(&cal.coefficients).unwrap();
            for raw in [
                Vector3::new(9.9, 0.1, -0.3),
                Vector3::new(-9.7, 0.2, 0.5),
                Vector3::new(0.3, 5.0, -8.1),
            ] {
                let ours = inv.apply(&raw).unwrap() * 9.81;
                let theirs = (raw - o).component_mul(&s);
                assert!((ours - theirs).amax() < 1e-5, "{ours} vs {theirs}");
            }
        }
    }

    /// The warning's figure is the true worst case: for a pure Exy misalignment the per-axis
    /// error at direction A is |(E⁻¹ − I)·A| up to the scale, so about |Exy| at A = ±z.
    #[test]
    fn misalignment_is_warned_with_its_worst_case_error() {
        let mut c = sample(false);
        c.0[7] = 5e-3; // Exy
        let e = to_px4(&calibration(c, "m/s^2")).unwrap();
        let text = &e.warnings[0];
        assert!(text.contains("the misalignment"), "{text}");
        let mg: f64 = text
            .split("up to ")
            .nth(1)
            .and_then(|s| s.split(' ').next())
            .and_then(|s| s.parse().ok())
            .unwrap();
        assert!((mg - 5.0).abs() < 0.05, "{mg} mg");
    }

    #[test]
    fn raw_counts_are_refused_and_g_is_converted() {
        let e = to_ardupilot(&calibration(sample(true), "pulse")).unwrap_err();
        assert!(e.to_string().contains("m/s²"), "{e}");
        let mut c = sample(false);
        c.0[..3].copy_from_slice(&[1.01, 0.99, 1.0]);
        let p = parse_params(&to_px4(&calibration(c, "g")).unwrap().text);
        // raw_ms2 = raw_g·9.80665; a = g_local·(raw_g − b)/K = (raw_ms2 − 9.80665·b)·s.
        assert!((p["CAL_ACC0_XOFF"] - 1.01 * 0.0105 * STANDARD_G).abs() < 1e-6);
        assert!((p["CAL_ACC0_XSCALE"] - 9.81 / (1.01 * STANDARD_G)).abs() < 1e-7);
    }
}
