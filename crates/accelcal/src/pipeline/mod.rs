//! One calibration from its inputs to its outcome: the only place where the steps are
//! sequenced. The command's `calibrate` and `record` and the Python package all call
//! [`calibrate`]; they only print, plot and write what it returns.
//!
//! The steps: what kind of input it is ([`input`]), reading, the absolute stillness tests and
//! the detection with its choice of k ([`crate::detect`]), the accelerometer fit, the
//! gyroscope fit after it, and the refusals. Everything the user should be told comes back as
//! [`Message`]s, in the order it happened, also when the run fails ([`Failure`]).
//!
//! ```
//! use accelcal::coefficients::{COUNT, Coefficients};
//! use accelcal::pipeline::{Options, Source, calibrate};
//! use accelcal::simulate_log::{LogSpec, simulate_log};
//!
//! // A simulated hand-held log: 14 rests of 3 s at 100 Hz, gyroscope in rad/s.
//! let mut truth = Coefficients([0.0; COUNT]);
//! truth.0[..6].copy_from_slice(&[1.01, 0.99, 1.02, 0.01, -0.02, 0.015]);
//! let spec = LogSpec {
//!     rate: 100.0,
//!     static_s: vec![3.0; 14],
//!     move_s: (1.0, 1.5),
//!     noise_g: 1e-3,
//!     gyro_noise: Some(1e-3),
//! };
//! let sim = simulate_log(&truth, &spec, &mut accelcal::simulate::noise_rng(1, 0));
//! let outcome = calibrate(&Options::new(Source::Log(sim.log))).map_err(|f| f.error)?;
//! let cal = &outcome.calibration;
//! assert_eq!(cal.model.name(), "gauge9");
//! assert!((cal.coefficients.0[0] - 1.01).abs() < 1e-3);
//! assert!(outcome.gyroscope.is_some());
//! for warning in outcome.warnings() {
//!     eprintln!("warning: {warning}");
//! }
//! # Ok::<(), accelcal::Error>(())
//! ```

mod gyro;
pub mod input;
mod mag;
pub mod summary;

pub use gyro::{GOOD_AFTER_DEG, MAX_AFTER_DEG, MIN_GAIN, judge};
pub use input::{InputKind, read_recorded_log};

use crate::calibration::{Calibration, Units};
use crate::coefficients::{COUNT, Coefficients, Model};
use crate::detect::choose::KTrial;
use crate::detect::{DetectOptions, Interval, LogCalibration, calibrate_log, calibrate_log_auto};
use crate::error::{Error, Result};
use crate::gyro::ferraris::{TurnAxes, calibrate_ferraris};
use crate::gyro::{GyroOptions, GyroOutcome, calibrate_gyro_after};
use crate::io::log::{Log, LogFormat};
use crate::mag::MagCalibration;
use crate::model::Inverse;
use crate::positions::Positions;
use crate::strategy::direct::{Outcome as FitOutcome, calibrate_lm, calibrate_turntable};
use crate::strategy::four_phase::SwarmKind;
use crate::strategy::swarm::{SwarmMethod, calibrate_swarm};
use std::path::PathBuf;

/// Identification methods.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Levenberg–Marquardt on the gravity norm (deterministic).
    Lm,
    /// The conventional turntable calibration (needs known orientations).
    Turntable,
    /// The paper's four-phase scheme with NAFSA (paper15), averaged over several runs.
    Nafsa,
    /// The four-phase scheme with OAFSA.
    Oafsa,
    /// The four-phase scheme with SAFSA.
    Safsa,
    /// One NAFSA over every gauge12/gauge9 coefficient in whitened coordinates (docs/swarms.md).
    NafsaJoint,
}

impl Method {
    /// Every method, in the order of the docs.
    pub const ALL: [Method; 6] = [
        Method::Lm,
        Method::Turntable,
        Method::Nafsa,
        Method::Oafsa,
        Method::Safsa,
        Method::NafsaJoint,
    ];

    /// The method's name (lm, turntable, nafsa, oafsa, safsa, nafsa-joint).
    pub fn name(self) -> &'static str {
        match self {
            Method::Lm => "lm",
            Method::Turntable => "turntable",
            Method::Nafsa => "nafsa",
            Method::Oafsa => "oafsa",
            Method::Safsa => "safsa",
            Method::NafsaJoint => "nafsa-joint",
        }
    }

    /// The swarm scheme of a swarm method (None for lm and turntable).
    pub fn swarm(self, model: Option<Model>) -> Option<SwarmMethod> {
        match self {
            Method::Lm | Method::Turntable => None,
            Method::Nafsa => Some(SwarmMethod::FourPhase(SwarmKind::Nafsa)),
            Method::Oafsa => Some(SwarmMethod::FourPhase(SwarmKind::Oafsa)),
            Method::Safsa => Some(SwarmMethod::FourPhase(SwarmKind::Safsa)),
            Method::NafsaJoint => Some(SwarmMethod::Joint(model.unwrap_or(Model::Gauge12))),
        }
    }
}

impl std::str::FromStr for Method {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
                Error::Data(format!("unknown method '{s}' ({})", names.join(", ")))
            })
    }
}

/// The coefficients to fit: a model, or `auto` for the one the data can carry.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ModelChoice {
    /// gauge9 for logs with ≥ 12 intervals (gauge12 for ≥ 15 positions), scale-bias with
    /// 9–11, else a refusal; linear12 for the turntable method.
    #[default]
    Auto,
    /// This model.
    Fixed(Model),
}

impl ModelChoice {
    /// The model asked for, None for `auto`.
    pub fn fixed(self) -> Option<Model> {
        match self {
            ModelChoice::Auto => None,
            ModelChoice::Fixed(m) => Some(m),
        }
    }
}

impl std::str::FromStr for ModelChoice {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        if s == "auto" {
            Ok(ModelChoice::Auto)
        } else {
            s.parse().map(ModelChoice::Fixed)
        }
    }
}

/// Most runs a swarm method may average (100 four-phase runs take seconds; 10 000, minutes).
pub const MAX_RUNS: u64 = 10_000;

/// What to calibrate from.
#[derive(Clone, Debug)]
pub enum Source {
    /// Files to read: one raw log or positions file, or several one-pose files.
    Files(Vec<PathBuf>),
    /// A raw log already in memory.
    Log(Log),
    /// Position means already in memory.
    Positions(Positions),
    /// Static shots of both sensors in memory (issue 29): the accelerometer's means and, for
    /// each, the magnetometer's.
    Shots(Positions, crate::io::MagShots),
}

/// The gyroscope's part of a calibration.
#[derive(Clone, Debug, PartialEq)]
pub struct GyroSettings {
    /// False calibrates the accelerometer alone, even when the log has a gyroscope (and the
    /// detector does not use it either).
    pub enabled: bool,
    /// A second file with the gyroscope and the same timestamps (imu_tk's layout).
    pub log: Option<PathBuf>,
    /// The gyroscope's raw unit: `auto` (from the data), rad/s, deg/s, a count's size such as
    /// `0.0175deg/s`, or any name (count, LSB, …); see [`crate::gyro::unit::GyroUnit`].
    pub unit: String,
}

impl Default for GyroSettings {
    fn default() -> Self {
        GyroSettings {
            enabled: true,
            log: None,
            unit: "auto".into(),
        }
    }
}

/// The magnetometer's part of a calibration.
#[derive(Clone, Debug, PartialEq)]
pub struct MagSettings {
    /// False calibrates without the magnetometer, even when the log has `mx, my, mz`.
    pub enabled: bool,
    /// A second file with the magnetometer (`mx, my, mz`, or its first three value columns)
    /// and the same timestamps.
    pub log: Option<PathBuf>,
    /// The magnetometer's raw unit ("uT", "gauss", "mG", "count", …), written as is.
    pub unit: String,
    /// The local field strength (µT): calibrated readings in µT; None: unit length.
    pub field_strength_ut: Option<f64>,
}

impl Default for MagSettings {
    fn default() -> Self {
        MagSettings {
            enabled: true,
            log: None,
            unit: "count".into(),
            field_strength_ut: None,
        }
    }
}

/// Everything a calibration is asked to do.
#[derive(Clone, Debug)]
pub struct Options {
    /// The data.
    pub source: Source,
    /// What the files are (None: decided from the file, with the reason).
    pub input: Option<InputKind>,
    /// How to read the files.
    pub read: LogFormat,
    /// Take a log's static positions from this column of section labels instead of detecting
    /// them (x_p, x_a, …; or +x, -x, …), each with its nominal orientation.
    pub sections: Option<String>,
    /// Length of a log's initial rest whose noise is the detector's reference (s); None: the
    /// quietest part of the log.
    pub init_static_s: Option<f64>,
    /// The shortest rest the detector looks for (s); None: 0.25 s, and only when the 1 s
    /// window finds too few orientations ([`DetectOptions::min_rest_s`]).
    pub min_rest_s: Option<f64>,
    /// With one-pose files: the known orientation of each (`+x`, `-z`, `x_up`, …), in order;
    /// empty: from the file names when every one says it ([`crate::io::poses`]).
    pub orientations: Vec<String>,
    /// The raw unit and local gravity.
    pub units: Units,
    /// The coefficients to fit.
    pub model: ModelChoice,
    /// The identification method; None for lm (turntable for positions with known
    /// orientations).
    pub method: Option<Method>,
    /// Monte Carlo runs of a swarm method (default 100 four-phase, 1 nafsa-joint).
    pub runs: Option<u64>,
    /// Seed of a swarm method's random streams (default 1).
    pub seed: Option<u64>,
    /// The gyroscope.
    pub gyro: GyroSettings,
    /// The magnetometer.
    pub mag: MagSettings,
    /// Where `units.g_local` came from, recorded in the file as `g_source` (None: not
    /// recorded).
    pub g_source: Option<crate::gravity::GravitySource>,
}

impl Options {
    /// The defaults (automatic model, lm, 9.80655 m/s², raw unit "pulse") for `source`.
    pub fn new(source: Source) -> Options {
        Options {
            source,
            input: None,
            read: LogFormat::default(),
            sections: None,
            init_static_s: None,
            min_rest_s: None,
            orientations: Vec::new(),
            units: Units::default(),
            model: ModelChoice::Auto,
            method: None,
            runs: None,
            seed: None,
            gyro: GyroSettings::default(),
            mag: MagSettings::default(),
            g_source: None,
        }
    }

    /// The option given that only logs have, if any (so the input is a log).
    fn log_only(&self) -> Option<&'static str> {
        if self.sections.is_some() {
            Some("--sections")
        } else if self.read.rate.is_some() {
            Some("--rate")
        } else if self.init_static_s.is_some() {
            Some("--init-static")
        } else if self.min_rest_s.is_some() {
            Some("--min-rest")
        } else if self.read.format == Some(crate::io::Format::Text) {
            Some("--format text")
        } else {
            None
        }
    }
}

/// Something the user should be told.
#[derive(Clone, Debug, PartialEq)]
pub enum Message {
    /// What was decided or found, for the record.
    Note(String),
    /// Something that may make the result less than asked for, or that needs the user's eye.
    Warning(String),
}

/// The messages of a run, in order.
#[derive(Default)]
struct Messages(Vec<Message>);

impl Messages {
    fn note(&mut self, text: impl Into<String>) {
        self.0.push(Message::Note(text.into()));
    }
    fn warn(&mut self, text: impl Into<String>) {
        self.0.push(Message::Warning(text.into()));
    }
}

/// What was decided on the way.
#[derive(Clone, Debug, PartialEq)]
pub struct Decisions {
    /// What the input was taken for.
    pub input: InputKind,
    /// Why ("it has a time column 't'", "--input poses", "arrays", …).
    pub input_reason: String,
    /// The model fitted.
    pub model: Model,
    /// The method used.
    pub method: Method,
    /// Local gravity (m/s²) that one g stands for.
    pub g_local: f64,
}

/// Why a detected static interval was left out of the fit.
#[derive(Clone, Debug, PartialEq)]
pub enum DropReason {
    /// An axis (0–2) was stuck at full scale.
    Stuck(usize),
    /// It failed the absolute stillness test, and how.
    Moving(String),
    /// Its residual was this many robust deviations off (goodness-of-fit check).
    Outlier(f64),
}

/// A raw log's static intervals and how they were chosen.
#[derive(Clone, Debug)]
pub struct Detection {
    /// The chosen threshold factor.
    pub k: f64,
    /// The intervals used, in time order.
    pub intervals: Vec<Interval>,
    /// The intervals left out, with the reason.
    pub dropped: Vec<(Interval, DropReason)>,
    /// Every k tried.
    pub trials: Vec<KTrial>,
    /// Σz²/(m − p) of the fit with the intervals' noise alone (about 1 for static data whose
    /// only error is that noise; the model error τ is in the calibration's `fit.accuracy`).
    pub chi2: f64,
    /// ς_ref of the accelerometer (sensor units²).
    pub reference: f64,
    /// ς_ref of the gyroscope, when the detector used one.
    pub gyro_reference: Option<f64>,
    /// |a| − g (m/s²) of each interval before calibration: the raw norm in m/s², or scaled by
    /// the mean of the data's scale factors.
    pub before_m_s2: Vec<f64>,
    /// |a| − g (m/s²) of each interval after calibration.
    pub after_m_s2: Vec<f64>,
}

/// What a calibration gave.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// The accelerometer's calibration.
    pub calibration: Calibration,
    /// The gyroscope's, when the input had one and it was asked for.
    pub gyroscope: Option<GyroOutcome>,
    /// The magnetometer's, when the input had one and it was asked for.
    pub magnetometer: Option<crate::mag::MagCalibration>,
    /// A raw log's intervals (None for positions, poses and labelled sections).
    pub detection: Option<Detection>,
    /// What was decided.
    pub decisions: Decisions,
    /// Notes and warnings, in order.
    pub messages: Vec<Message>,
    /// Where the calibration's g came from (from the options).
    pub g_source: Option<crate::gravity::GravitySource>,
    /// What the recorder's file said of the sensors: device ids, temperature at the rests.
    pub provenance: Option<crate::provenance::Provenance>,
}

impl Outcome {
    /// The warnings among the messages.
    pub fn warnings(&self) -> impl Iterator<Item = &str> {
        warnings(&self.messages)
    }

    /// The calibration file's JSON (with its `gyroscope` and `magnetometer` objects when there
    /// are, `g_source` when the options said where g came from, and `provenance` when the log
    /// was a recorder's file with device ids or a temperature).
    pub fn to_json(&self) -> serde_json::Value {
        let mut v = crate::io::calibration_file::to_json_all(
            &self.calibration,
            self.gyroscope.as_ref().map(|g| &g.calibration),
            self.magnetometer.as_ref(),
        );
        if let Some(source) = self.g_source {
            v["g_source"] = source.to_json();
        }
        if let Some(p) = &self.provenance {
            v["provenance"] = p.to_json();
        }
        v
    }
}

fn warnings(messages: &[Message]) -> impl Iterator<Item = &str> {
    messages.iter().filter_map(|m| match m {
        Message::Warning(w) => Some(w.as_str()),
        Message::Note(_) => None,
    })
}

/// A calibration that failed: the error, and what had been said before it.
#[derive(Debug)]
pub struct Failure {
    /// Why it failed.
    pub error: Error,
    /// The notes and warnings until then.
    pub messages: Vec<Message>,
}

impl Failure {
    /// The warnings among the messages.
    pub fn warnings(&self) -> impl Iterator<Item = &str> {
        warnings(&self.messages)
    }
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.error.fmt(f)
    }
}

impl std::error::Error for Failure {}

/// Runs one calibration: decides the input's kind, reads it, detects and fits the
/// accelerometer, then the gyroscope, with every refusal of the library.
pub fn calibrate(options: &Options) -> std::result::Result<Outcome, Failure> {
    let mut say = Messages::default();
    match run(options, &mut say) {
        Ok((calibration, gyroscope, magnetometer, detection, decisions, provenance)) => {
            Ok(Outcome {
                calibration,
                gyroscope,
                magnetometer,
                detection,
                decisions,
                messages: say.0,
                g_source: options.g_source,
                provenance,
            })
        }
        Err(error) => Err(Failure {
            error,
            messages: say.0,
        }),
    }
}

type Parts = (
    Calibration,
    Option<GyroOutcome>,
    Option<MagCalibration>,
    Option<Detection>,
    Decisions,
    Option<crate::provenance::Provenance>,
);
/// A calibration's parts as one way of calibrating found them.
type Found = (
    Calibration,
    Option<GyroOutcome>,
    Option<MagCalibration>,
    Method,
    Option<Detection>,
);

fn run(o: &Options, say: &mut Messages) -> Result<Parts> {
    check_options(o)?;
    let (kind, why) = match &o.source {
        Source::Files(inputs) => {
            let (kind, why) = input::decide(inputs, o.input, &o.read, o.log_only())?;
            let shown = match inputs.as_slice() {
                [one] => one.display().to_string(),
                many => format!("{} files", many.len()),
            };
            say.note(format!("reading {shown} as {} ({why})", kind.words()));
            (kind, why)
        }
        Source::Log(_) => (InputKind::Log, "a log in memory".into()),
        Source::Positions(_) => (InputKind::Positions, "positions in memory".into()),
        Source::Shots(..) => (InputKind::Positions, "shots in memory".into()),
    };
    if o.mag.log.is_some() && !(kind == InputKind::Log && o.sections.is_none()) {
        return Err(Error::Data(
            "--mag-log adds the magnetometer to a raw log; this input is not one".into(),
        ));
    }
    let mut provenance = None;
    let (cal, gyro, mag, method, found) = match (&o.source, kind, &o.sections) {
        (Source::Log(log), _, _) => {
            let ((), beside) = input::read_beside_while(beside_paths(o), &o.read, || ());
            log_calibration(o, with_sensors(log.clone(), o, beside)?, say)?
        }
        (Source::Files(inputs), InputKind::Log, None) => {
            let (read, beside) = input::read_beside_while(beside_paths(o), &o.read, || {
                crate::io::log::read_log_noted(&inputs[0], &o.read)
            });
            let (mut log, preamble) = read?;
            if let Some(note) = preamble.note(&log.file) {
                say.warn(note);
            }
            let with_unit;
            let mut o = o;
            if let Some(source) = &preamble.source {
                say.note(format!("read {}", source.said));
                if let Some((unit, why)) = input::recorded_mag(&mut log, source, &o.mag)? {
                    say.note(format!(
                        "the magnetometer beside the IMU is calibrated too, in {unit} ({why}; \
                         --no-mag leaves it out)"
                    ));
                    with_unit = Options {
                        mag: MagSettings {
                            unit,
                            ..o.mag.clone()
                        },
                        ..o.clone()
                    };
                    o = &with_unit;
                }
            }
            log.notes.iter().for_each(|n| say.warn(n.clone()));
            let found = log_calibration(o, with_sensors(log, o, beside)?, say)?;
            // The rests the fit used, for the temperature they were recorded at.
            let rests = found.4.as_ref().map_or(&[][..], |d| &d.intervals[..]);
            provenance = preamble
                .source
                .and_then(|s| crate::provenance::Provenance::of(&s, rests));
            if let Some(said) = provenance.as_ref().and_then(|p| p.describe()) {
                say.note(format!("provenance: {said}"));
            }
            found
        }
        (Source::Files(inputs), InputKind::Log, Some(column)) => {
            sections(o, &inputs[0], column, say)?
        }
        (Source::Files(inputs), InputKind::Poses, _) => {
            let poses = input::poses(inputs, &o.read, &o.orientations, say)?;
            let (cal, m) = fit_positions(o, &poses, "poses", say)?;
            (cal, None, None, m, None)
        }
        (Source::Files(inputs), InputKind::Positions, _) => {
            let (positions, shots) = input::positions(&inputs[0], &o.read)?;
            shots_calibration(o, &positions, shots.as_ref(), say)?
        }
        (Source::Shots(positions, shots), _, _) => {
            shots_calibration(o, positions, Some(shots), say)?
        }
        (Source::Positions(p), _, _) => {
            let (cal, m) = fit_positions(o, p, "positions", say)?;
            (cal, None, None, m, None)
        }
    };
    let decisions = Decisions {
        input: kind,
        input_reason: why,
        model: cal.model,
        method,
        g_local: o.units.g_local,
    };
    Ok((cal, gyro, mag, found, decisions, provenance))
}

/// The accelerometer's fit of `positions`, then the magnetometer's of their `shots` when
/// there are and it is asked for.
fn shots_calibration(
    o: &Options,
    positions: &Positions,
    shots: Option<&crate::io::MagShots>,
    say: &mut Messages,
) -> Result<Found> {
    let (cal, m) = fit_positions(o, positions, "positions", say)?;
    let mag = match shots {
        Some(shots) if o.mag.enabled => {
            let n = positions.len();
            if shots.means.len() != n
                || shots.lines.len() != n
                || shots.se.as_ref().is_some_and(|s| s.len() != n)
            {
                return Err(Error::Data(format!(
                    "{} magnetometer shots (with {} line numbers) for {n} positions",
                    shots.means.len(),
                    shots.lines.len(),
                )));
            }
            Some(mag::calibrate_shots(positions, shots, &cal, &o.mag, say)?)
        }
        _ => None,
    };
    Ok((cal, None, mag, m, None))
}

/// The option checks that need no data.
fn check_options(o: &Options) -> Result<()> {
    if let Err(e) = crate::validate::check_g_local(o.units.g_local) {
        return Err(Error::Data(format!("--g {e}")));
    }
    // A unit is pasted into exports: only a safe set of characters (issue 22).
    if let Err(e) = crate::validate::check_unit(&o.units.output_unit) {
        return Err(Error::Data(format!("--unit {e}")));
    }
    if let Some(runs) = o.runs
        && !(1..=MAX_RUNS).contains(&runs)
    {
        return Err(Error::Data(format!(
            "--runs must be between 1 and {MAX_RUNS}, not {runs}"
        )));
    }
    let swarm = o.method.and_then(|m| m.swarm(o.model.fixed()));
    if swarm.is_none() && (o.runs.is_some() || o.seed.is_some()) {
        return Err(Error::Data(format!(
            "--runs and --seed apply to the swarm methods; --method {} is deterministic",
            if o.method == Some(Method::Turntable) {
                "turntable"
            } else {
                "lm"
            }
        )));
    }
    if let Some(s) = o.init_static_s
        && !(s > 0.0 && s.is_finite())
    {
        return Err(Error::Data(format!(
            "--init-static must be a positive number of seconds, not {s}"
        )));
    }
    if let Some(s) = o.min_rest_s
        && !(s > 0.0 && s.is_finite())
    {
        return Err(Error::Data(format!(
            "--min-rest must be a positive number of seconds, not {s}"
        )));
    }
    if !o.orientations.is_empty() && o.input != Some(InputKind::Poses) {
        return Err(Error::Data(
            "--orientations names the pose of each file of --input poses".into(),
        ));
    }
    Ok(())
}

/// The second files that `o` reads beside a log: `--gyro-log`'s and `--mag-log`'s, when their
/// sensor is enabled.
fn beside_paths(o: &Options) -> [Option<&std::path::Path>; 2] {
    [
        o.gyro.log.as_deref().filter(|_| o.gyro.enabled),
        o.mag.log.as_deref().filter(|_| o.mag.enabled),
    ]
}

/// `log` with the gyroscope of `--gyro-log` (`read`: its log, from
/// [`input::read_beside_while`]), or without any with the gyroscope disabled.
fn with_gyro(mut log: Log, o: &Options, read: Option<Result<Log>>) -> Result<Log> {
    if !o.gyro.enabled {
        log.gyro = None;
        return Ok(log);
    }
    match (&o.gyro.log, read) {
        (Some(path), Some(read)) => input::with_gyro_log(log, path, read),
        _ => Ok(log),
    }
}

/// `log` with the gyroscope as [`with_gyro`] and the magnetometer of `--mag-log`, or without
/// any with the magnetometer disabled; `beside` holds the two files' logs, as
/// [`beside_paths`] names them.
fn with_sensors(log: Log, o: &Options, beside: [Option<Result<Log>>; 2]) -> Result<Log> {
    let [gyro, mag] = beside;
    let mut log = with_gyro(log, o, gyro)?;
    if !o.mag.enabled {
        log.mag = None;
        return Ok(log);
    }
    match (&o.mag.log, mag) {
        (Some(path), Some(read)) => input::with_mag_log(log, path, read),
        _ => Ok(log),
    }
}

/// The fit of static positions (a positions file, poses or labelled sections) by the method
/// asked for or implied.
fn fit_positions(
    o: &Options,
    positions: &Positions,
    what: &str,
    say: &mut Messages,
) -> Result<(Calibration, Method)> {
    let model = o.model.fixed();
    let method = match o.method {
        Some(m) => m,
        // Sections keep the gravity-norm default: their orientations are only nominal.
        None if positions.known().is_some() && what != "sections" => {
            say.note(format!(
                "the {what} have known orientations (ux, uy, uz): fitting them with \
                 --method turntable{} (give --method lm for the gravity-norm fit)",
                if model.is_none() {
                    " and --model linear12"
                } else {
                    ""
                }
            ));
            Method::Turntable
        }
        None => Method::Lm,
    };
    let units = &o.units;
    let outcome = match method {
        Method::Lm => {
            let model = match model {
                Some(m) => m,
                // Sections come from a log: K2 is not identifiable from a handful of poses.
                None if what == "sections" => Model::Gauge9,
                None => {
                    let (model, warning) = crate::strategy::direct::auto_model(positions, what)?;
                    if let Some(w) = warning {
                        say.warn(w);
                    }
                    model
                }
            };
            calibrate_lm(positions, model, &Coefficients([0.0; COUNT]), units).map_err(
                |e| match (&e, positions.known().is_some()) {
                    (Error::RankDeficient { .. }, true) => Error::Data(format!(
                        "{e}. These {what} have known orientations: --method turntable fits \
                         them without that limit"
                    )),
                    _ => e,
                },
            )?
        }
        Method::Turntable => {
            calibrate_turntable(positions, model.unwrap_or(Model::Linear12), units)?
        }
        swarm_method => {
            let swarm = swarm_method.swarm(model).expect("a swarm method");
            if swarm_method != Method::NafsaJoint && model.is_some_and(|m| m != Model::Paper15) {
                return Err(Error::Data(
                    "the four-phase swarm scheme fits paper15; use --model paper15 or nafsa-joint"
                        .into(),
                ));
            }
            let runs = o.runs.unwrap_or(if swarm_method == Method::NafsaJoint {
                1
            } else {
                100
            });
            let seed = o.seed.unwrap_or(1);
            say.note(format!("{} with {runs} runs, seed {seed}", swarm.name()));
            calibrate_swarm(positions, swarm, runs, seed, units)?
        }
    };
    Ok((checked(outcome, say)?, method))
}

/// The fit's warnings said, and a calibration every other command would refuse to read
/// refused here instead, as is one whose scale contradicts the declared unit
/// ([`crate::plausible::calibration_unit`]).
fn checked(outcome: FitOutcome, say: &mut Messages) -> Result<Calibration> {
    for w in outcome.warnings {
        say.warn(w);
    }
    let cal = outcome.calibration;
    let k = cal.coefficients.k().mean();
    match crate::plausible::calibration_unit(k, &cal.output_unit) {
        Ok(note) => note.into_iter().for_each(|n| say.warn(n)),
        Err(e) => return Err(Error::Data(format!("--unit {}: {e}", cal.output_unit))),
    }
    crate::validate::check_calibration(&cal).map_err(|(field, why)| {
        Error::Computation(format!(
            "the fit gave an implausible calibration, not written: {field} {why}"
        ))
    })?;
    if let Some(w) = cal.not_identifiable_warning() {
        say.warn(w);
    }
    Ok(cal)
}

/// Fewest samples a labelled section may have (0.1 s at 100 Hz): fewer is a mislabel.
const MIN_SECTION_SAMPLES: usize = 10;

/// A log's labelled sections (`sections` names the column): their positions fitted, then the
/// Ferraris gyroscope calibration of its labelled turns.
fn sections(
    o: &Options,
    path: &std::path::Path,
    column: &str,
    say: &mut Messages,
) -> Result<Found> {
    let mut table = crate::io::Table::read_with(path, &o.read.read_options())?;
    let log = crate::io::log::log_from_table(&mut table, &o.read)?;
    log.notes.iter().for_each(|n| say.warn(n.clone()));
    let labels = table.text(column)?;
    let positions = crate::sections::positions_from_sections(&log, &labels, MIN_SECTION_SAMPLES)?;
    say.note(format!(
        "{} labelled sections in column '{column}' of {}",
        positions.len(),
        path.display()
    ));
    let (cal, method) = fit_positions(o, &positions, "sections", say)?;
    let [gyro_read, _] = beside_paths(o);
    let gyro_read =
        gyro_read.map(|p| crate::io::log::read_sensor_log(p, &o.read).map(|(log, _)| log));
    let log = with_gyro(log, o, gyro_read)?;
    if log.mag.is_some() && o.mag.enabled {
        say.warn(
            "the log's magnetometer columns are not calibrated from labelled sections: calibrate it from the raw log without --sections",
        );
    }
    if log.gyro.is_none() {
        return Ok((cal, None, None, method, None));
    }
    let inv = Inverse::new(&cal.coefficients)?;
    let out = match calibrate_ferraris(&log, &labels, &inv, &o.gyro.unit, TurnAxes::Accelerometer) {
        Ok(out) => gyro::checked(out, &o.gyro, say),
        Err(e) => gyro::failed(e, say),
    };
    Ok((cal, out, None, method, None))
}

/// A raw log: detection, the automatic threshold and the weighted LM fit, then the
/// gyroscope's fit after it.
fn log_calibration(o: &Options, mut log: Log, say: &mut Messages) -> Result<Found> {
    if !matches!(o.method, None | Some(Method::Lm)) {
        return Err(Error::Data(
            "a raw log is calibrated with --method lm: the turntable method needs known \
             orientations (a positions file with ux,uy,uz)"
                .into(),
        ));
    }
    // A slow turn during a pause fails the gyroscope's stillness test, but it costs the
    // accelerometer nothing unless gravity's direction moves by more than the accelerometer
    // resolves, which its own moving-mean test judges: its rests are found without the
    // gyroscope's test, and only the gyroscope's fit leaves out the rests that fail it.
    let mut opts = DetectOptions {
        init_static_s: o.init_static_s,
        min_rest_s: o.min_rest_s,
        ..DetectOptions::default()
    };
    let gyro_test = opts.stillness.clone();
    if log.gyro.is_some() {
        opts.stillness.gyro_k = f64::INFINITY;
    }
    let fixed = Coefficients([0.0; COUNT]);
    let got = match o.model.fixed() {
        Some(model) => calibrate_log(&log, &opts, model, &fixed, &o.units),
        None => calibrate_log_auto(&log, &opts, &fixed, &o.units),
    };
    // A refusal of a log with a gyroscope says what the gyroscope's tests cost and what
    // --no-gyro would keep.
    let got = match got {
        Err(Error::Refused(why)) if log.gyro.is_some() => {
            let note = gyro::without_gyro_note(&mut log, &opts)?;
            return Err(Error::Refused(format!("{why}\n{note}")));
        }
        got => got?,
    };
    for w in &got.warnings {
        say.warn(w.clone());
    }
    let fit = FitOutcome {
        calibration: got.outcome.calibration.clone(),
        warnings: Vec::new(),
    };
    let cal = checked(fit, say)?;
    let detection = detection(&got, &cal, &o.units)?;
    // The rests that also pass the gyroscope's stillness test, when there is one: a slow turn
    // inside a "rest" would be taken for the gyroscope's bias, and for a change of the field.
    let still = match log.gyro {
        Some(_) => gyro_rests(&log, &got, &gyro_test, say)?,
        None => got.clone(),
    };
    let gyro = match log.gyro {
        Some(_) => {
            let opts = GyroOptions {
                unit: o.gyro.unit.clone(),
                ..GyroOptions::default()
            };
            match calibrate_gyro_after(&log, &still, cal.model, &opts) {
                Ok(out) => gyro::checked(out, &o.gyro, say),
                Err(e) => gyro::failed(e, say),
            }
        }
        None => None,
    };
    let mag = match &log.mag {
        Some(m) if !m.iter().any(mag::is_reading) => {
            say.note(
                "the magnetometer columns read 0, 0, 0 throughout: a board without a \
                 magnetometer sends that, so there is none to calibrate",
            );
            None
        }
        Some(_) => {
            let latitude = match o.g_source {
                Some(crate::gravity::GravitySource::Latitude { deg, .. }) => Some(deg),
                _ => None,
            };
            Some(mag::calibrate(
                &log,
                &still.intervals,
                &cal,
                &o.mag,
                latitude,
                say,
            )?)
        }
        None => None,
    };
    Ok((cal, gyro, mag, Method::Lm, Some(detection)))
}

/// The accelerometer's calibration `got` with only the rests that also pass the gyroscope's
/// stillness test `test` against the rest noise its detector found, for the gyroscope's fit (a
/// turn inside a "rest" would be taken for bias).
fn gyro_rests(
    log: &Log,
    got: &LogCalibration,
    test: &crate::detect::stillness::StillnessOptions,
    say: &mut Messages,
) -> Result<LogCalibration> {
    use crate::detect::stillness::check_static_at;
    use rayon::prelude::*;
    // Each rest's test is independent: in parallel, kept in the rests' order.
    let verdicts: Vec<_> = got
        .intervals
        .par_iter()
        .map(|iv| check_static_at(log, iv.start..iv.end, &got.rest, test))
        .collect();
    let mut kept = Vec::with_capacity(got.intervals.len());
    for (iv, verdict) in got.intervals.iter().zip(verdicts) {
        if verdict?.is_ok() {
            kept.push(*iv);
        }
    }
    let dropped = got.intervals.len() - kept.len();
    if dropped > 0 {
        say.note(format!(
            "{dropped} of the accelerometer's {} rests fail the gyroscope's stillness test \
             (a slow turn the accelerometer does not see): the gyroscope's fit uses the other {}",
            got.intervals.len(),
            kept.len()
        ));
    }
    // The accelerometer's covariance belongs to the intervals it was fitted on.
    let uncertainty = if dropped == 0 {
        got.uncertainty.clone()
    } else {
        None
    };
    Ok(LogCalibration {
        intervals: kept,
        uncertainty,
        ..got.clone()
    })
}

/// What the detector found, with |a| − g before and after calibration.
fn detection(got: &LogCalibration, cal: &Calibration, units: &Units) -> Result<Detection> {
    let readings: Vec<_> = got.intervals.iter().map(|i| i.mean).collect();
    let before = raw_norm_errors(&readings, units)?;
    let inv = Inverse::new(&cal.coefficients)?;
    let after = readings
        .iter()
        .map(|n| inv.apply(n).map(|a| (a.norm() - 1.0) * units.g_local))
        .collect::<std::result::Result<_, _>>()?;
    let mut dropped: Vec<(Interval, DropReason)> = Vec::new();
    dropped.extend(got.stuck.iter().map(|(i, a)| (*i, DropReason::Stuck(*a))));
    dropped.extend(
        got.moving
            .iter()
            .map(|(i, w)| (*i, DropReason::Moving(w.clone()))),
    );
    dropped.extend(
        got.outliers
            .iter()
            .map(|(i, z)| (*i, DropReason::Outlier(*z))),
    );
    Ok(Detection {
        k: got.k,
        intervals: got.intervals.clone(),
        dropped,
        trials: got.trials.clone(),
        chi2: got.chi2,
        reference: got.reference,
        gyro_reference: got.gyro_reference,
        before_m_s2: before,
        after_m_s2: after,
    })
}

/// True when `unit` names m/s² (so raw readings are already accelerations).
pub fn is_ms2(unit: &str) -> bool {
    matches!(unit, "m/s^2" | "m/s2" | "m/s²")
}

/// |N|·g/K̄ − g (m/s²) of raw readings "before calibration": the raw norm itself when the unit
/// is m/s², else scaled by the nominal scale K̄, the median |N| (1 g).
fn raw_norm_errors(readings: &[nalgebra::Vector3<f64>], units: &Units) -> Result<Vec<f64>> {
    // In another unit only the nominal scale is known before the fit: a per-axis scale from
    // the extremes would be wrong for poses that miss an axis.
    let scale = if is_ms2(&units.output_unit) {
        units.g_local
    } else {
        let mut norms: Vec<f64> = readings.iter().map(|n| n.norm()).collect();
        norms.sort_by(f64::total_cmp);
        norms.get(norms.len() / 2).copied().unwrap_or(f64::NAN)
    };
    Ok(readings
        .iter()
        .map(|n| (n.norm() / scale - 1.0) * units.g_local)
        .collect())
}
