//! Reading a 51 000-row log (issue 10): the same numbers as headerless text, as CSV with a
//! header, and in imu_tk's exponent notation, through `read_log` from a file. The CSV path
//! and the text path share one scanner, so they should cost the same.

use accelcal::io::log::{LogFormat, read_log};
use accelcal::simulate_log::benchmark_log_text;
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let text = benchmark_log_text();
    let csv = format!("t,ax,ay,az\n{}", text.replace(' ', ","));
    let exponent: String = text
        .lines()
        .map(|l| {
            let v: Vec<String> = l
                .split_whitespace()
                .enumerate()
                .map(|(col, x)| {
                    // Raw counts (imu_tk's 3.3e+04 range) for the accelerometer, s for t.
                    let scale = if col == 0 { 1.0 } else { 3378.0 };
                    format!("{:.7e}", x.parse::<f64>().unwrap() * scale)
                })
                .collect();
            v.join("   ") + "\n"
        })
        .collect();
    let files = [("text", text), ("csv", csv), ("exponent text", exponent)];
    for (name, content) in &files {
        let path = dir.path().join(name.replace(' ', "_"));
        std::fs::write(&path, content).unwrap();
        let how = LogFormat::default();
        c.bench_function(&format!("read 51k-row {name} log"), |b| {
            b.iter(|| black_box(read_log(&path, &how).unwrap()))
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30);
    targets = bench
}
criterion_main!(benches);
