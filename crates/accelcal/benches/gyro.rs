//! The gyroscope part of a 51 000-row, 38-rest log (issue 12: ≤ 10 ms; imu_tk's gyroscope
//! step takes 0.6–0.7 s on such a log): the fit alone, and with the accelerometer covariance
//! it carries into the 1σ. Detection and the accelerometer fit are done once, outside.

use accelcal::Model;
use accelcal::gyro::{GyroOptions, calibrate_gyro, calibrate_gyro_after};
use accelcal::model::Inverse;
use accelcal::simulate_log::gyro_benchmark_calibration;
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let (sim, acc) = gyro_benchmark_calibration();
    let inv = Inverse::new(&acc.outcome.calibration.coefficients).unwrap();
    let opts = GyroOptions::default();
    let once = calibrate_gyro_after(&sim.log, &acc, Model::Gauge9, &opts).unwrap();
    eprintln!(
        "{} rows, {} rests, {} pairs; RMS direction error {:.3}° before, {:.4}° after",
        sim.log.len(),
        acc.intervals.len(),
        once.calibration.fit.pairs,
        once.calibration.fit.rms_direction_error_deg[0],
        once.calibration.fit.rms_direction_error_deg[1]
    );
    c.bench_function("gyro fit, 51k rows / 38 rests", |b| {
        b.iter(|| calibrate_gyro(black_box(&sim.log), &acc.intervals, &inv, None, &opts).unwrap())
    });
    c.bench_function(
        "gyro fit + accelerometer covariance, 51k rows / 38 rests",
        |b| {
            b.iter(|| {
                calibrate_gyro_after(black_box(&sim.log), &acc, Model::Gauge9, &opts).unwrap()
            })
        },
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30);
    targets = bench
}
criterion_main!(benches);
