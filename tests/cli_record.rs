//! `accelcal record` end to end: a harness plays a simulated sensor with known coefficients
//! (the log simulator, driven through the poses a person following the guide would hold, with
//! a fidget during one hold, a repeated direction and garbage lines) into a pseudo-terminal,
//! as a USB serial sensor would stream; the calibration that comes out must recover the truth
//! within 3σ. Streams that stop mid-pose keep the log and say how to calibrate it later.
//! Everything runs on the stream's timestamps, so a session of minutes plays in a second.

use accelcal::coefficients::{COUNT, Coefficients, NAMES};
use accelcal::gyro::GyroModel;
use accelcal::simulate_log::{
    GyroTruth, LogSpec, MagTruth, simulate_log_with, simulate_mag_log_with,
};
use nalgebra::{UnitQuaternion, Vector3};
use rand::Rng;
use serialport::SerialPort as _;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod common;

/// A MEMS accelerometer in counts: 4 100 counts/g, biases of 15–30 mg, misalignments of
/// 1–2 mrad in the upper-triangular gauge (what gauge9 fits), no K2.
fn truth() -> Coefficients {
    let mut c = Coefficients([0.0; COUNT]);
    c.0[..6].copy_from_slice(&[4100.0, 4080.0, 4120.0, 0.020, -0.015, 0.030]);
    c.0[6] = 1.5e-3; // Exz
    c.0[7] = -2.0e-3; // Exy
    c.0[9] = 1.0e-3; // Eyx
    c
}

/// An attitude whose specific force points along `d` in the body frame, turned about the
/// vertical by a random yaw and tilted by up to `tilt` rad, as a hand holds it.
fn holding(d: &Vector3<f64>, tilt: f64, rng: &mut impl Rng) -> UnitQuaternion<f64> {
    let up = Vector3::z();
    let axis = Vector3::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        0.0,
    );
    let wobble = UnitQuaternion::from_scaled_axis(axis.normalize() * rng.random_range(0.0..tilt));
    let yaw = UnitQuaternion::from_scaled_axis(up * rng.random_range(0.0..std::f64::consts::TAU));
    // q maps body to world; the static reading is q⁻¹·up, so q must take d to up.
    let q = UnitQuaternion::rotation_between(d, &up)
        .unwrap_or_else(|| UnitQuaternion::from_scaled_axis(Vector3::x() * std::f64::consts::PI));
    wobble * yaw * q
}

/// The session: the stream's lines and where its samples and rests are.
struct Session {
    lines: Vec<String>,
    /// Index in `lines` of each sample.
    sample_line: Vec<usize>,
    /// First sample of each static interval.
    interval_start: Vec<usize>,
}

/// A person following the guide: 8 s initial rest (+z up), then 23 more of the 26
/// directions held 4.5–6.5 s each, with a 1.8 s hold broken by a fidget at the third pose
/// and a return to +z (already covered) after the sixth; garbage lines among the readings.
fn session(raw_lines: bool) -> Session {
    session_with(raw_lines, 8.0)
}

/// As [`session`], the initial rest lasting `first_s`.
fn session_with(raw_lines: bool, first_s: f64) -> Session {
    session_of(raw_lines, first_s, None)
}

/// As [`session_with`], with a magnetometer `mag` (a CSV stream with mx, my, mz; its
/// gyroscope then reads the true rates in rad/s).
fn session_of(raw_lines: bool, first_s: f64, mag: Option<&MagTruth>) -> Session {
    let dirs = accelcal::live::guide::directions();
    let mut rng = accelcal::simulate::noise_rng(1515, 0);
    // (direction index, seconds held): +z is index 2 in the guide's order.
    let mut plan: Vec<(usize, f64)> = vec![(2, first_s)];
    let order: Vec<usize> = (0..26).filter(|&k| k != 2 && k != 24 && k != 25).collect();
    for (n, &k) in order.iter().enumerate() {
        if n == 2 {
            plan.push((k, 1.8)); // the hold is broken…
        }
        plan.push((k, rng.random_range(4.5..6.5))); // …and held again
        if n == 5 {
            plan.push((2, 5.0)); // a direction covered already
        }
    }
    let spec = LogSpec {
        rate: 100.0,
        static_s: plan.iter().map(|p| p.1).collect(),
        move_s: (1.0, 2.5),
        noise_g: 2e-3,
        gyro_noise: Some(5e-3),
    };
    let attitude = |p: usize, rng: &mut _| holding(&dirs[plan[p].0].1, 0.1, rng);
    let sim = match mag {
        None => simulate_log_with(&truth(), &spec, &mut rng, attitude),
        Some(mag) => {
            let gyro = GyroTruth {
                model: GyroModel::ideal(1.0),
                turn_axis: None,
            };
            simulate_mag_log_with(&truth(), &gyro, mag, &spec, &mut rng, attitude)
        }
    };
    let t = sim.log.t.as_ref().unwrap();
    let gyro = sim.log.gyro.as_ref().unwrap();
    let mut lines = Vec::with_capacity(t.len() + 8);
    let mut sample_line = Vec::with_capacity(t.len());
    if !raw_lines {
        let mag_names = if mag.is_some() { ",mx,my,mz" } else { "" };
        lines.push(format!("t,ax,ay,az,wx,wy,wz{mag_names}"));
    }
    for (j, a) in sim.log.accel.iter().enumerate() {
        if j == 1200 {
            lines.push("garbage from a reset: \u{1}\u{2}boot v1.2".into());
        }
        if j == 3000 {
            lines.push("1.0,2.0".into());
        }
        let w = gyro[j] * 100.0;
        let mut l = String::new();
        if raw_lines {
            let _ = write!(
                l,
                "Raw:{:.0},{:.0},{:.0},{:.0},{:.0},{:.0},",
                a.x, a.y, a.z, w.x, w.y, w.z
            );
            // A magnetometer not ready for the first 30 lines sends zeros, as a board without
            // one always does.
            match sim.log.mag.as_ref().map(|m| m[j]) {
                Some(m) if j >= 30 => {
                    let _ = write!(l, "{:.2},{:.2},{:.2}", m.x, m.y, m.z);
                }
                _ => l.push_str("0,0,0"),
            }
        } else {
            let _ = write!(
                l,
                "{:.2},{:.2},{:.2},{:.2},{:.4},{:.4},{:.4}",
                t[j], a.x, a.y, a.z, w.x, w.y, w.z
            );
            if let Some(m) = sim.log.mag.as_ref().map(|m| m[j]) {
                let _ = write!(l, ",{:.2},{:.2},{:.2}", m.x, m.y, m.z);
            }
        }
        sample_line.push(lines.len());
        lines.push(l);
    }
    let interval_start = sim
        .intervals
        .iter()
        .map(|(start, _)| (start * 100.0).round() as usize)
        .collect();
    Session {
        lines,
        sample_line,
        interval_start,
    }
}

/// Waits for `child` for at most `limit`, killing it after.
fn wait(child: std::process::Child, limit: Duration) -> std::process::Output {
    let start = Instant::now();
    let id = child.id();
    let handle = std::thread::spawn(move || child.wait_with_output().unwrap());
    while !handle.is_finished() {
        if start.elapsed() > limit {
            let _ = Command::new("kill").arg(id.to_string()).status();
            panic!("accelcal record did not finish within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    handle.join().unwrap()
}

fn record(dir: &Path, args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_accelcal"));
    c.current_dir(dir)
        .arg("record")
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    c
}

/// Readings (lines that are not comments) in the log at `path`.
fn readings_in(path: &Path) -> usize {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    text.lines().filter(|l| !l.starts_with('#')).count()
}

/// Waits (at most 20 s) until the log at `path` holds `n` readings.
fn wait_for_readings(path: &Path, n: usize) {
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(20) && readings_in(path) < n {
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Held while a pseudo-terminal is created and while a process is spawned: the pty's file
/// descriptors are inheritable until they are re-made close-on-exec, and a child that
/// inherited the master would keep the device "connected" after the harness hangs up.
static SPAWN: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn spawn(mut c: Command) -> std::process::Child {
    let _guard = SPAWN.lock().unwrap_or_else(|e| e.into_inner());
    c.spawn().unwrap()
}

/// A close-on-exec duplicate of `fd` (std duplicates with F_DUPFD_CLOEXEC); the original is
/// closed.
fn cloexec(fd: impl std::os::fd::IntoRawFd) -> std::fs::File {
    use std::os::fd::FromRawFd;
    // SAFETY: the raw descriptor comes from a value that owned it and gave it up.
    let owned = unsafe { std::os::fd::OwnedFd::from_raw_fd(fd.into_raw_fd()) };
    std::fs::File::from(owned.try_clone().unwrap())
}

/// Writes `lines` into the master side of a new pseudo-terminal from a thread, as a sensor
/// on a USB serial port would (blocking while the reader catches up); returns the slave's
/// device name. With `hang_up_after = (log, n)`, the device vanishes once the log holds n
/// readings.
fn pty_stream(lines: Vec<String>, hang_up_after: Option<(std::path::PathBuf, usize)>) -> String {
    let (mut master, slave, name) = {
        let _guard = SPAWN.lock().unwrap_or_else(|e| e.into_inner());
        let (master, slave) = serialport::TTYPort::pair().expect("a pseudo-terminal");
        let name = slave.name().expect("the slave's name");
        (cloexec(master), cloexec(slave), name)
    };
    std::thread::spawn(move || {
        let _slave = slave;
        for l in &lines {
            if master.write_all(format!("{l}\n").as_bytes()).is_err() {
                return;
            }
        }
        if let Some((log, readings)) = hang_up_after {
            wait_for_readings(&log, readings);
            drop(master);
            return;
        }
        // Keep the device open while the session reads.
        std::thread::sleep(Duration::from_secs(60));
    });
    name
}

#[test]
fn a_guided_session_through_a_pty_recovers_the_truth_within_3_sigma() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let s = session(false);
    let port = pty_stream(s.lines, None);
    let child = spawn(record(
        d,
        &[
            "--port",
            &port,
            "--log",
            "session.log",
            "--out",
            "cal.json",
            "--unit",
            "count",
        ],
    ));
    let o = wait(child, Duration::from_secs(60));
    let screen = common::stdout(&o);
    eprintln!("{screen}");
    assert!(o.status.success(), "{}", common::stderr(&o));
    for expected in [
        "noise at rest",
        "✓ pose 1/24: +z up",
        "✗ MOVED during the hold",
        "+z up is covered already",
        "✓ pose 24/24",
        "line 1202 skipped",
        "2 lines could not be read",
        "calibration written to cal.json",
    ] {
        assert!(
            screen.contains(expected),
            "missing '{expected}' in:\n{screen}"
        );
    }
    let cal: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("cal.json")).unwrap()).unwrap();
    assert!(d.join("cal.svg").exists());
    let t = truth();
    for (k, name) in NAMES.iter().enumerate() {
        let Some(sigma) = cal["std"][name].as_f64() else {
            continue;
        };
        let got = cal["coefficients"][name].as_f64().unwrap();
        assert!(
            (got - t.0[k]).abs() <= 3.0 * sigma,
            "{name}: {got} vs truth {} (σ {sigma})",
            t.0[k]
        );
    }
    // The log is a log: calibrating it again gives the same file.
    calibrates_again(d, "session.log", "cal.json", &["--unit", "count"]);
}

/// `accelcal calibrate LOG` with record's initial rest and `args` writes the same file as
/// the session's `cal`.
fn calibrates_again(d: &Path, log: &str, cal: &str, args: &[&str]) {
    let _guard = SPAWN.lock().unwrap_or_else(|e| e.into_inner());
    let o = common::accelcal(
        d,
        &[
            &[
                "calibrate",
                log,
                "--init-static",
                "5",
                "--out",
                "again.json",
                "--force",
            ],
            args,
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}", common::stderr(&o));
    assert_eq!(
        std::fs::read_to_string(d.join("again.json")).unwrap(),
        std::fs::read_to_string(d.join(cal)).unwrap()
    );
}

/// The device vanishes in the middle of a pose: every line it sent is in the log, the exit is
/// 1 and the message says how to calibrate the log later.
#[test]
fn a_device_that_vanishes_mid_pose_keeps_the_log() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let s = session(false);
    // 2.5 s into the sixth rest: settled after 1 s, the 3 s hold not over.
    let data = s.interval_start[5] + 250;
    let mut lines = s.lines;
    lines.truncate(s.sample_line[data]);
    let port = pty_stream(lines, Some((d.join("session.log"), data)));
    let child = spawn(record(
        d,
        &["--port", &port, "--log", "session.log", "--out", "cal.json"],
    ));
    let o = wait(child, Duration::from_secs(60));
    let err = common::stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("accelcal calibrate session.log --init-static 5"),
        "{err}"
    );
    assert!(
        err.contains("everything the sensor sent is in session.log"),
        "{err}"
    );
    assert!(err.contains("the device stopped answering"), "{err}");
    assert!(
        err.contains("in the middle of a pose after 4 of the poses"),
        "{err}"
    );
    assert_eq!(readings_in(&d.join("session.log")), data);
    assert!(!d.join("cal.json").exists());
}

/// MotionCal `Raw:` lines on standard input at --rate 100, a file piped in that ends in the
/// middle of a pose: the session says where it stopped, and garbage is counted, not fatal.
#[test]
fn raw_lines_on_stdin_that_end_mid_pose() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut lines = session(true).lines;
    lines.truncate(3100);
    let mut c = record(
        d,
        &[
            "-",
            "--rate",
            "100",
            "--log",
            "s.log",
            "--out",
            "cal.json",
            "--json-events",
        ],
    );
    c.stdin(Stdio::piped());
    let mut child = spawn(c);
    child
        .stdin
        .take()
        .unwrap()
        .write_all((lines.join("\n") + "\n").as_bytes())
        .unwrap();
    let o = wait(child, Duration::from_secs(60));
    assert_eq!(o.status.code(), Some(1), "{}", common::stderr(&o));
    let events: Vec<serde_json::Value> = common::stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).expect("every stdout line is JSON"))
        .collect();
    let kinds: Vec<&str> = events
        .iter()
        .map(|e| e["event"].as_str().unwrap())
        .collect();
    assert_eq!(kinds[0], "started");
    // The Raw: lines' magnetometer reads 0,0,0: a board without one, so no field events.
    assert!(!kinds.contains(&"field"), "{kinds:?}");
    assert!(
        kinds.contains(&"noise") && kinds.contains(&"pose"),
        "{kinds:?}"
    );
    let skipped: Vec<_> = events.iter().filter(|e| e["event"] == "skipped").collect();
    assert_eq!(skipped.len(), 2, "{skipped:?}");
    let stopped = events.last().unwrap();
    assert_eq!(stopped["event"], "stopped");
    let message = stopped["message"].as_str().unwrap();
    assert!(message.contains("the stream ended"), "{message}");
    // The log holds the 3 098 readings (t at 100 Hz) and the two garbage lines as comments.
    assert_eq!(readings_in(&d.join("s.log")), 3098);
    let log = std::fs::read_to_string(d.join("s.log")).unwrap();
    assert_eq!(
        log.lines().filter(|l| l.starts_with("# skipped:")).count(),
        2
    );
}

/// Ctrl-C while the sensor is streaming, before enough poses: the log keeps every line and
/// the message says how to calibrate it later (exit 128 + 2, as for any interrupted command).
#[test]
fn ctrl_c_keeps_the_log_and_says_how_to_calibrate_it() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut lines = session(false).lines;
    lines.truncate(1500);
    let mut c = record(d, &["-", "--log", "s.log", "--out", "cal.json"]);
    c.stdin(Stdio::piped());
    let mut child = spawn(c);
    // The stream stays open (stdin is kept), as a live sensor's would.
    let mut stdin = child.stdin.take().unwrap();
    stdin
        .write_all((lines.join("\n") + "\n").as_bytes())
        .unwrap();
    let readings = 1500 - 2;
    wait_for_readings(&d.join("s.log"), readings);
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let o = wait(child, Duration::from_secs(20));
    drop(stdin);
    let err = common::stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted by Ctrl-C (SIGINT)"), "{err}");
    assert!(
        err.contains("accelcal calibrate s.log --init-static 5"),
        "{err}"
    );
    let log = std::fs::read_to_string(d.join("s.log")).unwrap();
    assert_eq!(
        log.lines().filter(|l| !l.starts_with('#')).count(),
        readings
    );
}

/// A stream without a time column and no --rate is a usage error (exit 2) at the first
/// reading, naming the fix; the empty log is not left behind to block the corrected command.
#[test]
fn a_stream_without_times_needs_rate() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut c = record(d, &["-", "--log", "s.log", "--out", "cal.json"]);
    c.stdin(Stdio::piped());
    let mut child = spawn(c);
    child
        .stdin
        .take()
        .unwrap()
        .write_all(b"ax,ay,az\n1,2,4100\n1,2,4101\n")
        .unwrap();
    let o = wait(child, Duration::from_secs(20));
    let err = common::stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--rate HZ"), "{err}");
    assert!(!d.join("s.log").exists());
}

/// Pipes `input` into `accelcal record - ARGS` in `d`; what it did (60 s at most).
fn play(d: &Path, input: Vec<u8>, args: &[&str]) -> std::process::Output {
    let mut c = record(d, &[&["-"], args].concat());
    c.stdin(Stdio::piped());
    let mut child = spawn(c);
    let mut stdin = child.stdin.take().unwrap();
    // A command that refuses before reading closes the pipe: the writer just stops.
    let writer = std::thread::spawn(move || {
        let _ = stdin.write_all(&input);
    });
    let o = wait(child, Duration::from_secs(60));
    let _ = writer.join();
    o
}

/// `lines` as a stream, one line break after each.
fn stream(lines: &[String]) -> Vec<u8> {
    (lines.join("\n") + "\n").into_bytes()
}

fn is_char_device(path: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::metadata(path).is_ok_and(|m| m.file_type().is_char_device())
}

/// Issue 22 (r01, r03): a device as --log is written in place and never read back or
/// removed, after an early error (no time column) as after a full device.
#[test]
fn a_device_as_the_log_is_written_in_place_never_read_back_or_removed() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    if !common::device(&d.join("null"), 3) || !common::device(&d.join("full"), 7) {
        return;
    }
    let notime = "0.01 -0.02 1.0\n".repeat(50).into_bytes();
    let o = play(
        d,
        notime,
        &["--log", "null", "--out", "cal.json", "--force"],
    );
    let err = common::stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--rate HZ"), "{err}");
    assert!(is_char_device(&d.join("null")), "the device is still there");
    let start = Instant::now();
    let o = play(
        d,
        stream(&session(false).lines),
        &["--log", "full", "--out", "cal.json", "--force"],
    );
    let err = common::stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("cannot append to the log"), "{err}");
    assert!(start.elapsed() < Duration::from_secs(20));
    assert!(is_char_device(&d.join("full")));
    assert!(!d.join("cal.json").exists());
}

/// Issue 22 (r02): replaying a log into record with the same file as --log is refused, even
/// with --force, and the file keeps every byte.
#[test]
fn the_file_on_standard_input_is_never_the_log() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let bytes = stream(&session(false).lines);
    std::fs::write(d.join("imu.log"), &bytes).unwrap();
    let mut c = record(
        d,
        &["-", "--log", "imu.log", "--out", "cal.json", "--force"],
    );
    c.stdin(std::fs::File::open(d.join("imu.log")).unwrap());
    let o = wait(spawn(c), Duration::from_secs(20));
    let err = common::stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("is also the input standard input"), "{err}");
    assert_eq!(std::fs::read(d.join("imu.log")).unwrap(), bytes);
}

/// Issue 22 (r07): every option and output is checked before the first reading, and a port
/// that cannot be opened leaves no log to block the retry.
#[test]
fn options_and_outputs_are_checked_before_the_first_reading() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let lines = session(false).lines;
    std::fs::write(d.join("e-gyro.svg"), "old").unwrap();
    let cases: [(&[&str], &str); 8] = [
        (
            &["--g", "9.6", "--out", "a.json"],
            "--g must be the local gravity",
        ),
        (
            &["--field-strength", "0", "--out", "f.json"],
            "--field-strength must be a positive number of µT",
        ),
        (&["--mag-unit", "", "--out", "g.json"], "--mag-unit"),
        (
            &["--model", "linear12", "--out", "b.json"],
            "linear12 needs known orientations",
        ),
        (
            &["--out", "nodir/c.json"],
            "cannot write into the folder nodir",
        ),
        (&["--out", "d.json", "--plot", "nodir/d.svg"], "nodir"),
        (&["--out", "x.log"], "are the same file"),
        (&["--out", "e.json"], "e-gyro.svg: already exists"),
    ];
    for (args, words) in cases {
        let o = play(d, stream(&lines), &[&["--log", "x.log"], args].concat());
        let err = common::stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(words), "{args:?}: {err}");
        assert!(!common::stdout(&o).contains("pose"), "{args:?}");
        assert!(!d.join("x.log").exists(), "{args:?}");
    }
    let gone = d.join("ttyNOPE").display().to_string();
    for _ in 0..2 {
        let o = common::accelcal(
            d,
            &[
                "record", "--port", &gone, "--log", "p.log", "--out", "p.json",
            ],
        );
        let err = common::stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(err.contains("cannot open the serial port"), "{err}");
        assert!(!d.join("p.log").exists());
    }
}

/// The session's lines without their time column (the first cell).
fn without_time(lines: &[String]) -> Vec<String> {
    lines
        .iter()
        .skip(1)
        .map(|l| {
            l.split_once(',')
                .map_or(l.clone(), |(_, rest)| rest.to_string())
        })
        .collect()
}

/// Runs a stream through a whole session: it must end in a calibration of 24 poses.
fn calibrates(d: &Path, input: Vec<u8>, args: &[&str]) -> String {
    for f in ["x.log", "x.json", "x.svg", "x-gyro.svg"] {
        let _ = std::fs::remove_file(d.join(f));
    }
    let o = play(
        d,
        input,
        &[&["--log", "x.log", "--out", "x.json"], args].concat(),
    );
    let screen = common::stdout(&o);
    assert!(
        o.status.success(),
        "{args:?}: {}\n{screen}",
        common::stderr(&o)
    );
    assert!(screen.contains("✓ pose 24/24"), "{screen}");
    assert!(screen.contains("calibration written to x.json"), "{screen}");
    screen
}

/// Issue 22 (r08 a–d): a boot banner before the readings, a header with the file reader's
/// aliases in another order, one timestamp with a lost decimal point and a device restart
/// each used to block the session; each now ends in a calibration.
#[test]
fn streams_that_used_to_block_the_session_now_calibrate() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let lines = session(false).lines;
    let mut banner: Vec<String> = [
        "Adafruit MPU6050 test!",
        "MPU6050 Found!",
        "Gyro range set to: +- 500 deg/s",
    ]
    .map(String::from)
    .to_vec();
    banner.extend(
        without_time(&lines)
            .into_iter()
            .map(|l| l.replace(',', " ")),
    );
    calibrates(d, stream(&banner), &["--rate", "100"]);
    let banner_readings = readings_in(&d.join("x.log"));
    // gyroX,…,accX: the gyroscope first, as `calibrate` reads such a file.
    let mut alias = vec!["gyroX,gyroY,gyroZ,accX,accY,accZ".to_string()];
    alias.extend(without_time(&lines).iter().map(|l| {
        let c: Vec<&str> = l.split(',').collect();
        if c.len() == 6 {
            [&c[3..], &c[..3]].concat().join(",")
        } else {
            l.clone()
        }
    }));
    calibrates(d, stream(&alias), &["--rate", "100"]);
    // The same readings in the log, the accelerometer first.
    assert_eq!(readings_in(&d.join("x.log")), banner_readings);
    let log = std::fs::read_to_string(d.join("x.log")).unwrap();
    let first = log.lines().find(|l| !l.starts_with('#')).unwrap();
    let sent: Vec<&str> = lines[1].split(',').collect();
    assert_eq!(first.split(' ').skip(1).collect::<Vec<_>>(), sent[1..]);
    let s = session(false);
    let mut glitch = lines.clone();
    let at = s.sample_line[1500];
    glitch[at] = glitch[at].replacen('.', "", 1);
    let screen = calibrates(d, stream(&glitch), &[]);
    assert!(screen.contains("breaks the sequence"), "{screen}");
    // The restart: from 60 s on, the device's clock starts again at 0.
    let reset: Vec<String> = lines
        .iter()
        .map(|l| match l.split_once(',') {
            Some((t, rest)) if t.parse::<f64>().is_ok_and(|t| t >= 60.0) => {
                format!("{:.2},{rest}", t.parse::<f64>().unwrap() - 60.0)
            }
            _ => l.clone(),
        })
        .collect();
    let screen = calibrates(d, stream(&reset), &[]);
    assert!(screen.contains("a restart"), "{screen}");
    let log = std::fs::read_to_string(d.join("x.log")).unwrap();
    let t: Vec<f64> = log
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split(' ').next().unwrap().parse().unwrap())
        .collect();
    assert!(
        t.windows(2).all(|w| w[1] > w[0]),
        "the log's times increase"
    );
}

/// Issue 22 (r08 e, f): a time column in milliseconds and a stuck sensor are diagnosed
/// instead of restarting the initial rest for ever; a header that names no accelerometer is
/// refused with a pointer to --columns instead of a guessed order.
#[test]
fn milliseconds_a_stuck_sensor_and_an_unknown_header_are_diagnosed() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let ms: Vec<String> = session(false)
        .lines
        .iter()
        .map(|l| match l.split_once(',') {
            Some((t, rest)) if t.parse::<f64>().is_ok() => {
                format!("{:.0},{rest}", t.parse::<f64>().unwrap() * 1000.0)
            }
            _ => l.clone(),
        })
        .collect();
    let o = play(d, stream(&ms), &["--log", "ms.log", "--out", "ms.json"]);
    let err = common::stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("milliseconds") && err.contains("--rate 100"),
        "{err}"
    );
    // The advice works: --rate replaces the stream's time column, with a note on the screen
    // and in the log, and the session calibrates (issue 20, item 5).
    let screen = calibrates(d, stream(&ms), &["--rate", "100"]);
    assert!(
        screen.contains("--rate 100 Hz replaces the stream's time column"),
        "{screen}"
    );
    let log = std::fs::read_to_string(d.join("x.log")).unwrap();
    assert!(log.contains("# --rate 100 Hz replaces"), "{log}");
    let t: Vec<f64> = log
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split(' ').next().unwrap().parse().unwrap())
        .collect();
    assert!((t[1] - t[0] - 0.01).abs() < 1e-12, "{:?}", &t[..2]);
    // --rate 0.01, the period, is refused up front naming it as one.
    let o = play(
        d,
        stream(&ms),
        &["--rate", "0.01", "--log", "p.log", "--out", "p.json"],
    );
    let err = common::stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--rate 100"), "{err}");
    assert!(!d.join("p.log").exists());
    let stuck: Vec<String> = (0..3000)
        .map(|i| format!("{:.2} 12 -7 4100", i as f64 / 100.0))
        .collect();
    let o = play(d, stream(&stuck), &["--log", "st.log", "--out", "st.json"]);
    let err = common::stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("the same reading (12, -7, 4100)"), "{err}");
    let mut unknown = vec!["u,v,w,x,y,z".to_string()];
    unknown.extend(without_time(&session(false).lines));
    let o = play(
        d,
        stream(&unknown),
        &["--rate", "100", "--log", "u.log", "--out", "u.json"],
    );
    let err = common::stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("not guessed") && err.contains("--columns"),
        "{err}"
    );
    assert!(
        !d.join("u.log").exists(),
        "a log without readings is not left behind"
    );
}

/// Issue 22 (r09): a line without end is cut at a few kB (the log stays small and the line
/// is counted as skipped), and CR-only line ends are line ends.
#[test]
fn long_lines_are_cut_and_a_carriage_return_ends_a_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = play(
        d,
        vec![b'1'; 20_000_000],
        &["--rate", "100", "--log", "a.log", "--out", "a.json"],
    );
    let err = common::stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    let log = std::fs::read_to_string(d.join("a.log")).unwrap();
    assert!(log.len() < 10_000, "{} bytes", log.len());
    assert_eq!(
        log.lines().filter(|l| l.starts_with("# skipped:")).count(),
        1
    );
    assert!(common::stdout(&o).contains("20000000 bytes long"));
    let cr = (session(false).lines.join("\r") + "\r").into_bytes();
    calibrates(d, cr, &[]);
}

/// Issue 22 (r16): SIGTERM and SIGHUP keep the log, say how to calibrate it and exit with
/// 128 + the signal; SIGINT during the final calibration ends the calibration, which leaves
/// no output behind.
#[test]
fn signals_keep_the_log_and_end_the_calibration() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut lines = session(false).lines;
    lines.truncate(1500);
    for (signal, code) in [("TERM", 143), ("HUP", 129)] {
        let log = format!("{signal}.log");
        let mut c = record(d, &["-", "--log", &log, "--out", "cal.json"]);
        c.stdin(Stdio::piped());
        let mut child = spawn(c);
        let mut stdin = child.stdin.take().unwrap();
        stdin.write_all(&stream(&lines)).unwrap();
        wait_for_readings(&d.join(&log), 1498);
        let ok = Command::new("kill")
            .args([&format!("-{signal}"), &child.id().to_string()])
            .status()
            .unwrap();
        assert!(ok.success());
        let o = wait(child, Duration::from_secs(20));
        drop(stdin);
        let err = common::stderr(&o);
        assert_eq!(o.status.code(), Some(code), "{err}");
        assert!(
            err.contains(&format!("interrupted by SIG{signal}")),
            "{err}"
        );
        assert!(err.contains(&format!("accelcal calibrate {log}")), "{err}");
        assert!(!err.contains("no output written"), "{err}");
        assert_eq!(readings_in(&d.join(&log)), 1498);
    }
    // A half-hour initial rest makes a log whose calibration takes long enough to interrupt.
    let lines = session_with(false, 1800.0).lines;
    let mut c = record(
        d,
        &["-", "--json-events", "--log", "c.log", "--out", "c.json"],
    );
    c.stdin(Stdio::piped());
    let mut child = spawn(c);
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || {
        let _ = stdin.write_all(&stream(&lines));
        stdin
    });
    let mut out = std::io::BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    while std::io::BufRead::read_line(&mut out, &mut line).unwrap() > 0 {
        if line.contains("\"done\"") {
            break;
        }
        line.clear();
    }
    assert!(line.contains("\"done\""), "the session got to its end");
    // SAFETY: signalling the child this test spawned and has not waited for yet.
    assert_eq!(
        unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) },
        0
    );
    let o = wait(child, Duration::from_secs(60));
    drop(writer.join());
    let err = common::stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(err.contains("during the calibration"), "{err}");
    std::thread::sleep(Duration::from_secs(1));
    let mut left: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('c') || n.contains("accelcal-tmp"))
        .collect();
    left.sort();
    assert_eq!(left, ["c.log"], "only the log is left");
}

/// Issue 21 item 7: a piped session that ends with enough distinct poses for --model auto is
/// calibrated, and the message says which directions would improve it.
#[test]
fn a_session_that_ends_with_enough_poses_is_calibrated() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let s = session(false);
    let mut lines = s.lines;
    lines.truncate(s.sample_line[s.interval_start[17]]);
    let o = play(d, stream(&lines), &["--log", "s.log", "--out", "cal.json"]);
    let screen = common::stdout(&o);
    assert!(o.status.success(), "{}\n{screen}", common::stderr(&o));
    let poses = screen.matches("✓ pose").count();
    assert!((9..24).contains(&poses), "{poses} poses\n{screen}");
    assert!(screen.contains("enough for --model auto"), "{screen}");
    assert!(screen.contains("would improve it"), "{screen}");
    let cal: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("cal.json")).unwrap()).unwrap();
    let kx = cal["coefficients"]["Kx"].as_f64().unwrap();
    let sigma = cal["std"]["Kx"].as_f64().unwrap();
    assert!(
        (kx - truth().0[0]).abs() <= 3.0 * sigma,
        "Kx {kx} ± {sigma}"
    );
}

/// Issue 22 (r20): control characters from the device are shown escaped, a stream cut in the
/// middle of a line does not log that line as a reading, and a closed standard output does
/// not end the session.
#[test]
fn device_text_is_escaped_a_cut_line_is_skipped_and_a_closed_stdout_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let s = session(false);
    let mut esc = s.lines.clone();
    esc.insert(300, "0.5,\u{1b}]0;pwned\u{7}\u{1b}[2J,2,3,4,5,6".into());
    esc.truncate(400);
    let o = play(d, stream(&esc), &["--log", "a.log", "--out", "a.json"]);
    let screen = common::stdout(&o);
    assert!(
        !screen.contains('\u{1b}') && !screen.contains('\u{7}'),
        "{screen:?}"
    );
    assert!(screen.contains("\\u{1b}]0;pwned\\u{7}"), "{screen}");
    let mut cut = s.lines.clone();
    cut.truncate(3000);
    let mut input = stream(&cut);
    input.extend_from_slice(b"30.00,150.596931,48.673200,42");
    let o = play(d, input, &["--log", "b.log", "--out", "b.json"]);
    assert_eq!(o.status.code(), Some(1), "{}", common::stderr(&o));
    let log = std::fs::read_to_string(d.join("b.log")).unwrap();
    assert_eq!(
        log.lines().last().unwrap(),
        "# skipped: 30.00,150.596931,48.673200,42"
    );
    // Standard output closed from the start: the session records and calibrates all the same.
    let mut c = record(d, &["-", "--log", "c.log", "--out", "c.json"]);
    c.stdin(Stdio::piped());
    let mut child = spawn(c);
    drop(child.stdout.take());
    let mut stdin = child.stdin.take().unwrap();
    let all = stream(&s.lines);
    let writer = std::thread::spawn(move || {
        let _ = stdin.write_all(&all);
    });
    let o = wait(child, Duration::from_secs(60));
    let _ = writer.join();
    let err = common::stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("standard output failed"), "{err}");
    assert!(readings_in(&d.join("c.log")) > s.sample_line.len() * 9 / 10);
    assert!(d.join("c.json").exists());
}

/// The tests' magnetometer in µT (issue 24; `simulate_log::mems_mag`), 0.3 µT of noise.
fn mag_truth() -> MagTruth {
    accelcal::simulate_log::mems_mag(0.3)
}

/// The calibration file `x.json` that [`calibrates`] wrote in `d`.
fn written(d: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(d.join("x.json")).unwrap()).unwrap()
}

/// Asserts that the `magnetometer` object `m` holds the hard iron of `truth` within 5σ.
fn hard_iron_within_5_sigma(m: &serde_json::Value, truth: &MagTruth) {
    for k in 0..3 {
        let b = m["offset"][k].as_f64().unwrap();
        let s = m["std"]["offset"][k].as_f64().unwrap();
        assert!(
            (b - truth.model.offset[k]).abs() < 5.0 * s,
            "b[{k}] {b} vs {} (1σ {s})",
            truth.model.offset[k]
        );
    }
}

/// A stream with mx, my, mz: record logs them, shows the field's coverage of the sphere after
/// each pose, its calibration writes the magnetometer object with the simulated hard iron
/// within 5σ, the log read again by `calibrate` gives
/// the same file, and --no-mag leaves the magnetometer out.
#[test]
fn a_stream_with_a_magnetometer_calibrates_it() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let truth = mag_truth();
    let lines = session_of(false, 8.0, Some(&truth)).lines;
    let mag_args = [
        "--unit",
        "count",
        "--mag-unit",
        "uT",
        "--field-strength",
        "50",
    ];
    let screen = calibrates(d, stream(&lines), &mag_args);
    // The field's coverage after every pose: none after the initial rest (the field has not
    // turned), all 14 directions by the last pose.
    let field: Vec<&str> = screen.lines().filter(|l| l.contains("field  ")).collect();
    assert_eq!(field.len(), 24, "{screen}");
    assert!(field[0].contains("0/14 directions passed"), "{}", field[0]);
    assert!(field[1].contains("/14 directions passed"), "{}", field[1]);
    assert!(
        field[23].contains("passed all 14 directions"),
        "{}",
        field[23]
    );
    let log = std::fs::read_to_string(d.join("x.log")).unwrap();
    let first = log.lines().find(|l| !l.starts_with('#')).unwrap();
    assert_eq!(first.split_whitespace().count(), 10, "{first}");
    let cal = written(d);
    let m = &cal["magnetometer"];
    assert_eq!(m["unit"], "uT", "{cal}");
    assert_eq!(m["field_unit"], "uT");
    hard_iron_within_5_sigma(m, &truth);
    let dip = m["fit"]["dip_deg"].as_f64().unwrap();
    assert!((dip - 62.0).abs() < 0.5, "dip {dip}");
    calibrates_again(d, "x.log", "x.json", &mag_args);

    let screen = calibrates(d, stream(&lines), &["--unit", "count", "--no-mag"]);
    // Nor is the field's coverage shown: it is not calibrated.
    assert!(!screen.contains("field  "), "{screen}");
    let cal = written(d);
    assert!(cal.get("magnetometer").is_none(), "{cal}");
    assert!(cal.get("gyroscope").is_some(), "{cal}");
}

/// MotionCal `Raw:` lines whose magnetometer sends 0,0,0 for its first 30 lines (not ready
/// yet): those are left out and the magnetometer is calibrated from the rest, its hard iron
/// within 5σ; a stream whose magnetometer fields are 0,0,0 throughout (a board without one)
/// is calibrated without it, and says so.
#[test]
fn raw_lines_whose_magnetometer_starts_late_or_never() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let truth = mag_truth();
    let args = ["--rate", "100", "--unit", "count", "--mag-unit", "uT"];
    let lines = session_of(true, 8.0, Some(&truth)).lines;
    let screen = calibrates(d, stream(&lines), &args);
    assert!(screen.contains("field  "), "{screen}");
    let log = std::fs::read_to_string(d.join("x.log")).unwrap();
    let first = log.lines().find(|l| !l.starts_with('#')).unwrap();
    assert_eq!(first.split_whitespace().count(), 10, "{first}");
    let cal = written(d);
    let m = &cal["magnetometer"];
    hard_iron_within_5_sigma(m, &truth);
    calibrates_again(d, "x.log", "x.json", &args);
    let o = common::accelcal(
        d,
        &[&["calibrate", "x.log", "--out", "again2.json"][..], &args].concat(),
    );
    assert!(
        common::stderr(&o).contains("readings of exactly 0, 0, 0"),
        "{}",
        common::stderr(&o)
    );

    let lines = session_of(true, 8.0, None).lines;
    let screen = calibrates(d, stream(&lines), &args);
    assert!(!screen.contains("field  "), "{screen}");
    let o = common::accelcal(
        d,
        &[&["calibrate", "x.log", "--out", "none.json"][..], &args].concat(),
    );
    assert!(
        common::stderr(&o).contains("read 0, 0, 0 throughout"),
        "{}",
        common::stderr(&o)
    );
    let cal = written(d);
    assert!(cal.get("magnetometer").is_none(), "{cal}");
    assert!(cal.get("gyroscope").is_some(), "{cal}");
}

/// A magnetometer without a gyroscope (named with --columns): the log's 7 columns would be
/// read as a gyroscope by their width, so record names them to the pipeline and in the
/// command it prints to calibrate later.
#[test]
fn a_magnetometer_without_a_gyroscope_is_named_in_the_later_command() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let truth = mag_truth();
    let lines: Vec<String> = session_of(false, 8.0, Some(&truth))
        .lines
        .iter()
        .skip(1)
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            if cells.len() == 10 {
                [&cells[..4], &cells[7..]].concat().join(",")
            } else {
                l.clone()
            }
        })
        .collect();
    let columns = ["--columns", "t,ax,ay,az,mx,my,mz", "--unit", "count"];
    // The whole session: its own calibration reads the log's columns as a magnetometer.
    calibrates(
        d,
        stream(&lines),
        &[&columns[..], &["--mag-unit", "uT"]].concat(),
    );
    let cal = written(d);
    assert!(cal.get("gyroscope").is_none(), "{cal}");
    assert_eq!(cal["magnetometer"]["unit"], "uT", "{cal}");
    // Stopped early: the command to calibrate later names them; the JSON events say the
    // field's coverage after each pose.
    let o = play(
        d,
        stream(&lines[..3000]),
        &[
            &columns[..],
            &["--log", "m.log", "--out", "m.json", "--json-events"],
        ]
        .concat(),
    );
    assert_eq!(o.status.code(), Some(1), "{}", common::stderr(&o));
    let err = common::stderr(&o);
    assert!(err.contains("--columns t,ax,ay,az,mx,my,mz"), "{err}");
    let field: Vec<serde_json::Value> = common::stdout(&o)
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
        .filter(|e| e["event"] == "field")
        .collect();
    assert!(field.len() >= 2, "{field:?}");
    assert_eq!(
        (&field[0]["passed"], &field[0]["of"]),
        (&0.into(), &14.into())
    );
    assert_eq!(field[0]["missing"].as_array().unwrap().len(), 14);
    let log = std::fs::read_to_string(d.join("m.log")).unwrap();
    let first = log.lines().find(|l| !l.starts_with('#')).unwrap();
    assert_eq!(first.split_whitespace().count(), 7, "{first}");
}
