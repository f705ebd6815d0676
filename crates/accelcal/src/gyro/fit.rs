//! Scale and misalignment from the rotations between consecutive rests: each motion's
//! calibrated rate, less the bias followed from the rests on either side ([`super::bias`]), is
//! integrated (exact per-step exponentials), the first rest's gravity direction is rotated by
//! it, and the result is compared with the next rest's direction in the plane perpendicular to
//! it (two residuals per pair, in rad). Gauss–Newton with the analytic Jacobian of
//! [`super::so3::rotation_and_derivative`]: one pass over the samples per step, and the same
//! pass gives each turn's first-order corrections for the bias ([`Linearization`]), which the
//! leave-one-turn-out check and the choice of bias model use without integrating again.

use super::bias::{BiasKind, BiasTrack, bridge_integral_var};
use super::model::{E_CELLS, GyroModel, NAMES};
use super::motion::{Motion, Rest};
use super::so3::{rotation, rotation_and_derivative, skew};
use crate::coefficients::Coefficients;
use crate::error::{Error, Result};
use crate::gauge::Information;
use crate::model::Inverse;
use nalgebra::{DMatrix, DVector, Matrix3, SVector, SymmetricEigen, Vector3};

/// One pair of consecutive rests, ready for the fit.
#[derive(Clone, Debug)]
struct Pair<'a> {
    /// The motion between them.
    motion: &'a Motion<'a>,
    /// The gyroscope's bias at the two rests' middles, kept through the fit.
    bias: [Vector3<f64>; 2],
    /// Those middles (s).
    t_bias: [f64; 2],
    /// The first rest's gravity direction.
    up_from: Vector3<f64>,
    /// Two unit vectors perpendicular to the second rest's direction.
    basis: [Vector3<f64>; 2],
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

/// One pair's unweighted rows at a model: rotation, residuals, ∂r/∂θ and ∂r/∂b of each end.
#[derive(Clone, Copy, Debug)]
struct PairRows {
    c: Matrix3<f64>,
    r: [f64; 2],
    dr: [[f64; 9]; 2],
    dr_db: [[Vector3<f64>; 2]; 2],
}

/// The rows of `pair` at M, with dm = ∂vec(M)/∂θ.
fn pair_rows(pair: &Pair, m: &Matrix3<f64>, dm: &[[f64; 9]; 9]) -> PairRows {
    let int = rotation_and_derivative(m, pair.motion.followed(&pair.bias, pair.t_bias));
    let up = int.c.transpose() * pair.up_from;
    // d(up) = [up×]·δφ, δφ = G·vec(δM) − H_e·M·δb_e.
    let s = skew(&up);
    let dphi_db = [int.h[0] * m, int.h[1] * m];
    let mut out = PairRows {
        c: int.c,
        r: [0.0; 2],
        dr: [[0.0; 9]; 2],
        dr_db: [[Vector3::zeros(); 2]; 2],
    };
    for (row, e) in pair.basis.iter().enumerate() {
        out.r[row] = e.dot(&up);
        let es = s.transpose() * e; // eᵀ·[up×] as a column
        let mut dvec = [0.0; 9];
        for (col, d) in dvec.iter_mut().enumerate() {
            *d = (0..3).map(|a| es[a] * int.g[a][col]).sum();
        }
        for q in 0..9 {
            out.dr[row][q] = (0..9).map(|col| dvec[col] * dm[col][q]).sum();
        }
        for end in 0..2 {
            out.dr_db[row][end] = -(dphi_db[end].transpose() * es);
        }
    }
    out
}

/// A fit linearized at its model: the weighted residuals and Jacobian, and what the
/// leave-one-turn-out check and the bias models need of each turn.
#[derive(Clone, Debug)]
pub struct Linearization {
    /// Weighted residuals, two per pair.
    pub r: DVector<f64>,
    /// Their Jacobian with respect to the nine parameters.
    pub jac: DMatrix<f64>,
    /// 1/σ of each pair's residuals.
    pub weights: Vec<f64>,
    /// Unweighted ∂r/∂b of each pair: [row][end] (end 0: the first rest's bias).
    pub dr_db: Vec<[[Vector3<f64>; 2]; 2]>,
    /// Each pair's rotation.
    pub rotations: Vec<Matrix3<f64>>,
}

/// All pairs' rows at `model` (pairs in parallel; the result does not depend on the thread
/// count), weighted by `weights`.
fn linearize(pairs: &[Pair], model: &GyroModel, weights: &[f64]) -> Option<Linearization> {
    use rayon::prelude::*;
    let e_inv = model.misalignment.try_inverse()?;
    let m = model.inverse_matrix()?;
    let dm = dm_dparams(model, &e_inv, &m);
    let rows: Vec<PairRows> = pairs.par_iter().map(|p| pair_rows(p, &m, &dm)).collect();
    Some(weigh(&rows, weights))
}

/// `lin` with its rows weighted by `weights` instead of its own.
fn reweigh(lin: &Linearization, weights: &[f64]) -> Linearization {
    let mut out = lin.clone();
    for (p, (w, old)) in weights.iter().zip(&lin.weights).enumerate() {
        let ratio = w / old;
        for row in 2 * p..2 * p + 2 {
            out.r[row] *= ratio;
            out.jac.row_mut(row).scale_mut(ratio);
        }
    }
    out.weights = weights.to_vec();
    out
}

fn weigh(rows: &[PairRows], weights: &[f64]) -> Linearization {
    let n = 2 * rows.len();
    let mut r = DVector::zeros(n);
    let mut jac = DMatrix::zeros(n, 9);
    for (p, (pr, w)) in rows.iter().zip(weights).enumerate() {
        for row in 0..2 {
            r[2 * p + row] = pr.r[row] * w;
            for q in 0..9 {
                jac[(2 * p + row, q)] = pr.dr[row][q] * w;
            }
        }
    }
    Linearization {
        r,
        jac,
        weights: weights.to_vec(),
        dr_db: rows.iter().map(|p| p.dr_db).collect(),
        rotations: rows.iter().map(|p| p.c).collect(),
    }
}

/// The Gauss–Newton step δ minimising |r + J·δ|², by the normal equations (Cholesky), or by
/// the SVD when they are singular (the rank check afterwards names what is unobservable).
pub(crate) fn gauss_newton_step(jac: &DMatrix<f64>, r: &DVector<f64>) -> SVector<f64, 9> {
    let a = jac.transpose() * jac;
    let g = jac.transpose() * r;
    let sol = match a.clone().cholesky() {
        Some(ch) => ch.solve(&g),
        None => a
            .svd(true, true)
            .solve(&g, 1e-14)
            .unwrap_or_else(|_| g.clone() * 0.0),
    };
    SVector::<f64, 9>::from_iterator(sol.iter().map(|v| -v))
}

/// At most this many Gauss–Newton steps: from the start scale the fit converges in 3–6.
const MAX_STEPS: usize = 40;

/// Stops when no parameter moved by more than this (K relative, E in rad) in the last step:
/// the convergence is quadratic, so what is left is of the order of its square.
const STEP_TOL: f64 = 1e-5;

/// Minimises the weighted residuals over K and E from `start` (bias kept), whose unweighted
/// linearization is `first`, returning the model and the linearization at it, and the passes
/// over the samples made.
fn solve(
    pairs: &[Pair],
    start: &GyroModel,
    first: &Linearization,
    weights: &[f64],
) -> Result<(GyroModel, Linearization, usize)> {
    let mut model = *start;
    let mut lin = reweigh(first, weights);
    let mut passes = 0;
    for _ in 0..MAX_STEPS {
        let delta = gauss_newton_step(&lin.jac, &lin.r);
        let cost = lin.r.norm_squared();
        let params = model.params();
        let mut fraction = 1.0;
        let mut accepted = None;
        // Backtracking: a full step that does not lower the cost is halved (far from the
        // solution, the linearization can overshoot).
        for _ in 0..30 {
            let mut trial = model;
            let p: Vec<f64> = (0..9).map(|k| params[k] + fraction * delta[k]).collect();
            trial.set_params(&p);
            passes += 1;
            if let Some(l) = linearize(pairs, &trial, weights) {
                let c = l.r.norm_squared();
                if c <= cost * (1.0 + 1e-12) || !(cost > 1e-300) {
                    accepted = Some((trial, l));
                    break;
                }
            }
            fraction *= 0.5;
        }
        let Some((trial, l)) = accepted else {
            return Ok((model, lin, passes));
        };
        let moved = (0..9)
            .map(|k| {
                let scale = if k < 3 { params[k].abs() } else { 1.0 };
                (fraction * delta[k]).abs() / scale
            })
            .fold(0.0, f64::max);
        model = trial;
        lin = l;
        if !(moved > STEP_TOL) {
            return Ok((model, lin, passes));
        }
    }
    Err(Error::Computation(format!(
        "the gyroscope fit did not converge in {MAX_STEPS} Gauss–Newton steps"
    )))
}

/// The direction error (deg) of each pair: the angle between the rotated first direction and
/// the second one, with `model` applied to the raw rates.
pub fn direction_errors(model: &GyroModel, rests: &[Rest], motions: &[Motion]) -> Result<Vec<f64>> {
    let m = model
        .inverse_matrix()
        .ok_or_else(|| Error::Data("the gyroscope's scale or misalignment is singular".into()))?;
    Ok(errors_by(rests, motions, &model.bias, |z| m * z))
}

/// [`direction_errors`] of the model with bias `bias`, every scale `k` and no misalignment,
/// bit for bit: its matrix is diag(1/k), whose product with a step is the step times 1/k (the
/// zeros add nothing). The search for the start scale evaluates it at many k, and the
/// product by a number is a third of the matrix's multiplications.
pub fn direction_errors_at_scale(
    k: f64,
    bias: &Vector3<f64>,
    rests: &[Rest],
    motions: &[Motion],
) -> Vec<f64> {
    let s = 1.0 / k;
    errors_by(rests, motions, bias, |z| z * s)
}

/// Each pair's direction error (deg) when its step z = (raw − `bias`)·dt turns by `to_rad(z)`
/// (pairs in parallel: the start scale's search integrates every turn at many scales; the
/// result does not depend on the thread count).
fn errors_by(
    rests: &[Rest],
    motions: &[Motion],
    bias: &Vector3<f64>,
    to_rad: impl Fn(Vector3<f64>) -> Vector3<f64> + Copy + Sync,
) -> Vec<f64> {
    use rayon::prelude::*;
    motions
        .par_iter()
        .map(|mo| {
            angle_deg(
                &(rotation(mo.increments(bias).map(to_rad)).transpose() * rests[mo.from].up),
                &rests[mo.from + 1].up,
            )
        })
        .collect()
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
    /// Passes over the turns' samples the fit made.
    pub evaluations: usize,
    /// The fit linearized at its solution.
    pub linearization: Linearization,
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

impl AccelUncertainty {
    /// The coefficients and covariance of the accelerometer's LM fit `fit`.
    pub fn of_fit(fit: &crate::solve::lm::LmFit) -> Self {
        Self {
            coefficients: fit.coefficients,
            free: fit.info.free.clone(),
            covariance: &fit.info.inverse * fit.s2,
            tau_g: fit.accuracy.tau_g,
        }
    }
}

/// The covariance of the nine parameters that the accelerometer's uncertainty causes,
/// D·Σ_a·Dᵀ with D = (JᵀJ)⁻¹·Jᵀ·∂r/∂a, and the share of Σr² it is expected to cause,
/// tr(P⊥·∂r/∂a·Σ_a·∂r/∂aᵀ·P⊥) with P⊥ the projection off J's columns. ∂r/∂a comes from
/// central differences of the residuals at the solution's rotations (only the directions
/// change, so nothing is integrated again).
fn accel_covariance(
    acc: &AccelUncertainty,
    weights: &[f64],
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
        let mut r = DVector::zeros(2 * weights.len());
        for (p, (w, mo)) in weights.iter().zip(motions).enumerate() {
            let up = rotations[p].transpose() * ups[mo.from];
            let basis = perpendicular_basis(&ups[mo.from + 1]);
            r[2 * p] = basis[0].dot(&up) * w;
            r[2 * p + 1] = basis[1].dot(&up) * w;
        }
        Ok(r)
    };
    let mut dr = DMatrix::zeros(2 * weights.len(), acc.free.len());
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

/// The variance of each pair's residuals: the two directions' (from the accelerometer's
/// standard errors and its model error `tau_g`, g, which moves each rest's direction by τ rad
/// per component, docs/model.md), the integrated white noise (`rate_var` per sample, rad²/s²),
/// and what the bias model `track` leaves unknown of the bias over the turn: its values at the
/// two rests (through the turn's ∂r/∂b) and, when it follows a walk, the walk between them.
pub fn pair_variances(
    rests: &[Rest],
    motions: &[Motion],
    rate_var: f64,
    tau_g: f64,
    track: &BiasTrack,
    scale: &Vector3<f64>,
    dr_db: &[[[Vector3<f64>; 2]; 2]],
) -> Vec<f64> {
    motions
        .iter()
        .zip(dr_db)
        .map(|(mo, d)| {
            let (j, k) = (mo.from, mo.from + 1);
            let (a, b) = (&rests[j], &rests[k]);
            let mut v =
                a.up_sigma.powi(2) + b.up_sigma.powi(2) + 2.0 * tau_g * tau_g + rate_var * mo.dt2;
            // a_rowᵀ·Cov(b_j, b_k)·a_row, averaged over the two rows.
            let mut from_bias = 0.0;
            for row in d {
                for ax in 0..3 {
                    from_bias += row[0][ax].powi(2) * track.var[j][ax]
                        + row[1][ax].powi(2) * track.var[k][ax]
                        + 2.0 * row[0][ax] * row[1][ax] * track.cov_next[j][ax];
                }
            }
            v += 0.5 * from_bias;
            if track.kind != BiasKind::Constant {
                let (t0, t1) = (track.t[j], track.t[k]);
                let (ta, tc) = (mo.t[0], mo.t[mo.t.len() - 1]);
                let bridge = bridge_integral_var(ta - t0, tc - t0, t1 - t0);
                v += (0..3)
                    .map(|ax| (track.walk[ax] / scale[ax]).powi(2) * bridge)
                    .sum::<f64>()
                    / 3.0;
            }
            v
        })
        .collect()
}

/// Fits K and E from the pairs of consecutive rests, starting from `start` (its bias is not
/// used: the bias of each turn comes from `track`, and is kept). `rate_var` is the white noise
/// variance of one gyroscope sample (rad²/s², per axis); with the rests' direction
/// uncertainties and the bias's it weights the pairs. With `accel`, the 1σ include the
/// accelerometer calibration's uncertainty.
pub fn fit_rotations(
    start: &GyroModel,
    rests: &[Rest],
    motions: &[Motion],
    rate_var: f64,
    accel: Option<&AccelUncertainty>,
    track: &BiasTrack,
) -> Result<RotationFit> {
    if 2 * motions.len() < 9 + 3 {
        return Err(Error::Data(format!(
            "{} turns between rests are too few for the gyroscope's nine coefficients (at \
             least 6 needed, more than 12 advised)",
            motions.len()
        )));
    }
    check_excitation(start, motions)?;
    let pairs: Vec<Pair> = motions
        .iter()
        .map(|mo| Pair {
            motion: mo,
            bias: [track.bias[mo.from], track.bias[mo.from + 1]],
            t_bias: [track.t[mo.from], track.t[mo.from + 1]],
            up_from: rests[mo.from].up,
            basis: perpendicular_basis(&rests[mo.from + 1].up),
        })
        .collect();
    // The weights come from the start's ∂r/∂b, and stay fixed through the fit.
    let ones = vec![1.0; pairs.len()];
    let first = linearize(&pairs, start, &ones)
        .ok_or_else(|| Error::Data("the gyroscope's start scale is singular".into()))?;
    let tau_g = accel.map_or(0.0, |a| a.tau_g);
    let sigmas: Vec<f64> = pair_variances(
        rests,
        motions,
        rate_var,
        tau_g,
        track,
        &start.scale,
        &first.dr_db,
    )
    .into_iter()
    .map(f64::sqrt)
    .collect();
    // Noise-free data have no σ: equal weights then.
    let weighted = sigmas.iter().all(|s| *s > 0.0 && s.is_finite());
    let weights: Vec<f64> = sigmas
        .iter()
        .map(|s| if weighted { 1.0 / s } else { 1.0 })
        .collect();
    let (model, lin, passes) = solve(&pairs, start, &first, &weights)?;
    if !model.params().iter().all(|v| v.is_finite()) || model.inverse_matrix().is_none() {
        return Err(Error::Computation(
            "the gyroscope fit ended on a singular or non-finite result".into(),
        ));
    }
    let (r, jac) = (&lin.r, &lin.jac);
    let free: Vec<usize> = (0..9).collect();
    let info = Information::new(jac, &free);
    if info.is_rank_deficient() {
        let mut names: Vec<&'static str> = info.unobservable.iter().map(|&k| NAMES[k]).collect();
        names.dedup();
        return Err(rank_error(names, info.ratio));
    }
    let dof = (r.len() - 9) as f64;
    let (mut s2, mut from_accel) = (r.norm_squared() / dof, None);
    if let Some(acc) = accel {
        let (cov, in_residuals) = accel_covariance(
            acc,
            &weights,
            motions,
            rests,
            &lin.rotations,
            jac,
            &info.inverse,
        )?;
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
        .zip(&lin.rotations)
        .map(|(mo, c)| angle_deg(&(c.transpose() * rests[mo.from].up), &rests[mo.from + 1].up))
        .collect();
    Ok(RotationFit {
        model,
        std,
        s2,
        after_deg,
        evaluations: passes + 1,
        linearization: lin,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The analytic Jacobian of the whole problem, and each turn's ∂r/∂b, against central
    /// differences of its residuals.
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
        let mut pairs: Vec<Pair> = motions
            .iter()
            .enumerate()
            .map(|(p, motion)| {
                let up = Vector3::new(0.3, -0.2 + 0.1 * p as f64, 0.9).normalize();
                Pair {
                    motion,
                    bias: [
                        Vector3::new(1e-3, -2e-3, 0.0),
                        Vector3::new(3e-3, 1e-3, -1e-3),
                    ],
                    t_bias: [-20.0, 170.0],
                    up_from: up,
                    basis: perpendicular_basis(&Vector3::new(0.1, 0.7, 0.6).normalize()),
                }
            })
            .collect();
        let weights: Vec<f64> = (0..4).map(|p| 2.0 + p as f64).collect();
        let lin = linearize(&pairs, &model, &weights).unwrap();
        let x = model.params();
        let h = 1e-7;
        let at = |pairs: &[Pair], p: &[f64]| {
            let mut m = model;
            m.set_params(p);
            linearize(pairs, &m, &weights).unwrap().r
        };
        for q in 0..9 {
            let (mut plus, mut minus) = (x, x);
            plus[q] += h;
            minus[q] -= h;
            let num = (at(&pairs, &plus) - at(&pairs, &minus)) / (2.0 * h);
            for row in 0..num.len() {
                let a = lin.jac[(row, q)];
                assert!(
                    (num[row] - a).abs() < 1e-7 * (1.0 + a.abs()),
                    "{} row {row}: {} vs {a}",
                    NAMES[q],
                    num[row],
                );
            }
        }
        for end in 0..2 {
            for ax in 0..3 {
                let shifted = |pairs: &mut Vec<Pair>, s: f64| {
                    for p in pairs.iter_mut() {
                        p.bias[end][ax] += s;
                    }
                };
                shifted(&mut pairs, h);
                let plus = at(&pairs, &x);
                shifted(&mut pairs, -2.0 * h);
                let minus = at(&pairs, &x);
                shifted(&mut pairs, h);
                for p in 0..4 {
                    for row in 0..2 {
                        let num = (plus[2 * p + row] - minus[2 * p + row]) / (2.0 * h);
                        let a = lin.dr_db[p][row][end][ax] * weights[p];
                        assert!((num - a).abs() < 1e-6 * (1.0 + a.abs()), "{num} vs {a}");
                    }
                }
            }
        }
    }
}
