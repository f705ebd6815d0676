//! Scale and misalignment from the rotations between consecutive rests: each motion's
//! calibrated rate is integrated (exact per-step exponentials), the first rest's gravity
//! direction is rotated by it, and the result is compared with the next rest's direction in
//! the plane perpendicular to it (two residuals per pair, in rad). LM with the analytic
//! Jacobian of [`super::so3::rotation_and_derivative`].

use super::model::{E_CELLS, GyroModel, NAMES};
use super::motion::{Motion, Rest};
use super::so3::{rotation, rotation_and_derivative, skew};
use crate::coefficients::Coefficients;
use crate::error::{Error, Result};
use crate::gauge::Information;
use crate::model::Inverse;
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Matrix3, Owned, SymmetricEigen, Vector3};

/// One pair of consecutive rests, ready for the fit.
#[derive(Clone, Debug)]
struct Pair<'a> {
    /// The motion between them.
    motion: &'a Motion<'a>,
    /// The gyroscope's bias, kept through the fit.
    bias: Vector3<f64>,
    /// The first rest's gravity direction.
    up_from: Vector3<f64>,
    /// Two unit vectors perpendicular to the second rest's direction.
    basis: [Vector3<f64>; 2],
    /// 1/σ of each residual.
    weight: f64,
}

/// The least-squares problem over the nine parameters K, E.
struct RotationProblem<'a> {
    pairs: &'a [Pair<'a>],
    model: GyroModel,
}

impl RotationProblem<'_> {
    fn residuals_of(&self, m: &Matrix3<f64>) -> DVector<f64> {
        use rayon::prelude::*;
        let ups: Vec<Vector3<f64>> = self
            .pairs
            .par_iter()
            .map(|pair| rotation(m, pair.motion.increments(&pair.bias)).transpose() * pair.up_from)
            .collect();
        let mut r = DVector::zeros(2 * self.pairs.len());
        for (p, (pair, up)) in self.pairs.iter().zip(&ups).enumerate() {
            r[2 * p] = pair.basis[0].dot(up) * pair.weight;
            r[2 * p + 1] = pair.basis[1].dot(up) * pair.weight;
        }
        r
    }
}

/// ∂vec(M)/∂θ (9 × 9, row 3·i + j is M_ij) for M = E⁻¹·diag(1/K).
fn dm_dparams(model: &GyroModel, e_inv: &Matrix3<f64>, m: &Matrix3<f64>) -> [[f64; 9]; 9] {
    let mut d = [[0.0; 9]; 9];
    for i in 0..3 {
        let k = model.scale[i];
        for r in 0..3 {
            // ∂M/∂K_i = −E⁻¹·e_i·e_iᵀ/K_i²: column i only.
            d[3 * r + i][i] = -e_inv[(r, i)] / (k * k);
        }
    }
    for (p, &(r, c)) in E_CELLS.iter().enumerate() {
        // ∂M/∂E_rc = −E⁻¹·e_r·e_cᵀ·E⁻¹·diag(1/K) = −(column r of E⁻¹)·(row c of M).
        for a in 0..3 {
            for b in 0..3 {
                d[3 * a + b][3 + p] = -e_inv[(a, r)] * m[(c, b)];
            }
        }
    }
    d
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for RotationProblem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.model.set_params(x.as_slice());
    }

    fn params(&self) -> DVector<f64> {
        DVector::from_row_slice(&self.model.params())
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        let m = self.model.inverse_matrix()?;
        Some(self.residuals_of(&m))
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        Some(self.linearize()?.1)
    }
}

/// One pair's rotation, residuals and Jacobian rows.
type PairRows = (Matrix3<f64>, [f64; 2], [[f64; 9]; 2]);

/// All pairs' residuals, the Jacobian and each pair's rotation.
type Linearization = (DVector<f64>, DMatrix<f64>, Vec<Matrix3<f64>>);

impl RotationProblem<'_> {
    /// The rotation, residuals and Jacobian rows of `pair` at M, with dm = ∂vec(M)/∂θ.
    fn pair_rows(pair: &Pair, m: &Matrix3<f64>, dm: &[[f64; 9]; 9]) -> PairRows {
        let (c, g) = rotation_and_derivative(m, pair.motion.increments(&pair.bias));
        let up = c.transpose() * pair.up_from;
        // d(up) = [up×]·δφ, δφ = G·vec(δM).
        let s = skew(&up);
        let mut r = [0.0; 2];
        let mut rows = [[0.0; 9]; 2];
        for (row, e) in pair.basis.iter().enumerate() {
            r[row] = e.dot(&up) * pair.weight;
            let es = s.transpose() * e; // eᵀ·[up×] as a column
            let mut dvec = [0.0; 9];
            for (col, d) in dvec.iter_mut().enumerate() {
                *d = (0..3).map(|a| es[a] * g[a][col]).sum();
            }
            for q in 0..9 {
                let v: f64 = (0..9).map(|col| dvec[col] * dm[col][q]).sum();
                rows[row][q] = v * pair.weight;
            }
        }
        (c, r, rows)
    }

    /// Residuals, Jacobian and each pair's rotation at the current parameters, in one pass
    /// over the samples (pairs in parallel; the result does not depend on the thread count).
    fn linearize(&self) -> Option<Linearization> {
        use rayon::prelude::*;
        let e_inv = self.model.misalignment.try_inverse()?;
        let m = self.model.inverse_matrix()?;
        let dm = dm_dparams(&self.model, &e_inv, &m);
        let per_pair: Vec<PairRows> = self
            .pairs
            .par_iter()
            .map(|pair| Self::pair_rows(pair, &m, &dm))
            .collect();
        let n = 2 * self.pairs.len();
        let mut r = DVector::zeros(n);
        let mut jac = DMatrix::zeros(n, 9);
        let mut rotations = Vec::with_capacity(self.pairs.len());
        for (p, (c, rp, rows)) in per_pair.into_iter().enumerate() {
            for row in 0..2 {
                r[2 * p + row] = rp[row];
                for q in 0..9 {
                    jac[(2 * p + row, q)] = rows[row][q];
                }
            }
            rotations.push(c);
        }
        Some((r, jac, rotations))
    }
}

/// The direction error (deg) of each pair: the angle between the rotated first direction and
/// the second one, with `model` applied to the raw rates.
pub fn direction_errors(model: &GyroModel, rests: &[Rest], motions: &[Motion]) -> Result<Vec<f64>> {
    let m = model
        .inverse_matrix()
        .ok_or_else(|| Error::Data("the gyroscope's scale or misalignment is singular".into()))?;
    Ok(motions
        .iter()
        .map(|mo| {
            angle_deg(
                &(rotation(&m, mo.increments(&model.bias)).transpose() * rests[mo.from].up),
                &rests[mo.from + 1].up,
            )
        })
        .collect())
}

/// The angle between two unit vectors (deg), precise for small angles too.
fn angle_deg(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b)).to_degrees()
}

/// Two unit vectors perpendicular to the unit vector `u` and to each other.
fn perpendicular_basis(u: &Vector3<f64>) -> [Vector3<f64>; 2] {
    let helper = if u.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let e1 = u.cross(&helper).normalize();
    [e1, u.cross(&e1)]
}

/// The fit's result.
#[derive(Clone, Debug)]
pub struct RotationFit {
    /// K and E at the solution (bias as given).
    pub model: GyroModel,
    /// 1σ of the nine parameters, in [`NAMES`] order.
    pub std: [f64; 9],
    /// Σr²/(2·pairs − 9) of the weighted residuals without the accelerometer's share (1 when
    /// the noise model holds).
    pub s2: f64,
    /// Each pair's direction error at the solution (deg).
    pub after_deg: Vec<f64>,
    /// Residual evaluations LM made.
    pub evaluations: usize,
}

/// Below this ratio of the weakest to the strongest RMS rate about any axis, the turns are
/// about too few axes: the coefficients of the weak axis would come from noise alone.
pub const MIN_EXCITATION: f64 = 0.01;

/// Names of the coefficients a rate along unit vector `v` (calibrated frame) is needed for:
/// for every axis c on which v has a share, K_c and the misalignments of column c.
fn names_for(v: &Vector3<f64>, names: &mut Vec<&'static str>) {
    for c in 0..3 {
        if v[c].abs() > 0.3 {
            let mut add = |n: &'static str| {
                if !names.contains(&n) {
                    names.push(n);
                }
            };
            add(NAMES[c]);
            for (p, &(_, col)) in E_CELLS.iter().enumerate() {
                if col == c {
                    add(NAMES[3 + p]);
                }
            }
        }
    }
}

fn rank_error(names: Vec<&'static str>, ratio: f64) -> Error {
    Error::Data(format!(
        "the turns cannot determine {} of the gyroscope (the weakest turn axis has {:.1e} of \
         the strongest's RMS rate): all turns are about too few distinct axes; turn the sensor \
         about at least three different axes between its rests",
        names.join(", "),
        ratio
    ))
}

/// Checks that the motions turn about every axis: the eigenvalues of Σ ω·ωᵀ·dt (ω at `start`)
/// must not be below MIN_EXCITATION² of the largest.
fn check_excitation(start: &GyroModel, motions: &[Motion]) -> Result<()> {
    let m = start
        .inverse_matrix()
        .ok_or_else(|| Error::Data("the gyroscope's start scale is singular".into()))?;
    let mut s = Matrix3::zeros();
    for mo in motions {
        for (w, dt) in mo.steps() {
            let omega = m * (w - start.bias);
            s += omega * omega.transpose() * dt;
        }
    }
    let eig = SymmetricEigen::new(s);
    let max = eig.eigenvalues.max();
    if !(max > 0.0) {
        return Err(Error::Data(
            "the gyroscope never turns between the rests: nothing to calibrate it with".into(),
        ));
    }
    let mut names = Vec::new();
    let mut worst: f64 = 1.0;
    for (k, &l) in eig.eigenvalues.iter().enumerate() {
        let ratio = (l.max(0.0) / max).sqrt();
        worst = worst.min(ratio);
        if ratio < MIN_EXCITATION {
            names_for(&eig.eigenvectors.column(k).into_owned(), &mut names);
        }
    }
    if !names.is_empty() {
        return Err(rank_error(names, worst));
    }
    Ok(())
}

/// The accelerometer calibration that fixes the frame, with its covariance: its errors move
/// every rest's gravity direction together, which the gyroscope's 1σ must include.
#[derive(Clone, Debug)]
pub struct AccelUncertainty {
    /// The accelerometer's coefficients.
    pub coefficients: Coefficients,
    /// Canonical indices of its free coefficients.
    pub free: Vec<usize>,
    /// Their covariance (canonical units).
    pub covariance: DMatrix<f64>,
    /// The model error τ of each rest's |a| (g, docs/model.md): taken as the same per axis, it
    /// moves each rest's gravity direction by τ rad per component, like its noise.
    pub tau_g: f64,
}

/// The covariance of the nine parameters that the accelerometer's uncertainty causes,
/// D·Σ_a·Dᵀ with D = (JᵀJ)⁻¹·Jᵀ·∂r/∂a, and the share of Σr² it is expected to cause,
/// tr(P⊥·∂r/∂a·Σ_a·∂r/∂aᵀ·P⊥) with P⊥ the projection off J's columns. ∂r/∂a comes from
/// central differences of the residuals at the solution's rotations (only the directions
/// change, so nothing is integrated again).
fn accel_covariance(
    acc: &AccelUncertainty,
    pairs: &[Pair],
    motions: &[Motion],
    rests: &[Rest],
    rotations: &[Matrix3<f64>],
    jac: &DMatrix<f64>,
    inverse: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, f64)> {
    let residuals = |c: &Coefficients| -> Result<DVector<f64>> {
        let inv = Inverse::new(c)?;
        let ups: Vec<Vector3<f64>> = rests
            .iter()
            .map(|r| inv.apply(&r.accel_mean).map(|a| a.normalize()))
            .collect::<std::result::Result<_, _>>()?;
        let mut r = DVector::zeros(2 * pairs.len());
        for (p, (pair, mo)) in pairs.iter().zip(motions).enumerate() {
            let up = rotations[p].transpose() * ups[mo.from];
            let basis = perpendicular_basis(&ups[mo.from + 1]);
            r[2 * p] = basis[0].dot(&up) * pair.weight;
            r[2 * p + 1] = basis[1].dot(&up) * pair.weight;
        }
        Ok(r)
    };
    let mut dr = DMatrix::zeros(2 * pairs.len(), acc.free.len());
    for (col, &k) in acc.free.iter().enumerate() {
        let h = 1e-7 * acc.coefficients.0[k].abs().max(1e-2);
        let (mut plus, mut minus) = (acc.coefficients, acc.coefficients);
        plus.0[k] += h;
        minus.0[k] -= h;
        dr.set_column(col, &((residuals(&plus)? - residuals(&minus)?) / (2.0 * h)));
    }
    let d = inverse * jac.transpose() * &dr;
    let off = &dr - jac * &d;
    // tr(off·Σ_a·offᵀ) as tr(Σ_a·offᵀ·off): a matrix of the accelerometer's size, not one of
    // (2·pairs)², which for a day-long log of ten thousand turns would take gigabytes.
    let in_residuals = (&acc.covariance * (off.transpose() * &off)).trace();
    Ok((&d * &acc.covariance * d.transpose(), in_residuals))
}

/// Fits K and E from the pairs of consecutive rests, starting from `start` (whose bias is used
/// and kept). `rate_var` is the white noise variance of one gyroscope sample (rad²/s², per
/// axis); with the rests' direction uncertainties it weights the pairs. With `accel`, the 1σ
/// include the accelerometer calibration's uncertainty.
pub fn fit_rotations(
    start: &GyroModel,
    rests: &[Rest],
    motions: &[Motion],
    rate_var: f64,
    accel: Option<&AccelUncertainty>,
) -> Result<RotationFit> {
    if 2 * motions.len() < 9 + 3 {
        return Err(Error::Data(format!(
            "{} turns between rests are too few for the gyroscope's nine coefficients (at \
             least 6 needed, more than 12 advised)",
            motions.len()
        )));
    }
    check_excitation(start, motions)?;
    let tau2 = accel.map_or(0.0, |a| a.tau_g * a.tau_g);
    let sigmas: Vec<f64> = motions
        .iter()
        .map(|mo| {
            let (a, b) = (&rests[mo.from], &rests[mo.from + 1]);
            (a.up_sigma.powi(2) + b.up_sigma.powi(2) + 2.0 * tau2 + rate_var * mo.dt2).sqrt()
        })
        .collect();
    // Noise-free data have no σ: equal weights then.
    let weighted = sigmas.iter().all(|s| *s > 0.0 && s.is_finite());
    let pairs: Vec<Pair> = motions
        .iter()
        .zip(&sigmas)
        .map(|(mo, s)| Pair {
            motion: mo,
            bias: start.bias,
            up_from: rests[mo.from].up,
            basis: perpendicular_basis(&rests[mo.from + 1].up),
            weight: if weighted { 1.0 / s } else { 1.0 },
        })
        .collect();
    let problem = RotationProblem {
        pairs: &pairs,
        model: *start,
    };
    let (problem, report) = LevenbergMarquardt::new().minimize(problem);
    if !report.termination.was_successful() {
        return Err(Error::Computation(format!(
            "the gyroscope fit did not converge: {:?}",
            report.termination
        )));
    }
    let model = problem.model;
    if !model.params().iter().all(|v| v.is_finite()) || model.inverse_matrix().is_none() {
        return Err(Error::Computation(
            "the gyroscope fit ended on a singular or non-finite result".into(),
        ));
    }
    let (r, jac, rotations) = problem
        .linearize()
        .ok_or(Error::Computation("gyroscope Jacobian".into()))?;
    let free: Vec<usize> = (0..9).collect();
    let info = Information::new(&jac, &free);
    if info.is_rank_deficient() {
        let mut names: Vec<&'static str> = info.unobservable.iter().map(|&k| NAMES[k]).collect();
        names.dedup();
        return Err(rank_error(names, info.ratio));
    }
    let dof = (r.len() - 9) as f64;
    let (mut s2, mut from_accel) = (r.norm_squared() / dof, None);
    if let Some(acc) = accel {
        let (cov, in_residuals) =
            accel_covariance(acc, &pairs, motions, rests, &rotations, &jac, &info.inverse)?;
        // The accelerometer's errors are in Σr² too: without their share, s² is the gyroscope
        // and direction noise's alone, and its covariance is not counted twice.
        s2 = ((r.norm_squared() - in_residuals) / dof).max(0.0);
        from_accel = Some(cov);
    }
    let mut cov = &info.inverse * s2;
    if let Some(extra) = from_accel {
        cov += extra;
    }
    let mut std = [0.0; 9];
    for (k, s) in std.iter_mut().enumerate() {
        *s = cov[(k, k)].sqrt();
    }
    let after_deg = motions
        .iter()
        .zip(&rotations)
        .map(|(mo, c)| angle_deg(&(c.transpose() * rests[mo.from].up), &rests[mo.from + 1].up))
        .collect();
    Ok(RotationFit {
        model,
        std,
        s2,
        after_deg,
        evaluations: report.number_of_evaluations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The analytic Jacobian of the whole problem against central differences of its residuals.
    #[test]
    fn jacobian_matches_central_differences() {
        let mut model = GyroModel::ideal(1.02);
        model.scale = Vector3::new(1.02, 0.99, 1.01);
        model.misalignment[(0, 1)] = 0.004;
        model.misalignment[(2, 0)] = -0.003;
        model.misalignment[(1, 2)] = 0.002;
        let raws: Vec<Vec<Vector3<f64>>> = (0..4)
            .map(|p| {
                let axis = Vector3::new(1.0 + p as f64, -0.5, 0.3 * p as f64).normalize();
                (0..150)
                    .map(|k| axis * (0.02 * (k as f64 / 150.0 * 3.1).sin()))
                    .collect()
            })
            .collect();
        let t: Vec<f64> = (0..=150).map(f64::from).collect();
        let motions: Vec<Motion> = raws
            .iter()
            .map(|raw| Motion {
                from: 0,
                raw,
                t: &t,
                dt2: 150.0,
            })
            .collect();
        let pairs: Vec<Pair> = motions
            .iter()
            .enumerate()
            .map(|(p, motion)| {
                let up = Vector3::new(0.3, -0.2 + 0.1 * p as f64, 0.9).normalize();
                Pair {
                    motion,
                    bias: Vector3::zeros(),
                    up_from: up,
                    basis: perpendicular_basis(&Vector3::new(0.1, 0.7, 0.6).normalize()),
                    weight: 2.0 + p as f64,
                }
            })
            .collect();
        let mut problem = RotationProblem {
            pairs: &pairs,
            model,
        };
        let jac = problem.jacobian().unwrap();
        let x = problem.params();
        for q in 0..9 {
            let h = 1e-7;
            let mut plus = x.clone();
            plus[q] += h;
            problem.set_params(&plus);
            let rp = problem.residuals().unwrap();
            let mut minus = x.clone();
            minus[q] -= h;
            problem.set_params(&minus);
            let rm = problem.residuals().unwrap();
            problem.set_params(&x);
            let num = (rp - rm) / (2.0 * h);
            for row in 0..num.len() {
                assert!(
                    (num[row] - jac[(row, q)]).abs() < 1e-7 * (1.0 + jac[(row, q)].abs()),
                    "{} row {row}: {} vs {}",
                    NAMES[q],
                    num[row],
                    jac[(row, q)]
                );
            }
        }
    }
}
