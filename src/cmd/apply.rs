//! `accelcal apply`: calibrated specific force (m/s²) from raw readings.

use crate::output::write_file;
use accelcal::io::log::{LogFormat, read_log};
use accelcal::io::{Format, read_calibration};
use accelcal::model::Inverse;
use std::fmt::Write;
use std::path::PathBuf;

/// Options of `accelcal apply`.
#[derive(clap::Args)]
pub struct Args {
    /// The calibration file.
    calibration: PathBuf,
    /// Readings: a positions file or a log with columns ax, ay, az (and optionally t).
    input: PathBuf,
    /// Layout of INPUT: csv (with header), text (whitespace, no header) or auto.
    #[arg(long, default_value = "auto")]
    format: Format,
    /// Names for INPUT's columns in order (`-` skips one), e.g. t,ax,ay,az.
    #[arg(long, value_delimiter = ',')]
    columns: Vec<String>,
    /// Sampling rate in Hz of a log without a time column (then t is written from it).
    #[arg(long)]
    rate: Option<f64>,
    /// The CSV file to write: t (when INPUT has it), ax, ay, az in m/s².
    #[arg(long)]
    out: PathBuf,
    /// Replace OUT if it exists.
    #[arg(long)]
    force: bool,
}

/// Runs `accelcal apply`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let cal = read_calibration(&a.calibration)?;
    let log = read_log(
        &a.input,
        &LogFormat {
            format: Some(a.format),
            columns: a.columns.clone(),
            rate: a.rate,
        },
    )?;
    let t = log.t.as_ref();
    let inv = Inverse::new(&cal.coefficients)?;
    let mut out = String::from(if t.is_some() {
        "t,ax,ay,az\n"
    } else {
        "ax,ay,az\n"
    });
    for (j, n) in log.accel.iter().enumerate() {
        let a_g = inv
            .apply(n)
            .map_err(|e| anyhow::anyhow!("{}:{}: {e}", log.file, log.lines[j]))?;
        let a_ms2 = a_g * cal.g_local;
        if let Some(t) = &t {
            let _ = write!(out, "{},", t[j]);
        }
        let _ = writeln!(out, "{:.9},{:.9},{:.9}", a_ms2.x, a_ms2.y, a_ms2.z);
    }
    write_file(&a.out, &out, a.force)?;
    eprintln!(
        "accelcal: {} readings calibrated ({} model, g = {} m/s²) -> {}",
        log.len(),
        cal.model,
        cal.g_local,
        a.out.display()
    );
    Ok(())
}
