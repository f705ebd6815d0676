//! `accelcal calibrate`: identify the error coefficients from a positions file.

use crate::output::{Outputs, usage, warn};
use accelcal::coefficients::{COUNT, Coefficients, Model, NAMES};
use accelcal::io::calibration_file::to_json_with_gyro;
use accelcal::io::read_positions;
use accelcal::strategy::direct::{G_LOCAL, Units, calibrate_lm, calibrate_turntable};
use accelcal::strategy::four_phase::SwarmKind;
use accelcal::strategy::swarm::{SwarmMethod, calibrate_swarm};
use std::path::PathBuf;

/// Identification methods.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    /// Levenberg–Marquardt on the gravity norm (deterministic).
    Lm,
    /// The conventional turntable calibration (needs known orientations).
    Turntable,
    /// The paper's four-phase scheme with NAFSA (paper15), averaged over --runs.
    Nafsa,
    /// The four-phase scheme with OAFSA.
    Oafsa,
    /// The four-phase scheme with SAFSA.
    Safsa,
    /// One NAFSA over every gauge12/gauge9 coefficient in whitened coordinates (SPEC §6.2).
    NafsaJoint,
}

impl Method {
    /// The swarm scheme of a swarm method (None for lm and turntable).
    fn swarm(self, model: Option<Model>) -> Option<SwarmMethod> {
        match self {
            Method::Lm | Method::Turntable => None,
            Method::Nafsa => Some(SwarmMethod::FourPhase(SwarmKind::Nafsa)),
            Method::Oafsa => Some(SwarmMethod::FourPhase(SwarmKind::Oafsa)),
            Method::Safsa => Some(SwarmMethod::FourPhase(SwarmKind::Safsa)),
            Method::NafsaJoint => Some(SwarmMethod::Joint(model.unwrap_or(Model::Gauge12))),
        }
    }
}

/// Options of `accelcal calibrate`.
#[derive(clap::Args)]
pub struct Args {
    /// A positions file (CSV with ax,ay,az and optionally sx,sy,sz and ux,uy,uz) or a raw log
    /// (headerless text, or CSV with a t column, or any file with the log options below).
    input: PathBuf,
    /// The coefficients to fit (default gauge12, paper15 for turntable, gauge9 for logs).
    #[arg(long)]
    model: Option<Model>,
    /// Identification method.
    #[arg(long, value_enum, default_value = "lm")]
    method: Method,
    /// Monte Carlo runs of a swarm method (default 100 for the four-phase swarms, 1 for
    /// nafsa-joint).
    #[arg(long)]
    runs: Option<u64>,
    /// Seed of a swarm method's random streams (default 1).
    #[arg(long)]
    seed: Option<u64>,
    /// Local gravity in m/s² (what 1 g means when the calibration is applied).
    #[arg(long = "g", default_value_t = G_LOCAL)]
    g_local: f64,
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
    gyro: super::gyro_fit::GyroArgs,
}

/// Runs `accelcal calibrate`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let outputs = check_arguments(&a)?;
    let positions = if let Some(column) = &a.log.sections {
        section_positions(&a, column)?
    } else if a.log.is_log(&a.input)? {
        return calibrate_log(&a, outputs);
    } else {
        read_positions(&a.input)?
    };
    let units = Units {
        output_unit: a.unit.clone(),
        g_local: a.g_local,
    };
    let outcome = match a.method {
        Method::Lm => calibrate_lm(
            &positions,
            // Sections come from a log: K2 is not identifiable from a handful of poses.
            a.model.unwrap_or(if a.log.sections.is_some() {
                Model::Gauge9
            } else {
                Model::Gauge12
            }),
            &Coefficients([0.0; COUNT]),
            &units,
        )?,
        Method::Turntable => {
            calibrate_turntable(&positions, a.model.unwrap_or(Model::Paper15), &units)?
        }
        swarm_method => {
            let swarm = swarm_method.swarm(a.model).expect("a swarm method");
            if swarm_method != Method::NafsaJoint && a.model.is_some_and(|m| m != Model::Paper15) {
                return usage(
                    "the four-phase swarm scheme fits paper15; use --model paper15 or nafsa-joint",
                );
            }
            let runs = a.runs.unwrap_or(if swarm_method == Method::NafsaJoint {
                1
            } else {
                100
            });
            let seed = a.seed.unwrap_or(1);
            eprintln!("accelcal: {} with {runs} runs, seed {seed}", swarm.name());
            calibrate_swarm(&positions, swarm, runs, seed, &units)?
        }
    };
    for w in &outcome.warnings {
        warn(w);
    }
    let cal = &outcome.calibration;
    refuse_implausible(cal)?;
    if !cal.not_identifiable.is_empty() {
        warn(&format!(
            "not identifiable from this data (1σ larger than the value): {}",
            cal.not_identifiable_names().join(", ")
        ));
    }
    let gyro = match &a.log.sections {
        Some(column) => {
            super::gyro_fit::ferraris(&a.gyro, &a.input, &a.log.log_format(), column, cal)?
        }
        None => None,
    };
    let json = to_json_with_gyro(cal, gyro.as_ref().map(|g| &g.calibration));
    let text = serde_json::to_string_pretty(&json)? + "\n";
    let to_stdout = outputs.uses_stdout();
    outputs.commit(&[&text])?;
    if a.json {
        print!("{text}");
    } else if !to_stdout {
        print_summary(cal);
        super::gyro_fit::print_summary(&gyro);
    }
    eprintln!("accelcal: calibration written to {}", a.out.display());
    Ok(())
}

/// Most runs a swarm method may average (100 four-phase runs take seconds; 10 000, minutes).
pub(crate) const MAX_RUNS: u64 = 10_000;

/// A fit whose result every other command would refuse to read fails here instead.
fn refuse_implausible(cal: &accelcal::Calibration) -> anyhow::Result<()> {
    accelcal::validate::check_calibration(cal).map_err(|(field, why)| {
        accelcal::Error::Computation(format!(
            "the fit gave an implausible calibration, not written: {field} {why}"
        ))
        .into()
    })
}

/// Checks the options against each other and every output path, before any work.
fn check_arguments(a: &Args) -> anyhow::Result<Outputs> {
    if let Err(e) = accelcal::validate::check_g_local(a.g_local) {
        return usage(format!("--g {e}"));
    }
    if let Some(runs) = a.runs
        && !(1..=MAX_RUNS).contains(&runs)
    {
        return usage(format!(
            "--runs must be between 1 and {MAX_RUNS}, not {runs}"
        ));
    }
    if a.method.swarm(a.model).is_none() && (a.runs.is_some() || a.seed.is_some()) {
        return usage(format!(
            "--runs and --seed apply to the swarm methods; --method {} is deterministic",
            if a.method == Method::Lm {
                "lm"
            } else {
                "turntable"
            }
        ));
    }
    if a.log.sections.is_some() && a.log.plot.is_some() {
        return usage(
            "--plot draws the detected static intervals of a raw log; --sections has none",
        );
    }
    if a.json && a.out.as_os_str() == "-" {
        return usage("--out - already prints the calibration on standard output: drop --json");
    }
    let mut outputs = Outputs::new(a.force, &[&a.input]);
    outputs.add(&a.out)?;
    if let Some(plot) = &a.log.plot {
        outputs.add(plot)?;
    }
    Ok(outputs)
}

/// A table of the coefficients with their 1σ, for people.
pub(crate) fn print_summary(cal: &accelcal::Calibration) {
    println!(
        "{} fit of {} on {} positions: σ = {:.3e} g², RMS(|a|-1) = {:.3e} g",
        cal.fit.method, cal.model, cal.fit.positions, cal.fit.sigma, cal.fit.residual_rms_g
    );
    for k in 0..COUNT {
        let note = if cal.fixed.contains(&k) {
            "fixed"
        } else if cal.not_identifiable.contains(&k) {
            "not identifiable from this data"
        } else {
            ""
        };
        let std = cal.std[k].map_or("-".to_string(), |s| format!("{s:.3e}"));
        println!(
            "  {:<4} {:>+20.12e}  ± {:<10} {}",
            NAMES[k], cal.coefficients.0[k], std, note
        );
    }
}

// ---------------------------------------------------------------------------------------
// Raw logs (issue 7): detect the static intervals, then LM weighted by their standard errors.

/// How to read a raw log: shared by every command that reads one.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct LogReadOptions {
    /// Layout of a log: csv (with a header) or text (whitespace, no header).
    #[arg(long)]
    pub(crate) format: Option<accelcal::io::Format>,
    /// Names for the log's columns in order (`-` skips one), e.g. t,ax,ay,az,wx,wy,wz.
    #[arg(long, value_delimiter = ',')]
    pub(crate) columns: Vec<String>,
    /// Sampling rate in Hz, for a log without a time column.
    #[arg(long)]
    pub(crate) rate: Option<f64>,
}

impl LogReadOptions {
    /// The reading options of the library.
    pub fn log_format(&self) -> accelcal::io::log::LogFormat {
        accelcal::io::log::LogFormat {
            format: self.format,
            columns: self.columns.clone(),
            rate: self.rate,
        }
    }
}

/// Options of `accelcal calibrate` for raw logs.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct LogOptions {
    /// How to read the log.
    #[command(flatten)]
    pub(crate) read: LogReadOptions,
    /// Length in seconds of the initial rest whose noise is the detector's reference
    /// (default: the 25th percentile of the whole log).
    #[arg(long = "init-static")]
    pub(crate) init_static: Option<f64>,
    /// Draw |a| − g of every interval before and after calibration into this SVG file.
    #[arg(long)]
    pub(crate) plot: Option<PathBuf>,
    /// Print one line per static interval.
    #[arg(long)]
    pub(crate) verbose: bool,
    /// Take the static positions from this column of section labels instead of detecting
    /// them (imucal's `part`: x_p, x_a, …; or +x, -x, …), each with its nominal orientation,
    /// e.g. for `--method turntable --model linear12` on a Ferraris session.
    #[arg(long)]
    pub(crate) sections: Option<String>,
}

impl LogOptions {
    /// The reading options of the library.
    pub fn log_format(&self) -> accelcal::io::log::LogFormat {
        self.read.log_format()
    }

    /// True when `input` is to be read as a raw log: any log option is given, or the file has
    /// no header, or its header has a time column `t`.
    fn is_log(&self, input: &std::path::Path) -> anyhow::Result<bool> {
        if self.read.format.is_some()
            || !self.read.columns.is_empty()
            || self.read.rate.is_some()
            || self.init_static.is_some()
            || self.plot.is_some()
            || self.verbose
            || self.sections.is_some()
        {
            return Ok(true);
        }
        // The first data line decides; parsing the whole file twice would double the time of
        // a log calibration.
        let text = std::fs::read_to_string(input).map_err(|error| accelcal::Error::Io {
            path: input.to_path_buf(),
            error,
        })?;
        let head: String = text.lines().take(2).map(|l| format!("{l}\n")).collect();
        let table = accelcal::io::Table::parse(
            &input.display().to_string(),
            &head,
            accelcal::io::Format::Auto,
        )?;
        let headerless = table.columns.iter().all(|c| c.parse::<usize>().is_ok());
        Ok(headerless || table.has("t"))
    }
}

/// True when `unit` names m/s² (so raw readings are already accelerations).
pub(crate) fn is_ms2(unit: &str) -> bool {
    matches!(unit, "m/s^2" | "m/s2" | "m/s²")
}

/// |N|·g/K̄ − g (m/s²) of raw readings "before calibration": the raw norm itself when the unit
/// is m/s², else scaled by the mean of the data-derived scale factors (SPEC §5.4's start).
pub(crate) fn raw_norm_errors(
    readings: &[nalgebra::Vector3<f64>],
    units: &Units,
) -> anyhow::Result<Vec<f64>> {
    let scale = if is_ms2(&units.output_unit) {
        units.g_local
    } else {
        let start = accelcal::solve::data_start(readings, &Coefficients([0.0; COUNT]))?;
        start.k().mean()
    };
    Ok(readings
        .iter()
        .map(|n| (n.norm() / scale - 1.0) * units.g_local)
        .collect())
}

/// Fewest samples a labelled section may have (0.1 s at 100 Hz): fewer is a mislabel.
const MIN_SECTION_SAMPLES: usize = 10;

/// The positions of a log's labelled sections (`--sections COLUMN`).
fn section_positions(a: &Args, column: &str) -> anyhow::Result<accelcal::Positions> {
    let how = a.log.log_format();
    let mut table =
        accelcal::io::Table::read(&a.input, how.format.unwrap_or(accelcal::io::Format::Auto))?;
    let log = accelcal::io::log::log_from_table(&mut table, &how)?;
    let labels = table.text(column)?;
    let positions =
        accelcal::sections::positions_from_sections(&log, &labels, MIN_SECTION_SAMPLES)?;
    eprintln!(
        "accelcal: {} labelled sections in column '{column}' of {}",
        positions.len(),
        a.input.display()
    );
    Ok(positions)
}

/// `accelcal calibrate LOG`: detection, the automatic threshold and the weighted LM fit.
fn calibrate_log(a: &Args, outputs: Outputs) -> anyhow::Result<()> {
    use accelcal::detect::{DetectOptions, calibrate_log};
    if !matches!(a.method, Method::Lm) {
        return usage(
            "a raw log is calibrated with --method lm: the turntable method needs known \
             orientations (a positions file with ux,uy,uz)",
        );
    }
    if let Some(s) = a.log.init_static
        && !(s > 0.0 && s.is_finite())
    {
        return usage(format!(
            "--init-static must be a positive number of seconds, not {s}"
        ));
    }
    let log = accelcal::io::log::read_log(&a.input, &a.log.log_format())?;
    let log = super::gyro_fit::with_gyro_log(log, &a.gyro, &a.log.log_format())?;
    let units = Units {
        output_unit: a.unit.clone(),
        g_local: a.g_local,
    };
    let opts = DetectOptions {
        init_static_s: a.log.init_static,
        ..DetectOptions::default()
    };
    let model = a.model.unwrap_or(Model::Gauge9);
    let got = calibrate_log(&log, &opts, model, &Coefficients([0.0; COUNT]), &units)?;
    for w in &got.warnings {
        warn(w);
    }
    let cal = &got.outcome.calibration;
    refuse_implausible(cal)?;
    if !cal.not_identifiable.is_empty() {
        warn(&format!(
            "not identifiable from this data (1σ larger than the value): {}",
            cal.not_identifiable_names().join(", ")
        ));
    }
    let readings: Vec<_> = got.intervals.iter().map(|i| i.mean).collect();
    let before = raw_norm_errors(&readings, &units)?;
    let inv = accelcal::model::Inverse::new(&cal.coefficients)?;
    let after: Vec<f64> = readings
        .iter()
        .map(|n| inv.apply(n).map(|a| (a.norm() - 1.0) * units.g_local))
        .collect::<Result<_, _>>()?;
    if a.log.verbose {
        eprintln!(
            "accelcal: {} static intervals at k = {} (ς_ref = {:.3e}{}); |a| − g in m/s²:",
            got.intervals.len(),
            got.k,
            got.reference,
            got.gyro_reference
                .map_or(String::new(), |g| format!(", gyroscope {g:.3e}"))
        );
        for (j, iv) in got.intervals.iter().enumerate() {
            eprintln!(
                "  {:>3} {:>9.3}–{:<9.3} s {:>6} samples  mean ({:+.6}, {:+.6}, {:+.6}) ± \
                 ({:.1e}, {:.1e}, {:.1e})  before {:+.5}  after {:+.6}",
                j + 1,
                iv.t_start,
                iv.t_end,
                iv.len(),
                iv.mean.x,
                iv.mean.y,
                iv.mean.z,
                iv.se.x,
                iv.se.y,
                iv.se.z,
                before[j],
                after[j]
            );
        }
        for t in &got.trials {
            eprintln!(
                "  k = {:>4}: {:>3} intervals, cost {}{}",
                t.k,
                t.intervals,
                t.cost.map_or("-".into(), |c| format!("{c:.4e}")),
                t.note.as_ref().map_or(String::new(), |n| format!(" ({n})"))
            );
        }
    }
    let gyro = super::gyro_fit::fit(&a.gyro, &log, &got, model)?;
    let json = to_json_with_gyro(cal, gyro.as_ref().map(|g| &g.calibration));
    let text = serde_json::to_string_pretty(&json)? + "\n";
    let mut contents = vec![text.clone()];
    if a.log.plot.is_some() {
        contents.push(super::plot_intervals::render(
            &got.intervals,
            &before,
            &after,
            units.g_local,
        )?);
    }
    let to_stdout = outputs.uses_stdout();
    outputs.commit(&contents)?;
    if let Some(plot) = &a.log.plot {
        super::gyro_fit::plot(&gyro, plot, a.force)?;
    }
    if a.json {
        print!("{text}");
    } else if !to_stdout {
        print_summary(cal);
        let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
        println!(
            "  {} static intervals (k = {}): RMS of |a| − g {:.4e} m/s² before, {:.4e} after",
            got.intervals.len(),
            got.k,
            rms(&before),
            rms(&after)
        );
        super::gyro_fit::print_summary(&gyro);
    }
    eprintln!("accelcal: calibration written to {}", a.out.display());
    Ok(())
}
