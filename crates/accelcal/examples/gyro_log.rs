//! Writes the 51 000-row gyroscope benchmark log in imu_tk's two-file layout, for timing
//! `accelcal calibrate ACC --gyro-log GYRO` against the accelerometer alone:
//! `cargo run -p accelcal --example gyro_log -- acc.txt gyro.txt [COUNTS_PER_RAD_S]`
//! (`t ax ay az` in m/s² and `t wx wy wz` in rad/s, or in counts of that many per rad/s, as
//! imu_tk's Xsens files hold them, in its exponent notation).

use std::fmt::Write;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (acc, gyro, counts) = match args.as_slice() {
        [a, g] => (a, g, 1.0),
        [a, g, c] => match c.parse::<f64>() {
            Ok(c) if c > 0.0 && c.is_finite() => (a, g, c),
            _ => return usage(),
        },
        _ => return usage(),
    };
    let sim = accelcal::simulate_log::gyro_benchmark_log();
    let t = sim.log.t.unwrap_or_default();
    let w = sim.log.gyro.unwrap_or_default();
    let (mut a_text, mut g_text) = (String::new(), String::new());
    for j in 0..t.len() {
        let (a, g) = (sim.log.accel[j], w[j] * counts);
        let _ = writeln!(a_text, "{:.7e} {:.7e} {:.7e} {:.7e}", t[j], a.x, a.y, a.z);
        let _ = writeln!(g_text, "{:.7e} {:.7e} {:.7e} {:.7e}", t[j], g.x, g.y, g.z);
    }
    for (path, text) in [(acc, a_text), (gyro, g_text)] {
        if let Err(e) = std::fs::write(path, text) {
            eprintln!("gyro_log: {path}: {e}");
            return ExitCode::FAILURE;
        }
    }
    ExitCode::SUCCESS
}

fn usage() -> ExitCode {
    eprintln!("usage: gyro_log ACC_FILE GYRO_FILE [COUNTS_PER_RAD_S]");
    ExitCode::from(2)
}
