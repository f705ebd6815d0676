//! `accelcal export CAL.json --to imutk|kalibr`: the calibration in another tool's format.

use crate::output::{warn, write_file};
use accelcal::io::export::{to_imutk, to_kalibr};
use accelcal::io::read_calibration;
use std::path::PathBuf;

/// Target formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Target {
    /// imu_tk's .calib text (a = T·K·(raw − b)).
    Imutk,
    /// Kalibr's scale-misalignment YAML (a_meas = M·a + b, M lower-triangular).
    Kalibr,
}

/// Options of `accelcal export`.
#[derive(clap::Args)]
pub struct Args {
    /// The calibration file.
    calibration: PathBuf,
    /// The format to write.
    #[arg(long, value_enum)]
    to: Target,
    /// The file to write (default: standard output).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace OUT if it exists.
    #[arg(long)]
    force: bool,
    /// Print {"to", "text", "warnings"} as JSON on stdout.
    #[arg(long)]
    json: bool,
}

/// Runs `accelcal export`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let cal = read_calibration(&a.calibration)?;
    let export = match a.to {
        Target::Imutk => to_imutk(&cal)?,
        Target::Kalibr => to_kalibr(&cal)?,
    };
    for w in &export.warnings {
        warn(w);
    }
    if let Some(path) = &a.out {
        write_file(path, &export.text, a.force)?;
        eprintln!("accelcal: exported to {}", path.display());
    }
    if a.json {
        let to = match a.to {
            Target::Imutk => "imutk",
            Target::Kalibr => "kalibr",
        };
        let v = serde_json::json!({ "to": to, "text": export.text, "warnings": export.warnings });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else if a.out.is_none() {
        print!("{}", export.text);
    }
    Ok(())
}
