//! `accelcal apply`: calibrated specific force (m/s²) from raw readings.

use crate::output::Outputs;
use accelcal::io::log::{LogFormat, log_from_table};
use accelcal::io::{Format, Table, read_calibration};
use accelcal::model::Inverse;
use std::fmt::Write;
use std::path::{Path, PathBuf};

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
    /// The CSV file to write: INPUT's columns with ax, ay, az calibrated (m/s²), wx, wy, wz
    /// calibrated (rad/s) when the calibration has a gyroscope, and every other column (t,
    /// labels) passed through unchanged; t first when made from --rate (`-`: standard
    /// output).
    #[arg(long)]
    out: PathBuf,
    /// Replace OUT if it exists.
    #[arg(long)]
    force: bool,
}

/// Runs `accelcal apply`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let mut outputs = Outputs::new(a.force, &[&a.calibration, &a.input]);
    outputs.add(&a.out)?;
    let cal = read_calibration(&a.calibration)?;
    let how = LogFormat {
        format: Some(a.format),
        columns: a.columns.clone(),
        rate: a.rate,
        ..LogFormat::default()
    };
    let mut table = Table::read(&a.input, a.format)?;
    let log = log_from_table(&mut table, &how)?;
    let inv = Inverse::new(&cal.coefficients)?;
    let mut accel = [Vec::new(), Vec::new(), Vec::new()];
    for (j, n) in log.accel.iter().enumerate() {
        let a_ms2 = inv
            .apply(n)
            .map_err(|e| anyhow::anyhow!("{}:{}: {e}", log.file, log.lines.get(j)))?
            * cal.g_local;
        for axis in 0..3 {
            accel[axis].push(a_ms2[axis]);
        }
    }
    let [ax, ay, az] = accel;
    let mut replaced = vec![("ax", ax), ("ay", ay), ("az", az)];
    if let Some(w) = gyro_rates(&a.calibration, &log)? {
        for (axis, name) in ["wx", "wy", "wz"].into_iter().enumerate() {
            replaced.push((name, w.iter().map(|v| v[axis]).collect()));
        }
    }
    // A time column made from --rate goes first; a time column of the input passes through.
    if !table.has("t")
        && let Some(t) = &log.t
    {
        replaced.push(("t", t.clone()));
    }
    let out = calibrated_table(&table, &replaced)?;
    outputs.commit(&[out])?;
    eprintln!(
        "accelcal: {} readings calibrated ({} model, g = {} m/s²) -> {}",
        log.len(),
        cal.model,
        cal.g_local,
        a.out.display()
    );
    Ok(())
}

/// The input table as CSV with the columns of `replaced` holding the given values and every
/// other named column passed through with its values (unnamed, `-`, columns are left out).
/// Numbers are written as the shortest decimal that reads back to the same f64; other cells
/// (labels) as read. A replaced column the input
/// lacks (t from --rate) comes first.
fn calibrated_table(table: &Table, replaced: &[(&str, Vec<f64>)]) -> anyhow::Result<String> {
    enum Cells<'a> {
        Values(&'a [f64]),
        Text(Vec<&'a str>),
        Numbers(Vec<f64>),
    }
    let mut columns: Vec<(&str, Cells)> = replaced
        .iter()
        .filter(|(name, _)| !table.has(name))
        .map(|(name, v)| (*name, Cells::Values(v)))
        .collect();
    for name in table.columns.iter().filter(|c| !c.is_empty()) {
        let cells = match replaced.iter().find(|(r, _)| r == name) {
            Some((_, v)) => Cells::Values(v),
            // A CSV keeps its cells' text (labels included); headerless text is numbers only.
            None => match table.text(name) {
                Ok(text) => Cells::Text(text),
                Err(_) => Cells::Numbers(table.numeric(name)?),
            },
        };
        columns.push((name, cells));
    }
    let mut out = String::new();
    let header: Vec<&str> = columns.iter().map(|c| c.0).collect();
    let _ = writeln!(out, "{}", header.join(","));
    for row in 0..table.len() {
        let cells: Vec<String> = columns
            .iter()
            .map(|(_, c)| match c {
                Cells::Values(v) => v[row].to_string(),
                Cells::Numbers(v) => v[row].to_string(),
                // A number is rewritten in the shortest form that reads back to it.
                Cells::Text(t) if t[row].parse::<f64>().is_ok_and(f64::is_finite) => t[row]
                    .parse::<f64>()
                    .map_or(String::new(), |v| v.to_string()),
                Cells::Text(t) if t[row].contains([',', '"']) => {
                    format!("\"{}\"", t[row].replace('"', "\"\""))
                }
                Cells::Text(t) => t[row].to_string(),
            })
            .collect();
        let _ = writeln!(out, "{}", cells.join(","));
    }
    Ok(out)
}

/// Calibrated rates (rad/s) of a log's gyroscope columns with the calibration file's
/// gyroscope: None when either is missing.
fn gyro_rates(
    calibration: &Path,
    log: &accelcal::io::log::Log,
) -> anyhow::Result<Option<Vec<nalgebra::Vector3<f64>>>> {
    let (Some(g), Some(raw)) = (
        accelcal::io::calibration_file::read_gyroscope(calibration)?,
        &log.gyro,
    ) else {
        return Ok(None);
    };
    g.model
        .calibrate(raw)
        .map(Some)
        .ok_or_else(|| anyhow::anyhow!("the gyroscope's calibration is singular"))
}
