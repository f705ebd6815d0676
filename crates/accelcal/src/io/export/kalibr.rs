//! Kalibr (`scale-misalignment` IMU model, YAML): a_meas = M_k·a + b with M_k
//! lower-triangular. accelcal's M/g is upper-triangular in the gauge models; its LQ
//! decomposition M/g = L·Q gives M_k = L, and Kalibr's IMU frame is accelcal's calibrated
//! frame rotated by Q (gravity cannot see that rotation; the angle is written in the file).
//! Kalibr estimates its bias online, so b is written as a comment-documented prior.
//!
//! The gyroscope: ω_meas = M_g·C_gyro_i·ω_i + b with M_g lower-triangular, C_gyro_i the
//! rotation from Kalibr's IMU frame i to the gyroscope's and ω_i = Q·ω (Q from the
//! accelerometer's export). With raw in rad/s (a unit of deg/s is converted): LQ of
//! diag(K)·E·Qᵀ gives M_g and C_gyro_i. Kalibr's g-sensitivity A is not estimated by
//! accelcal and written as zero; the bias is a prior, as for the accelerometer.

use super::{Export, linear_parts, plain};
use crate::calibration::Calibration;
use crate::error::Result;
use crate::gyro::{GyroCalibration, unit_scale};
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::fmt::Write;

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

/// The Kalibr `scale-misalignment` YAML of `cal`, with the `gyroscopes` block of `gyro` when
/// given.
pub fn to_kalibr(cal: &Calibration, gyro: Option<&GyroCalibration>) -> Result<Export> {
    let (_, b, mut warnings) = linear_parts(cal, "Kalibr")?;
    let unit = plain(&cal.output_unit);
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# Kalibr scale-misalignment IMU intrinsics, exported by accelcal ({} fit of {}, g = {} \
         m/s^2).",
        plain(&cal.fit.method),
        cal.model,
        cal.g_local
    );
    out.push_str(
        "# This file has the shape of the IMU block Kalibr writes after a camera-IMU calibration \
         with\n# --imu-models scale-misalignment (Kalibr reads no intrinsics from its input imu \
         yaml): use it\n# to compare with Kalibr's estimate, or to correct readings with Kalibr's \
         model below.\n",
    );
    let _ = writeln!(
        out,
        "# Model: a_meas = M * a + b, a in m/s^2 in Kalibr's IMU frame, M lower-triangular;\n\
         # a_imu = accelcal_q * a_accelcal (accelcal's calibrated frame, a rotation gravity \
         cannot see)."
    );
    if !is_ms2(&cal.output_unit) {
        let w = format!(
            "Kalibr expects raw accelerations in m/s²; this sensor's unit is '{unit}', so M is \
             in {unit} per m/s² and b in {unit}: calibrate a log in m/s² for a file Kalibr's \
             users can compare"
        );
        let _ = writeln!(out, "# Warning: {}", w.replace('²', "^2"));
        warnings.push(w);
    }
    let (l, q) = kalibr_frame(cal);
    let angle = Rotation3::from_matrix_unchecked(q).angle();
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
    yaml_matrix(&mut out, "accelcal_q", &q);
    yaml_vector(&mut out, "accelcal_bias", &b);
    if let Some(g) = gyro {
        let (text, gyro_warnings) = gyro_block(&q, g)?;
        out.push_str(&text);
        warnings.extend(gyro_warnings);
    }
    Ok(Export {
        text: out,
        gyro_text: None,
        warnings,
    })
}

/// True for the spellings of m/s² that a calibration's unit may have.
pub(crate) fn is_ms2(unit: &str) -> bool {
    matches!(unit, "m/s^2" | "m/s2" | "m/s²")
}

/// A YAML 1.1 float that reads back as exactly `v`: the shortest round-trip digits in
/// exponent form, with a decimal point and a signed exponent (`1.0e+0`, `-2.5e-3`), which
/// every YAML 1.1 reader (PyYAML included) takes as a float and not as text or an integer.
pub(crate) fn yaml_float(v: f64) -> String {
    let s = format!("{v:e}");
    let (mantissa, exponent) = s.split_once('e').unwrap_or((&s, "0"));
    let mantissa = if mantissa.contains('.') {
        mantissa.to_string()
    } else {
        format!("{mantissa}.0")
    };
    let sign = if exponent.starts_with('-') { "" } else { "+" };
    format!("{mantissa}e{sign}{exponent}")
}

/// `    NAME:` and the three rows of `m` as YAML lists, at Kalibr's indentation.
fn yaml_matrix(out: &mut String, name: &str, m: &Matrix3<f64>) {
    let _ = writeln!(out, "    {name}:");
    for r in 0..3 {
        let cells: Vec<String> = (0..3).map(|c| yaml_float(m[(r, c)])).collect();
        let _ = writeln!(out, "    - [{}]", cells.join(", "));
    }
}

/// `  NAME: [x, y, z]`.
fn yaml_vector(out: &mut String, name: &str, v: &Vector3<f64>) {
    let cells: Vec<String> = v.iter().map(|&x| yaml_float(x)).collect();
    let _ = writeln!(out, "  {name}: [{}]", cells.join(", "));
}

/// The `gyroscopes` block of Kalibr's YAML for `g`, in the IMU frame that `q` rotates
/// accelcal's calibrated frame to, and its warnings.
fn gyro_block(q: &Matrix3<f64>, g: &GyroCalibration) -> Result<(String, Vec<String>)> {
    super::gyro_inverse(g)?;
    let mut warnings = Vec::new();
    let unit = plain(&g.unit);
    let mut out = String::new();
    // Raw units per rad/s of the unit: Kalibr's raw rate is in rad/s.
    let per_rad = match unit_scale(&g.unit) {
        Some(s) => s,
        None => {
            let w = format!(
                "Kalibr expects raw rates in rad/s; this gyroscope's unit is '{unit}', so M_g is \
                 in {unit} per rad/s"
            );
            let _ = writeln!(out, "  # Warning: {w}");
            warnings.push(w);
            1.0
        }
    };
    let m = Matrix3::from_diagonal(&g.model.scale) * g.model.misalignment * q.transpose() / per_rad;
    let (l, c) = lq(&m);
    let b = g.model.bias / per_rad;
    let _ = writeln!(
        out,
        "  # gyroscope ({} fit, {} pairs): w_meas = M * C_gyro_i * w + b, rad/s; A (g-sensitivity) \
         not estimated by accelcal.",
        plain(&g.fit.method),
        g.fit.pairs
    );
    let _ = writeln!(out, "  gyroscopes:");
    for (name, mat) in [("M", &l), ("A", &Matrix3::zeros()), ("C_gyro_i", &c)] {
        yaml_matrix(&mut out, name, mat);
    }
    yaml_vector(&mut out, "accelcal_gyro_bias", &b);
    Ok((out, warnings))
}

#[cfg(test)]
mod tests {
    use super::super::testing::{calibration, gyro, sample, yaml_numbers};
    use super::*;
    use crate::model::Inverse;

    /// Kalibr's M is lower-triangular, and its model with the file's b and accelcal_q gives
    /// accelcal's own calibrated reading: M⁻¹·(raw − b) = accelcal_q·a.
    #[test]
    fn kalibr_model_on_the_file_reproduces_accelcals_reading() {
        let cal = calibration(sample(false), "m/s^2");
        let export = to_kalibr(&cal, None).unwrap();
        assert!(export.warnings.is_empty(), "{:?}", export.warnings);
        let l = Matrix3::from_row_slice(&yaml_numbers(&export.text, "M", 0));
        let q = Matrix3::from_row_slice(&yaml_numbers(&export.text, "accelcal_q", 0));
        let b = Vector3::from_row_slice(&yaml_numbers(&export.text, "accelcal_bias", 0));
        assert_eq!([l[(0, 1)], l[(0, 2)], l[(1, 2)]], [0.0; 3]);
        assert!(l.diagonal().iter().all(|&d| d > 0.0));
        assert!((b[2] - 9.873 * 0.0349).abs() < 1e-12);
        let raw = Vector3::new(-8.42, 0.067, 5.245);
        let ours = Inverse::new(&cal.coefficients)
            .unwrap()
            .apply(&raw)
            .unwrap()
            * 9.81;
        let theirs = l.try_inverse().unwrap() * (raw - b);
        assert!((q * ours - theirs).amax() < 1e-12, "{ours} vs {theirs}");
    }

    /// Every number is written as a YAML 1.1 float (digits, a point, a signed exponent) that
    /// reads back exactly.
    #[test]
    fn numbers_are_yaml_floats_that_read_back_exactly() {
        for (v, want) in [(1.0, "1.0e+0"), (-2.5e-3, "-2.5e-3"), (0.0, "0.0e+0")] {
            assert_eq!(yaml_float(v), want);
        }
        for v in [1.003_565_870_493_249_5, 9.81, -1e-300, 6.02e23, 0.1 + 0.2] {
            let s = yaml_float(v);
            let (mantissa, exponent) = s.split_once('e').unwrap();
            assert!(mantissa.contains('.'), "{s}");
            assert!(exponent.starts_with(['+', '-']), "{s}");
            assert_eq!(s.parse::<f64>().unwrap(), v);
        }
    }

    /// A calibration in counts is said, in the warning and in the file.
    #[test]
    fn a_counts_unit_is_said_in_the_file() {
        let e = to_kalibr(&calibration(sample(false), "count"), None).unwrap();
        assert_eq!(e.warnings.len(), 1, "{:?}", e.warnings);
        assert!(e.warnings[0].contains("count per m/s²"), "{:?}", e.warnings);
        assert!(e.text.contains("# Warning: Kalibr expects"), "{}", e.text);
    }

    /// Kalibr's M_g is lower-triangular and M_g·C_gyro_i·(Q·ω) is the raw reading (in rad/s)
    /// of the rate ω of accelcal's frame, also for a gyroscope in deg/s.
    #[test]
    fn kalibr_gyro_block_reproduces_the_raw_reading() {
        use crate::coefficients::{COUNT, Coefficients};
        let mut c = Coefficients([0.0; COUNT]);
        c.0[..3].copy_from_slice(&[9.85, 9.78, 9.87]);
        c.0[6] = 2e-3;
        c.0[7] = -3e-3;
        c.0[9] = 1e-3;
        let cal = calibration(c, "m/s^2");
        let (_, q) = kalibr_frame(&cal);
        for (unit, per_rad) in [("rad/s", 1.0), ("deg/s", 180.0 / std::f64::consts::PI)] {
            let g = gyro(unit, per_rad);
            let text = to_kalibr(&cal, Some(&g)).unwrap().text;
            let m = Matrix3::from_row_slice(&yaml_numbers(&text, "M", 1));
            let rot = Matrix3::from_row_slice(&yaml_numbers(&text, "C_gyro_i", 0));
            let b = Vector3::from_row_slice(&yaml_numbers(&text, "accelcal_gyro_bias", 0));
            assert_eq!([m[(0, 1)], m[(0, 2)], m[(1, 2)]], [0.0; 3]);
            assert!((rot * rot.transpose() - Matrix3::identity()).amax() < 1e-14);
            let w = Vector3::new(0.3, -0.5, 0.8);
            let raw = g.model.forward(&w) / per_rad;
            assert!((m * rot * (q * w) + b - raw).amax() < 1e-13, "{unit}");
        }
    }
}
