//! Detection + fit of a 51 000-row, 100 Hz log (issue 7's benchmark), and the reading of its
//! `t ax ay az` text, so that the process time of `accelcal calibrate` can be split.

use accelcal::coefficients::{COUNT, Coefficients, Model};
use accelcal::detect::{DetectOptions, calibrate_log};
use accelcal::io::log::{LogFormat, log_from_table};
use accelcal::io::{Format, Table};
use accelcal::simulate::noise_rng;
use accelcal::simulate_log::{LogSpec, simulate_log};
use accelcal::strategy::direct::Units;
use criterion::{Criterion, criterion_group, criterion_main};
use rand::Rng;
use std::fmt::Write;
use std::hint::black_box;

fn log_text() -> String {
    let mut c = Coefficients([0.0; COUNT]);
    c.0[..6].copy_from_slice(&[9.85, 9.78, 9.87, 0.010, -0.005, 0.020]);
    let mut rng = noise_rng(51, 0);
    let spec = LogSpec {
        rate: 100.0,
        static_s: (0..64).map(|_| rng.random_range(4.0..9.0)).collect(),
        move_s: (1.0, 3.0),
        noise_g: 5e-3,
        gyro_noise: None,
    };
    let sim = simulate_log(&c, &spec, &mut rng);
    let t = sim.log.t.unwrap();
    let mut out = String::new();
    for j in 0..51_000 {
        let a = sim.log.accel[j];
        let _ = writeln!(out, "{:.2} {:.5} {:.5} {:.5}", t[j], a.x, a.y, a.z);
    }
    out
}

fn bench(c: &mut Criterion) {
    let text = log_text();
    let read = || {
        let mut table = Table::parse("bench.txt", &text, Format::Auto).unwrap();
        log_from_table(&mut table, &LogFormat::default()).unwrap()
    };
    let log = read();
    let units = Units {
        output_unit: "m/s^2".into(),
        g_local: 9.81,
    };
    c.bench_function("read 51k-row text log", |b| b.iter(|| black_box(read())));
    c.bench_function("detect + fit 51k-row log, k = 2..10", |b| {
        b.iter(|| {
            calibrate_log(
                black_box(&log),
                &DetectOptions::default(),
                Model::Gauge9,
                &Coefficients([0.0; COUNT]),
                &units,
            )
            .unwrap()
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
