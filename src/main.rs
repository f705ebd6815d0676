//! The `accelcal` command: calibrate triaxial accelerometers without a turntable.
//!
//! Exit codes: 0 success, 1 the computation failed, 2 bad usage or bad input.

mod cmd;
mod output;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Calibrate triaxial accelerometers from static positions, without a turntable.
#[derive(Parser)]
#[command(name = "accelcal", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate static positions of a sensor with known coefficients.
    Simulate(cmd::simulate::Args),
    /// Identify the error coefficients from a positions file or a raw log.
    Calibrate(cmd::calibrate::Args),
    /// Apply a calibration to readings: calibrated specific force in m/s².
    Apply(cmd::apply::Args),
    /// Verify a calibration on positions with known orientations (24-position test).
    Verify(cmd::verify::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Simulate(a) => cmd::simulate::run(a),
        Command::Calibrate(a) => cmd::calibrate::run(a),
        Command::Apply(a) => cmd::apply::run(a),
        Command::Verify(a) => cmd::verify::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("accelcal: error: {e:#}");
            ExitCode::from(output::exit_code(&e))
        }
    }
}
