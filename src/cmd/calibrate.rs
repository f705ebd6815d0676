//! `accelcal calibrate`: identify the error coefficients from a positions file.

use super::calibrate_input::{InputKind, decide};
use crate::output::{Outputs, usage, warn};
use accelcal::coefficients::{COUNT, Coefficients, Model, NAMES};
use accelcal::io::calibration_file::to_json_with_gyro;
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
    /// One NAFSA over every gauge12/gauge9 coefficient in whitened coordinates (docs/swarms.md).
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

/// The coefficients to fit: a model, or `auto` for the one the data can carry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelChoice {
    /// gauge9 for logs with ≥ 12 intervals (gauge12 for ≥ 15 positions), scale-bias with
    /// 9–11, else a refusal; linear12 for the turntable method.
    Auto,
    /// This model.
    Fixed(Model),
}

impl std::str::FromStr for ModelChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s == "auto" {
            Ok(ModelChoice::Auto)
        } else {
            s.parse().map(ModelChoice::Fixed)
        }
    }
}

impl ModelChoice {
    fn fixed(self) -> Option<Model> {
        match self {
            ModelChoice::Auto => None,
            ModelChoice::Fixed(m) => Some(m),
        }
    }
}

/// Options of `accelcal calibrate`.
#[derive(clap::Args)]
pub struct Args {
    /// A raw log (headerless text, or CSV with a time or gyroscope column, or any file with
    /// --rate), a positions file (CSV with ax,ay,az and optionally sx,sy,sz and ux,uy,uz), or
    /// with --input poses several files of one static pose each.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// What the input is: log, positions or poses (default: decided from the file, and
    /// printed).
    #[arg(long, value_enum)]
    input: Option<InputKind>,
    /// The coefficients to fit: auto (default), gauge12, gauge9, scale-bias, paper15 or
    /// linear12.
    #[arg(long)]
    model: Option<ModelChoice>,
    /// Identification method (default lm; turntable for positions with known orientations).
    #[arg(long, value_enum)]
    method: Option<Method>,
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
    let how = a.log.log_format();
    let kind = decide(&a.inputs, a.input, &how, a.log.log_only())?;
    let (positions, what) = match kind {
        InputKind::Log => {
            let Some(column) = &a.log.sections else {
                return calibrate_log(&a, outputs);
            };
            (section_positions(&a, column)?, "sections")
        }
        InputKind::Positions => (
            super::calibrate_input::positions(&a.inputs[0], &how)?,
            "positions",
        ),
        InputKind::Poses => (super::calibrate_input::poses(&a.inputs, &how)?, "poses"),
    };
    let units = Units {
        output_unit: a.unit.clone(),
        g_local: a.g_local,
    };
    let model = a.model.and_then(ModelChoice::fixed);
    let method = match a.method {
        Some(m) => m,
        // Sections keep the gravity-norm default: their orientations are only nominal.
        None if positions.known().is_some() && what != "sections" => {
            eprintln!(
                "accelcal: the {what} have known orientations (ux, uy, uz): fitting them with \
                 --method turntable{} (give --method lm for the gravity-norm fit)",
                if model.is_none() {
                    " and --model linear12"
                } else {
                    ""
                }
            );
            Method::Turntable
        }
        None => Method::Lm,
    };
    let outcome = match method {
        Method::Lm => {
            let model = match model {
                Some(m) => m,
                // Sections come from a log: K2 is not identifiable from a handful of poses.
                None if a.log.sections.is_some() => Model::Gauge9,
                None => auto_positions_model(positions.len(), what)?,
            };
            calibrate_lm(&positions, model, &Coefficients([0.0; COUNT]), &units).map_err(
                |e| match (&e, positions.known().is_some()) {
                    (accelcal::Error::RankDeficient { .. }, true) => {
                        accelcal::Error::Data(format!(
                            "{e}. These {what} have known orientations: --method turntable fits \
                         them without that limit"
                        ))
                    }
                    _ => e,
                },
            )?
        }
        Method::Turntable => {
            calibrate_turntable(&positions, model.unwrap_or(Model::Linear12), &units)?
        }
        swarm_method => {
            let swarm = swarm_method.swarm(model).expect("a swarm method");
            if swarm_method != Method::NafsaJoint && model.is_some_and(|m| m != Model::Paper15) {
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
            super::gyro_fit::ferraris(&a.gyro, &a.inputs[0], &a.log.log_format(), column, cal)?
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

/// The model `m` positions can carry by LM, with a warning when it is not gauge12.
fn auto_positions_model(m: usize, what: &str) -> anyhow::Result<Model> {
    let (model, warning) = accelcal::solve::auto_positions_model(m, what)?;
    if let Some(w) = warning {
        warn(&w);
    }
    Ok(model)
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
    let swarm = a
        .method
        .and_then(|m| m.swarm(a.model.and_then(ModelChoice::fixed)));
    if swarm.is_none() && (a.runs.is_some() || a.seed.is_some()) {
        return usage(format!(
            "--runs and --seed apply to the swarm methods; --method {} is deterministic",
            if a.method == Some(Method::Turntable) {
                "turntable"
            } else {
                "lm"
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
    let inputs: Vec<&std::path::Path> = a.inputs.iter().map(|p| p.as_path()).collect();
    let mut outputs = Outputs::new(a.force, &inputs);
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
    if let Some(accuracy) = &cal.fit.accuracy {
        let raw_per_g = cal.coefficients.k().mean();
        for line in accuracy.summary_lines(
            cal.fit.residual_rms_g,
            &cal.output_unit,
            raw_per_g,
            cal.g_local,
        ) {
            println!("  {line}");
        }
    }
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
    /// Lines to skip before the table (header or first row); default: any lines of metadata
    /// before it are found and skipped, and reported.
    #[arg(long = "skip-rows")]
    pub(crate) skip_rows: Option<usize>,
}

impl LogReadOptions {
    /// The reading options of the library.
    pub fn log_format(&self) -> accelcal::io::log::LogFormat {
        accelcal::io::log::LogFormat {
            format: self.format,
            columns: self.columns.clone(),
            rate: self.rate,
            skip_rows: self.skip_rows,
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
    /// (default: the quietest part of the log).
    #[arg(long = "init-static")]
    pub(crate) init_static: Option<f64>,
    /// Draw |a| − g of every interval before and after calibration, and as predicted with the
    /// interval left out, into this SVG file.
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

    /// The option given that only logs have, if any (so the input is a log).
    fn log_only(&self) -> Option<&'static str> {
        if self.sections.is_some() {
            Some("--sections")
        } else if self.read.rate.is_some() {
            Some("--rate")
        } else if self.init_static.is_some() {
            Some("--init-static")
        } else if self.read.format == Some(accelcal::io::Format::Text) {
            Some("--format text")
        } else {
            None
        }
    }
}

/// True when `unit` names m/s² (so raw readings are already accelerations).
pub(crate) fn is_ms2(unit: &str) -> bool {
    matches!(unit, "m/s^2" | "m/s2" | "m/s²")
}

/// |N|·g/K̄ − g (m/s²) of raw readings "before calibration": the raw norm itself when the unit
/// is m/s², else scaled by the mean of the data-derived scale factors.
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
    let mut table = accelcal::io::Table::read_with(&a.inputs[0], &how.read_options())?;
    let log = accelcal::io::log::log_from_table(&mut table, &how)?;
    let labels = table.text(column)?;
    let positions =
        accelcal::sections::positions_from_sections(&log, &labels, MIN_SECTION_SAMPLES)?;
    eprintln!(
        "accelcal: {} labelled sections in column '{column}' of {}",
        positions.len(),
        a.inputs[0].display()
    );
    Ok(positions)
}

/// `accelcal calibrate LOG`: detection, the automatic threshold and the weighted LM fit.
fn calibrate_log(a: &Args, outputs: Outputs) -> anyhow::Result<()> {
    use accelcal::detect::{DetectOptions, calibrate_log, calibrate_log_auto};
    if !matches!(a.method, None | Some(Method::Lm)) {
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
    let (log, preamble) = accelcal::io::log::read_log_noted(&a.inputs[0], &a.log.log_format())?;
    if let Some(note) = preamble.note(&log.file) {
        warn(&note);
    }
    let log = super::gyro_fit::with_gyro_log(log, &a.gyro, &a.log.log_format())?;
    let units = Units {
        output_unit: a.unit.clone(),
        g_local: a.g_local,
    };
    let opts = DetectOptions {
        init_static_s: a.log.init_static,
        ..DetectOptions::default()
    };
    let fixed = Coefficients([0.0; COUNT]);
    let got = match a.model.and_then(ModelChoice::fixed) {
        Some(model) => calibrate_log(&log, &opts, model, &fixed, &units)?,
        None => calibrate_log_auto(&log, &opts, &fixed, &units)?,
    };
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
    // The leave-one-position-out prediction of each interval's |a| − g (m/s²).
    let left_out: Vec<Option<f64>> = match &cal.fit.accuracy {
        Some(acc) => acc
            .loo_g
            .iter()
            .map(|v| v.map(|v| v * units.g_local))
            .collect(),
        None => vec![None; readings.len()],
    };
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
                 ({:.1e}, {:.1e}, {:.1e})  before {:+.5}  after {:+.6}  left out {}",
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
                after[j],
                left_out[j].map_or("-".into(), |v| format!("{v:+.6}"))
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
    let gyro = super::gyro_fit::fit(&a.gyro, &log, &got, cal.model)?;
    let json = to_json_with_gyro(cal, gyro.as_ref().map(|g| &g.calibration));
    let text = serde_json::to_string_pretty(&json)? + "\n";
    let mut contents = vec![text.clone()];
    if a.log.plot.is_some() {
        contents.push(super::plot_intervals::render(
            &got.intervals,
            &before,
            &after,
            &left_out,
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
            "  {} static intervals (k = {}): RMS of |a| − g {:.4e} m/s² before, {:.4e} after; \
             residuals {:.2} times their noise (χ²/dof {:.2})",
            got.intervals.len(),
            got.k,
            rms(&before),
            rms(&after),
            got.chi2.sqrt(),
            got.chi2
        );
        super::gyro_fit::print_summary(&gyro);
    }
    eprintln!("accelcal: calibration written to {}", a.out.display());
    Ok(())
}
