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

use super::{Export, linear_parts};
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

/// The `gyroscopes` block of Kalibr's YAML for `g`, in the IMU frame of `cal`'s export.
pub fn gyro_to_kalibr(cal: &Calibration, g: &GyroCalibration) -> Result<Export> {
    super::gyro_inverse(g)?;
    let mut warnings = Vec::new();
    // Raw units per rad/s of the unit: Kalibr's raw rate is in rad/s.
    let per_rad = match unit_scale(&g.unit) {
        Some(s) => s,
        None => {
            warnings.push(format!(
                "Kalibr expects raw rates in rad/s; this gyroscope's unit is '{}', so M_g is \
                 in {} per rad/s",
                g.unit, g.unit
            ));
            1.0
        }
    };
    let (_, q) = kalibr_frame(cal);
    let m = Matrix3::from_diagonal(&g.model.scale) * g.model.misalignment * q.transpose() / per_rad;
    let (l, c) = lq(&m);
    let b = g.model.bias / per_rad;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "  # gyroscope ({} fit, {} pairs): w_meas = M * C_gyro_i * w + b, rad/s; A (g-sensitivity) \
         not estimated by accelcal.",
        g.fit.method, g.fit.pairs
    );
    let _ = writeln!(out, "  gyroscopes:");
    for (name, mat) in [("M", &l), ("A", &Matrix3::zeros()), ("C_gyro_i", &c)] {
        yaml_matrix(&mut out, name, mat);
    }
    yaml_vector(&mut out, "accelcal_gyro_bias", &b);
    Ok(Export {
        text: out,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::super::testing::{calibration, gyro, numbers, sample};
    use super::*;

    /// Kalibr's M must be lower-triangular and reproduce the raw reading of a calibrated
    /// acceleration up to the rotation the file states (|M_k·a'| vs |M·a| with a' = Q·a).
    #[test]
    fn kalibr_matrix_is_lower_triangular_and_equivalent_up_to_a_rotation() {
        let cal = calibration(sample(false), "m/s^2");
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
        let cal = calibration(c, "pulse");
        let (_, q) = kalibr_frame(&cal);
        for (unit, per_rad) in [("rad/s", 1.0), ("deg/s", 180.0 / std::f64::consts::PI)] {
            let g = gyro(unit, per_rad);
            let v = numbers(&gyro_to_kalibr(&cal, &g).unwrap().text);
            let m = Matrix3::from_row_slice(&v[v.len() - 30..v.len() - 21]);
            let rot = Matrix3::from_row_slice(&v[v.len() - 12..v.len() - 3]);
            assert_eq!([m[(0, 1)], m[(0, 2)], m[(1, 2)]], [0.0; 3]);
            assert!((rot * rot.transpose() - Matrix3::identity()).amax() < 1e-14);
            let w = Vector3::new(0.3, -0.5, 0.8);
            let raw = (g.model.forward(&w) - g.model.bias) / per_rad;
            assert!((m * rot * (q * w) - raw).amax() < 1e-13, "{unit}");
        }
    }
}
