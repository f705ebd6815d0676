//! The gyroscope's part of the exports (issue 12).
//!
//! accelcal's gyroscope model is raw = diag(K)·E·ω + b, ω in rad/s in the accelerometer's
//! calibrated frame, so ω = E⁻¹·diag(1/K)·(raw − b).
//!
//! * **imu_tk** (`gyro.calib`): ω = T_g·K_g·(raw − b_g) with T_g unit-diagonal and K_g
//!   diagonal. With D = diag(E⁻¹): T_g = E⁻¹·D⁻¹, K_g = D·diag(1/K), b_g = b. ω comes out in
//!   rad/s in accelcal's accelerometer frame, which for the gauge models is imu_tk's own
//!   accelerometer frame (the `acc.calib` written beside it).
//! * **Kalibr** (`scale-misalignment`): ω_meas = M_g·C_gyro_i·ω_i + b with M_g
//!   lower-triangular, C_gyro_i the rotation from Kalibr's IMU frame i to the gyroscope's and
//!   ω_i = Q·ω (Q from the accelerometer's export). With raw in rad/s (a unit of deg/s is
//!   converted): LQ of diag(K)·E·Qᵀ gives M_g and C_gyro_i. Kalibr's g-sensitivity A is not
//!   estimated by accelcal and written as zero; the bias is a prior, as for the accelerometer.

use super::export::{Export, imutk_layout, kalibr_frame, lq, yaml_matrix, yaml_vector};
use crate::calibration::Calibration;
use crate::error::{Error, Result};
use crate::gyro::{GyroCalibration, unit_scale};
use nalgebra::Matrix3;
use std::fmt::Write;

/// E⁻¹ of the gyroscope, or an error for a singular one.
fn e_inverse(g: &GyroCalibration) -> Result<Matrix3<f64>> {
    g.model
        .misalignment
        .try_inverse()
        .filter(|m| m.iter().all(|v| v.is_finite()) && g.model.scale.iter().all(|k| *k != 0.0))
        .ok_or_else(|| Error::Data("the gyroscope's calibration is singular".into()))
}

/// The imu_tk `gyro.calib` text of `g` (ω in rad/s when the raw unit is; see the module).
pub fn gyro_to_imutk(g: &GyroCalibration) -> Result<Export> {
    let e_inv = e_inverse(g)?;
    let d = e_inv.diagonal();
    let t = e_inv * Matrix3::from_diagonal(&d.map(|v| 1.0 / v));
    let s = d.component_div(&g.model.scale);
    Ok(Export {
        text: imutk_layout(&t, &s, &g.model.bias),
        warnings: Vec::new(),
    })
}

/// The `gyroscopes` block of Kalibr's YAML for `g`, in the IMU frame of `cal`'s export.
pub fn gyro_to_kalibr(cal: &Calibration, g: &GyroCalibration) -> Result<Export> {
    e_inverse(g)?;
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
    use super::*;
    use crate::gyro::{GyroFitSummary, GyroModel, GyroStd};
    use nalgebra::Vector3;

    fn gyro(unit: &str, scale: f64) -> GyroCalibration {
        GyroCalibration {
            unit: unit.into(),
            model: GyroModel {
                scale: Vector3::new(1.01, 0.99, 1.02) * scale,
                bias: Vector3::new(0.01, -0.02, 0.005) * scale,
                misalignment: Matrix3::new(
                    1.0, 0.01, -0.004, 0.006, 1.0, 0.012, -0.009, 0.003, 1.0,
                ),
            },
            std: GyroStd {
                scale: Vector3::zeros(),
                bias: Vector3::zeros(),
                misalignment: Matrix3::zeros(),
            },
            fit: GyroFitSummary {
                method: "rotations".into(),
                pairs: 20,
                rms_direction_error_deg: [1.0, 0.01],
                drift: None,
            },
        }
    }

    fn numbers(text: &str) -> Vec<f64> {
        text.split(|c: char| c.is_whitespace() || c == '[' || c == ']' || c == ',')
            .filter_map(|s| s.parse().ok())
            .collect()
    }

    /// imu_tk's formula on the exported numbers gives accelcal's own calibrated rate.
    #[test]
    fn imutk_gyro_file_reproduces_accelcals_rate() {
        let g = gyro("rad/s", 1.0);
        let v = numbers(&gyro_to_imutk(&g).unwrap().text);
        assert_eq!(v.len(), 21);
        let t = Matrix3::from_row_slice(&v[0..9]);
        let k = Matrix3::from_row_slice(&v[9..18]);
        let b = Vector3::new(v[18], v[19], v[20]);
        assert_eq!(t.diagonal(), Vector3::repeat(1.0));
        let raw = Vector3::new(0.7, -1.2, 2.1);
        let ours = g.model.inverse_matrix().unwrap() * (raw - g.model.bias);
        assert!((ours - t * k * (raw - b)).amax() < 1e-14);
    }

    /// Kalibr's M_g is lower-triangular and M_g·C_gyro_i·(Q·ω) is the raw reading (in rad/s)
    /// of the rate ω of accelcal's frame, also for a gyroscope in deg/s.
    #[test]
    fn kalibr_gyro_block_reproduces_the_raw_reading() {
        use crate::calibration::FitSummary;
        use crate::coefficients::{COUNT, Coefficients, Model};
        let mut c = Coefficients([0.0; COUNT]);
        c.0[..3].copy_from_slice(&[9.85, 9.78, 9.87]);
        c.0[6] = 2e-3;
        c.0[7] = -3e-3;
        c.0[9] = 1e-3;
        let cal = Calibration::new(
            Model::Gauge9,
            &crate::calibration::Units::default(),
            c,
            [None; COUNT],
            FitSummary {
                method: "lm".into(),
                positions: 20,
                sigma: 0.0,
                residual_rms_g: 0.0,
                evaluations: 0,
                seed: None,
                runs: 1,
                stopped_by: Default::default(),
                accuracy: None,
            },
        );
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
