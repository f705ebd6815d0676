//! Results depend on (seed, run) only, never on the number of threads.

use afsa::*;

fn rastrigin(x: &[f64]) -> f64 {
    x.iter()
        .map(|v| v * v - 10.0 * (2.0 * std::f64::consts::PI * v).cos() + 10.0)
        .sum()
}

fn batch(threads: usize, seed: u64) -> Vec<Vec<RunResult>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let algos = [
        Algorithm::Safsa(SafsaConfig::new(vec![1.0], vec![0.5])),
        Algorithm::Oafsa(OafsaConfig::new(vec![1.0], vec![0.5])),
        Algorithm::Nafsa(NafsaConfig::new(vec![1.0, 2.0, 0.5])),
    ];
    let (lo, hi) = (vec![-5.12; 3], vec![5.12; 3]);
    let term = Termination {
        g_max: 30,
        ..Termination::default()
    };
    pool.install(|| {
        run_many(8, seed, |_, rng| {
            algos
                .iter()
                .map(|a| {
                    minimize(
                        a,
                        rastrigin,
                        &[2.0, -1.0, 3.0],
                        Some((&lo, &hi)),
                        &term,
                        rng,
                    )
                    .unwrap()
                })
                .collect()
        })
    })
}

#[test]
fn one_and_two_threads_give_bit_identical_results() {
    let one = batch(1, 42);
    let two = batch(2, 42);
    for (a, b) in one.iter().flatten().zip(two.iter().flatten()) {
        assert_eq!(a.best_f.to_bits(), b.best_f.to_bits());
        assert_eq!(a.best_x, b.best_x);
        assert_eq!(a.trace, b.trace);
    }
    assert_eq!(one, two);
}

#[test]
fn different_seeds_and_runs_differ() {
    let a = batch(2, 42);
    let b = batch(2, 43);
    for (ra, rb) in a.iter().flatten().zip(b.iter().flatten()) {
        assert_ne!(ra.best_x, rb.best_x);
    }
    // Runs of one seed use different streams too.
    assert_ne!(a[0][2].best_x, a[1][2].best_x);
}

#[test]
fn run_many_returns_results_in_run_order() {
    let streams = run_many(50, 7, |run, rng| (run, rng.get_stream()));
    assert!(
        streams
            .iter()
            .enumerate()
            .all(|(i, &(run, s))| run == i as u64 && s == run)
    );
}
