//! `accelcal noise`: the Allan deviation of a static log and the noise parameters that
//! filters and Kalibr take (white noise density, random walk, bias instability), each with
//! its 1σ.

use super::calibrate::LogReadOptions;
use crate::output::{Outputs, usage, warn};
use accelcal::io::log::read_sensor_log;
use accelcal::io::read_calibration;
use accelcal::noise::Estimate;
use accelcal::noise::report::{
    Sensor, accel_unit_scale, gyro_unit_scale, kalibr_yaml, noise_report, to_json,
};
use std::path::PathBuf;

/// Options of `accelcal noise`.
#[derive(clap::Args)]
pub struct Args {
    /// A static log (the layouts of `calibrate`: headerless text, or CSV with a t column, or a
    /// recorder's file: ROS bag, MCAP, ULog, NovAtel ASCII, .mat) of an accelerometer, a
    /// gyroscope (wx, wy, wz alone) or both.
    input: PathBuf,
    /// A calibration file: the accelerometer columns are raw readings, calibrated with it
    /// first (the gyroscope columns still need --gyro-unit).
    #[arg(long)]
    cal: Option<PathBuf>,
    /// Unit of the accelerometer columns without --cal: m/s^2 or g.
    #[arg(long)]
    unit: Option<String>,
    /// Unit of the gyroscope columns: rad/s or deg/s.
    #[arg(long = "gyro-unit")]
    gyro_unit: Option<String>,
    /// The Kalibr imu.yaml to write.
    #[arg(long)]
    out: PathBuf,
    /// Also print the per-axis results and the Allan curves as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// Draw the Allan deviation of every axis, with its band and fit, into this SVG file.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Replace existing outputs.
    #[arg(long)]
    force: bool,
    /// How to read the log.
    #[command(flatten)]
    log: LogReadOptions,
}

/// Runs `accelcal noise`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let mut inputs = vec![a.input.as_path()];
    inputs.extend(a.cal.as_deref());
    let mut outputs = Outputs::new(a.force, &inputs);
    outputs.add(&a.out)?;
    if let Some(plot) = &a.plot {
        outputs.add(plot)?;
    }
    let (log, preamble) = read_sensor_log(&a.input, &a.log.log_format())?;
    if let Some(note) = preamble.note(&log.file) {
        warn(&note);
    }
    if let Some(source) = &preamble.source {
        eprintln!("accelcal: read {}", source.said);
    }
    log.notes.iter().for_each(|n| warn(n));
    if log.accel.is_empty() && log.gyro.is_none() {
        return usage(format!(
            "{}: no accelerometer or gyroscope columns to measure the noise of",
            log.file
        ));
    }
    let accel_scale = match (&a.cal, a.unit.as_deref()) {
        _ if log.accel.is_empty() => {
            if a.cal.is_some() || a.unit.is_some() {
                return usage(format!(
                    "{} has no accelerometer columns: --unit and --cal are for them",
                    log.file
                ));
            }
            None
        }
        (Some(_), Some(_)) => {
            return usage("--unit is for a log in SI units; with --cal the readings are raw");
        }
        (Some(_), None) => None,
        (None, Some(u)) => match accel_unit_scale(u) {
            Some(s) => Some(s),
            None => return usage(format!("--unit must be m/s^2 or g, not '{u}'")),
        },
        (None, None) => {
            return usage(
                "give the accelerometer's unit with --unit m/s^2 or --unit g, or calibrate raw \
                 readings first with --cal CAL",
            );
        }
    };
    let gyro_scale = match (&log.gyro, a.gyro_unit.as_deref()) {
        (None, _) => None,
        (Some(_), Some(u)) => match gyro_unit_scale(u) {
            Some(s) => Some(s),
            None => return usage(format!("--gyro-unit must be rad/s or deg/s, not '{u}'")),
        },
        (Some(_), None) => {
            return usage(
                "the log has gyroscope columns: give their unit with --gyro-unit rad/s or deg/s",
            );
        }
    };
    let cal = a.cal.as_deref().map(read_calibration).transpose()?;
    if let (Some(cal), Some(path)) = (&cal, &a.cal) {
        super::gravity::say_from_file(cal, path);
    }
    let file = log.file.clone();
    let report = noise_report(
        log,
        a.log.log_format().rate,
        accel_scale,
        cal.as_ref(),
        gyro_scale.unwrap_or(1.0),
    )?;
    for w in &report.warnings {
        warn(w);
    }
    let mut contents = vec![kalibr_yaml(&report)];
    if a.plot.is_some() {
        contents.push(super::noise_plot::render(&report.sensors, &file)?);
    }
    outputs.commit(&contents)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&to_json(&report))?);
    } else {
        print_summary(&report.sensors);
    }
    eprintln!("accelcal: noise parameters written to {}", a.out.display());
    Ok(())
}

/// Axis names.
const AXES: [&str; 3] = ["x", "y", "z"];

/// A table of the per-axis parameters, for people.
fn print_summary(sensors: &[Sensor]) {
    let show = |e: Estimate| match (e.value, e.std) {
        (Some(v), Some(s)) => format!("{v:.3e} ± {s:.1e}"),
        _ => format!("< {:.2e} (2σ)", e.upper),
    };
    for s in sensors {
        let (density, walk) = if s.name == "accelerometer" {
            ("m/s²/√Hz", "m/s³/√Hz")
        } else {
            ("rad/s/√Hz", "rad/s²/√Hz")
        };
        println!(
            "{} ({}): N [{density}], B [{}], K [{walk}]",
            s.name, s.unit, s.unit
        );
        for (i, a) in s.axes.iter().enumerate() {
            println!(
                "  {}  N {:<22} B {:<22} K {}",
                AXES[i],
                show(a.fit.noise_density()),
                show(a.fit.bias_instability()),
                show(a.fit.random_walk())
            );
        }
    }
}
