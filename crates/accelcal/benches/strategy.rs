//! Whole identification runs on the standard case: one four-phase NAFSA run (the paper's
//! scheme, start = Table 2) and one joint whitened NAFSA run (docs/swarms.md). Divide a run's
//! evaluations (printed once) by its median time for evaluations per second.

use accelcal::coefficients::{COUNT, Coefficients, TABLE2};
use accelcal::schedule::paper24;
use accelcal::simulate::{STANDARD_NOISE_G, noise_rng, simulate_positions};
use accelcal::strategy::four_phase::{FourPhaseConfig, four_phase};
use accelcal::strategy::joint::{JointConfig, joint};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let readings =
        simulate_positions(&TABLE2, &paper24(), STANDARD_NOISE_G, &mut noise_rng(1, 0)).readings();
    let cfg = FourPhaseConfig::default();
    let evals = four_phase(&readings, &TABLE2, &cfg, &mut afsa::run_rng(1, 0))
        .unwrap()
        .evaluations;
    eprintln!("four-phase NAFSA run: {evals} evaluations");
    let mut group = c.benchmark_group("strategy");
    group.sample_size(20);
    group.bench_function("four_phase_nafsa_paper24", |b| {
        b.iter(|| {
            four_phase(
                black_box(&readings),
                &TABLE2,
                &cfg,
                &mut afsa::run_rng(1, 0),
            )
            .unwrap()
        })
    });
    let zero = Coefficients([0.0; COUNT]);
    let jcfg = JointConfig::default();
    let evals = joint(&readings, &zero, &jcfg, &mut afsa::run_rng(1, 0))
        .unwrap()
        .evaluations;
    eprintln!("joint NAFSA run: {evals} evaluations");
    group.sample_size(10);
    group.bench_function("joint_nafsa_paper24", |b| {
        b.iter(|| joint(black_box(&readings), &zero, &jcfg, &mut afsa::run_rng(1, 0)).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
