//! The gyroscope's part of `calibrate`, `apply` and `export` (issue 12): options, the second
//! gyroscope file, the fit after the accelerometer's, its summary, plot and exports.

use crate::output::{usage, warn, write_file};
use crate::plot::{Chart, Mark, Series, render_svg};
use accelcal::Model;
use accelcal::detect::LogCalibration;
use accelcal::gyro::ferraris::{TurnAxes, calibrate_ferraris};
use accelcal::gyro::{GyroCalibration, GyroOptions, GyroOutcome, calibrate_gyro_after};
use accelcal::io::log::{Log, LogFormat, read_log};
use accelcal::model::Inverse;
use nalgebra::Vector3;
use std::path::{Path, PathBuf};

/// Gyroscope options of `accelcal calibrate`.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct GyroArgs {
    /// Calibrate the accelerometer only, even when the log has gyroscope columns.
    #[arg(long = "no-gyro", conflicts_with = "gyro_log")]
    no_gyro: bool,
    /// Read the gyroscope from this second file with the same timestamps (imu_tk's layout:
    /// `t wx wy wz`, or the columns given by --columns).
    #[arg(long = "gyro-log")]
    gyro_log: Option<PathBuf>,
    /// The gyroscope's raw unit: rad/s and deg/s give the start scale; any other name (count,
    /// LSB, …) is recorded and the scale is searched for.
    #[arg(long = "gyro-unit", default_value = "rad/s")]
    gyro_unit: String,
}

/// Adds the gyroscope of `--gyro-log` to `log` (its first three value columns, by the same
/// layout options), or drops the log's gyroscope with `--no-gyro`.
pub fn with_gyro_log(mut log: Log, g: &GyroArgs, how: &LogFormat) -> anyhow::Result<Log> {
    if g.no_gyro {
        log.gyro = None;
        return Ok(log);
    }
    let Some(path) = &g.gyro_log else {
        return Ok(log);
    };
    let other = read_log(path, how)?;
    other.notes.iter().for_each(|n| crate::output::warn(n));
    let file = path.display().to_string();
    if other.len() != log.len() {
        return Err(accelcal::Error::File {
            file,
            message: format!(
                "{} samples, but the log {} has {}: the gyroscope file needs the same timestamps",
                other.len(),
                log.file,
                log.len()
            ),
        }
        .into());
    }
    if let (Some(t), Some(u)) = (&log.t, &other.t) {
        let tol = 1e-6 * accelcal::io::log::median_step(t);
        if let Some(j) = (0..t.len()).find(|&j| (t[j] - u[j]).abs() > tol) {
            return Err(accelcal::Error::Input {
                file,
                line: other.lines.get(j),
                column: "t".into(),
                message: format!(
                    "time {} differs from the log's {} on line {}",
                    u[j],
                    t[j],
                    log.lines.get(j)
                ),
            }
            .into());
        }
    }
    log.gyro = Some(other.accel);
    Ok(log)
}

fn options(g: &GyroArgs) -> GyroOptions {
    GyroOptions {
        unit: g.gyro_unit.clone(),
        ..GyroOptions::default()
    }
}

/// The gyroscope calibration of a log after its accelerometer's (`got`, fitted with `model`):
/// None when the log has no gyroscope.
pub fn fit(
    g: &GyroArgs,
    log: &Log,
    got: &LogCalibration,
    model: Model,
) -> anyhow::Result<Option<GyroOutcome>> {
    if log.gyro.is_none() {
        return Ok(None);
    }
    let out =
        calibrate_gyro_after(log, got, model, &options(g)).map_err(|e| with_hint(e.into()))?;
    for w in &out.warnings {
        warn(w);
    }
    Ok(Some(out))
}

/// The Ferraris gyroscope calibration of a labelled session (`--sections COLUMN`), None when
/// it has no gyroscope or `--no-gyro` is given.
pub fn ferraris(
    g: &GyroArgs,
    input: &Path,
    how: &LogFormat,
    column: &str,
    cal: &accelcal::Calibration,
) -> anyhow::Result<Option<GyroOutcome>> {
    if g.no_gyro {
        return Ok(None);
    }
    let mut table =
        accelcal::io::Table::read(input, how.format.unwrap_or(accelcal::io::Format::Auto))?;
    let log = with_gyro_log(accelcal::io::log::log_from_table(&mut table, how)?, g, how)?;
    if log.gyro.is_none() {
        return Ok(None);
    }
    let labels = table.text(column)?;
    let inv = Inverse::new(&cal.coefficients)?;
    let out = calibrate_ferraris(&log, &labels, &inv, &g.gyro_unit, TurnAxes::Accelerometer)
        .map_err(|e| with_hint(e.into()))?;
    for w in &out.warnings {
        warn(w);
    }
    Ok(Some(out))
}

fn with_hint(e: anyhow::Error) -> anyhow::Error {
    e.context("gyroscope calibration (give --no-gyro to calibrate the accelerometer alone)")
}

/// The gyroscope's lines of the summary table.
pub fn print_summary(out: &Option<GyroOutcome>) {
    let Some(o) = out else { return };
    let c = &o.calibration;
    let m = &c.model;
    println!(
        "gyroscope ({} fit on {} pairs, unit {}): RMS direction error {:.4}° before, {:.4}° after",
        c.fit.method,
        c.fit.pairs,
        c.unit,
        c.fit.rms_direction_error_deg[0],
        c.fit.rms_direction_error_deg[1]
    );
    for i in 0..3 {
        let axis = ["x", "y", "z"][i];
        println!(
            "  Kg{axis} {:>+16.9e} ± {:.2e} {}/(rad/s)   bg{axis} {:>+13.6e} ± {:.2e} {}   E row {axis} \
             [{:+.6}, {:+.6}, {:+.6}]",
            m.scale[i],
            c.std.scale[i],
            c.unit,
            m.bias[i],
            c.std.bias[i],
            c.unit,
            m.misalignment[(i, 0)],
            m.misalignment[(i, 1)],
            m.misalignment[(i, 2)]
        );
    }
    if let Some(d) = &c.fit.drift {
        println!("  bias drift first → last rest: {}", d.describe());
    }
}

/// The path of the gyroscope's plot beside `plot`: `NAME.svg` → `NAME-gyro.svg`.
pub fn plot_path(plot: &Path) -> PathBuf {
    let stem = plot
        .file_stem()
        .map_or("plot".into(), |s| s.to_string_lossy());
    plot.with_file_name(format!("{stem}-gyro.svg"))
}

/// Writes the per-pair direction error before and after calibration beside `plot`.
pub fn plot(out: &Option<GyroOutcome>, plot: &Path, force: bool) -> anyhow::Result<()> {
    let Some(o) = out else { return Ok(()) };
    let mid: Vec<f64> = o.pairs.iter().map(|p| 0.5 * (p.t_from + p.t_to)).collect();
    let series = |name: &str, f: fn(&accelcal::gyro::PairError) -> f64| {
        Series::new(
            name,
            mid.iter().copied().zip(o.pairs.iter().map(f)).collect(),
            Mark::LinePoints,
        )
    };
    let svg = render_svg(&Chart {
        title: format!(
            "gyroscope: direction error per pair of rests ({} fit)",
            o.calibration.fit.method
        ),
        x_label: "middle of the turn (s)".into(),
        y_label: "direction error (deg)".into(),
        series: vec![
            series("raw rate (nominal unit, no bias removed)", |p| p.before_deg),
            series("calibrated", |p| p.after_deg),
        ],
        log_y: true,
        markers: Vec::new(),
    })?;
    let path = plot_path(plot);
    write_file(&path, &svg, force)?;
    eprintln!("accelcal: gyroscope plot written to {}", path.display());
    Ok(())
}

/// Calibrated rates (rad/s) of a log's gyroscope columns with the calibration file's
/// gyroscope: None when either is missing.
pub fn apply(calibration: &Path, log: &Log) -> anyhow::Result<Option<Vec<Vector3<f64>>>> {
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

/// `export --gyro-out FILE` (imu_tk) or the gyroscope block appended to Kalibr's YAML: the
/// text to append to the accelerometer's export of target `to`, if any. The other targets
/// hold the accelerometer only.
pub fn export(
    calibration: &Path,
    cal: &accelcal::Calibration,
    to: &str,
    gyro_out: Option<&Path>,
    force: bool,
) -> anyhow::Result<String> {
    if gyro_out.is_some() && to != "imutk" {
        return usage(format!(
            "--gyro-out is for --to imutk (Kalibr's YAML holds both sensors; --to {to} writes \
             the accelerometer only)"
        ));
    }
    let gyro: Option<GyroCalibration> =
        accelcal::io::calibration_file::read_gyroscope(calibration)?;
    let Some(g) = gyro else {
        if gyro_out.is_some() {
            return usage(format!(
                "{}: the calibration has no gyroscope to write with --gyro-out",
                calibration.display()
            ));
        }
        return Ok(String::new());
    };
    match (to, gyro_out) {
        ("kalibr", _) => {
            let e = accelcal::io::export_gyro::gyro_to_kalibr(cal, &g)?;
            e.warnings.iter().for_each(|w| warn(w));
            Ok(e.text)
        }
        ("imutk", Some(path)) => {
            let e = accelcal::io::export_gyro::gyro_to_imutk(&g)?;
            write_file(path, &e.text, force)?;
            eprintln!("accelcal: gyroscope exported to {}", path.display());
            Ok(String::new())
        }
        ("imutk", None) => {
            warn("the calibration has a gyroscope: give --gyro-out FILE to export it for imu_tk");
            Ok(String::new())
        }
        _ => Ok(String::new()),
    }
}
