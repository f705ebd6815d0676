//! Noise characterization of 3 hours at 200 Hz (2.16 million samples × 6 axes): the Allan
//! deviation at every octave and the N, B, K fit of each axis, as `accelcal noise` runs them
//! (the readers' time is in benches/detect.rs and in the process timing).

use accelcal::noise::simulate::{MEMS_ACCEL, MEMS_GYRO, simulate_axis};
use accelcal::noise::{basis_for, characterize_axis};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use rand::SeedableRng;
use rayon::prelude::*;
use std::hint::black_box;

const SAMPLES: usize = 2_160_000;
const RATE: f64 = 200.0;

fn sensor(base: &accelcal::noise::simulate::AxisNoise, seed: u64) -> Vec<Vector3<f64>> {
    let axes: Vec<Vec<f64>> = (0..3)
        .map(|k| {
            simulate_axis(
                base,
                RATE,
                SAMPLES,
                &mut rand_chacha::ChaCha8Rng::seed_from_u64(seed + k),
            )
        })
        .collect();
    (0..SAMPLES)
        .map(|j| Vector3::new(axes[0][j], axes[1][j], axes[2][j]))
        .collect()
}

fn bench(c: &mut Criterion) {
    let accel = sensor(&MEMS_ACCEL, 1);
    let gyro = sensor(&MEMS_GYRO, 4);
    let run = || {
        let basis = basis_for(SAMPLES).unwrap();
        [&accel, &gyro]
            .par_iter()
            .flat_map(|s| (0..3).into_par_iter().map(move |axis| (s, axis)))
            .map(|(s, axis)| characterize_axis(s.iter().map(|v| v[axis]), RATE, &basis).unwrap())
            .collect::<Vec<_>>()
    };
    let mut group = c.benchmark_group("noise");
    group.sample_size(10);
    group.bench_function("allan + fit, 2.16M samples x 6 axes", |b| {
        b.iter(|| black_box(run()))
    });
    group.bench_function("covariance basis, 2.16M samples", |b| {
        b.iter(|| black_box(basis_for(SAMPLES).unwrap()))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
