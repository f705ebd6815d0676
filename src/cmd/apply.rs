//! `accelcal apply`: calibrated specific force (m/s²) from raw readings.

use crate::output::write_file;
use accelcal::io::{Format, Table, read_calibration};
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
    let mut table = Table::read(&a.input, a.format)?;
    if table.columns.iter().all(|c| c.parse::<usize>().is_ok()) && a.columns.is_empty() {
        // Headerless text: imu_tk's `t ax ay az` when four columns, else `ax ay az …`.
        let names: &[&str] = if table.columns.len() == 4 {
            &["t", "ax", "ay", "az"]
        } else {
            &["ax", "ay", "az"]
        };
        table.rename(&names.iter().map(|s| s.to_string()).collect::<Vec<_>>())?;
    } else {
        table.rename(&a.columns)?;
    }
    let [x, y, z] = ["ax", "ay", "az"].map(|c| table.numeric(c));
    let (x, y, z) = (x?, y?, z?);
    let t = if table.has("t") {
        Some(table.numeric("t")?)
    } else {
        None
    };
    let inv = Inverse::new(&cal.coefficients)?;
    let mut out = String::from(if t.is_some() {
        "t,ax,ay,az\n"
    } else {
        "ax,ay,az\n"
    });
    for j in 0..x.len() {
        let n = nalgebra::Vector3::new(x[j], y[j], z[j]);
        let a_g = inv
            .apply(&n)
            .map_err(|e| anyhow::anyhow!("{}:{}: {e}", table.file, table.line(j)))?;
        let a_ms2 = a_g * cal.g_local;
        if let Some(t) = &t {
            let _ = write!(out, "{},", t[j]);
        }
        let _ = writeln!(out, "{:.9},{:.9},{:.9}", a_ms2.x, a_ms2.y, a_ms2.z);
    }
    write_file(&a.out, &out, a.force)?;
    eprintln!(
        "accelcal: {} readings calibrated ({} model, g = {} m/s²) -> {}",
        x.len(),
        cal.model,
        cal.g_local,
        a.out.display()
    );
    Ok(())
}
