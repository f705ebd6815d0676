//! Exports of a calibration to other tools' formats.
//!
//! accelcal's model (docs/model.md) is N = diag(K)·E·A + K⊙A0 + K2⊙A², A in g; with M = diag(K)·E
//! and K2 = 0, a calibrated reading in m/s² is a = g·M⁻¹·(N − b) with b = K⊙A0 (raw units).
//!
//! * **imu_tk** (`.calib`, read by `CalibratedTriad::load`): a = T·K·(raw − b), T the
//!   misalignment matrix with unit diagonal, K = diag(s) the scale matrix. With
//!   D = diag(E⁻¹): T = E⁻¹·D⁻¹, K = D·diag(g/K_i), b = K⊙A0. For the gauge models E is
//!   upper unit-triangular, so D = I, T = E⁻¹ (imu_tk's "body frame" form) and s_i = g/K_i.
//!   The file holds T (3 rows), a blank line, K (3 rows), a blank line, b (3 rows).
//! * **Kalibr** (`scale-misalignment` IMU model, YAML): a_meas = M_k·a + b with M_k
//!   lower-triangular. accelcal's M/g is upper-triangular in the gauge models; its LQ
//!   decomposition M/g = L·Q gives M_k = L, and Kalibr's IMU frame is accelcal's calibrated
//!   frame rotated by Q (gravity cannot see that rotation; the angle is written in the file).
//!   Kalibr estimates its bias online, so b is written as a comment-documented prior.
//!
//! Both tools' models are linear: a nonzero K2 is dropped with a warning.

use crate::calibration::Calibration;
use crate::error::{Error, Result};
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::fmt::Write;

/// An exported calibration: the file's text and what the user should know about it.
#[derive(Clone, Debug, PartialEq)]
pub struct Export {
    /// The text of the exported file.
    pub text: String,
    /// Approximations the export made.
    pub warnings: Vec<String>,
}

/// E⁻¹ and M⁻¹ = (diag(K)·E)⁻¹ of `cal`, refused in words when either is singular or not
/// finite (no export can apply such a calibration).
pub(crate) fn inverses(cal: &Calibration) -> Result<(Matrix3<f64>, Matrix3<f64>)> {
    let c = &cal.coefficients;
    let finite_inverse =
        |m: Matrix3<f64>| m.try_inverse().filter(|m| m.iter().all(|v| v.is_finite()));
    let e_inv = finite_inverse(c.e_matrix())
        .ok_or_else(|| Error::Data("the calibration's misalignment matrix is singular".into()))?;
    let m_inv = finite_inverse(c.linear_matrix())
        .filter(|_| c.k().iter().all(|k| k.abs() > 0.0))
        .ok_or_else(|| Error::Data("the calibration has a zero scale factor".into()))?;
    Ok((e_inv, m_inv))
}

/// The parts both exports need: E⁻¹, b = K⊙A0 (raw units) and the warnings.
fn linear_parts(
    cal: &Calibration,
    tool: &str,
) -> Result<(Matrix3<f64>, Vector3<f64>, Vec<String>)> {
    let c = &cal.coefficients;
    let (e_inv, m_inv) = inverses(cal)?;
    let mut warnings = Vec::new();
    let bias = c.k().component_mul(&c.a0());
    if let Some(w) = k2_warning(cal, tool, |n| m_inv * (n - bias)) {
        warnings.push(w);
    }
    Ok((e_inv, bias, warnings))
}

/// The warning for a target whose model is linear, when `cal` has a nonzero K2: the
/// worst-case error of `linear` (the target's inverse, raw → g) at 1 g. None when K2 = 0.
pub(crate) fn k2_warning(
    cal: &Calibration,
    tool: &str,
    linear: impl Fn(&Vector3<f64>) -> Vector3<f64>,
) -> Option<String> {
    if cal.coefficients.k2().iter().all(|&v| v == 0.0) {
        return None;
    }
    Some(format!(
        "{tool}'s model is linear: the quadratic terms K2 are dropped (an error of up to \
         {:.3} mg over all directions of a 1 g specific force)",
        worst_case_error_mg(cal, linear)
    ))
}

/// The largest error (mg) that `approx` (a target's inverse, raw reading → specific force in
/// g) makes over all directions of a 1 g specific force, against accelcal's full model.
///
/// A dense spiral of 4 000 directions (about 3.2° apart) finds the worst region, then a
/// shrinking local search around the best direction refines it to well below 1e-6 of the
/// error; errors of a static model vary smoothly with direction, so this is the maximum.
pub fn worst_case_error_mg(
    cal: &Calibration,
    approx: impl Fn(&Vector3<f64>) -> Vector3<f64>,
) -> f64 {
    let c = &cal.coefficients;
    let error = |d: &Vector3<f64>| {
        let a = d.normalize();
        (approx(&crate::model::forward(c, &a)) - a).norm()
    };
    const SPIRAL: usize = 4000;
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let mut best = Vector3::z();
    let mut worst = 0.0_f64;
    for i in 0..SPIRAL {
        let z = 1.0 - 2.0 * (i as f64 + 0.5) / SPIRAL as f64;
        let r = (1.0 - z * z).sqrt();
        let phi = golden * i as f64;
        let d = Vector3::new(r * phi.cos(), r * phi.sin(), z);
        let e = error(&d);
        if e > worst {
            (worst, best) = (e, d);
        }
    }
    let mut step = 0.06;
    while step > 1e-7 {
        let (u, v) = orthonormal_pair(&best);
        let mut moved = false;
        for (du, dv) in [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)] {
            let d = (best + u * (du * step) + v * (dv * step)).normalize();
            let e = error(&d);
            if e > worst {
                (worst, best, moved) = (e, d, true);
            }
        }
        if !moved {
            step *= 0.5;
        }
    }
    worst * 1e3
}

/// Two unit vectors orthogonal to `d` and to each other.
fn orthonormal_pair(d: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let other = if d.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let u = d.cross(&other).normalize();
    (u, d.cross(&u).normalize())
}

fn row(out: &mut String, values: &[f64]) {
    let cells: Vec<String> = values.iter().map(|v| format!("{v:.17e}")).collect();
    let _ = writeln!(out, "{}", cells.join(" "));
}

/// The imu_tk `.calib` file of `cal` (calibrated output in m/s² with the calibration's g).
pub fn to_imutk(cal: &Calibration) -> Result<Export> {
    let (e_inv, b, warnings) = linear_parts(cal, "imu_tk")?;
    let d = e_inv.diagonal();
    let t = e_inv * Matrix3::from_diagonal(&d.map(|v| 1.0 / v));
    let s = d.component_mul(&cal.coefficients.k().map(|k| cal.g_local / k));
    Ok(Export {
        text: imutk_layout(&t, &s, &b),
        warnings,
    })
}

/// imu_tk's `.calib` text: T (3 rows), a blank line, diag(s) (3 rows), a blank line, b.
pub(crate) fn imutk_layout(t: &Matrix3<f64>, s: &Vector3<f64>, b: &Vector3<f64>) -> String {
    let mut out = String::new();
    for r in 0..3 {
        row(&mut out, &[t[(r, 0)], t[(r, 1)], t[(r, 2)]]);
    }
    out.push('\n');
    for r in 0..3 {
        let mut cells = [0.0; 3];
        cells[r] = s[r];
        row(&mut out, &cells);
    }
    out.push('\n');
    for r in 0..3 {
        row(&mut out, &[b[r]]);
    }
    out.push('\n');
    out
}

/// LQ decomposition m = L·Q: L lower-triangular with positive diagonal, Q orthogonal.
pub(crate) fn lq(m: &Matrix3<f64>) -> (Matrix3<f64>, Matrix3<f64>) {
    let qr = m.transpose().qr();
    let (q, r) = (qr.q(), qr.r());
    let s = Matrix3::from_diagonal(&r.diagonal().map(|v| if v < 0.0 { -1.0 } else { 1.0 }));
    ((s * r).transpose(), (q * s).transpose())
}

/// The LQ factors of accelcal's M/g: Kalibr's lower-triangular M and the rotation Q from
/// accelcal's calibrated frame to Kalibr's IMU frame.
pub(crate) fn kalibr_frame(cal: &Calibration) -> (Matrix3<f64>, Matrix3<f64>) {
    lq(&(cal.coefficients.linear_matrix() / cal.g_local))
}

/// The Kalibr `scale-misalignment` YAML of `cal`.
pub fn to_kalibr(cal: &Calibration) -> Result<Export> {
    let (_, b, mut warnings) = linear_parts(cal, "Kalibr")?;
    let unit = cal.output_unit.as_str();
    if !matches!(unit, "m/s^2" | "m/s2" | "m/s²") {
        warnings.push(format!(
            "Kalibr expects raw accelerations in m/s²; this sensor's unit is '{unit}', so M is \
             in {unit} per m/s²"
        ));
    }
    let (l, q) = kalibr_frame(cal);
    let angle = Rotation3::from_matrix_unchecked(q).angle();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# Kalibr scale-misalignment accelerometer intrinsics, exported by accelcal \
         ({} fit of {}, g = {} m/s^2).",
        cal.fit.method, cal.model, cal.g_local
    );
    let _ = writeln!(
        out,
        "# Model: a_meas = M * a + b, a in m/s^2 in Kalibr's IMU frame, M lower-triangular."
    );
    let _ = writeln!(
        out,
        "# Kalibr's IMU frame is accelcal's calibrated frame rotated by {:.3} arcsec.",
        angle.to_degrees() * 3600.0
    );
    let _ = writeln!(
        out,
        "# Kalibr estimates b online; accelcal's static bias ({unit}) is given as a prior."
    );
    let _ = writeln!(out, "imu0:");
    let _ = writeln!(out, "  model: scale-misalignment");
    let _ = writeln!(out, "  accelerometers:");
    yaml_matrix(&mut out, "M", &l);
    yaml_vector(&mut out, "accelcal_bias", &b);
    Ok(Export {
        text: out,
        warnings,
    })
}

/// `    NAME:` and the three rows of `m` as YAML lists, at Kalibr's indentation.
pub(crate) fn yaml_matrix(out: &mut String, name: &str, m: &Matrix3<f64>) {
    let _ = writeln!(out, "    {name}:");
    for r in 0..3 {
        let _ = writeln!(
            out,
            "    - [{:.17e}, {:.17e}, {:.17e}]",
            m[(r, 0)],
            m[(r, 1)],
            m[(r, 2)]
        );
    }
}

/// `  NAME: [x, y, z]`.
pub(crate) fn yaml_vector(out: &mut String, name: &str, v: &Vector3<f64>) {
    let _ = writeln!(out, "  {name}: [{:.17e}, {:.17e}, {:.17e}]", v.x, v.y, v.z);
}

/// The export targets by name, in the order the command lists them.
pub const TARGETS: [&str; 6] = ["imutk", "kalibr", "c", "px4", "ardupilot", "fusion"];

/// The accelerometer export of `cal` for target `name` (one of [`TARGETS`]).
pub fn to_target(name: &str, cal: &Calibration) -> Result<Export> {
    use super::{export_autopilot, export_c, export_fusion};
    match name {
        "imutk" => to_imutk(cal),
        "kalibr" => to_kalibr(cal),
        "c" => export_c::to_c_header(cal),
        "px4" => export_autopilot::to_px4(cal),
        "ardupilot" => export_autopilot::to_ardupilot(cal),
        "fusion" => export_fusion::to_fusion(cal),
        other => Err(Error::Data(format!(
            "unknown export target '{other}' (one of {})",
            TARGETS.join(", ")
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibration::FitSummary;
    use crate::coefficients::{COUNT, Coefficients, Model};
    use crate::model::Inverse;
    use std::collections::BTreeMap;

    fn calibration(c: Coefficients) -> Calibration {
        Calibration {
            model: Model::Gauge9,
            g_local: 9.81,
            output_unit: "m/s^2".into(),
            coefficients: c,
            std: [None; COUNT],
            fixed: Model::Gauge9.fixed(),
            not_identifiable: vec![],
            fit: FitSummary {
                method: "lm".into(),
                positions: 22,
                sigma: 0.0,
                residual_rms_g: 0.0,
                evaluations: 0,
                seed: None,
                runs: 1,
                stopped_by: BTreeMap::new(),
                accuracy: None,
            },
        }
    }

    fn numbers(text: &str) -> Vec<f64> {
        text.split(|c: char| c.is_whitespace() || c == '[' || c == ']' || c == ',')
            .filter_map(|s| s.parse().ok())
            .collect()
    }

    fn sample(full_e: bool) -> Coefficients {
        let mut c = Coefficients([0.0; COUNT]);
        c.0[..6].copy_from_slice(&[9.846, 9.841, 9.873, 0.0105, 0.0099, 0.0349]);
        c.0[6] = 3.5e-4; // Exz
        c.0[7] = 5.5e-3; // Exy
        c.0[9] = 2.1e-3; // Eyx
        if full_e {
            c.0[8] = -1e-3;
            c.0[10] = 2e-3;
            c.0[11] = 4e-4;
        }
        c
    }

    /// imu_tk's formula applied to the exported numbers must give exactly accelcal's own
    /// calibrated reading (to rounding, 1e-12 m/s²), for triangular and full misalignments.
    #[test]
    fn imutk_file_reproduces_accelcals_calibrated_reading() {
        for full in [false, true] {
            let cal = calibration(sample(full));
            let export = to_imutk(&cal).unwrap();
            assert!(export.warnings.is_empty());
            let v = numbers(&export.text);
            assert_eq!(v.len(), 21);
            let t = Matrix3::from_row_slice(&v[0..9]);
            let k = Matrix3::from_row_slice(&v[9..18]);
            let b = Vector3::new(v[18], v[19], v[20]);
            assert_eq!(t.diagonal(), Vector3::new(1.0, 1.0, 1.0));
            if !full {
                assert_eq!([t[(1, 0)], t[(2, 0)], t[(2, 1)]], [0.0; 3]);
            }
            let raw = Vector3::new(-8.42, 0.067, 5.245);
            let ours = Inverse::new(&cal.coefficients)
                .unwrap()
                .apply(&raw)
                .unwrap()
                * 9.81;
            let theirs = t * k * (raw - b);
            assert!((ours - theirs).amax() < 1e-12, "{ours} vs {theirs}");
        }
    }

    /// Kalibr's M must be lower-triangular and reproduce the raw reading of a calibrated
    /// acceleration up to the rotation the file states (|M_k·a'| vs |M·a| with a' = Q·a).
    #[test]
    fn kalibr_matrix_is_lower_triangular_and_equivalent_up_to_a_rotation() {
        let cal = calibration(sample(false));
        let export = to_kalibr(&cal).unwrap();
        let v = numbers(&export.text);
        let l = Matrix3::from_row_slice(&v[v.len() - 12..v.len() - 3]);
        assert_eq!([l[(0, 1)], l[(0, 2)], l[(1, 2)]], [0.0; 3]);
        assert!(l.diagonal().iter().all(|&d| d > 0.0));
        let m = cal.coefficients.linear_matrix() / 9.81;
        // M = L·Q: M·Mᵀ = L·Lᵀ whatever Q is.
        assert!((m * m.transpose() - l * l.transpose()).amax() < 1e-14);
        let b = &v[v.len() - 3..];
        assert!((b[2] - 9.873 * 0.0349).abs() < 1e-12);
    }

    #[test]
    fn quadratic_terms_are_dropped_with_a_warning() {
        let mut c = sample(false);
        c.0[12] = 1e-3;
        let export = to_imutk(&calibration(c)).unwrap();
        assert_eq!(export.warnings.len(), 1, "{:?}", export.warnings);
        assert!(export.warnings[0].contains(" mg "), "{:?}", export.warnings);
    }

    /// Dropping K2x alone makes the linear inverse err by M⁻¹·(K2x·Ax², 0, 0): largest along
    /// ±x, where it is |K2x|/Kx·(1 + small misalignment terms) g. The search must find that
    /// maximum, not a sampled value below it.
    #[test]
    fn worst_case_error_finds_the_analytic_maximum() {
        let mut c = sample(false);
        c.0[12] = 0.02;
        let cal = calibration(c);
        let m_inv = c.linear_matrix().try_inverse().unwrap();
        let b = c.k().component_mul(&c.a0());
        let got = worst_case_error_mg(&cal, |n| m_inv * (n - b));
        // Along x (|A| = 1 at the sphere's point of largest Ax² = 1), the error vector is the
        // first column of M⁻¹·diag(K2); the norm of the quadratic map is largest there.
        let want = (m_inv * Vector3::new(0.02, 0.0, 0.0)).norm() * 1e3;
        assert!((got - want).abs() < 1e-9 * want, "{got} vs {want}");
    }
}
