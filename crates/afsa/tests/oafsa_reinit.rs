//! OAFSA's automated secondary initialization (docs/swarms.md, OAFSA).

use afsa::*;

fn plateau(x: &[f64]) -> f64 {
    // Sphere above 1, flat below: the swarm improves until it reaches the plateau, then stalls.
    x.iter().map(|v| v * v).sum::<f64>().max(1.0)
}

#[test]
fn reinit_fires_once_on_a_flat_objective_with_the_visual_of_eq7() {
    // Flat f: the best never improves, so the first iteration allowed (G = 10) re-initializes.
    // Visual₀ = 1, Visual_min = 1e-3, G_max = 60: Visual(10) = e^(−0.5) + 1e-3 becomes the new
    // Visual₀, so the re-init iteration moves with e^(−0.5) + 2e-3.
    let algo = Algorithm::Oafsa(OafsaConfig::new(vec![1.0], vec![0.5]));
    let t = Termination {
        patience: u64::MAX,
        ..Termination::default()
    };
    let r = minimize(&algo, |_| 1.0, &[0.0, 0.0], None, &t, &mut run_rng(1, 0)).unwrap();
    let marks: Vec<u64> = r
        .trace
        .iter()
        .filter(|row| row.reinit)
        .map(|row| row.iteration)
        .collect();
    assert_eq!(marks, [11]); // trace row 11 is the iteration with G = 10
    let v = &r.trace[11].visual;
    approx::assert_abs_diff_eq!(v[0], (-0.5f64).exp() + 2e-3, epsilon = 1e-12);
    approx::assert_abs_diff_eq!(
        r.trace[11].step.as_ref().unwrap()[1],
        0.5 * (-0.5f64).exp() + 1e-3,
        epsilon = 1e-12
    );
    // Before: eq. 7 from the original Visual₀; the re-init costs N = 50 extra evaluations.
    approx::assert_abs_diff_eq!(
        r.trace[10].visual[0],
        (-3.0f64 * 9.0 / 60.0).exp() + 1e-3,
        epsilon = 1e-12
    );
    assert_eq!(r.stopped_by, Stop::MaxIterations);
}

#[test]
fn reinit_fires_on_a_constructed_stall_with_default_termination() {
    let algo = Algorithm::Oafsa(OafsaConfig::new(vec![1.0], vec![1.0]));
    let r = minimize(
        &algo,
        plateau,
        &[2.5, 2.5],
        None,
        &Termination::default(),
        &mut run_rng(8, 0),
    )
    .unwrap();
    let marks: Vec<u64> = r
        .trace
        .iter()
        .filter(|row| row.reinit)
        .map(|row| row.iteration)
        .collect();
    assert_eq!(
        marks.len(),
        1,
        "{:?}",
        r.trace.iter().map(|t| t.best_f).collect::<Vec<_>>()
    );
    let g = marks[0] as usize;
    assert!(g > 10, "re-init at trace row {g}");
    // It fired because the best had been flat at the plateau for reinit_patience iterations.
    assert!(r.trace[g - 5..g].iter().all(|row| row.best_f == 1.0));
    // The schedule restarted from Visual(G_r) (λ = 1 in the re-init iteration).
    let visual_at = (-3.0 * (g as f64 - 1.0) / 60.0).exp() + 1e-3;
    approx::assert_abs_diff_eq!(r.trace[g].visual[0], visual_at + 1e-3, epsilon = 1e-12);
    // The stall rule still ends the run: re-init does not reset it.
    assert_eq!(r.stopped_by, Stop::Stall);
    assert!(r.iterations > g as u64);
    let without = OafsaConfig {
        max_reinit: 0,
        ..OafsaConfig::new(vec![1.0], vec![1.0])
    };
    let r = minimize(
        &Algorithm::Oafsa(without),
        plateau,
        &[2.5, 2.5],
        None,
        &Termination::default(),
        &mut run_rng(8, 0),
    )
    .unwrap();
    assert!(r.trace.iter().all(|row| !row.reinit));
}
