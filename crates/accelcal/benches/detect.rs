//! Detection + fit of a 51 000-row, 100 Hz log (issue 7's benchmark), and the parsing of its
//! `t ax ay az` text in memory, so that the process time of `accelcal calibrate` can be split
//! (benches/read.rs reads it from files).

use accelcal::coefficients::{COUNT, Coefficients, Model};
use accelcal::detect::{DetectOptions, calibrate_log};
use accelcal::io::log::{LogFormat, log_from_table};
use accelcal::io::{Format, Table};
use accelcal::simulate_log::benchmark_log_text;
use accelcal::strategy::direct::Units;
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let text = benchmark_log_text();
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
