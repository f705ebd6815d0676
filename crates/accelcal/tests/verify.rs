//! The 24-position verification (issue 5's "must show").

mod common;

use accelcal::coefficients::{Model, TABLE2, TABLE3};
use accelcal::schedule::paper24;
use accelcal::simulate::{STANDARD_NOISE_G, noise_rng, simulate_positions};
use accelcal::solve::turntable;
use accelcal::verify::verify;
use nalgebra::{DMatrix, Rotation3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const G: f64 = 9.80655;

fn noise_free() -> accelcal::Positions {
    simulate_positions(&TABLE2, &paper24(), 0.0, &mut ChaCha8Rng::seed_from_u64(0))
}

#[test]
fn noise_free_turntable_calibration_verifies_to_1e9_mg() {
    let data = noise_free();
    let fit = turntable::fit(&data, Model::Paper15).unwrap();
    let v = verify(&fit.coefficients, &data, G, false).unwrap();
    for p in &v.positions {
        assert!(p.error_mg.amax() <= 1e-9, "{:?}", p.error_mg);
    }
}

/// Â for raw N by plain Newton on F(A) = K⊙(E·A + A0) + K2⊙A² − N, written independently of
/// accelcal's inverse (no precomputed M⁻¹, no fixed point).
fn independent_inverse(c: &accelcal::Coefficients, n: &Vector3<f64>) -> Vector3<f64> {
    let (k, a0, k2, e) = (c.k(), c.a0(), c.k2(), c.e_matrix());
    let mut a = Vector3::zeros();
    for _ in 0..20 {
        let f = Vector3::from_fn(|i, _| k[i] * ((e * a)[i] + a0[i]) + k2[i] * a[i] * a[i] - n[i]);
        let mut j = e;
        for i in 0..3 {
            for col in 0..3 {
                j[(i, col)] *= k[i];
            }
            j[(i, i)] += 2.0 * k2[i] * a[i];
        }
        a -= j.lu().solve(&f).unwrap();
    }
    a
}

#[test]
fn the_papers_own_pair_gives_the_independent_errors() {
    let data = noise_free();
    let v = verify(&TABLE3, &data, G, false).unwrap();
    let doc = common::toml_doc("reference_values.toml");
    let reference = doc["verification_paper_pair"]["error_mg"]
        .as_array()
        .unwrap();
    for (j, p) in v.positions.iter().enumerate() {
        let mine = (independent_inverse(&TABLE3, &data.items[j].n) - paper24()[j]) * 1e3;
        let row = reference[j].as_array().unwrap();
        for axis in 0..3 {
            // Our inverse against an independent Newton solve: both converge to 1e-15 g.
            assert!((p.error_mg[axis] - mine[axis]).abs() < 1e-9, "{j}/{axis}");
            // The numpy reference is printed to 1e-6 mg.
            let want = common::as_f64(&row[axis]);
            assert!(
                (p.error_mg[axis] - want).abs() <= 6e-7,
                "{j}/{axis}: {} vs {want}",
                p.error_mg[axis]
            );
        }
    }
    let mean = doc["verification_paper_pair"]["mean_mg"]
        .as_array()
        .unwrap();
    let std = doc["verification_paper_pair"]["std_mg"].as_array().unwrap();
    for axis in 0..3 {
        assert!((v.stats.mean_mg[axis] - common::as_f64(&mean[axis])).abs() <= 1e-6);
        assert!((v.stats.std_mg[axis] - common::as_f64(&std[axis])).abs() <= 1e-6);
    }
}

#[test]
fn conventional_verification_spread_matches_error_propagation() {
    // Per axis i the turntable fit is linear: N_ij = x_jᵀβ_i + K_i·n_ij with
    // x_j = (A_x, A_y, A_z, 1, A_i²). The verification error on fresh data is then
    // e_ij ≈ n'_ij − x_jᵀΔβ_i/K_i with Cov(Δβ_i/K_i) = σ_n²(XᵀX)⁻¹, so
    // E[Σ_j (e_ij − ē_i)²] = σ_n²·[(m − 1) + tr((XᵀX)⁻¹·Σ_j (x_j − x̄)(x_j − x̄)ᵀ)].
    let schedule = paper24();
    let m = schedule.len();
    let mut predicted = [0.0; 3];
    for (axis, pred) in predicted.iter_mut().enumerate() {
        let x = DMatrix::from_fn(m, 5, |j, c| match c {
            0..3 => schedule[j][c],
            3 => 1.0,
            _ => schedule[j][axis].powi(2),
        });
        let mean = x.row_mean();
        let mut centred = x.clone();
        for j in 0..m {
            centred.set_row(j, &(x.row(j) - &mean));
        }
        let xtx_inv = (x.transpose() * &x).try_inverse().unwrap();
        let trace = (xtx_inv * centred.transpose() * centred).trace();
        *pred = (STANDARD_NOISE_G * 1e3).powi(2) * ((m - 1) as f64 + trace) / (m - 1) as f64;
    }
    let seeds = 1000;
    let mut var = [0.0; 3];
    for r in 0..seeds {
        let cal_data =
            simulate_positions(&TABLE2, &schedule, STANDARD_NOISE_G, &mut noise_rng(11, r));
        let fresh = simulate_positions(&TABLE2, &schedule, STANDARD_NOISE_G, &mut noise_rng(12, r));
        let fit = turntable::fit(&cal_data, Model::Paper15).unwrap();
        let v = verify(&fit.coefficients, &fresh, G, false).unwrap();
        for axis in 0..3 {
            var[axis] += v.stats.std_mg[axis].powi(2) / seeds as f64;
        }
    }
    for axis in 0..3 {
        let ratio = (var[axis] / predicted[axis]).sqrt();
        println!("axis {axis}: verification std measured/predicted = {ratio:.4}");
        // Over 1000 seeds of 23-dof variances the RMS scatters by ≈ 0.5 %: ±10 % is generous.
        assert!(
            (ratio - 1.0).abs() < 0.10,
            "axis {axis}: measured/predicted = {ratio:.4}"
        );
        assert!(
            (ratio - 1.0).abs() < 0.03,
            "axis {axis}: measured/predicted = {ratio:.4}"
        );
    }
}

#[test]
fn a_known_rotation_is_recovered_to_an_arcsecond() {
    let r = Rotation3::from_euler_angles(2e-4, -3e-4, 1e-4);
    let mut data = noise_free();
    for p in &mut data.items {
        p.known = p.known.map(|k| r * k);
    }
    let v = verify(&TABLE2, &data, G, true).unwrap();
    let want = r.angle().to_degrees() * 3600.0;
    assert!(
        (v.rotation_arcsec - want).abs() <= 1.0,
        "{} vs {want}",
        v.rotation_arcsec
    );
    assert!((v.rotation - r.into_inner()).amax() < 1e-12);
    // Aligned, the errors vanish; unaligned they show the rotation (≈ 80 arcsec ≈ 0.4 mg).
    assert!(v.stats.std_mg.amax() < 1e-9);
    assert!(v.unaligned.std_mg.amax() > 0.1);
}

#[test]
fn data_without_orientations_is_an_error() {
    let mut data = noise_free();
    data.items[7].known = None;
    let e = verify(&TABLE2, &data, G, false).unwrap_err().to_string();
    assert!(e.contains("known orientation"), "{e}");
}
