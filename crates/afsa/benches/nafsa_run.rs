//! A whole NAFSA run as the four-phase scheme uses it: 50 fish × 60 iterations (Table 1) on a
//! 3-D sphere, through `minimize` and argmin's Executor.

use afsa::*;
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}

fn nafsa_run(c: &mut Criterion) {
    let algo = Algorithm::Nafsa(NafsaConfig::new(vec![5.0, 2.0, 0.1]));
    let term = Termination::iterations(60);
    c.bench_function("nafsa_50_fish_60_iterations_sphere3", |b| {
        let mut seed = 0;
        b.iter(|| {
            seed += 1;
            let mut rng = run_rng(seed, 0);
            black_box(
                minimize(&algo, sphere, &[1.0, 1.0, 1.0], None, &term, &mut rng)
                    .map(|r| r.evaluations),
            )
        });
    });
}

criterion_group!(benches, nafsa_run);
criterion_main!(benches);
