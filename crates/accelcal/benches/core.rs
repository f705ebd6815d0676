//! The hot paths of the calibration core at m = 24 (the paper's schedule): one σ evaluation,
//! one LM calibration, one turntable calibration.

use accelcal::coefficients::{COUNT, Coefficients, Model, TABLE2};
use accelcal::residual::sigma;
use accelcal::schedule::paper24;
use accelcal::simulate::{STANDARD_NOISE_G, noise_rng, simulate_positions};
use accelcal::solve::{lm, turntable};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let data = simulate_positions(&TABLE2, &paper24(), STANDARD_NOISE_G, &mut noise_rng(1, 0));
    let readings = data.readings();
    c.bench_function("sigma_m24", |b| {
        b.iter(|| sigma(black_box(&TABLE2), black_box(&readings)).unwrap())
    });
    let zero = Coefficients([0.0; COUNT]);
    let free = Model::Gauge12.free();
    c.bench_function("jacobian_m24", |b| {
        b.iter(|| accelcal::residual::jacobian(black_box(&TABLE2), &readings, free).unwrap())
    });
    let j = accelcal::residual::jacobian(&TABLE2, &readings, free).unwrap();
    c.bench_function("information_m24", |b| {
        b.iter(|| accelcal::gauge::Information::new(black_box(&j), free))
    });
    c.bench_function("lm_gauge12_m24", |b| {
        b.iter(|| lm::fit(black_box(&data), Model::Gauge12, &zero).unwrap())
    });
    c.bench_function("turntable_paper15_m24", |b| {
        b.iter(|| turntable::fit(black_box(&data), Model::Paper15).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
