//! `accelcal record` end to end: a harness plays a simulated sensor with known coefficients
//! (the log simulator, driven through the poses a person following the guide would hold, with
//! a fidget during one hold, a repeated direction and garbage lines) into a pseudo-terminal,
//! as a USB serial sensor would stream; the calibration that comes out must recover the truth
//! within 3σ. Streams that stop mid-pose keep the log and say how to calibrate it later.
//! Everything runs on the stream's timestamps, so a session of minutes plays in a second.

use accelcal::coefficients::{COUNT, Coefficients, NAMES};
use accelcal::simulate_log::{LogSpec, simulate_log_with};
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
    let dirs = accelcal::live::guide::directions();
    let mut rng = accelcal::simulate::noise_rng(1515, 0);
    // (direction index, seconds held): +z is index 2 in the guide's order.
    let mut plan: Vec<(usize, f64)> = vec![(2, 8.0)];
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
    let sim = simulate_log_with(&truth(), &spec, &mut rng, |p, rng| {
        holding(&dirs[plan[p].0].1, 0.1, rng)
    });
    let t = sim.log.t.as_ref().unwrap();
    let gyro = sim.log.gyro.as_ref().unwrap();
    let mut lines = Vec::with_capacity(t.len() + 8);
    let mut sample_line = Vec::with_capacity(t.len());
    if !raw_lines {
        lines.push("t,ax,ay,az,wx,wy,wz".to_string());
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
                "Raw:{:.0},{:.0},{:.0},{:.0},{:.0},{:.0},0,0,0",
                a.x, a.y, a.z, w.x, w.y, w.z
            );
        } else {
            let _ = write!(
                l,
                "{:.2},{:.2},{:.2},{:.2},{:.4},{:.4},{:.4}",
                t[j], a.x, a.y, a.z, w.x, w.y, w.z
            );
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
    let _guard = SPAWN.lock().unwrap_or_else(|e| e.into_inner());
    let o = common::accelcal(
        d,
        &[
            "calibrate",
            "session.log",
            "--init-static",
            "5",
            "--unit",
            "count",
            "--out",
            "again.json",
        ],
    );
    assert!(o.status.success(), "{}", common::stderr(&o));
    assert_eq!(
        std::fs::read_to_string(d.join("again.json")).unwrap(),
        std::fs::read_to_string(d.join("cal.json")).unwrap()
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

/// Ctrl-C while the sensor is streaming: the log keeps every line and the message says how
/// to calibrate it later (exit 1).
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
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("interrupted after"), "{err}");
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
