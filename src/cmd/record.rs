//! `accelcal record (--port DEV [--baud B] | -) --log LOG --out CAL.json`: a guided live
//! calibration session.
//!
//! Every line the sensor sends is appended to LOG as it arrives (a reading as `t ax ay az
//! [wx wy wz]` with its numbers as sent, anything else as a `# skipped:` comment), so LOG is a
//! log that `accelcal calibrate` reads. The guide ([`accelcal::live::Guide`]) runs on the
//! samples' times (from the stream's `t` column or `--rate`), never on the wall clock. When
//! enough poses are held, LOG is calibrated in this process by the library's pipeline, as
//! `accelcal calibrate` does it (the same detection, fit, plot and file); when the stream ends, the
//! device vanishes or the user presses Ctrl-C first, LOG is kept and the message says how to
//! calibrate it later.

use super::calibrate::LogOptions;
use crate::output::usage;
use accelcal::coefficients::Model;
use accelcal::live::guide::MAX_POSES;
use accelcal::live::{Event, Guide, GuideOptions, Line, LineParser};
use accelcal::strategy::direct::G_LOCAL;
use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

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
    /// The raw log to append every line to (a new file unless --force).
    #[arg(long)]
    log: PathBuf,
    /// The calibration file to write when enough poses are in.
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
    /// Local gravity in m/s².
    #[arg(long = "g", default_value_t = G_LOCAL)]
    g_local: f64,
    /// The sensor's raw output unit, recorded in the calibration file.
    #[arg(long, default_value = "pulse")]
    unit: String,
    /// The gyroscope's raw unit, as for `calibrate` (auto: from the data).
    #[arg(long = "gyro-unit", default_value = "auto")]
    gyro_unit: String,
    /// Calibrate the accelerometer only, even when the stream has a gyroscope.
    #[arg(long = "no-gyro")]
    no_gyro: bool,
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

/// How the session ended before enough poses were in.
struct Stopped {
    why: String,
}

/// The text screens, or the JSON lines.
struct Screen {
    json: bool,
    /// A countdown is being written on the current line.
    counting: bool,
}

impl Screen {
    fn line(&mut self, text: &str) {
        let mut out = std::io::stdout().lock();
        if self.counting {
            let _ = writeln!(out);
            self.counting = false;
        }
        let _ = writeln!(out, "{text}");
        let _ = out.flush();
    }

    fn json(&mut self, value: &serde_json::Value) {
        let mut out = std::io::stdout().lock();
        let _ = writeln!(out, "{value}");
        let _ = out.flush();
    }

    fn countdown(&mut self, start: &str, remaining: u32) {
        let mut out = std::io::stdout().lock();
        if !self.counting {
            let _ = write!(out, "{start}");
            self.counting = true;
        }
        let _ = write!(out, " {remaining}");
        let _ = out.flush();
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
            a.hold
        ));
    }
    if !(a.g_local > 0.0 && a.g_local.is_finite()) {
        return usage(format!(
            "--g must be a positive number of m/s², not {}",
            a.g_local
        ));
    }
    let init_s = a.stream.init_static.unwrap_or(INIT_S);
    if !(init_s > 0.0 && init_s.is_finite()) {
        return usage(format!(
            "--init-static must be a positive number of seconds, not {init_s}"
        ));
    }
    if let Some(rate) = a.stream.read.rate
        && !(rate > 0.0 && rate.is_finite())
    {
        return usage(format!(
            "--rate must be a positive number of Hz, not {rate}"
        ));
    }
    if a.stream.sections.is_some() || a.stream.read.format.is_some() {
        return usage(
            "record reads a live stream line by line (CSV, whitespace or Raw: lines, found \
             from the first line): --sections and --format are for files",
        );
    }
    let plot = a
        .stream
        .plot
        .clone()
        .unwrap_or_else(|| a.out.with_extension("svg"));
    for path in [&a.out, &plot] {
        if path.exists() && !a.force {
            return Err(accelcal::Error::Exists(path.clone()).into());
        }
    }
    let log = open_log(&a.log, a.force)?;
    let input: Box<dyn Read> = match &source {
        Source::Stdin => Box::new(std::io::stdin()),
        Source::Port(p) => Box::new(
            serialport::new(p, a.baud)
                .timeout(std::time::Duration::from_millis(250))
                .open()
                .map_err(|e| anyhow::anyhow!("{p}: cannot open the serial port: {e}"))?,
        ),
    };
    let later = later_command(&a, init_s);
    let poses = Arc::new(AtomicUsize::new(0));
    {
        let (poses, later, log_name) = (poses.clone(), later.clone(), a.log.display().to_string());
        // Every line is already in the log when it is shown: on Ctrl-C only the advice is
        // left to give.
        let _ = ctrlc::set_handler(move || {
            eprintln!(
                "\naccelcal: interrupted after {} poses; everything the sensor sent is in \
                 {log_name}. Calibrate it later with:\n  {later}",
                poses.load(Ordering::Relaxed)
            );
            std::process::exit(1);
        });
    }
    let mut screen = Screen {
        json: a.json_events,
        counting: false,
    };
    if screen.json {
        screen.json(&serde_json::json!({
            "event": "started", "source": source.describe(), "log": a.log.display().to_string(),
            "poses": a.poses, "init_s": init_s, "hold_s": a.hold,
        }));
    } else {
        screen.line(&format!(
            "accelcal record: reading {}; every line goes to {}.\nPut the sensor down in any \
             direction and keep it still for {init_s} s while it learns the noise.\nThen hold \
             it in {} directions (faces, edges, corners: [+z] means z axis up).",
            source.describe(),
            a.log.display(),
            a.poses
        ));
    }
    let guide = Guide::new(GuideOptions {
        init_s,
        hold_s: a.hold,
        poses: a.poses,
        ..GuideOptions::default()
    });
    let session = Session {
        parser: LineParser::new(&a.stream.read.columns),
        guide,
        log,
        rate: a.stream.read.rate,
        samples: 0,
        bad: 0,
        line_no: 0,
        poses,
    };
    let (bad, outcome) = match session.run(BufReader::new(input), &mut screen) {
        Ok(r) => r,
        Err(e) => {
            // A usage error at the first reading (no time for the stream): the log holds no
            // data yet, and keeping it would only make the corrected command refuse it.
            let text = std::fs::read_to_string(&a.log).unwrap_or_default();
            if text
                .lines()
                .all(|l| l.starts_with("# accelcal") || l.starts_with("# header:"))
            {
                let _ = std::fs::remove_file(&a.log);
            }
            return Err(e);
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
    if let Err(stopped) = outcome {
        let message = format!(
            "{}; everything the sensor sent is in {}. Calibrate it later (after recording more \
             poses, or as it is) with:\n  {later}",
            stopped.why,
            a.log.display()
        );
        if screen.json {
            screen.json(&serde_json::json!({"event": "stopped", "message": message}));
        }
        anyhow::bail!(message);
    }
    calibrate(&a, init_s, &plot, &mut screen)
}

/// The command that calibrates the log later.
fn later_command(a: &Args, init_s: f64) -> String {
    let mut c = format!(
        "accelcal calibrate {} --init-static {init_s} --unit {} --g {} --out {}",
        a.log.display(),
        a.unit,
        a.g_local,
        a.out.display()
    );
    if let Some(m) = a.model {
        c.push_str(&format!(" --model {m}"));
    }
    if a.no_gyro {
        c.push_str(" --no-gyro");
    } else if a.gyro_unit != "auto" {
        c.push_str(&format!(" --gyro-unit {}", a.gyro_unit));
    }
    c
}

/// Creates the log (no clobbering unless `force`).
fn open_log(path: &Path, force: bool) -> anyhow::Result<std::fs::File> {
    let mut options = std::fs::OpenOptions::new();
    options.write(true);
    if force {
        options.create(true).truncate(true);
    } else {
        options.create_new(true);
    }
    options.open(path).map_err(|error| {
        if error.kind() == std::io::ErrorKind::AlreadyExists {
            accelcal::Error::Exists(path.to_path_buf()).into()
        } else {
            anyhow::Error::from(accelcal::Error::Io {
                path: path.to_path_buf(),
                error,
            })
        }
    })
}

/// The state of a running session.
struct Session {
    parser: LineParser,
    guide: Guide,
    log: std::fs::File,
    rate: Option<f64>,
    samples: usize,
    bad: usize,
    line_no: usize,
    poses: Arc<AtomicUsize>,
}

impl Session {
    /// Appends `text` to the log at once (one write per line, so that a stop leaves whole
    /// lines).
    fn append(&mut self, text: &str) -> anyhow::Result<()> {
        self.log
            .write_all(text.as_bytes())
            .and_then(|_| self.log.flush())
            .map_err(|e| anyhow::anyhow!("cannot append to the log: {e}"))
    }

    /// Reads until enough poses are in (Ok(Ok)) or the stream stops (Ok(Err)); returns the
    /// count of unreadable lines too.
    fn run(
        mut self,
        mut input: impl BufRead,
        screen: &mut Screen,
    ) -> anyhow::Result<(usize, Result<(), Stopped>)> {
        self.append("# accelcal record: t ax ay az [wx wy wz] in the sensor's raw units\n")?;
        let mut buf = Vec::new();
        loop {
            match input.read_until(b'\n', &mut buf) {
                Ok(0) => {
                    return Ok((self.bad, Err(self.stopped("the stream ended"))));
                }
                Ok(_) if !buf.ends_with(b"\n") => {
                    // The last line of a stream that ended without a line break.
                    let text = String::from_utf8_lossy(&buf).into_owned();
                    buf.clear();
                    if self.line(&text, screen)? {
                        return Ok((self.bad, Ok(())));
                    }
                }
                Ok(_) => {
                    let text = String::from_utf8_lossy(&buf[..buf.len() - 1]).into_owned();
                    buf.clear();
                    if self.line(&text, screen)? {
                        return Ok((self.bad, Ok(())));
                    }
                }
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::TimedOut | std::io::ErrorKind::Interrupted
                    ) => {}
                Err(e) => {
                    return Ok((
                        self.bad,
                        Err(self.stopped(&format!("the device stopped answering ({e})"))),
                    ));
                }
            }
        }
    }

    fn stopped(&self, what: &str) -> Stopped {
        Stopped {
            why: format!(
                "{what} {} after {} of the poses ({} readings)",
                self.guide.doing(),
                self.guide.poses(),
                self.samples
            ),
        }
    }

    /// Handles one line; true when the session has enough poses.
    fn line(&mut self, text: &str, screen: &mut Screen) -> anyhow::Result<bool> {
        self.line_no += 1;
        let text = text.trim_end_matches('\r');
        let sample = match self.parser.parse(text) {
            Line::Sample(s) => s,
            Line::Ignored => {
                let t = text.trim();
                if !t.is_empty() {
                    let line = if t.starts_with('#') {
                        format!("{t}\n")
                    } else {
                        format!("# header: {t}\n")
                    };
                    self.append(&line)?;
                }
                return Ok(false);
            }
            Line::Bad(reason) => {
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
                return Ok(false);
            }
        };
        let t = match (sample.t, self.rate) {
            (Some(_), Some(_)) => {
                anyhow::bail!(crate::output::UsageError(
                    "the stream has a time column 't' and --rate was given: use one of them".into()
                ))
            }
            (Some(t), None) => t,
            (None, Some(rate)) => self.samples as f64 / rate,
            (None, None) => anyhow::bail!(crate::output::UsageError(
                "the stream has no time column: give the sensor's sampling rate with --rate HZ \
                 (or name a time column with --columns)"
                    .into()
            )),
        };
        self.samples += 1;
        self.append(&format!("{t} {}\n", sample.cells.join(" ")))?;
        for event in self.guide.push(t, sample.accel) {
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
        }
        self.poses.store(self.guide.poses(), Ordering::Relaxed);
        Ok(self.guide.is_done())
    }
}

/// Calibrates the finished log with the library's pipeline, as `accelcal calibrate` would.
fn calibrate(a: &Args, init_s: f64, plot: &Path, screen: &mut Screen) -> anyhow::Result<()> {
    use super::calibrate::{Show, finish};
    use accelcal::pipeline::{ModelChoice, Options, Source};
    let mut options = Options::new(Source::Files(vec![a.log.clone()]));
    options.init_static_s = Some(init_s);
    options.units = accelcal::calibration::Units {
        output_unit: a.unit.clone(),
        g_local: a.g_local,
    };
    options.model = a.model.map_or(ModelChoice::Auto, ModelChoice::Fixed);
    options.gyro.unit = a.gyro_unit.clone();
    options.gyro.enabled = !a.no_gyro;
    let show = Show {
        out: &a.out,
        plot: Some(plot),
        force: a.force,
        verbose: a.stream.verbose,
        json: false,
        summary: !screen.json,
    };
    let written = (|| {
        let mut outputs = crate::output::Outputs::new(a.force, &[a.log.as_path()]);
        outputs.add(&a.out)?;
        outputs.add(plot)?;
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
