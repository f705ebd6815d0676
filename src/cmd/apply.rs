//! `accelcal apply`: calibrated specific force (m/s²) from raw readings.

use super::log_options::LogReadOptions;
use crate::output::{Outputs, warn};
use accelcal::io::log::{Log, find_roles, log_from_table};
use accelcal::io::{Table, read_calibration};
use accelcal::model::Inverse;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Options of `accelcal apply`.
#[derive(clap::Args)]
pub struct Args {
    /// The calibration file.
    calibration: PathBuf,
    /// Readings: a positions file or a log with columns ax, ay, az (and optionally t), or a
    /// recorder's file as `calibrate` reads it (ROS bag, MCAP, ULog, NovAtel ASCII, .mat),
    /// written as t, ax, ay, az and its gyroscope and magnetometer.
    input: PathBuf,
    /// How to read INPUT (a time column made from --rate is written as t).
    #[command(flatten)]
    read: LogReadOptions,
    /// The CSV file to write: INPUT's columns under their own names, the accelerometer's
    /// calibrated (m/s²), the gyroscope's calibrated (rad/s) when the calibration has a
    /// gyroscope (else passed through raw, with a warning), the magnetometer's calibrated
    /// (the field in the accelerometer's frame: µT with a field strength, else unit length)
    /// when it has a magnetometer (else raw, with a warning), every other column (labels)
    /// passed through; the time first, from INPUT or made from --rate (`-`: standard output).
    #[arg(long)]
    out: PathBuf,
    /// Replace OUT if it exists.
    #[arg(long)]
    force: bool,
    /// Remove the gyroscope's bias as the calibration followed it through its log (between
    /// the rests, in time), not its mean: for the log the calibration was made from.
    #[arg(long = "followed-bias")]
    followed_bias: bool,
    /// Add the tilt-compensated magnetic heading of this axis of the device (+x, -y, …, in
    /// the accelerometer's frame), its 1σ from the magnetometer's calibration, and the axis'
    /// inclination above the horizon, all in degrees (columns heading_deg, heading_sd_deg,
    /// inclination_deg): for static shots, with a calibration that has a magnetometer.
    #[arg(long, allow_hyphen_values = true)]
    forward: Option<String>,
}

/// Runs `accelcal apply`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let mut outputs = Outputs::new(a.force, &[&a.calibration, &a.input]);
    outputs.add(&a.out)?;
    let cal = read_calibration(&a.calibration)?;
    let how = a.read.log_format();
    let (table, log) = match accelcal::pipeline::read_recorded_log(&a.input, &how)? {
        Some((log, said)) => {
            eprintln!("accelcal: read {said}");
            (table_of(&log), log)
        }
        None => {
            let mut table = Table::read_with(&a.input, &how.read_options())?;
            let log = log_from_table(&mut table, &how)?;
            (table, log)
        }
    };
    let forward = match &a.forward {
        Some(f) => Some(
            accelcal::sections::nominal_orientation(f)
                .ok_or_else(|| anyhow::anyhow!("--forward {f}: give an axis, +x, -x, … -z"))?,
        ),
        None => None,
    };
    let inv = Inverse::new(&cal.coefficients)?;
    let mut accel = [Vec::new(), Vec::new(), Vec::new()];
    let mut ups = Vec::with_capacity(log.accel.len());
    for (j, n) in log.accel.iter().enumerate() {
        let a_ms2 = inv
            .apply(n)
            .map_err(|e| anyhow::anyhow!("{}:{}: {e}", log.file, log.lines.get(j)))?
            * cal.g_local;
        for axis in 0..3 {
            accel[axis].push(a_ms2[axis]);
        }
        ups.push(a_ms2);
    }
    // The calibrated values go in place, under the input's own names (acc_x stays acc_x).
    let roles = find_roles(&table.file, &table.columns, false)?;
    let name = |c: usize| table.columns[c].clone();
    let accel_columns = roles.accel_columns(&table.file)?;
    let mut replaced: Vec<(String, Vec<f64>)> =
        accel_columns.iter().map(|&c| name(c)).zip(accel).collect();
    match (
        gyro_rates(&a.calibration, &log, a.followed_bias)?,
        roles.gyro,
    ) {
        (Some(w), Some(cols)) => {
            for (axis, &c) in cols.iter().enumerate() {
                replaced.push((name(c), w.iter().map(|v| v[axis]).collect()));
            }
        }
        (None, Some(cols)) => warn(&format!(
            "{} has no gyroscope calibration: the columns {} pass through raw (the sensor's \
             unit, not rad/s)",
            a.calibration.display(),
            cols.map(name).join(", ")
        )),
        _ => {}
    }
    let mag = accelcal::io::calibration_mag::read_magnetometer(&a.calibration)?;
    if let Some(f) = &forward {
        let (Some(m), Some(raw)) = (&mag, &log.mag) else {
            return crate::output::usage(
                "--forward needs a calibration with a magnetometer and readings with mx, my, mz",
            );
        };
        replaced.extend(headings(m, raw, &ups, f, &log)?);
    }
    match (mag, &log.mag, roles.mag) {
        (Some(m), Some(raw), Some(cols)) => {
            let field = m
                .calibrate(raw)
                .ok_or_else(|| anyhow::anyhow!("the magnetometer's calibration is singular"))?;
            for (axis, &c) in cols.iter().enumerate() {
                replaced.push((name(c), field.iter().map(|v| v[axis]).collect()));
            }
        }
        (None, _, Some(cols)) => warn(&format!(
            "{} has no magnetometer calibration: the columns {} pass through raw",
            a.calibration.display(),
            cols.map(name).join(", ")
        )),
        _ => {}
    }
    // The time first: the input's own column, or one made from --rate.
    let t_name = match (roles.t, &log.t) {
        // --rate replaced the time column: its times are written.
        (Some(c), Some(t)) if a.read.rate.is_some() => {
            replaced.push((name(c), t.clone()));
            Some(name(c))
        }
        (Some(c), _) => Some(name(c)),
        (None, Some(t)) => {
            replaced.push(("t".into(), t.clone()));
            Some("t".into())
        }
        (None, None) => None,
    };
    let out = calibrated_table(&table, &replaced, t_name.as_deref())?;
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

/// The columns of a recorder's `log` as a table: t, ax, ay, az, and wx, wy, wz and mx, my, mz
/// when it has them.
fn table_of(log: &Log) -> Table {
    let mut names = Vec::new();
    let mut values = Vec::new();
    if let Some(t) = &log.t {
        names.push("t".to_string());
        values.push(t.clone());
    }
    let sensors = [
        (["ax", "ay", "az"], Some(&log.accel)),
        (["wx", "wy", "wz"], log.gyro.as_ref()),
        (["mx", "my", "mz"], log.mag.as_ref()),
    ];
    for (axes, readings) in sensors {
        if let Some(r) = readings {
            for (axis, name) in axes.iter().enumerate() {
                names.push(name.to_string());
                values.push(r.iter().map(|v| v[axis]).collect());
            }
        }
    }
    Table::from_columns(&log.file, names, values, log.lines.clone())
}

/// The input table as CSV with the columns of `replaced` holding the given values and every
/// other named column passed through with its values (unnamed, `-`, columns are left out);
/// the column `first` (the time) comes first. Numbers are written as the shortest decimal
/// that reads back to the same f64 (in exponent notation beyond 1e16 or below 1e-5); other
/// cells (labels) as read. A replaced column the input lacks (t from --rate) is added.
fn calibrated_table(
    table: &Table,
    replaced: &[(String, Vec<f64>)],
    first: Option<&str>,
) -> anyhow::Result<String> {
    enum Cells<'a> {
        Values(&'a [f64]),
        Text(Vec<&'a str>),
        Numbers(Vec<f64>),
    }
    // The input's columns, then the added ones (the heading's after them; t moves first).
    let mut names: Vec<&str> = table
        .columns
        .iter()
        .filter(|c| !c.is_empty())
        .map(String::as_str)
        .collect();
    names.extend(
        replaced
            .iter()
            .map(|(n, _)| n.as_str())
            .filter(|n| !table.has(n)),
    );
    if let Some(t) = first
        && let Some(k) = names.iter().position(|n| *n == t)
    {
        let t = names.remove(k);
        names.insert(0, t);
    }
    let mut columns: Vec<(&str, Cells)> = Vec::new();
    for name in names {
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
                Cells::Values(v) => number(v[row]),
                Cells::Numbers(v) => number(v[row]),
                // A number is rewritten in the shortest form that reads back to it.
                Cells::Text(t) if t[row].parse::<f64>().is_ok_and(f64::is_finite) => {
                    t[row].parse::<f64>().map_or(String::new(), number)
                }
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

/// `x` in the shortest form that reads back to it, in exponent notation when plain digits
/// would run long.
fn number(x: f64) -> String {
    if x == 0.0 || (1e-5..1e16).contains(&x.abs()) {
        x.to_string()
    } else {
        format!("{x:e}")
    }
}

/// The columns heading_deg, heading_sd_deg and inclination_deg of each row (`ups` the
/// calibrated specific force, `raw` the magnetometer's readings); a row without a heading
/// (the axis vertical) is an error naming its line.
fn headings(
    m: &accelcal::mag::MagCalibration,
    raw: &[nalgebra::Vector3<f64>],
    ups: &[nalgebra::Vector3<f64>],
    forward: &nalgebra::Vector3<f64>,
    log: &accelcal::io::log::Log,
) -> anyhow::Result<Vec<(String, Vec<f64>)>> {
    use accelcal::mag::heading::{heading, heading_sd};
    let field = m
        .calibrate(raw)
        .ok_or_else(|| anyhow::anyhow!("the magnetometer's calibration is singular"))?;
    let mut cols = [Vec::new(), Vec::new(), Vec::new()];
    for (j, (up, f)) in ups.iter().zip(&field).enumerate() {
        let at = |e: accelcal::Error| anyhow::anyhow!("{}:{}: {e}", log.file, log.lines.get(j));
        let (h, inclination) = heading(up, f, forward).map_err(at)?;
        cols[0].push(h);
        cols[1].push(heading_sd(m, &raw[j], up, forward).map_err(at)?);
        cols[2].push(inclination);
    }
    let [h, sd, inclination] = cols;
    Ok(vec![
        ("heading_deg".into(), h),
        ("heading_sd_deg".into(), sd),
        ("inclination_deg".into(), inclination),
    ])
}

/// Calibrated rates (rad/s) of a log's gyroscope columns with the calibration file's
/// gyroscope: None when either is missing.
fn gyro_rates(
    calibration: &Path,
    log: &accelcal::io::log::Log,
    followed: bool,
) -> anyhow::Result<Option<Vec<nalgebra::Vector3<f64>>>> {
    let (Some(g), Some(raw)) = (
        accelcal::io::calibration_file::read_gyroscope(calibration)?,
        &log.gyro,
    ) else {
        if followed {
            return crate::output::usage(
                "--followed-bias needs a calibration with a gyroscope and a log with one",
            );
        }
        return Ok(None);
    };
    if followed {
        return Ok(Some(g.calibrate_followed(raw, log.times()?)?));
    }
    g.model
        .calibrate(raw)
        .map(Some)
        .ok_or_else(|| anyhow::anyhow!("the gyroscope's calibration is singular"))
}
