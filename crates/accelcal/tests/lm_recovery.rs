//! Levenberg–Marquardt and the turntable method against the truth they were simulated from,
//! and the Monte Carlo spread of LM against the Cramér–Rao bound (issue 2's "must show").

mod common;

use accelcal::coefficients::{COUNT, Coefficients, Model, NAMES, TABLE2};
use accelcal::gauge::{Information, crlb, to_gauge12};
use accelcal::residual::jacobian;
use accelcal::schedule::{paper24, random};
use accelcal::simulate::{STANDARD_NOISE_G, noise_rng, simulate_positions};
use accelcal::solve::{lm, turntable};
use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn noise_free(orientations: &[Vector3<f64>]) -> accelcal::Positions {
    simulate_positions(
        &TABLE2,
        orientations,
        0.0,
        &mut ChaCha8Rng::seed_from_u64(0),
    )
}

#[test]
fn lm_recovers_the_gauge_mapped_truth_from_noise_free_data() {
    let truth = to_gauge12(&TABLE2).unwrap().coefficients;
    let fit = lm::fit(
        &noise_free(&paper24()),
        Model::Gauge12,
        &Coefficients([0.0; COUNT]),
    )
    .unwrap();
    let c = fit.coefficients;
    for i in 0..3 {
        // K relative 1e-9, A0 1e-9 g (issue 2); the K2 term left unrotated by the RQ map
        // limits the match to about that level.
        assert!(
            ((c.0[i] - truth.0[i]) / truth.0[i]).abs() <= 1e-9,
            "{}",
            NAMES[i]
        );
        assert!(
            (c.0[3 + i] - truth.0[3 + i]).abs() <= 1e-9,
            "{}",
            NAMES[3 + i]
        );
    }
    for k in [6, 7, 9] {
        assert!(
            (c.0[k] - truth.0[k]).abs() <= 1e-10,
            "{}: {} vs {}",
            NAMES[k],
            c.0[k],
            truth.0[k]
        );
    }
    for k in [8, 10, 11] {
        assert_eq!(c.0[k], 0.0);
    }
}

#[test]
fn turntable_recovers_all_15_coefficients_from_noise_free_data() {
    let fit = turntable::fit(&noise_free(&paper24()), Model::Paper15).unwrap();
    for k in 0..COUNT {
        let rel = ((fit.coefficients.0[k] - TABLE2.0[k]) / TABLE2.0[k]).abs();
        assert!(rel <= 1e-9, "{}: relative error {rel:e}", NAMES[k]);
    }
}

#[test]
fn turntable_linear12_fixes_k2_at_zero_and_needs_orientations() {
    let fit = turntable::fit(&noise_free(&paper24()), Model::Linear12).unwrap();
    assert_eq!(&fit.coefficients.0[12..], &[0.0; 3]);
    // The quadratic terms it cannot model leak into bias: K2·A² averages ≈ K2·(1/3)·… g.
    assert!((fit.coefficients.0[0] - TABLE2.0[0]).abs() / TABLE2.0[0] < 1e-6);
    let mut blind = noise_free(&paper24());
    blind.items[3].known = None;
    let e = turntable::fit(&blind, Model::Paper15)
        .unwrap_err()
        .to_string();
    assert!(e.contains("known orientation"), "{e}");
    let few = noise_free(&paper24()[..5]);
    assert!(turntable::fit(&few, Model::Paper15).is_err());
}

/// RMS over `draws` noise realizations of (LM estimate − gauge truth), divided by the CRLB,
/// per free coefficient; and the CRLB itself.
fn rms_over_crlb(
    orientations: &[Vector3<f64>],
    model: Model,
    draws: u64,
) -> (Vec<(usize, f64)>, [Option<f64>; COUNT]) {
    let truth = to_gauge12(&TABLE2).unwrap().coefficients;
    let free = model.free();
    let exact: Vec<_> = orientations
        .iter()
        .map(|a| accelcal::model::forward(&truth, a))
        .collect();
    let bound = crlb(
        &Information::new(&jacobian(&truth, &exact, free).unwrap(), free),
        STANDARD_NOISE_G,
    );
    // gauge9 holds K2 at its true value (the reference CRLB's assumption).
    let mut fixed = Coefficients([0.0; COUNT]);
    fixed.0[12..].copy_from_slice(&TABLE2.0[12..]);
    let mut sum_sq = [0.0; COUNT];
    for r in 0..draws {
        let data = simulate_positions(
            &TABLE2,
            orientations,
            STANDARD_NOISE_G,
            &mut noise_rng(7, r),
        );
        let fit = lm::fit(&data, model, &fixed).unwrap();
        let est = to_gauge12(&fit.coefficients).unwrap().coefficients;
        for &k in free {
            sum_sq[k] += (est.0[k] - truth.0[k]).powi(2);
        }
    }
    let ratios = free
        .iter()
        .map(|&k| (k, (sum_sq[k] / draws as f64).sqrt() / bound[k].unwrap()))
        .collect();
    (ratios, bound)
}

fn assert_efficient(ratios: &[(usize, f64)], what: &str) {
    let shown: Vec<String> = ratios
        .iter()
        .map(|&(k, r)| format!("{}={r:.3}", NAMES[k]))
        .collect();
    println!("{what} RMS/CRLB: {}", shown.join(" "));
    // An RMS over 1000 draws scatters by about 1/√2000 ≈ 2.2 %; [0.9, 1.1] is over 4σ.
    for &(k, r) in ratios {
        assert!(
            (0.9..=1.1).contains(&r),
            "{what}: {} RMS/CRLB = {r:.3}",
            NAMES[k]
        );
    }
}

#[test]
fn lm_reaches_the_crlb_on_paper24_and_the_crlb_matches_the_reference() {
    for (model, key) in [(Model::Gauge12, "gauge12"), (Model::Gauge9, "gauge9")] {
        let reference = common::reference("crlb_paper24", &format!("{key}_names"), key);
        let (ratios, bound) = rms_over_crlb(&paper24(), model, 1000);
        assert_efficient(&ratios, key);
        for (name, want) in &reference {
            let k = accelcal::coefficients::index_of(name).unwrap();
            let got = bound[k].unwrap();
            // The reference must be reproduced to ±5 % (ours is exact: agree to 1e-4).
            assert!(
                (got / want - 1.0).abs() < 0.05,
                "{key} {name}: {got:e} vs {want:e}"
            );
        }
    }
}

#[test]
fn lm_reaches_the_crlb_on_random_schedules() {
    for m in [24, 100] {
        let orientations = random(m, &mut ChaCha8Rng::seed_from_u64(2024 + m as u64));
        for model in [Model::Gauge12, Model::Gauge9] {
            let (ratios, _) = rms_over_crlb(&orientations, model, 1000);
            assert_efficient(&ratios, &format!("random:{m} {model}"));
        }
    }
}

#[test]
fn paper15_warns_and_marks_the_rotations_not_identifiable() {
    let data = simulate_positions(&TABLE2, &paper24(), STANDARD_NOISE_G, &mut noise_rng(1, 0));
    let fit = lm::fit(&data, Model::Paper15, &Coefficients([0.0; COUNT])).unwrap();
    assert!(fit.warnings[0].contains("Eyx with -Ezx"));
    let std = fit.std();
    let unidentifiable =
        accelcal::gauge::not_identifiable(&fit.coefficients, &std, Model::Paper15.free());
    for name in ["Exz", "Exy", "Eyz", "Eyx", "Ezy", "Ezx"] {
        assert!(
            unidentifiable.contains(&accelcal::coefficients::index_of(name).unwrap()),
            "{name} should not be identifiable: {unidentifiable:?}"
        );
    }
    // The unobservable part is exactly the start's: a data-derived start has E = 0, so the
    // lower triangle stays 0 and the fit equals the gauge12 solution.
    let g12 = lm::fit(&data, Model::Gauge12, &Coefficients([0.0; COUNT])).unwrap();
    for k in 0..COUNT {
        assert!(
            (fit.coefficients.0[k] - g12.coefficients.0[k]).abs()
                <= 1e-12 * g12.coefficients.0[k].abs().max(1e-6)
        );
    }
}

#[test]
fn too_few_and_degenerate_positions_are_clear_errors() {
    let zero = Coefficients([0.0; COUNT]);
    // As many positions as coefficients: nothing left to judge the fit by (p + 1 is the
    // fewest; p + 3 is --model auto's margin).
    let few = noise_free(&paper24()[..12]);
    let e = lm::fit(&few, Model::Gauge12, &zero)
        .unwrap_err()
        .to_string();
    assert!(e.contains("at least 13"), "{e}");
    // Two orientations repeated: far too little spread to fix 12 coefficients.
    let same: Vec<_> = (0..30)
        .map(|j| {
            if j % 2 == 0 {
                Vector3::new(0.0, 0.0, 1.0)
            } else {
                Vector3::new(1.0, 0.0, 0.0)
            }
        })
        .collect();
    let mut data = noise_free(&same);
    data.items[0].n.y += 1.0; // give the y axis a range so the start exists
    let e = lm::fit(&data, Model::Gauge12, &zero).unwrap_err();
    assert!(matches!(e, accelcal::Error::RankDeficient { .. }), "{e}");
    assert!(e.to_string().contains("cannot determine"), "{e}");
}
