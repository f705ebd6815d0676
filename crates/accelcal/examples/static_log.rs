//! Writes a simulated static MEMS IMU log (`t ax ay az wx wy wz`, s, m/s², rad/s) on stdout,
//! for timing `accelcal noise` on a log of any length:
//! `cargo run --release -p accelcal --example static_log -- 200 2160000 > still.txt`
//! (3 hours at 200 Hz).

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let parsed = match args.as_slice() {
        [rate, rows] => rate.parse::<f64>().ok().zip(rows.parse::<usize>().ok()),
        _ => None,
    };
    match parsed {
        Some((rate, rows)) if rate > 0.0 && rate.is_finite() => {
            print!(
                "{}",
                accelcal::noise::simulate::static_log_text(rate, rows, 1)
            );
            ExitCode::SUCCESS
        }
        _ => {
            eprintln!("usage: static_log RATE_HZ ROWS");
            ExitCode::from(2)
        }
    }
}
