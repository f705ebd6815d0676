//! `accelcal calibrate`: the options in, one call of the library's pipeline
//! ([`accelcal::pipeline::calibrate`]), its outcome printed and its files written.

use super::plot_intervals;
use crate::output::{Outputs, usage, warn};
use accelcal::gravity::GravitySource;
use accelcal::pipeline::{
    self, GyroSettings, InputKind, MagSettings, Message, Method, ModelChoice, Options, Outcome,
    Source,
};
use accelcal::strategy::direct::Units;
use clap::builder::{PossibleValuesParser, TypedValueParser};
use std::path::{Path, PathBuf};

pub use super::log_options::{LogOptions, LogReadOptions};

/// Options of `accelcal calibrate`.
#[derive(clap::Args)]
pub struct Args {
    /// A raw log (headerless text, or CSV with a time or gyroscope column, or any file with
    /// --rate; or a recorder's file, known by its content: ROS 1 bag, ROS 2 MCAP or .db3, PX4
    /// ULog, NovAtel ASCII, MATLAB .mat), a positions file (CSV with ax,ay,az and optionally
    /// sx,sy,sz and ux,uy,uz; with mx,my,mz, static shots of the magnetometer too), or with
    /// --input poses several files of one static pose each.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// What the input is: log, positions or poses (default: decided from the file, and
    /// printed).
    #[arg(long, value_parser = PossibleValuesParser::new(["log", "positions", "poses"])
        .try_map(|s| s.parse::<InputKind>()))]
    input: Option<InputKind>,
    /// With --input poses: the known orientation of each file, in order (+x,-x,+y,…: the axis
    /// that points up), for the turntable method. Default: from the file names when every one
    /// says it (x_up, z_down, +x, xp, xn, …).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    orientations: Vec<String>,
    /// The coefficients to fit: auto (default), gauge12, gauge9, scale-bias, paper15 or
    /// linear12.
    #[arg(long)]
    model: Option<ModelChoice>,
    /// Identification method: lm (Levenberg–Marquardt on the gravity norm, deterministic;
    /// the default), turntable (the conventional calibration; the default for positions with
    /// known orientations), nafsa (the paper's four-phase scheme, averaged over --runs),
    /// oafsa, safsa, or nafsa-joint (one NAFSA over every gauge12/gauge9 coefficient,
    /// docs/swarms.md).
    #[arg(long, value_parser = PossibleValuesParser::new(Method::ALL.map(Method::name))
        .try_map(|s| s.parse::<Method>()))]
    method: Option<Method>,
    /// Monte Carlo runs of a swarm method (default 100 for the four-phase swarms, 1 for
    /// nafsa-joint).
    #[arg(long)]
    runs: Option<u64>,
    /// Seed of a swarm method's random streams (default 1).
    #[arg(long)]
    seed: Option<u64>,
    /// Local gravity: --g, --lat, --height.
    #[command(flatten)]
    gravity: super::gravity::GravityArgs,
    /// The sensor's raw output unit, recorded in the calibration file.
    #[arg(long, default_value = "pulse")]
    unit: String,
    /// The calibration file to write (`-`: standard output).
    #[arg(long)]
    out: PathBuf,
    /// Also print the calibration JSON on stdout.
    #[arg(long)]
    json: bool,
    /// Replace OUT if it exists.
    #[arg(long)]
    force: bool,
    /// Options for raw logs.
    #[command(flatten)]
    log: LogOptions,
    /// Options for a log's gyroscope.
    #[command(flatten)]
    gyro: GyroArgs,
    /// Options for a log's magnetometer.
    #[command(flatten)]
    mag: MagArgs,
}

/// Magnetometer options of `accelcal calibrate`.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct MagArgs {
    /// Read the magnetometer from this second file with the same timestamps (`t mx my mz`,
    /// or its first three value columns).
    #[arg(long = "mag-log", conflicts_with = "no_mag")]
    mag_log: Option<PathBuf>,
    /// --no-mag, --mag-unit, --field-strength.
    #[command(flatten)]
    field: MagFieldArgs,
}

/// The magnetometer options that `calibrate` and `record` share.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct MagFieldArgs {
    /// Calibrate without the magnetometer, even when the log or the stream has magnetometer
    /// columns (and, in `record`, show no field coverage).
    #[arg(long = "no-mag")]
    pub no_mag: bool,
    /// The magnetometer's raw unit, written to the calibration file: uT, gauss, mG, count, …
    /// (the autopilots' exports need uT, gauss or mG). A recorder's file states its own (PX4:
    /// gauss; ROS MagneticField: tesla, read as uT), which this may repeat, not contradict.
    #[arg(long = "mag-unit", default_value = "count")]
    pub mag_unit: String,
    /// The local magnetic field strength (µT, e.g. from a geomagnetic model): calibrated
    /// readings in µT instead of unit length.
    #[arg(long = "field-strength")]
    pub field_strength: Option<f64>,
}

impl MagFieldArgs {
    /// The library's magnetometer settings, its readings from `log` when given (else the
    /// main log's columns).
    pub fn settings(&self, log: Option<PathBuf>) -> MagSettings {
        MagSettings {
            enabled: !self.no_mag,
            log,
            unit: self.mag_unit.clone(),
            field_strength_ut: self.field_strength,
        }
    }

    /// Checks --mag-unit and --field-strength before any work.
    pub fn check(&self) -> anyhow::Result<()> {
        if let Err(e) = accelcal::validate::check_unit(&self.mag_unit) {
            return usage(format!("--mag-unit {e}"));
        }
        if let Some(f) = self.field_strength
            && !(f.is_finite() && f > 0.0)
        {
            return usage(format!(
                "--field-strength must be a positive number of µT, not {f}"
            ));
        }
        Ok(())
    }
}

/// Gyroscope options of `accelcal calibrate`.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct GyroArgs {
    /// Calibrate the accelerometer only, even when the log has gyroscope columns.
    #[arg(long = "no-gyro", conflicts_with = "gyro_log")]
    no_gyro: bool,
    /// Read the gyroscope from this second file with the same timestamps (imu_tk's layout:
    /// `t wx wy wz`; a header's gyroscope names, such as t,wx,wy,wz, or --columns).
    #[arg(long = "gyro-log")]
    gyro_log: Option<PathBuf>,
    /// The gyroscope's raw unit: auto (from the scale the turns give: rad/s, deg/s or count,
    /// printed), rad/s, deg/s, a count's size (0.0175deg/s, 17.5mdps), or any name (count, …);
    /// a named unit is checked against the fitted scale (docs/gyro.md).
    #[arg(long = "gyro-unit", default_value = "auto")]
    gyro_unit: String,
}

impl Args {
    /// The library's options for this command line, with local gravity `g_local` (m/s²)
    /// from `g_source`.
    fn options(&self, g_local: f64, g_source: GravitySource) -> Options {
        Options {
            source: Source::Files(self.inputs.clone()),
            input: self.input,
            read: self.log.log_format(),
            sections: self.log.sections.clone(),
            init_static_s: self.log.init_static,
            min_rest_s: self.log.min_rest,
            orientations: self.orientations.clone(),
            units: Units {
                output_unit: self.unit.clone(),
                g_local,
            },
            model: self.model.unwrap_or_default(),
            method: self.method,
            runs: self.runs,
            seed: self.seed,
            gyro: GyroSettings {
                enabled: !self.gyro.no_gyro,
                log: self.gyro.gyro_log.clone(),
                unit: self.gyro.gyro_unit.clone(),
            },
            mag: self.mag.field.settings(self.mag.mag_log.clone()),
            g_source: Some(g_source),
        }
    }
}

/// Runs `accelcal calibrate`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let (g, source) = a.gravity.resolve()?;
    let outputs = check_arguments(&a)?;
    eprintln!("accelcal: {}", source.describe(g));
    let outcome = calibrate(&a.options(g, source))?;
    let show = Show {
        out: &a.out,
        plot: a.log.plot.as_deref(),
        verbose: a.log.verbose,
        json: a.json,
        summary: !outputs.uses_stdout(),
    };
    finish(&outcome, outputs, &show).map(|_| ())
}

/// Runs the library's pipeline, with its notes and warnings on stderr in the order they came.
pub(crate) fn calibrate(options: &Options) -> anyhow::Result<Outcome> {
    let result = pipeline::calibrate(options);
    let messages = match &result {
        Ok(outcome) => &outcome.messages,
        Err(failure) => &failure.messages,
    };
    for m in messages {
        match m {
            Message::Note(text) => eprintln!("accelcal: {text}"),
            Message::Warning(text) => warn(text),
        }
    }
    result.map_err(|failure| failure.error.into())
}

/// Where an outcome goes and what is shown of it.
pub(crate) struct Show<'a> {
    /// The calibration file (for the message).
    pub out: &'a Path,
    /// The plot of a raw log's intervals, and beside it the gyroscope's.
    pub plot: Option<&'a Path>,
    /// One line per static interval on stderr.
    pub verbose: bool,
    /// Print the calibration's JSON on stdout …
    pub json: bool,
    /// … or else the table of coefficients for people.
    pub summary: bool,
}

/// Writes the calibration file (and the plots) of `o` and shows it; returns the file's text.
pub(crate) fn finish(o: &Outcome, mut outputs: Outputs, show: &Show) -> anyhow::Result<String> {
    if let (true, Some(d)) = (show.verbose, &o.detection) {
        o.interval_lines(d).iter().for_each(|l| eprintln!("{l}"));
    }
    let text = serde_json::to_string_pretty(&o.to_json())? + "\n";
    let mut contents = vec![text.clone()];
    if let (Some(_), Some(d)) = (show.plot, &o.detection) {
        let left_out = o.left_out_m_s2(d);
        contents.push(plot_intervals::render(d, &left_out, o.calibration.g_local)?);
    }
    // The gyroscope's plot, checked with the other outputs when a plot was asked for.
    let gyro_plot = show
        .plot
        .map(plot_intervals::gyro_path)
        .filter(|p| outputs.has(p));
    let mut gyro_written = false;
    if let Some(p) = &gyro_plot {
        match plot_intervals::gyro(&o.gyroscope)? {
            Some(svg) => {
                contents.push(svg);
                gyro_written = true;
            }
            None => outputs.forget(p),
        }
    }
    outputs.commit(&contents)?;
    if let (true, Some(p)) = (gyro_written, &gyro_plot) {
        eprintln!("accelcal: gyroscope plot written to {}", p.display());
    }
    if show.json {
        print!("{text}");
    } else if show.summary {
        o.summary_lines().iter().for_each(|l| println!("{l}"));
    }
    eprintln!("accelcal: calibration written to {}", show.out.display());
    Ok(text)
}

/// Checks the options that concern the outputs, and every output path, before any work.
fn check_arguments(a: &Args) -> anyhow::Result<Outputs> {
    if a.log.sections.is_some() && a.log.plot.is_some() {
        return usage(
            "--plot draws the detected static intervals of a raw log; --sections has none",
        );
    }
    if a.json && a.out.as_os_str() == "-" {
        return usage("--out - already prints the calibration on standard output: drop --json");
    }
    if let Err(e) = accelcal::validate::check_unit(&a.unit) {
        return usage(format!("--unit {e}"));
    }
    if let Err(e) = accelcal::validate::check_unit(&a.gyro.gyro_unit) {
        return usage(format!("--gyro-unit {e}"));
    }
    a.mag.field.check()?;
    let mut inputs: Vec<&Path> = a.inputs.iter().map(|p| p.as_path()).collect();
    inputs.extend(a.gyro.gyro_log.as_deref());
    inputs.extend(a.mag.mag_log.as_deref());
    let mut outputs = Outputs::new(a.force, &inputs);
    outputs.add(&a.out)?;
    if let Some(plot) = &a.log.plot {
        outputs.add(plot)?;
        if !a.gyro.no_gyro {
            outputs.add(&plot_intervals::gyro_path(plot))?;
        }
    }
    Ok(outputs)
}
