//! `accelcal record (--port DEV [--baud B] | -) --log LOG --out CAL.json`: a guided live
//! calibration session.
//!
//! Every line the sensor sends is appended to LOG as it arrives (a reading as `t ax ay az
//! [wx wy wz]` with its numbers as sent, anything else as a `# skipped:` comment), so LOG is a
//! log that `accelcal calibrate` reads. The guide ([`accelcal::live::Guide`]) runs on the
//! samples' times (from the stream's `t` column or `--rate`), never on the wall clock. When
//! enough poses are held, LOG is calibrated in this process by the library's pipeline, as
//! `accelcal calibrate` does it (the same detection, fit, plot and file). When the stream
//! ends, the device vanishes or the user presses Ctrl-C first, LOG is kept; if the poses held
//! suffice for the model, they are calibrated, else the message says how to calibrate LOG
//! later.
//!
//! LOG, the calibration and the plots are checked as outputs before the first reading (see
//! [`crate::output`]): standard input when it is a file is an input, so `record - --log F <
//! F` is refused; a device or FIFO as LOG is written in place, never read back or removed.

use super::calibrate::LogOptions;
use crate::output::{Interrupted, Outputs, on_signal, usage, warn};
use accelcal::coefficients::Model;
use accelcal::io::table::shown_number;
use accelcal::io::write::remove_temporaries_then;
use accelcal::live::guide::MAX_POSES;
use accelcal::live::{
    Clock, Event, FieldCoverage, Guide, GuideOptions, Line, LineParser, Sample, Timed,
};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

/// Options of `accelcal record`.
#[derive(clap::Args)]
#[command(mut_arg("init_static", |a| a.help(
    "Length in seconds of the initial rest, which learns the noise and is the first pose \
     [default: 5]"
)))]
#[command(mut_arg("plot", |a| a.help(
    "The plot of |a| − g per static interval before and after calibration (SVG) [default: \
     OUT with the extension .svg]"
)))]
pub struct Args {
    /// `-` reads the stream from standard input (instead of --port).
    source: Option<String>,
    /// The serial port the sensor streams on (e.g. /dev/ttyACM0).
    #[arg(long)]
    port: Option<String>,
    /// The serial port's speed (baud).
    #[arg(long, default_value_t = 115_200)]
    baud: u32,
    /// The raw log to append every line to (a new file unless --force; a device or FIFO is
    /// written in place, but cannot be read back to calibrate).
    #[arg(long)]
    log: PathBuf,
    /// The calibration file to write when enough poses are in (or when the stream ends or
    /// Ctrl-C is pressed with enough distinct poses for the model).
    #[arg(long)]
    out: PathBuf,
    /// Poses to hold, the initial rest included (12 to 26, in different directions).
    #[arg(long, default_value_t = 24)]
    poses: usize,
    /// Seconds each pose is held still, after the sensor has settled.
    #[arg(long, default_value_t = 3.0)]
    hold: f64,
    /// The coefficients to fit (default gauge9, as for any log).
    #[arg(long)]
    model: Option<Model>,
    /// Local gravity (--g, --lat, --height), as for calibrate.
    #[command(flatten)]
    gravity: super::gravity::GravityArgs,
    /// The sensor's raw output unit, recorded in the calibration file.
    #[arg(long, default_value = "pulse")]
    unit: String,
    /// The gyroscope's raw unit, as for `calibrate` (auto: from the data).
    #[arg(long = "gyro-unit", default_value = "auto")]
    gyro_unit: String,
    /// Calibrate the accelerometer only, even when the stream has a gyroscope.
    #[arg(long = "no-gyro")]
    no_gyro: bool,
    /// The magnetometer (a stream with mx, my, mz), as for calibrate: --no-mag, --mag-unit,
    /// --field-strength.
    #[command(flatten)]
    mag: super::calibrate::MagFieldArgs,
    /// Print the session as JSON lines on stdout instead of text.
    #[arg(long)]
    json_events: bool,
    /// Replace LOG, OUT and the plot if they exist.
    #[arg(long)]
    force: bool,
    /// Options for the stream (as for raw logs; --init-static defaults to 5 s here).
    #[command(flatten)]
    stream: LogOptions,
}

/// Default length of the initial rest (s).
const INIT_S: f64 = 5.0;
/// Fewest poses: gauge9's 9 coefficients and the detector's p + 3 intervals.
const MIN_POSES: usize = 12;
/// Unparseable lines shown one by one; after these only the count.
const SHOWN_BAD_LINES: usize = 10;

/// Where the stream comes from.
enum Source {
    Stdin,
    Port(String),
}

impl Source {
    fn describe(&self) -> String {
        match self {
            Source::Stdin => "standard input".into(),
            Source::Port(p) => p.clone(),
        }
    }
}

/// The text screens, or the JSON lines.
struct Screen {
    json: bool,
    /// A countdown is being written on the current line.
    counting: bool,
    /// Why standard output failed, once it has: the session goes on without it.
    closed: Option<String>,
}

impl Screen {
    /// Writes to standard output, unless it has failed before.
    fn write(&mut self, text: &str) {
        if self.closed.is_some() {
            return;
        }
        // Straight to the descriptor, past std's buffer: what a closed pipe refused must not
        // stay buffered to fail again at exit.
        use std::os::fd::FromRawFd;
        // SAFETY: descriptor 1 is open for the life of the process; ManuallyDrop never
        // closes it.
        let mut out = std::mem::ManuallyDrop::new(unsafe { std::fs::File::from_raw_fd(1) });
        if let Err(e) = out.write_all(text.as_bytes()) {
            self.fail(&e);
        }
    }

    /// Standard output failed: said once on stderr.
    fn fail(&mut self, e: &std::io::Error) {
        if self.closed.is_none() {
            // Not eprintln!, which panics when standard error is closed too.
            let _ = writeln!(
                std::io::stderr(),
                "accelcal: standard output failed ({e}); the session goes on, every line still \
                 goes to the log"
            );
            self.closed = Some(e.to_string());
        }
    }

    fn line(&mut self, text: &str) {
        let mut all = String::new();
        if self.counting {
            all.push('\n');
            self.counting = false;
        }
        all += text;
        all.push('\n');
        self.write(&all);
    }

    fn json(&mut self, value: &serde_json::Value) {
        self.write(&format!("{value}\n"));
    }

    /// A note on the stream (a restart, a gap).
    fn note(&mut self, text: &str) {
        if self.json {
            self.json(&serde_json::json!({"event": "note", "message": text}));
        } else {
            self.line(&format!("! {text}"));
        }
    }

    /// The opening screen.
    fn start(&mut self, a: &Args, source: &Source, init_s: f64) {
        if self.json {
            self.json(&serde_json::json!({
                "event": "started", "source": source.describe(),
                "log": a.log.display().to_string(), "poses": a.poses, "init_s": init_s,
                "hold_s": a.hold,
            }));
        } else {
            self.line(&format!(
                "accelcal record: reading {}; every line goes to {}.\nPut the sensor down in any \
                 direction and keep it still for {init_s} s while it learns the noise.\nThen \
                 hold it in {} directions (faces, edges, corners: [+z] means z axis up).",
                source.describe(),
                a.log.display(),
                a.poses
            ));
        }
    }

    fn countdown(&mut self, start: &str, remaining: u32) {
        let mut text = String::new();
        if !self.counting {
            text += start;
            self.counting = true;
        }
        text += &format!(" {remaining}");
        self.write(&text);
    }

    fn event(&mut self, e: &Event, missing_hint: Option<&str>) {
        if self.json {
            self.json(&serde_json::to_value(e).expect("events serialize"));
            return;
        }
        match e {
            Event::Rest { remaining_s, .. } => self.countdown("  keep it still:", *remaining_s),
            Event::RestMoved { .. } => self.line(
                "✗ the sensor moved during the initial rest: keep it still, starting the rest again",
            ),
            Event::Noise { std, std_mg, .. } => self.line(&format!(
                "noise at rest: σ = ({:.3e}, {:.3e}, {:.3e}) raw = ({:.2}, {:.2}, {:.2}) mg per axis",
                std[0], std[1], std[2], std_mg[0], std_mg[1], std_mg[2]
            )),
            Event::Turn { .. } => self.line(&format!(
                "→ turn the sensor so that another direction points up{} and hold it still",
                missing_hint.map_or(String::new(), |m| format!(" (missing: {m})"))
            )),
            Event::Moving { .. } => self.line("  turning…"),
            Event::Hold { remaining_s, .. } => self.countdown("  hold still:", *remaining_s),
            Event::Moved { held_s, .. } => self.line(&format!(
                "✗ MOVED during the hold (after {held_s:.1} s): this pose does not count, hold \
                 still again"
            )),
            Event::Repeated { direction, .. } => self.line(&format!(
                "· {direction} up is covered already: this pose does not count"
            )),
            Event::Pose {
                pose,
                of,
                direction,
                covered,
                ..
            } => {
                self.line(&format!("✓ pose {pose}/{of}: {direction} up"));
                self.line(&coverage_map(covered));
            }
            Event::Done { poses, .. } => self.line(&format!("enough poses ({poses}): calibrating")),
        }
    }
}

impl Screen {
    /// The directions the magnetometer's field has not passed, of the 14 it must.
    fn field(&mut self, missing: &[String]) {
        let passed = FIELD_DIRECTIONS - missing.len();
        if self.json {
            self.json(&serde_json::json!({
                "event": "field", "passed": passed, "of": FIELD_DIRECTIONS,
                "missing": missing,
            }));
        } else if missing.is_empty() {
            self.line(&format!(
                "    field   the magnetometer has passed all {FIELD_DIRECTIONS} directions"
            ));
        } else {
            self.line(&format!(
                "    field   {passed}/{FIELD_DIRECTIONS} directions passed, missing: {}",
                missing.join(", ")
            ));
        }
    }
}

/// The directions of the sphere the magnetometer's field must pass: the six axes and the
/// eight diagonals (those the calibration checks).
const FIELD_DIRECTIONS: usize = 14;

/// The 26 directions in three rows, covered ones in brackets.
fn coverage_map(covered: &[String]) -> String {
    let names: Vec<String> = accelcal::live::guide::directions()
        .into_iter()
        .map(|(n, _)| n)
        .collect();
    let cell = |n: &String| {
        if covered.contains(n) {
            format!("[{n}]")
        } else {
            format!(" {n} ")
        }
    };
    let row = |label: &str, len: usize| {
        let cells: Vec<String> = names.iter().filter(|n| n.len() == len).map(cell).collect();
        format!("    {label:<8}{}", cells.join(""))
    };
    [row("faces", 2), row("edges", 4), row("corners", 6)].join("\n")
}

/// Runs `accelcal record`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let source = match (&a.source, &a.port) {
        (Some(s), None) if s == "-" => Source::Stdin,
        (None, Some(p)) => Source::Port(p.clone()),
        (Some(s), None) => {
            return usage(format!(
                "'{s}': give `-` to read standard input, or --port DEV for a serial port"
            ));
        }
        (Some(_), Some(_)) => return usage("give either `-` or --port DEV, not both"),
        (None, None) => {
            return usage("give the stream: `-` for standard input, or --port DEV");
        }
    };
    let init_s = check_options(&a)?;
    let plot = a
        .stream
        .plot
        .clone()
        .unwrap_or_else(|| a.out.with_extension("svg"));
    // Every file the session writes, checked before the first reading: the log (never the
    // file on standard input), the calibration, its plot and the gyroscope's plot.
    let mut outputs = Outputs::new(a.force, &[]);
    if matches!(source, Source::Stdin) {
        outputs.reading_stdin();
    }
    for path in [
        &a.log,
        &a.out,
        &plot,
        &super::plot_intervals::gyro_path(&plot),
    ] {
        outputs.add(path)?;
    }
    // The port first: a port that cannot be opened leaves no log behind.
    let input: Box<dyn Read + Send> = match &source {
        Source::Stdin => Box::new(std::io::stdin()),
        Source::Port(p) => Box::new(
            serialport::new(p, a.baud)
                .timeout(std::time::Duration::from_millis(250))
                .open()
                .map_err(|e| anyhow::anyhow!("{p}: cannot open the serial port: {e}"))?,
        ),
    };
    let (log, log_is_new) = outputs.open_live(&a.log)?;
    let log_is_file = log.metadata().is_ok_and(|m| m.is_file());
    // The command to calibrate the log later; it names the log's columns once the stream's
    // layout is known (the signal handler reads it during the calibration).
    let later = std::sync::Arc::new(std::sync::Mutex::new(later_command(&a, init_s, None)));
    let mut screen = Screen {
        json: a.json_events,
        counting: false,
        closed: None,
    };
    // A closed standard output must not end the session (SIGPIPE's default would, silently):
    // the screen notices the failed write and says so on stderr.
    // SAFETY: changing a signal's disposition; no handler runs Rust code.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_IGN);
    }
    screen.start(&a, &source, init_s);
    if !log_is_file {
        warn(&format!(
            "{} is not a regular file: it is written, never read back, so the session cannot be \
             calibrated at the end (give --log a file to calibrate it)",
            a.log.display()
        ));
    }
    // A signal stops the reading (SIGINT: and calibrates what there is, if enough). During
    // the calibration, which runs in this process, it ends the run as it ends any command
    // (no output left), saying what is kept.
    {
        let (log, later) = (a.log.clone(), std::sync::Arc::clone(&later));
        on_signal(move |signal| {
            if CALIBRATING.load(Ordering::SeqCst) {
                remove_temporaries_then(|_| {
                    crate::output::abandon();
                    let _ = writeln!(
                        std::io::stderr(),
                        "accelcal: error: {}",
                        stopped_calibration(
                            signal,
                            &log,
                            &later.lock().map(|l| l.clone()).unwrap_or_default()
                        )
                    );
                    std::process::exit(128 + signal);
                });
            }
            SIGNAL.store(signal, Ordering::SeqCst);
            true
        });
    }
    let session = Session {
        parser: LineParser::new(&a.stream.read.columns),
        clock: Clock::default(),
        guide: Guide::new(GuideOptions {
            init_s,
            hold_s: a.hold,
            poses: a.poses,
            ..GuideOptions::default()
        }),
        log,
        rate: a.stream.read.rate,
        samples: 0,
        bad: 0,
        line_no: 0,
        same: 0,
        last_accel: None,
        init_s,
        field: (!a.mag.no_mag).then(FieldCoverage::default),
    };
    let (rx, _reader) = read_lines(input);
    let Run {
        bad,
        poses,
        missing,
        ended,
        cells,
    } = match session.run(&rx, &mut screen) {
        Ok(r) => r,
        Err(e) => {
            // A usage error before the first reading was logged: the log holds no data, and
            // keeping a file this run created would only make the corrected command refuse
            // it. A device, a FIFO or a replaced file is left as it is.
            if e.1 == 0 && log_is_new {
                let _ = std::fs::remove_file(&a.log);
            }
            return Err(e.0);
        }
    };
    if bad > 0 {
        let text =
            format!("{bad} lines could not be read as readings (kept in the log as comments)");
        if screen.json {
            screen.json(&serde_json::json!({"event": "skipped_total", "count": bad}));
        } else {
            screen.line(&format!("! {text}"));
        }
    }
    let cells = cells.as_deref();
    let later = {
        let text = later_command(&a, init_s, cells);
        if let Ok(mut shared) = later.lock() {
            shared.clone_from(&text);
        }
        text
    };
    let enough = poses >= enough_poses(a.model);
    let stop = |screen: &mut Screen, why: String| -> anyhow::Result<()> {
        let message = format!(
            "{why}; everything the sensor sent is in {}. Calibrate it later (after recording \
             more poses, or as it is) with:\n  {later}",
            a.log.display()
        );
        if screen.json {
            screen.json(&serde_json::json!({"event": "stopped", "message": message}));
        }
        Err(anyhow::anyhow!(message))
    };
    let by_signal = matches!(ended, Ended::Signal(..));
    let why = match ended {
        Ended::Done => None,
        Ended::Signal(s, doing) if s == libc::SIGINT && enough => Some(format!(
            "interrupted by {} {doing} with {poses} of the poses",
            signal_name(s)
        )),
        Ended::Signal(s, doing) => {
            let message = format!(
                "interrupted by {} {doing} after {poses} of the poses; everything the sensor \
                 sent is in {}. Calibrate it later with:\n  {later}",
                signal_name(s),
                a.log.display()
            );
            if screen.json {
                screen.json(&serde_json::json!({"event": "stopped", "message": message}));
            }
            return Err(Interrupted { signal: s, message }.into());
        }
        Ended::Stream(why) if enough => Some(why),
        Ended::Stream(why) | Ended::Diagnosed(why) => return stop(&mut screen, why),
    };
    if !log_is_file {
        return stop(
            &mut screen,
            format!(
                "{} is not a regular file, so it cannot be read back to calibrate",
                a.log.display()
            ),
        );
    }
    if let Some(why) = why {
        let what = match a.model {
            Some(m) => format!("{m}"),
            None => "--model auto".into(),
        };
        let text = format!(
            "{why}: enough for {what}, so they are calibrated now; poses in the missing \
             directions ({}) would improve it",
            missing.join(", ")
        );
        if screen.json {
            screen.json(&serde_json::json!({
                "event": "calibrating_early", "message": text, "poses": poses,
                "missing": missing,
            }));
        } else {
            screen.line(&text);
        }
    }
    if by_signal {
        // The Ctrl-C that stopped the reading is spent: another one stops the calibration.
        SIGNAL.store(0, Ordering::SeqCst);
    }
    CALIBRATING.store(true, Ordering::SeqCst);
    let signal = SIGNAL.load(Ordering::SeqCst);
    if signal != 0 {
        let message = stopped_calibration(signal, &a.log, &later);
        return Err(Interrupted { signal, message }.into());
    }
    let done = calibrate(&a, init_s, cells, &plot, &mut screen);
    CALIBRATING.store(false, Ordering::SeqCst);
    done
}

/// A signal's name for a message.
fn signal_name(signal: i32) -> &'static str {
    match signal {
        libc::SIGINT => "Ctrl-C (SIGINT)",
        libc::SIGTERM => "SIGTERM",
        libc::SIGHUP => "SIGHUP",
        _ => "a signal",
    }
}

/// What a signal during the final calibration leaves, and what to do.
fn stopped_calibration(signal: i32, log: &Path, later: &str) -> String {
    format!(
        "interrupted by {} during the calibration, which was stopped: no calibration written; \
         everything the sensor sent is in {}. Calibrate it with:\n  {later}",
        signal_name(signal),
        log.display()
    )
}

/// The signal that stopped the session (0: none yet).
static SIGNAL: AtomicI32 = AtomicI32::new(0);
/// True while the final calibration runs.
static CALIBRATING: AtomicBool = AtomicBool::new(false);

/// Fewest distinct poses that calibrate: p + 3 of the model asked for, or of scale-bias,
/// the smallest model `--model auto` fits.
fn enough_poses(model: Option<Model>) -> usize {
    model.unwrap_or(Model::ScaleBias).dim() + 3
}

/// Checks every option before the first reading; returns the initial rest's length.
fn check_options(a: &Args) -> anyhow::Result<f64> {
    if !(MIN_POSES..=MAX_POSES).contains(&a.poses) {
        return usage(format!(
            "--poses must be {MIN_POSES} to {MAX_POSES} (one per direction of the 26 that the \
             guide tells apart), not {}",
            a.poses
        ));
    }
    if !(a.hold > 0.0 && a.hold.is_finite()) {
        return usage(format!(
            "--hold must be a positive number of seconds, not {}",
            shown_number(a.hold)
        ));
    }
    if let Err(e) = accelcal::validate::check_g_local(a.gravity.resolve()?.0) {
        return usage(format!("--g {e}"));
    }
    if let Err(e) = accelcal::validate::check_unit(&a.unit) {
        return usage(format!("--unit {e}"));
    }
    if let Some(m) = a.model {
        if m == Model::Linear12 {
            return usage(
                "--model linear12 needs known orientations (calibrate --method turntable); a \
                 hand-turned session is calibrated with gauge9, gauge12, paper15 or scale-bias",
            );
        }
        if enough_poses(Some(m)) > a.poses {
            return usage(format!(
                "--model {m} fits {} coefficients and needs {} poses: give --poses {} or more",
                m.dim(),
                enough_poses(Some(m)),
                enough_poses(Some(m))
            ));
        }
    }
    let init_s = a.stream.init_static.unwrap_or(INIT_S);
    if !(init_s > 0.0 && init_s.is_finite()) {
        return usage(format!(
            "--init-static must be a positive number of seconds, not {}",
            shown_number(init_s)
        ));
    }
    if let Some(rate) = a.stream.read.rate
        && let Err(e) = accelcal::io::clock::check_rate(rate, "--rate")
    {
        return usage(e.to_string());
    }
    if a.stream.sections.is_some() || a.stream.read.format.is_some() {
        return usage(
            "record reads a live stream line by line (CSV, whitespace or Raw: lines, found \
             from the first line): --sections and --format are for files",
        );
    }
    a.mag.check()?;
    let parser = LineParser::new(&a.stream.read.columns);
    if let Err(e) = parser.check_columns() {
        return usage(format!("--columns: {e}"));
    }
    Ok(init_s)
}

/// A path as a shell word, for the command printed to run later.
fn shell_word(path: &Path) -> String {
    let text = path.display().to_string();
    if !text.is_empty()
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "._/-+,:=@".contains(c))
    {
        text
    } else {
        format!("'{}'", text.replace('\'', "'\\''"))
    }
}

/// The columns of the log for `calibrate`, from the names of a reading's cells: None when
/// the log's width names them (4, 7 and 10 columns are `t` with the accelerometer, then the
/// gyroscope, then the magnetometer), the names when a magnetometer comes without a
/// gyroscope (7 columns that the width would read as a gyroscope).
fn log_columns(cells: Option<&[&str]>) -> Option<Vec<String>> {
    let cells = cells?;
    (cells.contains(&"mx") && !cells.contains(&"wx")).then(|| {
        std::iter::once("t")
            .chain(cells.iter().copied())
            .map(String::from)
            .collect()
    })
}

/// The command that calibrates the log later, whose readings have the cells `cells` (None
/// before the first reading).
fn later_command(a: &Args, init_s: f64, cells: Option<&[&str]>) -> String {
    let mut c = format!(
        "accelcal calibrate {} --init-static {init_s} --unit {}{} --out {}",
        shell_word(&a.log),
        a.unit,
        a.gravity
            .forwarded()
            .iter()
            .map(|w| format!(" {w}"))
            .collect::<String>(),
        shell_word(&a.out)
    );
    if let Some(m) = a.model {
        c.push_str(&format!(" --model {m}"));
    }
    if a.no_gyro {
        c.push_str(" --no-gyro");
    } else if a.gyro_unit != "auto" {
        c.push_str(&format!(" --gyro-unit {}", a.gyro_unit));
    }
    if let Some(columns) = log_columns(cells) {
        c.push_str(&format!(" --columns {}", columns.join(",")));
    }
    if a.mag.no_mag {
        c.push_str(" --no-mag");
    } else {
        if a.mag.mag_unit != "count" {
            c.push_str(&format!(
                " --mag-unit {}",
                shell_word(Path::new(&a.mag.mag_unit))
            ));
        }
        if let Some(f) = a.mag.field_strength {
            c.push_str(&format!(" --field-strength {}", shown_number(f)));
        }
    }
    c
}

/// Longest line kept (bytes): a reading is well under 200; the rest of a longer line is
/// dropped, and the line logged cut and counted as skipped.
const MAX_LINE: usize = 4096;

/// What the reading thread hands over.
enum Chunk {
    /// A whole line (its end `\n`, `\r\n` or `\r` removed).
    Line(String),
    /// A line longer than [`MAX_LINE`]: its start, and its length in bytes.
    Long(String, usize),
    /// The last line, which the stream ended in the middle of.
    Cut(String),
    /// The stream ended.
    End,
    /// The device failed.
    Failed(String),
}

/// Reads `input` into lines on a thread of its own (so that a signal is seen while a read
/// blocks); at most a few thousand lines wait.
fn read_lines(
    mut input: Box<dyn Read + Send>,
) -> (
    std::sync::mpsc::Receiver<Chunk>,
    std::thread::JoinHandle<()>,
) {
    let (tx, rx) = std::sync::mpsc::sync_channel(4096);
    let handle = std::thread::spawn(move || {
        let mut buf = [0u8; 1 << 14];
        let mut line: Vec<u8> = Vec::with_capacity(256);
        let mut length = 0usize;
        let mut after_cr = false;
        let text = |l: &[u8]| String::from_utf8_lossy(l).into_owned();
        loop {
            let n = match input.read(&mut buf) {
                Ok(0) => {
                    if length > MAX_LINE {
                        let _ = tx.send(Chunk::Long(text(&line), length));
                    } else if length > 0 {
                        let _ = tx.send(Chunk::Cut(text(&line)));
                    }
                    let _ = tx.send(Chunk::End);
                    return;
                }
                Ok(n) => n,
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::TimedOut
                            | std::io::ErrorKind::Interrupted
                            | std::io::ErrorKind::WouldBlock
                    ) =>
                {
                    continue;
                }
                Err(e) => {
                    let _ = tx.send(Chunk::Failed(e.to_string()));
                    return;
                }
            };
            for &b in &buf[..n] {
                if b == b'\n' && after_cr {
                    after_cr = false;
                    continue;
                }
                after_cr = b == b'\r';
                if b == b'\n' || b == b'\r' {
                    let chunk = if length > MAX_LINE {
                        Chunk::Long(text(&line), length)
                    } else {
                        Chunk::Line(text(&line))
                    };
                    if tx.send(chunk).is_err() {
                        return;
                    }
                    line.clear();
                    length = 0;
                    continue;
                }
                length += 1;
                if line.len() < MAX_LINE {
                    line.push(b);
                }
            }
        }
    });
    (rx, handle)
}

/// How the reading ended.
enum Ended {
    /// Enough poses.
    Done,
    /// The stream ended or the device failed: why, in words.
    Stream(String),
    /// The stream cannot give a calibration (a stuck sensor, times not in seconds).
    Diagnosed(String),
    /// A signal, and what the session was doing.
    Signal(i32, &'static str),
}

/// The state of a running session.
struct Session {
    parser: LineParser,
    clock: Clock<Sample>,
    guide: Guide,
    log: std::fs::File,
    rate: Option<f64>,
    samples: usize,
    bad: usize,
    line_no: usize,
    /// Readings in a row with the same accelerometer cells, and those cells.
    same: usize,
    last_accel: Option<Vec<String>>,
    init_s: f64,
    /// The magnetometer's coverage of the sphere, shown after each pose (None under
    /// `--no-mag`: the magnetometer is then not calibrated).
    field: Option<FieldCoverage>,
}

/// What a session read.
struct Run {
    /// Lines that were no readings.
    bad: usize,
    /// Poses held.
    poses: usize,
    /// The directions no pose points in.
    missing: Vec<String>,
    /// How the reading ended.
    ended: Ended,
    /// The names of a reading's cells, once the stream's layout is known.
    cells: Option<Vec<&'static str>>,
}

/// A failure of the session, with the readings logged before it.
type Failure = (anyhow::Error, usize);

impl Session {
    /// Appends `text` to the log at once (one write per line, so that a stop leaves whole
    /// lines).
    fn append(&mut self, text: &str) -> anyhow::Result<()> {
        self.log
            .write_all(text.as_bytes())
            .and_then(|_| self.log.flush())
            .map_err(|e| anyhow::anyhow!("cannot append to the log: {e}"))
    }

    /// Reads until enough poses are in or the stream stops.
    fn run(
        mut self,
        rx: &std::sync::mpsc::Receiver<Chunk>,
        screen: &mut Screen,
    ) -> Result<Run, Failure> {
        let ended = self.read(rx, screen).map_err(|e| (e, self.samples))?;
        let (_, missing) = self.guide.coverage();
        Ok(Run {
            bad: self.bad,
            poses: self.guide.poses(),
            missing,
            ended,
            cells: self.parser.cell_names(),
        })
    }

    fn read(
        &mut self,
        rx: &std::sync::mpsc::Receiver<Chunk>,
        screen: &mut Screen,
    ) -> anyhow::Result<Ended> {
        use std::sync::mpsc::RecvTimeoutError;
        self.append(
            "# accelcal record: t ax ay az [wx wy wz] [mx my mz] in the sensor's raw units\n",
        )?;
        loop {
            let signal = SIGNAL.load(Ordering::SeqCst);
            if signal != 0 {
                return Ok(Ended::Signal(signal, self.guide.doing()));
            }
            let chunk = match rx.recv_timeout(std::time::Duration::from_millis(100)) {
                Ok(c) => c,
                Err(RecvTimeoutError::Timeout) => continue,
                Err(RecvTimeoutError::Disconnected) => Chunk::End,
            };
            let ended = match chunk {
                Chunk::Line(text) => {
                    self.line_no += 1;
                    self.line(&text, screen)?
                }
                Chunk::Long(start, bytes) => {
                    self.line_no += 1;
                    self.skip(
                        &start,
                        &format!("{bytes} bytes long, more than {MAX_LINE}: cut"),
                        screen,
                    )?;
                    None
                }
                Chunk::Cut(text) => {
                    self.line_no += 1;
                    self.skip(&text, "the stream ended in the middle of this line", screen)?;
                    None
                }
                Chunk::End => {
                    self.flush_clock(screen)?;
                    Some(Ended::Stream(self.stopped("the stream ended")))
                }
                Chunk::Failed(e) => {
                    self.flush_clock(screen)?;
                    Some(Ended::Stream(
                        self.stopped(&format!("the device stopped answering ({e})")),
                    ))
                }
            };
            if let Some(ended) = ended {
                return Ok(ended);
            }
        }
    }

    fn stopped(&self, what: &str) -> String {
        format!(
            "{what} {} after {} of the poses ({} readings)",
            self.guide.doing(),
            self.guide.poses(),
            self.samples
        )
    }

    /// Logs `text` as a skipped line, and says why.
    fn skip(&mut self, text: &str, reason: &str, screen: &mut Screen) -> anyhow::Result<()> {
        self.bad += 1;
        self.append(&format!("# skipped: {}\n", text.replace(['\n', '\r'], " ")))?;
        if screen.json {
            screen.json(&serde_json::json!({
                "event": "skipped", "line": self.line_no, "reason": reason,
                "count": self.bad,
            }));
        } else if self.bad <= SHOWN_BAD_LINES {
            screen.line(&format!(
                "! line {} skipped: {reason} ({} skipped so far)",
                self.line_no, self.bad
            ));
        }
        Ok(())
    }

    /// The reading the clock still holds at the end of the stream.
    fn flush_clock(&mut self, screen: &mut Screen) -> anyhow::Result<()> {
        if let Some((sample, Timed::Rejected(why))) = self.clock.finish() {
            let text = format!("{} {}", sample.t.unwrap_or(0.0), sample.cells.join(" "));
            self.skip(&text, &why, screen)?;
        }
        Ok(())
    }

    /// Handles one line; Some when the session ends.
    fn line(&mut self, text: &str, screen: &mut Screen) -> anyhow::Result<Option<Ended>> {
        let sample = match self.parser.parse(text) {
            Line::Sample(s) => s,
            Line::Ignored => {
                let t = text.trim();
                if !t.is_empty() {
                    let line = if t.starts_with('#') {
                        format!("{t}\n")
                    } else {
                        format!("# text: {t}\n")
                    };
                    self.append(&line)?;
                }
                return Ok(None);
            }
            Line::Refused(why) => {
                self.append(&format!("# text: {}\n", text.trim()))?;
                return usage(why);
            }
            Line::Bad(reason) => {
                self.skip(text, &reason, screen)?;
                return Ok(None);
            }
        };
        let timed = match (sample.t, self.rate) {
            (Some(t), None) => self.clock.push(t, sample),
            // --rate replaces a time column, as for a file (a device's clock in ms, or one
            // that jumps): the readings are evenly spaced at the rate, said once.
            (t, Some(rate)) => {
                let note = (t.is_some() && self.samples == 0).then(|| {
                    format!(
                        "--rate {} Hz replaces the stream's time column: the readings are \
                         taken as evenly spaced at that rate",
                        shown_number(rate)
                    )
                });
                let t = self.samples as f64 / rate;
                vec![(sample, Timed::At(t, note))]
            }
            (None, None) => {
                return usage(
                    "the stream has no time column: give the sensor's sampling rate with --rate \
                     HZ (or name a time column with --columns)",
                );
            }
        };
        for (sample, timed) in timed {
            match timed {
                Timed::Rejected(why) => {
                    let text = format!("{} {}", sample.t.unwrap_or(0.0), sample.cells.join(" "));
                    self.skip(&text, &why, screen)?;
                }
                Timed::At(t, note) => {
                    if let Some(note) = note {
                        self.append(&format!("# {note}\n"))?;
                        screen.note(&note);
                    }
                    if let Some(ended) = self.reading(t, &sample, screen)? {
                        return Ok(Some(ended));
                    }
                }
            }
        }
        Ok(None)
    }

    /// One reading at log time `t`.
    fn reading(
        &mut self,
        t: f64,
        sample: &Sample,
        screen: &mut Screen,
    ) -> anyhow::Result<Option<Ended>> {
        self.samples += 1;
        self.append(&format!("{t:?} {}\n", sample.cells.join(" ")))?;
        let accel = &sample.cells[..3];
        if self.last_accel.as_deref() == Some(accel) {
            self.same += 1;
        } else {
            self.same = 1;
            self.last_accel = Some(accel.to_vec());
        }
        if let (Some(m), Some(field)) = (sample.mag, &mut self.field) {
            field.push(m);
        }
        for event in self.guide.push(t, sample.accel) {
            if matches!(event, Event::RestMoved { .. })
                && let Some(why) = self.diagnose()
            {
                return Ok(Some(Ended::Diagnosed(why)));
            }
            let (_, missing) = self.guide.coverage();
            let hint = (!missing.is_empty()).then(|| {
                missing
                    .iter()
                    .take(4)
                    .cloned()
                    .collect::<Vec<_>>()
                    .join(", ")
                    + if missing.len() > 4 { ", …" } else { "" }
            });
            screen.event(&event, hint.as_deref());
            if let Some(field) = &self.field
                && sample.mag.is_some()
                && matches!(event, Event::Pose { .. })
            {
                screen.field(&field.missing());
            }
        }
        Ok(self.guide.is_done().then_some(Ended::Done))
    }

    /// Why the initial rest cannot succeed, when the stream says so: a sensor that sends the
    /// same reading over and over, or times too far apart to be seconds.
    fn diagnose(&self) -> Option<String> {
        let window = GuideOptions::default().window_s;
        if let Some(step) = self.clock.median_step()
            && step > window / 4.0
        {
            return Some(format!(
                "the readings are {} apart on the time column (the median step), fewer than 4 \
                 per second: the stillness window of {window} s cannot see the noise. If t is in \
                 milliseconds, give the rate instead, which replaces the time column: --rate {}",
                shown_number(step),
                shown_number((1e3 / step * 100.0).round() / 100.0)
            ));
        }
        let rate = self
            .rate
            .or_else(|| self.clock.median_step().map(|s| 1.0 / s))?;
        if self.same >= 3 && self.same as f64 >= self.init_s * rate {
            return Some(format!(
                "the accelerometer sent the same reading ({}) {} times in a row ({:.1} s): a \
                 still sensor's noise always moves its last digits, so it is stuck or the stream \
                 repeats a stale value; check the sensor and its wiring",
                self.last_accel.as_deref().unwrap_or_default().join(", "),
                self.same,
                self.same as f64 / rate
            ));
        }
        None
    }
}

/// Calibrates the finished log with the library's pipeline, as `accelcal calibrate` would.
fn calibrate(
    a: &Args,
    init_s: f64,
    cells: Option<&[&str]>,
    plot: &Path,
    screen: &mut Screen,
) -> anyhow::Result<()> {
    use super::calibrate::{Show, finish};
    use accelcal::pipeline::{ModelChoice, Options, Source};
    let (g, source) = a.gravity.resolve()?;
    eprintln!("accelcal: {}", source.describe(g));
    let mut options = Options::new(Source::Files(vec![a.log.clone()]));
    options.init_static_s = Some(init_s);
    options.units = accelcal::calibration::Units {
        output_unit: a.unit.clone(),
        g_local: g,
    };
    options.g_source = Some(source);
    options.model = a.model.map_or(ModelChoice::Auto, ModelChoice::Fixed);
    options.gyro.unit = a.gyro_unit.clone();
    options.gyro.enabled = !a.no_gyro;
    options.mag = a.mag.settings(None);
    if let Some(columns) = log_columns(cells) {
        options.read.columns = columns;
    }
    let show = Show {
        out: &a.out,
        plot: Some(plot),
        verbose: a.stream.verbose,
        json: false,
        // A closed standard output would make the summary's println! end the run.
        summary: !screen.json && screen.closed.is_none(),
    };
    let written = (|| {
        let mut outputs = crate::output::Outputs::new(a.force, &[a.log.as_path()]);
        outputs.add(&a.out)?;
        outputs.add(plot)?;
        outputs.add(&super::plot_intervals::gyro_path(plot))?;
        let outcome = super::calibrate::calibrate(&options)?;
        finish(&outcome, outputs, &show)
    })();
    let text = match written {
        Ok(text) => text,
        Err(e) => {
            eprintln!("accelcal: error: {e:#}");
            anyhow::bail!(
                "calibrating {} failed (see above); the log is kept: record more poses, or \
                 calibrate it with other options",
                a.log.display()
            );
        }
    };
    if screen.json {
        let calibration: serde_json::Value = serde_json::from_str(&text)?;
        screen.json(&serde_json::json!({
            "event": "calibrated", "out": a.out.display().to_string(),
            "plot": plot.display().to_string(), "calibration": calibration,
        }));
    } else {
        screen.line(&format!(
            "calibration written to {}, its plot to {}",
            a.out.display(),
            plot.display()
        ));
    }
    Ok(())
}
