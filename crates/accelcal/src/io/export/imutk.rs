//! imu_tk (`.calib`, read by `CalibratedTriad::load`): a = T·K·(raw − b), T the
//! misalignment matrix with unit diagonal, K = diag(s) the scale matrix. With
//! D = diag(E⁻¹): T = E⁻¹·D⁻¹, K = D·diag(g/K_i), b = K⊙A0. For the gauge models E is
//! upper unit-triangular, so D = I, T = E⁻¹ (imu_tk's "body frame" form) and s_i = g/K_i.
//! The file holds T (3 rows), a blank line, K (3 rows), a blank line, b (3 rows).
//!
//! The gyroscope (`gyro.calib`, issue 12): accelcal's model is raw = diag(K)·E·ω + b, ω in
//! rad/s in the accelerometer's calibrated frame, so ω = T_g·K_g·(raw − b_g) with
//! D = diag(E⁻¹), T_g = E⁻¹·D⁻¹, K_g = D·diag(1/K), b_g = b. ω comes out in rad/s in
//! accelcal's accelerometer frame, which for the gauge models is imu_tk's own accelerometer
//! frame (the `acc.calib` written beside it).

use super::{Export, linear_parts};
use crate::calibration::Calibration;
use crate::error::Result;
use crate::gyro::GyroCalibration;
use nalgebra::{Matrix3, Vector3};
use std::fmt::Write;

/// The imu_tk `.calib` file of `cal` (calibrated output in m/s² with the calibration's g),
/// and the `gyro.calib` of `gyro` as [`Export::gyro_text`] when given.
pub fn to_imutk(cal: &Calibration, gyro: Option<&GyroCalibration>) -> Result<Export> {
    let (e_inv, b, warnings) = linear_parts(cal, "imu_tk")?;
    let d = e_inv.diagonal();
    let t = e_inv * Matrix3::from_diagonal(&d.map(|v| 1.0 / v));
    let s = d.component_mul(&cal.coefficients.k().map(|k| cal.g_local / k));
    Ok(Export {
        text: imutk_layout(&t, &s, &b),
        gyro_text: gyro.map(gyro_to_imutk).transpose()?,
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

fn row(out: &mut String, values: &[f64]) {
    let cells: Vec<String> = values.iter().map(|v| format!("{v:.17e}")).collect();
    let _ = writeln!(out, "{}", cells.join(" "));
}

/// The imu_tk `gyro.calib` text of `g` (ω in rad/s; see the module).
pub fn gyro_to_imutk(g: &GyroCalibration) -> Result<String> {
    let e_inv = super::gyro_inverse(g)?;
    let d = e_inv.diagonal();
    let t = e_inv * Matrix3::from_diagonal(&d.map(|v| 1.0 / v));
    let s = d.component_div(&g.model.scale);
    Ok(imutk_layout(&t, &s, &g.model.bias))
}

#[cfg(test)]
mod tests {
    use super::super::testing::{calibration, gyro, numbers, sample};
    use super::*;
    use crate::model::Inverse;

    /// imu_tk's formula applied to the exported numbers must give exactly accelcal's own
    /// calibrated reading (to rounding, 1e-12 m/s²), for triangular and full misalignments.
    #[test]
    fn imutk_file_reproduces_accelcals_calibrated_reading() {
        for full in [false, true] {
            let cal = calibration(sample(full), "m/s^2");
            let export = to_imutk(&cal, None).unwrap();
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

    #[test]
    fn quadratic_terms_are_dropped_with_a_warning() {
        let mut c = sample(false);
        c.0[12] = 1e-3;
        let export = to_imutk(&calibration(c, "m/s^2"), None).unwrap();
        assert_eq!(export.warnings.len(), 1, "{:?}", export.warnings);
        assert!(export.warnings[0].contains(" mg "), "{:?}", export.warnings);
    }

    /// imu_tk's formula on the exported numbers gives accelcal's own calibrated rate.
    #[test]
    fn imutk_gyro_file_reproduces_accelcals_rate() {
        let g = gyro("rad/s", 1.0);
        let v = numbers(&gyro_to_imutk(&g).unwrap());
        assert_eq!(v.len(), 21);
        let t = Matrix3::from_row_slice(&v[0..9]);
        let k = Matrix3::from_row_slice(&v[9..18]);
        let b = Vector3::new(v[18], v[19], v[20]);
        assert_eq!(t.diagonal(), Vector3::repeat(1.0));
        let raw = Vector3::new(0.7, -1.2, 2.1);
        let ours = g.model.inverse_matrix().unwrap() * (raw - g.model.bias);
        assert!((ours - t * k * (raw - b)).amax() < 1e-14);
    }
}
