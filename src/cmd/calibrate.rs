//! `accelcal calibrate`: the options in, one call of the library's pipeline
//! ([`accelcal::pipeline::calibrate`]), its outcome printed and its files written.

use super::plot_intervals;
use crate::output::{Outputs, usage, warn};
use accelcal::coefficients::{COUNT, NAMES};
use accelcal::gravity::GravitySource;
use accelcal::gyro::GyroOutcome;
use accelcal::pipeline::{
    self, Detection, GyroSettings, InputKind, Message, Method, ModelChoice, Options, Outcome,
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
    /// --rate), a positions file (CSV with ax,ay,az and optionally sx,sy,sz and ux,uy,uz), or
    /// with --input poses several files of one static pose each.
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
}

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
        print_intervals(d, &left_out_m_s2(o, d));
    }
    let text = serde_json::to_string_pretty(&o.to_json())? + "\n";
    let mut contents = vec![text.clone()];
    if let (Some(_), Some(d)) = (show.plot, &o.detection) {
        let left_out = left_out_m_s2(o, d);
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
        print_summary(o);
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
    let mut inputs: Vec<&Path> = a.inputs.iter().map(|p| p.as_path()).collect();
    inputs.extend(a.gyro.gyro_log.as_deref());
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

/// The coefficients with their 1σ, the intervals' fit and the gyroscope, for people.
fn print_summary(o: &Outcome) {
    let cal = &o.calibration;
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
    if let Some(d) = &o.detection {
        let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
        println!(
            "  {} static intervals (k = {}): RMS of |a| − g {:.4e} m/s² before, {:.4e} after; \
             residuals {:.2} times their noise (χ²/dof {:.2})",
            d.intervals.len(),
            d.k,
            rms(&d.before_m_s2),
            rms(&d.after_m_s2),
            d.chi2.sqrt(),
            d.chi2
        );
    }
    print_gyro_summary(&o.gyroscope);
}

/// The gyroscope's lines of the summary table.
fn print_gyro_summary(out: &Option<GyroOutcome>) {
    let Some(o) = out else { return };
    let (c, m, u) = (&o.calibration, &o.calibration.model, &o.calibration.unit);
    let [before, after] = c.fit.rms_direction_error_deg;
    println!(
        "gyroscope ({} fit on {} pairs, unit {u}): RMS direction error {before:.4}° before, \
         {after:.4}° after",
        c.fit.method, c.fit.pairs
    );
    for (i, axis) in ["x", "y", "z"].into_iter().enumerate() {
        let (k, dk, b, db) = (m.scale[i], c.std.scale[i], m.bias[i], c.std.bias[i]);
        let e = m.misalignment.row(i);
        println!(
            "  Kg{axis} {k:>+16.9e} ± {dk:.2e} {u}/(rad/s)   bg{axis} {b:>+13.6e} ± {db:.2e} {u}   \
             E row {axis} [{:+.6}, {:+.6}, {:+.6}]",
            e[0], e[1], e[2]
        );
    }
    if let Some(d) = &c.fit.drift {
        println!("  bias drift first → last rest: {}", d.describe());
    }
    c.fit
        .bias_lines(&m.scale)
        .iter()
        .for_each(|l| println!("{l}"));
}

/// The leave-one-position-out prediction of each interval's |a| − g (m/s²), where there is one.
fn left_out_m_s2(o: &Outcome, d: &Detection) -> Vec<Option<f64>> {
    let g = o.calibration.g_local;
    match &o.calibration.fit.accuracy {
        Some(acc) => acc.loo_g.iter().map(|v| v.map(|v| v * g)).collect(),
        None => vec![None; d.intervals.len()],
    }
}

/// `--verbose`: one line per static interval (with its leave-one-out prediction `left_out`) and
/// one per k tried, on stderr.
fn print_intervals(d: &Detection, left_out: &[Option<f64>]) {
    let gyro = d
        .gyro_reference
        .map_or(String::new(), |g| format!(", gyroscope {g:.3e}"));
    eprintln!(
        "accelcal: {} static intervals at k = {} (ς_ref = {:.3e}{gyro}); |a| − g in m/s²:",
        d.intervals.len(),
        d.k,
        d.reference,
    );
    for (j, iv) in d.intervals.iter().enumerate() {
        let (m, se) = (iv.mean, iv.se);
        eprintln!(
            "  {:>3} {:>9.3}–{:<9.3} s {:>6} samples  mean ({:+.6}, {:+.6}, {:+.6}) ± \
             ({:.1e}, {:.1e}, {:.1e})  before {:+.5}  after {:+.6}  left out {}",
            j + 1,
            iv.t_start,
            iv.t_end,
            iv.len(),
            m.x,
            m.y,
            m.z,
            se.x,
            se.y,
            se.z,
            d.before_m_s2[j],
            d.after_m_s2[j],
            left_out[j].map_or("-".into(), |v| format!("{v:+.6}"))
        );
    }
    for t in &d.trials {
        let cost = t.cost.map_or("-".into(), |c| format!("{c:.4e}"));
        let note = t.note.as_ref().map_or(String::new(), |n| format!(" ({n})"));
        eprintln!(
            "  k = {:>4}: {:>3} intervals, cost {cost}{note}",
            t.k, t.intervals
        );
    }
}
