//! The optimizers' own cost per fish, iteration and dimension.
//!
//! The objective is the sphere, whose ~2 flops per dimension per evaluation are negligible
//! next to the swarm's bookkeeping; the stopping rules are off so that every run does the
//! same number of iterations. Criterion's throughput is in fish·iterations·dimensions per
//! second: 1000 / (Melem/s) is the time in ns per fish, iteration and dimension.

use afsa::*;
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

const FISH: usize = 50;
const ITERATIONS: u64 = 20;

fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}

fn algorithms() -> [(&'static str, Algorithm); 3] {
    [
        (
            "safsa",
            Algorithm::Safsa(SafsaConfig::new(vec![0.5], vec![0.25])),
        ),
        (
            "oafsa",
            Algorithm::Oafsa(OafsaConfig::new(vec![0.5], vec![0.25])),
        ),
        // The slow contraction keeps the swarm moving for all iterations.
        (
            "nafsa",
            Algorithm::Nafsa(NafsaConfig::new(vec![0.5]).with_contraction(0.97, 1.0)),
        ),
    ]
}

fn overhead(c: &mut Criterion) {
    let mut group = c.benchmark_group("overhead_per_fish_iteration_dimension");
    for d in [3usize, 10, 30] {
        group.throughput(Throughput::Elements(FISH as u64 * ITERATIONS * d as u64));
        let start = vec![1.0; d];
        let (lo, hi) = (vec![-5.0; d], vec![5.0; d]);
        for (name, algo) in algorithms() {
            group.bench_with_input(BenchmarkId::new(name, d), &d, |b, _| {
                let mut seed = 0;
                b.iter(|| {
                    seed += 1;
                    let mut rng = run_rng(seed, 0);
                    let r = minimize(
                        &algo,
                        sphere,
                        &start,
                        Some((&lo, &hi)),
                        &Termination::iterations(ITERATIONS),
                        &mut rng,
                    );
                    black_box(r.map(|r| r.best_f))
                });
            });
        }
    }
    group.finish();
}

criterion_group!(benches, overhead);
criterion_main!(benches);
