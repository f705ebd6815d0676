//! Each algorithm reaches 1e-6 on the 10-D sphere within a stated budget; NAFSA with Table 1's
//! contraction shrinks Visual at the rate docs/swarms.md (NAFSA) states.

use afsa::*;

fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}

/// Runs `algo` from `start` on the 10-D sphere in [−5, 5]^10 until f ≤ 1e-6 or `budget`
/// evaluations, for seeds 0..5, and checks every run hit the target within the budget.
fn reaches_1e6(algo: &Algorithm, start: f64, budget: u64) {
    let d = 10;
    let (lo, hi) = (vec![-5.0; d], vec![5.0; d]);
    let term = Termination {
        g_max: 10_000,
        target: 1e-6,
        patience: u64::MAX,
        max_evaluations: Some(budget),
        ..Termination::default()
    };
    let runs = run_many(5, 2024, |_, rng| {
        minimize(algo, sphere, &vec![start; d], Some((&lo, &hi)), &term, rng).unwrap()
    });
    for (seed, r) in runs.iter().enumerate() {
        assert_eq!(
            r.stopped_by,
            Stop::Target,
            "{} run {seed}: best {:.3e} after {} evaluations",
            algo.name(),
            r.best_f,
            r.evaluations
        );
        assert!(r.best_f <= 1e-6 && r.evaluations <= budget);
    }
}

// SAFSA's resolution is fixed by Step, so it must start within a few Steps of the optimum:
// start 0.003·1 (f = 9e-5), Visual 0.003, Step 0.001.
#[test]
fn safsa_reaches_1e6_on_sphere10_within_20000_evaluations() {
    reaches_1e6(
        &Algorithm::Safsa(SafsaConfig::new(vec![0.003], vec![0.001])),
        0.003,
        20_000,
    );
}

// OAFSA's attenuation buys two more decades: start 0.1·1 (f = 0.1), Visual₀ 0.05, Step₀ 0.02,
// attenuated over G_max = 300 iterations.
#[test]
fn oafsa_reaches_1e6_on_sphere10_within_50000_evaluations() {
    let algo = Algorithm::Oafsa(OafsaConfig::new(vec![0.05], vec![0.02]));
    let d = 10;
    let (lo, hi) = (vec![-5.0; d], vec![5.0; d]);
    let term = Termination {
        g_max: 300,
        target: 1e-6,
        patience: u64::MAX,
        max_evaluations: Some(50_000),
        ..Termination::default()
    };
    let runs = run_many(5, 2024, |_, rng| {
        minimize(&algo, sphere, &vec![0.1; d], Some((&lo, &hi)), &term, rng).unwrap()
    });
    for (seed, r) in runs.iter().enumerate() {
        assert_eq!(
            r.stopped_by,
            Stop::Target,
            "run {seed}: best {:.3e} after {} evaluations",
            r.best_f,
            r.evaluations
        );
    }
}

// NAFSA needs a slower contraction than Table 1's to travel: CF ∈ [0.8, 1], from 1·1 (f = 10)
// with Visual₀ 1.
#[test]
fn nafsa_reaches_1e6_on_sphere10_within_25000_evaluations() {
    let algo = Algorithm::Nafsa(NafsaConfig::new(vec![1.0]).with_contraction(0.8, 1.0));
    reaches_1e6(&algo, 1.0, 25_000);
}

/// Median of Visual/Visual₀ after `g` iterations over 1000 seeds, NAFSA with Table 1 defaults.
/// Visual/Visual₀ is a product of g independent U(1e-6, 0.999999) factors, so its median is
/// about exp(−median of Gamma(g, 1)): 9.4e-3 for g = 5, 6.3e-5 for g = 10.
fn median_visual_ratio(g: u64) -> f64 {
    let algo = Algorithm::Nafsa(NafsaConfig::new(vec![0.5]));
    let mut ratios = run_many(1000, 99, |_, rng| {
        let r = minimize(
            &algo,
            |x| x[0].abs(),
            &[1.0],
            None,
            &Termination::iterations(g),
            rng,
        )
        .unwrap();
        r.final_visual[0] / 0.5
    });
    ratios.sort_by(f64::total_cmp);
    0.5 * (ratios[499] + ratios[500])
}

#[test]
fn nafsa_table1_visual_shrinks_as_spec_says() {
    let m5 = median_visual_ratio(5);
    let m10 = median_visual_ratio(10);
    eprintln!("median Visual/Visual0: {m5:.3e} after 5, {m10:.3e} after 10");
    // Within a factor of 2 (the criterion); the sampling error of a 1000-seed median
    // of these log-gamma products is about 10 %.
    assert!(
        (9e-3 / 2.0..=9e-3 * 2.0).contains(&m5),
        "median after 5: {m5:.3e}"
    );
    assert!(
        (6e-5 / 2.0..=6e-5 * 2.0).contains(&m10),
        "median after 10: {m10:.3e}"
    );
}
