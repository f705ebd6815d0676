//! The 15 named error coefficients of the static model (docs/model.md), their categories, and the
//! parameterizations ("models") that say which of them a fit may move (docs/model.md, Gauges).

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// Number of coefficients in the full static error model.
pub const COUNT: usize = 15;

/// Canonical coefficient names, in the canonical order of docs/model.md.
pub const NAMES: [&str; COUNT] = [
    "Kx", "Ky", "Kz", "A0x", "A0y", "A0z", "Exz", "Exy", "Eyz", "Eyx", "Ezy", "Ezx", "K2x", "K2y",
    "K2z",
];

/// Index of the first scale factor, bias, misalignment and quadratic coefficient.
pub const K: usize = 0;
/// Index of A0x (biases are 3..6).
pub const A0: usize = 3;
/// Index of Exz (misalignments are 6..12).
pub const E: usize = 6;
/// Index of K2x (quadratic terms are 12..15).
pub const K2: usize = 12;

/// Row and column in the matrix E of each misalignment coefficient, in canonical order:
/// E = [[1, Exz, Exy], [Eyz, 1, Eyx], [Ezy, Ezx, 1]].
pub const E_CELLS: [(usize, usize); 6] = [(0, 1), (0, 2), (1, 0), (1, 2), (2, 0), (2, 1)];

/// The four coefficient categories that the paper's scheme optimizes in turn (§5.3.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Category {
    /// Scale factors Kx, Ky, Kz (output unit per g).
    Scale,
    /// Biases A0x, A0y, A0z (g).
    Bias,
    /// Misalignments Exz … Ezx (rad).
    Misalignment,
    /// Quadratic coefficients K2x, K2y, K2z (output unit per g²).
    Quadratic,
}

impl Category {
    /// The categories in the order of the paper's four phases.
    pub const ALL: [Category; 4] = [
        Category::Scale,
        Category::Bias,
        Category::Misalignment,
        Category::Quadratic,
    ];

    /// Canonical indices of this category's coefficients.
    pub fn indices(self) -> std::ops::Range<usize> {
        match self {
            Category::Scale => K..A0,
            Category::Bias => A0..E,
            Category::Misalignment => E..K2,
            Category::Quadratic => K2..COUNT,
        }
    }

    /// The category of coefficient `index`.
    pub fn of(index: usize) -> Category {
        match index {
            0..3 => Category::Scale,
            3..6 => Category::Bias,
            6..12 => Category::Misalignment,
            _ => Category::Quadratic,
        }
    }

    /// The unit of this category's coefficients, with `output_unit` the sensor's raw unit.
    pub fn unit(self, output_unit: &str) -> String {
        match self {
            Category::Scale => format!("{output_unit}/g"),
            Category::Bias => "g".to_string(),
            Category::Misalignment => "rad".to_string(),
            Category::Quadratic => format!("{output_unit}/g²"),
        }
    }
}

/// Index of the coefficient called `name` (canonical spelling).
pub fn index_of(name: &str) -> Option<usize> {
    NAMES.iter().position(|n| *n == name)
}

/// One full set of the 15 coefficients, in canonical order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients(pub [f64; COUNT]);

impl Coefficients {
    /// The ideal sensor with scale factor `k` on every axis: no bias, misalignment or nonlinearity.
    pub fn ideal(k: f64) -> Self {
        let mut v = [0.0; COUNT];
        v[..3].fill(k);
        Coefficients(v)
    }

    /// Scale factors (output unit per g).
    pub fn k(&self) -> Vector3<f64> {
        Vector3::new(self.0[0], self.0[1], self.0[2])
    }

    /// Biases (g).
    pub fn a0(&self) -> Vector3<f64> {
        Vector3::new(self.0[3], self.0[4], self.0[5])
    }

    /// Quadratic coefficients (output unit per g²).
    pub fn k2(&self) -> Vector3<f64> {
        Vector3::new(self.0[12], self.0[13], self.0[14])
    }

    /// The misalignment matrix E with unit diagonal (rad off the diagonal).
    pub fn e_matrix(&self) -> Matrix3<f64> {
        let mut e = Matrix3::identity();
        for (k, &(r, c)) in E_CELLS.iter().enumerate() {
            e[(r, c)] = self.0[E + k];
        }
        e
    }

    /// M = diag(K)·E, the linear part of the model.
    pub fn linear_matrix(&self) -> Matrix3<f64> {
        Matrix3::from_diagonal(&self.k()) * self.e_matrix()
    }

    /// Builds a set from its parts: scale factors, biases, misalignment matrix (its diagonal is
    /// ignored) and quadratic coefficients.
    pub fn from_parts(
        k: Vector3<f64>,
        a0: Vector3<f64>,
        e: &Matrix3<f64>,
        k2: Vector3<f64>,
    ) -> Self {
        let mut v = [0.0; COUNT];
        for i in 0..3 {
            v[K + i] = k[i];
            v[A0 + i] = a0[i];
            v[K2 + i] = k2[i];
        }
        for (k, &(r, c)) in E_CELLS.iter().enumerate() {
            v[E + k] = e[(r, c)];
        }
        Coefficients(v)
    }

    /// True when every coefficient is finite.
    pub fn is_finite(&self) -> bool {
        self.0.iter().all(|v| v.is_finite())
    }
}

/// Which coefficients a fit may move; the others are held at given values (docs/model.md, Gauges).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Model {
    /// K, A0, Exz, Exy, Eyx, K2 free; Eyz = Ezy = Ezx = 0 (upper-triangular gauge).
    Gauge12,
    /// As gauge12 with K2 held fixed (at 0 or a given value).
    Gauge9,
    /// All 15 free (three rotation combinations unobservable from gravity alone).
    Paper15,
    /// K, A0 and the six misalignments free; K2 = 0 (turntable method only).
    Linear12,
    /// K and A0 free; E = identity and K2 = 0: the model of 9–11 poses, too few to separate
    /// misalignments from noise.
    #[serde(rename = "scale-bias")]
    ScaleBias,
}

/// Canonical indices of gauge12's free coefficients.
const GAUGE12: [usize; 12] = [0, 1, 2, 3, 4, 5, 6, 7, 9, 12, 13, 14];
const GAUGE9: [usize; 9] = [0, 1, 2, 3, 4, 5, 6, 7, 9];
const PAPER15: [usize; 15] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14];
const LINEAR12: [usize; 12] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11];
const SCALE_BIAS: [usize; 6] = [0, 1, 2, 3, 4, 5];

impl Model {
    /// Every model, in the order the command line lists them.
    pub const ALL: [Model; 5] = [
        Model::Gauge12,
        Model::Gauge9,
        Model::Paper15,
        Model::Linear12,
        Model::ScaleBias,
    ];

    /// Canonical indices of the free coefficients.
    pub fn free(self) -> &'static [usize] {
        match self {
            Model::Gauge12 => &GAUGE12,
            Model::Gauge9 => &GAUGE9,
            Model::Paper15 => &PAPER15,
            Model::Linear12 => &LINEAR12,
            Model::ScaleBias => &SCALE_BIAS,
        }
    }

    /// Number of free coefficients p.
    pub fn dim(self) -> usize {
        self.free().len()
    }

    /// Canonical indices of the coefficients this model holds fixed.
    pub fn fixed(self) -> Vec<usize> {
        (0..COUNT).filter(|i| !self.free().contains(i)).collect()
    }

    /// True when the model fixes the calibrated frame (upper-triangular E), so that the
    /// gravity norm determines every free coefficient.
    pub fn is_gauge_fixed(self) -> bool {
        matches!(self, Model::Gauge12 | Model::Gauge9 | Model::ScaleBias)
    }

    /// The command-line and JSON name of the model.
    pub fn name(self) -> &'static str {
        match self {
            Model::Gauge12 => "gauge12",
            Model::Gauge9 => "gauge9",
            Model::Paper15 => "paper15",
            Model::Linear12 => "linear12",
            Model::ScaleBias => "scale-bias",
        }
    }
}

impl fmt::Display for Model {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Model {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Model::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| {
                format!(
                    "unknown model '{s}' (expected gauge12, gauge9, scale-bias, paper15 or \
                     linear12)"
                )
            })
    }
}

/// The paper's Table 2 preset: the simulation truth (and, in the paper, also its start).
pub const TABLE2: Coefficients = Coefficients([
    701.887665,
    701.777454,
    701.663265,
    -0.006662897,
    0.012276399,
    0.013897022,
    0.00040520,
    0.00077257,
    -0.00057700,
    -0.00033773,
    0.00022593,
    -0.00034751,
    0.0001134,
    0.0001765,
    0.0001762,
]);

/// The paper's Table 3 MCS-NAFSA identification result.
pub const TABLE3: Coefficients = Coefficients([
    701.887542,
    701.777946,
    701.663155,
    -0.006669367,
    0.012272449,
    0.013893412,
    0.00040370,
    0.00077564,
    -0.00057029,
    -0.00033027,
    0.00022029,
    -0.00034299,
    0.0001105,
    0.0001706,
    0.0001728,
]);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn e_matrix_places_each_name_where_spec_writes_it() {
        let e = TABLE2.e_matrix();
        assert_eq!(e[(0, 1)], 0.00040520); // Exz
        assert_eq!(e[(0, 2)], 0.00077257); // Exy
        assert_eq!(e[(1, 0)], -0.00057700); // Eyz
        assert_eq!(e[(1, 2)], -0.00033773); // Eyx
        assert_eq!(e[(2, 0)], 0.00022593); // Ezy
        assert_eq!(e[(2, 1)], -0.00034751); // Ezx
        let back = Coefficients::from_parts(TABLE2.k(), TABLE2.a0(), &e, TABLE2.k2());
        assert_eq!(back, TABLE2);
    }

    #[test]
    fn models_free_the_coefficients_spec_lists() {
        let names = |m: Model| m.free().iter().map(|&i| NAMES[i]).collect::<Vec<_>>();
        assert_eq!(
            names(Model::Gauge12),
            [
                "Kx", "Ky", "Kz", "A0x", "A0y", "A0z", "Exz", "Exy", "Eyx", "K2x", "K2y", "K2z"
            ]
        );
        assert_eq!(Model::Gauge9.fixed(), vec![8, 10, 11, 12, 13, 14]);
        assert_eq!(Model::Linear12.fixed(), vec![12, 13, 14]);
        assert_eq!("paper15".parse::<Model>(), Ok(Model::Paper15));
        assert!("gauge13".parse::<Model>().is_err());
        assert_eq!(Model::ScaleBias.fixed(), (6..15).collect::<Vec<_>>());
        assert_eq!("scale-bias".parse::<Model>(), Ok(Model::ScaleBias));
        assert_eq!(
            serde_json::to_string(&Model::ScaleBias).unwrap(),
            "\"scale-bias\""
        );
    }
}
