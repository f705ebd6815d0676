//! Speed of the static navigation test: issue 6 asks for 24 h at 100 Hz (8.64 million steps) in
//! ≤ 3 s on one core. The full run is measured directly (10 samples); the 1-h run and the single
//! step are there for quicker comparisons when tuning.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, SamplingMode, criterion_group, criterion_main};
use nalgebra::Vector3;
use sins::{
    BodyVector, GyroErrors, NavState, Navigator, StaticImu, StaticTestConfig, run_static_test,
};

/// A cheap stand-in for accelcal's forward-then-inverse model: a small scale-factor and bias
/// error, so the closure call is not optimised away.
fn accel_error(f: Vector3<f64>) -> Vector3<f64> {
    f.component_mul(&Vector3::new(1.0 + 2e-6, 1.0 - 1e-6, 1.0 + 3e-6))
        + Vector3::new(1e-5, -2e-5, 0.0)
}

fn bench_step(c: &mut Criterion) {
    let config = StaticTestConfig::default();
    let mut imu = StaticImu::new(&config).unwrap();
    let f = BodyVector::from_raw(accel_error(imu.true_specific_force().raw()));
    let mut nav = Navigator::new(
        NavState::at_rest(config.attitude, config.position),
        config.rate_hz,
    )
    .unwrap();
    let w0 = imu.true_angular_rate();
    let mut nav0 = nav.clone();
    c.bench_function("navigator_step", |b| {
        b.iter(|| nav0.step(black_box(w0), black_box(f)))
    });
    c.bench_function("navigator_step_with_arw", |b| {
        b.iter(|| {
            let w = imu.next_gyro();
            nav.step(black_box(w), black_box(f));
        })
    });
}

fn bench_runs(c: &mut Criterion) {
    let mut group = c.benchmark_group("static_test_100Hz");
    group.sample_size(10);
    group.sampling_mode(SamplingMode::Flat);

    let one_hour = StaticTestConfig {
        hours: 1.0,
        gyro: GyroErrors::fog_default(),
        ..StaticTestConfig::default()
    };
    group.measurement_time(Duration::from_secs(5));
    group.bench_function("1h", |b| {
        b.iter(|| run_static_test(black_box(&one_hour), accel_error).unwrap())
    });

    let full = StaticTestConfig::default();
    group.measurement_time(Duration::from_secs(20));
    group.bench_function("24h", |b| {
        b.iter(|| run_static_test(black_box(&full), accel_error).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench_step, bench_runs);
criterion_main!(benches);
