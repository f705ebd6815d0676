//! The gyroscope's error model: raw = K ⊙ (E·ω) + b, ω in rad/s in the accelerometer's
//! calibrated frame, K the scale (raw units per rad/s), E unit-diagonal, b the bias (raw).

use nalgebra::{Matrix3, Vector3};

/// Row and column of each misalignment of E, in the order of the fit's parameters.
pub const E_CELLS: [(usize, usize); 6] = [(0, 1), (0, 2), (1, 0), (1, 2), (2, 0), (2, 1)];

/// Names of the nine fitted coefficients (scale, then E's off-diagonals by row and column),
/// for messages: `Egxy` is row x, column y of E.
pub const NAMES: [&str; 9] = [
    "Kgx", "Kgy", "Kgz", "Egxy", "Egxz", "Egyx", "Egyz", "Egzx", "Egzy",
];

/// The coefficients of one gyroscope.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GyroModel {
    /// K: raw units per rad/s, per axis.
    pub scale: Vector3<f64>,
    /// b: the reading at rest (raw units), per axis.
    pub bias: Vector3<f64>,
    /// E: unit diagonal; off-diagonals are the axes' misalignments (rad).
    pub misalignment: Matrix3<f64>,
}

impl GyroModel {
    /// An ideal gyroscope reading `scale` raw units per rad/s on every axis.
    pub fn ideal(scale: f64) -> GyroModel {
        GyroModel {
            scale: Vector3::repeat(scale),
            bias: Vector3::zeros(),
            misalignment: Matrix3::identity(),
        }
    }

    /// The raw reading under the angular rate `w` (rad/s).
    pub fn forward(&self, w: &Vector3<f64>) -> Vector3<f64> {
        self.scale.component_mul(&(self.misalignment * w)) + self.bias
    }

    /// M = E⁻¹·diag(1/K): ω = M·(raw − b). None when E or K is singular or not finite.
    pub fn inverse_matrix(&self) -> Option<Matrix3<f64>> {
        let m =
            self.misalignment.try_inverse()? * Matrix3::from_diagonal(&self.scale.map(|k| 1.0 / k));
        m.iter().all(|v| v.is_finite()).then_some(m)
    }

    /// Calibrated angular rates (rad/s) of raw readings; None when the model is singular.
    pub fn calibrate(&self, raw: &[Vector3<f64>]) -> Option<Vec<Vector3<f64>>> {
        let m = self.inverse_matrix()?;
        Some(raw.iter().map(|w| m * (w - self.bias)).collect())
    }

    /// The nine fitted parameters: K, then E's off-diagonals in [`E_CELLS`] order.
    pub fn params(&self) -> [f64; 9] {
        let mut p = [0.0; 9];
        for i in 0..3 {
            p[i] = self.scale[i];
        }
        for (k, &(r, c)) in E_CELLS.iter().enumerate() {
            p[3 + k] = self.misalignment[(r, c)];
        }
        p
    }

    /// Sets K and E from the nine parameters of [`GyroModel::params`].
    pub fn set_params(&mut self, p: &[f64]) {
        for i in 0..3 {
            self.scale[i] = p[i];
        }
        for (k, &(r, c)) in E_CELLS.iter().enumerate() {
            self.misalignment[(r, c)] = p[3 + k];
        }
    }
}

/// Raw units per rad/s of a named unit: 1 for rad/s, 180/π for deg/s. None for units whose
/// scale is not known from the name (counts, LSB, …).
pub fn unit_scale(unit: &str) -> Option<f64> {
    match unit.trim() {
        "rad/s" | "rad/sec" => Some(1.0),
        "deg/s" | "°/s" | "dps" | "deg/sec" => Some(180.0 / std::f64::consts::PI),
        _ => None,
    }
}
