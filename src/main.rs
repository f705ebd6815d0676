//! The `accelcal` command: calibrate triaxial accelerometers without a turntable.
//!
//! Exit codes: 0 success, 1 the computation failed, 2 bad usage or bad input.

mod cmd;
mod output;
mod plot;
mod report;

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
    /// Reproduce the paper's experiments end to end (report, results.json, figures).
    Reproduce(cmd::reproduce::Args),
    /// Simulate static positions of a sensor with known coefficients.
    Simulate(cmd::simulate::Args),
    /// Identify the error coefficients from a positions file or a raw log.
    Calibrate(cmd::calibrate::Args),
    /// Apply a calibration to readings: calibrated specific force in m/s².
    Apply(cmd::apply::Args),
    /// Export a calibration for imu_tk, Kalibr, PX4, ArduPilot, Fusion or as a C header.
    Export(cmd::export::Args),
    /// A guided live session: read a sensor's stream pose by pose, log it, calibrate it.
    Record(cmd::record::Args),
    /// Verify a calibration on positions with known orientations (24-position test).
    Verify(cmd::verify::Args),
    /// Static navigation test (24 h) with perfect or calibrated accelerometers.
    Navigate(cmd::navigate::Args),
    /// Allan deviation of a static log and its noise parameters (Kalibr imu.yaml).
    Noise(cmd::noise::Args),
}

fn main() -> ExitCode {
    output::install_handlers();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Reproduce(a) => cmd::reproduce::run(a),
        Command::Simulate(a) => cmd::simulate::run(a),
        Command::Calibrate(a) => cmd::calibrate::run(a),
        Command::Apply(a) => cmd::apply::run(a),
        Command::Export(a) => cmd::export::run(a),
        Command::Record(a) => cmd::record::run(a),
        Command::Verify(a) => cmd::verify::run(a),
        Command::Navigate(a) => cmd::navigate::run(a),
        Command::Noise(a) => cmd::noise::run(a),
    };
    // What print! left in the buffer must reach its destination too (a full disk shows here).
    let result = result.and_then(|()| {
        std::io::Write::flush(&mut std::io::stdout()).map_err(|error| {
            anyhow::Error::from(accelcal::Error::Io {
                path: "standard output".into(),
                error,
            })
        })
    });
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            output::abandon();
            eprintln!("accelcal: error: {e:#}");
            ExitCode::from(output::exit_code(&e))
        }
    }
}
