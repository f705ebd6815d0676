//! Process timing of the gyroscope part of the 51 000-row, 38-rest benchmark log: CPU time and
//! wall time per fit over 100 fits (CPU time is what a loaded shared machine does not distort).
//! `cargo run --release -p accelcal --example gyro_timing`

use accelcal::gyro::{GyroOptions, calibrate_gyro};
use accelcal::model::Inverse;
use accelcal::simulate_log::gyro_benchmark_calibration;
/// User + system CPU time of this process (s), from /proc/self/stat (Linux).
fn cpu() -> f64 {
    let s = std::fs::read_to_string("/proc/self/stat").unwrap();
    let f: Vec<&str> = s.rsplit(')').next().unwrap().split_whitespace().collect();
    (f[11].parse::<f64>().unwrap() + f[12].parse::<f64>().unwrap()) / 100.0
}
fn main() {
    let (sim, acc) = gyro_benchmark_calibration();
    let inv = Inverse::new(&acc.outcome.calibration.coefficients).unwrap();
    let opts = GyroOptions::default();
    let c0 = cpu();
    let t0 = std::time::Instant::now();
    for _ in 0..100 {
        calibrate_gyro(&sim.log, &acc.intervals, &inv, None, &opts).unwrap();
    }
    eprintln!(
        "cpu per fit {:.2} ms, wall {:.2} ms",
        (cpu() - c0) * 10.0,
        t0.elapsed().as_secs_f64() * 10.0
    );
}
