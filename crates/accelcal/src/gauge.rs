//! The gauge freedom of gravity-only calibration (docs/model.md, Gauges): the RQ mapping of any
//! coefficient set into the upper-triangular gauge, covariance and Cramér–Rao bounds, and the rank
//! check that names unobservable coefficients.

use crate::coefficients::{COUNT, Category, Coefficients, NAMES};
use nalgebra::{DMatrix, Matrix3, Rotation3, Vector3};

/// RQ decomposition M = R·Q of a 3×3 matrix: R upper-triangular with positive diagonal, Q
/// orthogonal. Built by Gram–Schmidt from the last row up (twice, for orthogonality to
/// rounding), which is exact enough for the near-diagonal matrices of a sensor.
/// Returns None when M is singular.
pub fn rq(m: &Matrix3<f64>) -> Option<(Matrix3<f64>, Matrix3<f64>)> {
    let rows = [
        m.row(0).transpose(),
        m.row(1).transpose(),
        m.row(2).transpose(),
    ];
    let mut q = [Vector3::zeros(); 3];
    let mut r = Matrix3::zeros();
    for i in (0..3).rev() {
        let mut v = rows[i];
        for _ in 0..2 {
            for j in i + 1..3 {
                let c = v.dot(&q[j]);
                v -= c * q[j];
            }
        }
        let norm = v.norm();
        if !(norm > 1e-300) || !norm.is_finite() {
            return None;
        }
        q[i] = v / norm;
        for (j, qj) in q.iter().enumerate().skip(i) {
            r[(i, j)] = rows[i].dot(qj);
        }
    }
    let q = Matrix3::from_rows(&[q[0].transpose(), q[1].transpose(), q[2].transpose()]);
    Some((r, q))
}

/// A coefficient set expressed in the gauge12 frame, with the rotation that leads there.
#[derive(Clone, Copy, Debug)]
pub struct Gauged {
    /// The coefficients in the gauge frame (Eyz = Ezy = Ezx = 0).
    pub coefficients: Coefficients,
    /// Q: the rotation from the reference frame to the gauge frame (A' = Q·A).
    pub rotation: Matrix3<f64>,
}

impl Gauged {
    /// The angle of Q (rad).
    pub fn angle(&self) -> f64 {
        Rotation3::from_matrix_unchecked(self.rotation).angle()
    }
}

/// Maps `c` into the gauge12 frame: M = diag(K)·E = R·Q, K'_i = R_ii, E' = diag(K')⁻¹·R,
/// A0'_i = K_i·A0_i/K'_i, K2 kept. Returns None when M is singular or Q is a reflection.
pub fn to_gauge12(c: &Coefficients) -> Option<Gauged> {
    let (r, q) = rq(&c.linear_matrix())?;
    if q.determinant() <= 0.0 {
        return None;
    }
    let k_new = r.diagonal();
    let e_new = Matrix3::from_diagonal(&k_new.map(|v| 1.0 / v)) * r;
    let a0_new = c.k().component_mul(&c.a0()).component_div(&k_new);
    let mut out = Coefficients::from_parts(k_new, a0_new, &e_new, c.k2());
    // Exactly zero below the diagonal, not rounding residue.
    for i in [8, 10, 11] {
        out.0[i] = 0.0;
    }
    Some(Gauged {
        coefficients: out,
        rotation: q,
    })
}

/// The inverse mapping: coefficients `g` of the gauge frame expressed in a frame rotated by
/// `q` from it, i.e. M = R·Q with R = diag(K')·E' (how a paper15 fit is returned).
pub fn from_gauge(g: &Coefficients, q: &Matrix3<f64>) -> Coefficients {
    let m = g.linear_matrix() * q;
    let k = m.diagonal();
    let e = Matrix3::from_diagonal(&k.map(|v| 1.0 / v)) * m;
    let a0 = g.k().component_mul(&g.a0()).component_div(&k);
    Coefficients::from_parts(k, a0, &e, g.k2())
}

/// Singular value ratio below which JᵀJ counts as rank-deficient.
pub const RANK_RATIO: f64 = 1e-10;

/// The covariance structure (JᵀJ)⁻¹ of a fit, computed on column-scaled J so that units do
/// not masquerade as ill-conditioning.
#[derive(Clone, Debug)]
pub struct Information {
    /// Canonical indices of the columns of J.
    pub free: Vec<usize>,
    /// (JᵀJ)⁻¹ in canonical units (p × p), through the pseudo-inverse when rank-deficient.
    pub inverse: DMatrix<f64>,
    /// Smallest over largest singular value of the column-scaled J.
    pub ratio: f64,
    /// Canonical indices of the coefficients that take part in a near-null direction.
    pub unobservable: Vec<usize>,
    /// The near-null directions themselves (in canonical units, unit norm in scaled units).
    pub null_directions: Vec<Vec<f64>>,
}

impl Information {
    /// Analyses the Jacobian `j` (m × p) whose columns are the canonical coefficients `free`.
    pub fn new(j: &DMatrix<f64>, free: &[usize]) -> Information {
        let p = free.len();
        let scale: Vec<f64> = (0..p)
            .map(|c| {
                let n = j.column(c).norm();
                if n > 0.0 { n } else { 1.0 }
            })
            .collect();
        // With fewer rows than columns the SVD would return only m singular values and hide
        // the null space; zero rows change nothing in JᵀJ and make it visible.
        let mut js = if j.nrows() < p {
            j.clone().resize_vertically(p, 0.0)
        } else {
            j.clone()
        };
        for (c, s) in scale.iter().enumerate() {
            js.column_mut(c).scale_mut(1.0 / s);
        }
        let svd = js.svd(false, true);
        let v_t = svd.v_t.expect("V requested");
        let smax = svd.singular_values.max();
        let ratio = if smax > 0.0 {
            svd.singular_values.min() / smax
        } else {
            0.0
        };
        let mut inverse = DMatrix::zeros(p, p);
        let mut unobservable = Vec::new();
        let mut null_directions = Vec::new();
        for (k, &s) in svd.singular_values.iter().enumerate() {
            let v = v_t.row(k);
            if s <= RANK_RATIO * smax {
                let dir: Vec<f64> = (0..p).map(|c| v[c] / scale[c]).collect();
                for c in 0..p {
                    if v[c].abs() > 0.1 && !unobservable.contains(&free[c]) {
                        unobservable.push(free[c]);
                    }
                }
                null_directions.push(dir);
                continue;
            }
            for a in 0..p {
                for b in 0..p {
                    inverse[(a, b)] += v[a] * v[b] / (s * s * scale[a] * scale[b]);
                }
            }
        }
        unobservable.sort_unstable();
        Information {
            free: free.to_vec(),
            inverse,
            ratio,
            unobservable,
            null_directions,
        }
    }

    /// True when JᵀJ is numerically singular.
    pub fn is_rank_deficient(&self) -> bool {
        !self.unobservable.is_empty()
    }

    /// 1σ of each free coefficient for a residual variance `s2` (s²·diag((JᵀJ)⁻¹))^½, in
    /// canonical order over all 15 (None for coefficients that are not free or not observable).
    pub fn std(&self, s2: f64) -> [Option<f64>; COUNT] {
        let mut out = [None; COUNT];
        for (c, &k) in self.free.iter().enumerate() {
            if !self.unobservable.contains(&k) {
                out[k] = Some((s2 * self.inverse[(c, c)]).sqrt());
            }
        }
        out
    }

    /// Names of the unobservable coefficients, for messages.
    pub fn unobservable_names(&self) -> Vec<&'static str> {
        self.unobservable.iter().map(|&k| NAMES[k]).collect()
    }
}

/// Cramér–Rao lower bound (1σ per free coefficient) for white noise `noise_g` (g per axis) on
/// each position mean: CRLB = 4σ_n²·(JᵀJ)⁻¹ at the truth. δ_j ≈ 2·A_j·n_j has
/// variance 4σ_n² because |A_j| = 1.
pub fn crlb(info: &Information, noise_g: f64) -> [Option<f64>; COUNT] {
    info.std(4.0 * noise_g * noise_g)
}

/// A coefficient is not identifiable when its 1σ is larger than this, in physical terms: 1 %
/// of the axis's scale factor (for K, and for K2 per g²), 10 mg of bias, 10 mrad (0.57°) of
/// misalignment. That is what an uncalibrated MEMS accelerometer is typically off by, so a 1σ
/// beyond it means the data did not fix the coefficient. A 1σ is never judged against the
/// value itself: a good sensor's biases and misalignments are near zero.
pub const LOOSE_SCALE: f64 = 0.01;
/// See [`LOOSE_SCALE`] (g).
pub const LOOSE_BIAS_G: f64 = 0.01;
/// See [`LOOSE_SCALE`] (rad).
pub const LOOSE_MISALIGNMENT: f64 = 0.01;

/// The largest 1σ of coefficient `k` that counts as identified ([`LOOSE_SCALE`]), in its own
/// unit, with `c` the fitted coefficients (for the scale factors).
pub fn loose_limit(c: &Coefficients, k: usize) -> f64 {
    match Category::of(k) {
        Category::Scale => LOOSE_SCALE * c.0[k].abs(),
        Category::Bias => LOOSE_BIAS_G,
        Category::Misalignment => LOOSE_MISALIGNMENT,
        Category::Quadratic => LOOSE_SCALE * c.0[k - crate::coefficients::K2].abs(),
    }
}

/// Coefficients whose 1σ is large in physical terms ([`loose_limit`]), or unknown: not
/// identifiable from this data.
pub fn not_identifiable(
    c: &Coefficients,
    std: &[Option<f64>; COUNT],
    free: &[usize],
) -> Vec<usize> {
    free.iter()
        .copied()
        .filter(|&k| match std[k] {
            Some(s) => !(s <= loose_limit(c, k)),
            None => true,
        })
        .collect()
}

/// The 1σ of coefficient `k` in words a user can act on: % of the scale factor, mg of bias,
/// mrad of misalignment ("unknown" when it cannot be computed).
pub fn std_in_words(c: &Coefficients, std: &[Option<f64>; COUNT], k: usize) -> String {
    let Some(s) = std[k] else {
        return "unknown (not observable)".into();
    };
    match Category::of(k) {
        Category::Scale => format!("{:.2} %", 100.0 * s / c.0[k].abs()),
        Category::Bias => format!("{:.1} mg", 1e3 * s),
        Category::Misalignment => format!("{:.1} mrad", 1e3 * s),
        Category::Quadratic => format!(
            "{:.2} % per g²",
            100.0 * s / c.0[k - crate::coefficients::K2].abs()
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coefficients::TABLE2;

    fn reference(section: &str, key: &str) -> Vec<f64> {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../data/paper/reference_values.toml"
        ))
        .unwrap();
        let doc: toml::Table = text.parse().unwrap();
        doc[section][key]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_float().or(v.as_integer().map(|i| i as f64)).unwrap())
            .collect()
    }

    #[test]
    fn rq_reconstructs_and_is_triangular_and_orthogonal() {
        let m = TABLE2.linear_matrix();
        let (r, q) = rq(&m).unwrap();
        assert!((r * q - m).amax() < 1e-12);
        assert!((q * q.transpose() - Matrix3::identity()).amax() < 1e-15);
        assert_eq!([r[(1, 0)], r[(2, 0)], r[(2, 1)]], [0.0; 3]);
        assert!(r.diagonal().iter().all(|&d| d > 0.0));
    }

    #[test]
    fn table2_in_gauge12_matches_the_independent_numpy_values() {
        let g = to_gauge12(&TABLE2).unwrap();
        let want = reference("gauge12_truth", "values");
        for k in 0..COUNT {
            let tol = 1e-12 * want[k].abs().max(1e-6);
            assert!(
                (g.coefficients.0[k] - want[k]).abs() <= tol,
                "{}: {} vs {}",
                NAMES[k],
                g.coefficients.0[k],
                want[k]
            );
        }
        let arcsec = g.angle().to_degrees() * 3600.0;
        assert!((arcsec - 146.521).abs() < 1e-3, "{arcsec}");
    }

    #[test]
    fn fewer_rows_than_coefficients_is_rank_deficient() {
        // A Vandermonde matrix: full row rank 6, so exactly three null directions.
        let j = DMatrix::from_fn(6, 9, |r, c| (1.0 + r as f64 / 5.0).powi(c as i32));
        let info = Information::new(&j, &(0..9).collect::<Vec<_>>());
        assert!(info.is_rank_deficient());
        assert_eq!(info.null_directions.len(), 3);
    }

    #[test]
    fn from_gauge_undoes_to_gauge12() {
        let g = to_gauge12(&TABLE2).unwrap();
        let back = from_gauge(&g.coefficients, &g.rotation);
        for k in 0..COUNT {
            assert!((back.0[k] - TABLE2.0[k]).abs() < 1e-12 * TABLE2.0[k].abs().max(1.0));
        }
    }
}
