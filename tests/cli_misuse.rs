//! Every misuse reproduced in issue 11, now a clear error or the right result: no panic, no
//! abort, no output lost, replaced or left half-done. Device cases use a device node or FIFO
//! this test makes in its own folder, never the machine's.

use std::fs;
use std::io::Read;
use std::os::unix::fs::FileTypeExt;
use std::os::unix::process::ExitStatusExt;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{accelcal, stderr, stdout};

/// A folder with the standard 24 simulated positions `p.csv` and their LM calibration `c.json`.
fn setup() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = accelcal(d, &["simulate", "--out", "p.csv"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = accelcal(d, &["calibrate", "p.csv", "--out", "c.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    dir
}

/// Asserts a usage or input error (exit 2) whose message contains every one of `words`.
fn refused(o: &Output, words: &[&str]) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    for w in words {
        assert!(e.contains(w), "'{w}' not in: {e}");
    }
}

/// The names in folder `d`, sorted.
fn names(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Runs a child to its end, killing it (and failing) after `limit`.
fn wait_within(mut child: std::process::Child, limit: Duration) -> Output {
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            child.kill().unwrap();
            panic!("still running after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn spawn(d: &Path, args: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_accelcal"))
        .current_dir(d)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn mkfifo(path: &Path) {
    let ok = Command::new("mkfifo").arg(path).status().unwrap().success();
    assert!(ok, "mkfifo {}", path.display());
}

/// A character device node like /dev/null (1,3) or /dev/full (1,7) at `path`, when this test
/// may make one (root); None otherwise.
fn device(path: &Path, minor: u32) -> Option<()> {
    let ok = Command::new("mknod")
        .arg(path)
        .args(["c", "1", &minor.to_string()])
        .stderr(Stdio::null())
        .status()
        .ok()?
        .success();
    if !ok {
        eprintln!("not root: the device-node cases are skipped");
    }
    ok.then_some(())
}

#[test]
fn huge_run_and_position_counts_are_bounded_not_aborts() {
    let dir = setup();
    let d = dir.path();
    for runs in ["1000000000", "18446744073709551615", "0"] {
        for method in ["nafsa", "nafsa-joint"] {
            let o = accelcal(
                d,
                &[
                    "calibrate",
                    "p.csv",
                    "--method",
                    method,
                    "--runs",
                    runs,
                    "--out",
                    "s.json",
                ],
            );
            refused(&o, &["--runs must be between 1 and 10000"]);
        }
        let o = accelcal(d, &["reproduce", "--runs", runs, "--out", "r"]);
        refused(&o, &["--runs must be between 2"]);
    }
    for m in ["18446744073709551615", "3000000"] {
        let o = accelcal(
            d,
            &[
                "simulate",
                "--schedule",
                &format!("random:{m}"),
                "--out",
                "q.csv",
            ],
        );
        refused(&o, &["random:M", "from 1 to 100000"]);
    }
    assert!(!d.join("s.json").exists() && !d.join("q.csv").exists() && !d.join("r").exists());
}

#[test]
fn a_closed_stdout_ends_quietly() {
    let dir = setup();
    let d = dir.path();
    for args in [
        &["verify", "c.json", "--simulate"][..],
        &["export", "c.json", "--to", "imutk"][..],
        &["calibrate", "p.csv", "--out", "-", "--force"][..],
    ] {
        let mut child = spawn(d, args);
        drop(child.stdout.take()); // `| true`: the reader is gone
        let o = wait_within(child, Duration::from_secs(30));
        let e = stderr(&o);
        assert!(
            !e.contains("panicked") && !e.contains("accelcal: error"),
            "{args:?}: {e}"
        );
        // Either it finished before noticing, or SIGPIPE ended it, as for any Unix tool.
        assert!(
            o.status.success() || o.status.signal() == Some(libc::SIGPIPE),
            "{args:?}: {:?}",
            o.status
        );
    }
}

#[test]
fn a_full_disk_is_an_error_naming_the_file_and_leaves_no_output() {
    let dir = setup();
    let d = dir.path();
    if device(&d.join("full"), 7).is_none() {
        return;
    }
    // Printing the summary into a full disk (`> /dev/full`).
    let o = Command::new(env!("CARGO_BIN_EXE_accelcal"))
        .current_dir(d)
        .args(["calibrate", "p.csv", "--out", "new.json"])
        .stdout(
            fs::OpenOptions::new()
                .write(true)
                .open(d.join("full"))
                .unwrap(),
        )
        .output()
        .unwrap();
    refused(&o, &["standard output", "No space left on device"]);
    assert!(
        !d.join("new.json").exists(),
        "a failed command leaves no output"
    );
    // The calibration itself into the full device: written in place, so the error shows.
    let o = accelcal(d, &["calibrate", "p.csv", "--out", "full", "--force"]);
    refused(&o, &["full", "No space left on device"]);
    assert!(
        fs::metadata(d.join("full"))
            .unwrap()
            .file_type()
            .is_char_device()
    );
}

#[test]
fn devices_and_fifos_are_written_in_place_never_replaced() {
    let dir = setup();
    let d = dir.path();
    if device(&d.join("null"), 3).is_some() {
        let o = accelcal(d, &["calibrate", "p.csv", "--out", "null", "--force"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let o = accelcal(d, &["simulate", "--out", "null"]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(
            fs::metadata(d.join("null"))
                .unwrap()
                .file_type()
                .is_char_device()
        );
    }
    let fifo = d.join("fifo");
    mkfifo(&fifo);
    let reader = std::thread::spawn({
        let fifo = fifo.clone();
        move || {
            let mut text = String::new();
            fs::File::open(fifo)
                .unwrap()
                .read_to_string(&mut text)
                .unwrap();
            text
        }
    });
    let o = accelcal(d, &["calibrate", "p.csv", "--out", "fifo"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = reader.join().unwrap();
    assert_eq!(text, fs::read_to_string(d.join("c.json")).unwrap());
    assert!(fs::metadata(&fifo).unwrap().file_type().is_fifo());
}

#[test]
fn dash_is_standard_output() {
    let dir = setup();
    let d = dir.path();
    let o = accelcal(d, &["calibrate", "p.csv", "--out", "-"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o), fs::read_to_string(d.join("c.json")).unwrap());
    assert!(!d.join("-").exists());
    let o = accelcal(d, &["simulate", "--out", "-"]);
    assert_eq!(stdout(&o), fs::read_to_string(d.join("p.csv")).unwrap());
    let o = accelcal(d, &["calibrate", "p.csv", "--out", "-", "--json"]);
    refused(&o, &["drop --json"]);
}

#[test]
fn two_runs_started_together_never_both_write_one_file() {
    let dir = setup();
    let d = dir.path();
    for round in 0..8 {
        let out = format!("race{round}.json");
        let args = ["calibrate", "p.csv", "--method", "turntable", "--out", &out];
        let (a, b) = (spawn(d, &args), spawn(d, &args));
        let (a, b) = (
            wait_within(a, Duration::from_secs(30)),
            wait_within(b, Duration::from_secs(30)),
        );
        let wins = [&a, &b].iter().filter(|o| o.status.success()).count();
        assert_eq!(wins, 1, "round {round}: {} / {}", stderr(&a), stderr(&b));
        let loser = if a.status.success() { &b } else { &a };
        refused(loser, &[&out, "already exists"]);
    }
    assert!(
        !names(d).iter().any(|n| n.starts_with('.')),
        "{:?}",
        names(d)
    );
}

#[test]
fn every_output_is_checked_before_work_and_a_failure_leaves_none() {
    let dir = setup();
    let d = dir.path();
    fs::write(d.join("log.txt"), "0 0 0 1\n").unwrap();
    let log_with = |out: &str, plot: &str| {
        let args = [
            "calibrate",
            "log.txt",
            "--rate",
            "100",
            "--out",
            out,
            "--plot",
            plot,
        ];
        accelcal(d, &args)
    };
    // --out and --plot the same file.
    refused(&log_with("x.json", "x.json"), &["the same file"]);
    assert!(!d.join("x.json").exists());
    // A missing folder for one output: the other is not written either.
    refused(&log_with("nodir/x.json", "p.svg"), &["nodir"]);
    assert!(!d.join("p.svg").exists());
    // An output that is an input, even with --force.
    let before = fs::read(d.join("p.csv")).unwrap();
    let o = accelcal(d, &["calibrate", "p.csv", "--out", "p.csv", "--force"]);
    refused(&o, &["is also the input"]);
    let o = accelcal(
        d,
        &["apply", "c.json", "p.csv", "--out", "c.json", "--force"],
    );
    refused(&o, &["is also the input"]);
    let o = accelcal(
        d,
        &[
            "export", "c.json", "--to", "kalibr", "--out", "c.json", "--force",
        ],
    );
    refused(&o, &["is also the input"]);
    assert_eq!(fs::read(d.join("p.csv")).unwrap(), before);
    assert!(
        fs::read_to_string(d.join("c.json"))
            .unwrap()
            .contains("accelcal-calibration")
    );
    // An existing report is refused before the experiment (which takes many seconds).
    fs::create_dir(d.join("r")).unwrap();
    fs::write(d.join("r/results.json"), "{}").unwrap();
    let start = Instant::now();
    let o = accelcal(d, &["reproduce", "--out", "r", "--runs", "2"]);
    refused(&o, &["results.json", "already exists"]);
    assert!(
        start.elapsed() < Duration::from_secs(5),
        "{:?}",
        start.elapsed()
    );
    assert_eq!(names(&d.join("r")), ["results.json"]);
    // apply refuses its output before reading the input: a FIFO no one writes would block.
    mkfifo(&d.join("endless"));
    let o = wait_within(
        spawn(d, &["apply", "c.json", "endless", "--out", "p.csv"]),
        Duration::from_secs(10),
    );
    refused(&o, &["p.csv", "already exists"]);
    assert!(
        !names(d).iter().any(|n| n.starts_with('.')),
        "{:?}",
        names(d)
    );
}

#[test]
fn an_interrupted_run_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let child = spawn(d, &["reproduce", "--out", "deep/report", "--runs", "2"]);
    std::thread::sleep(Duration::from_millis(1500));
    let pid = child.id().to_string();
    assert!(
        Command::new("kill")
            .args(["-TERM", &pid])
            .status()
            .unwrap()
            .success()
    );
    let o = wait_within(child, Duration::from_secs(10));
    assert_eq!(o.status.code(), Some(128 + libc::SIGTERM), "{}", stderr(&o));
    assert!(stderr(&o).contains("interrupted"), "{}", stderr(&o));
    assert!(
        names(d).is_empty(),
        "the folders it made are gone too: {:?}",
        names(d)
    );
}

#[test]
fn simulate_never_writes_a_non_finite_value() {
    let dir = setup();
    let d = dir.path();
    let o = accelcal(d, &["simulate", "--noise", "1e308", "--out", "q.csv"]);
    refused(&o, &["--noise must be between 0 and 1"]);
    let cal: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(d.join("c.json")).unwrap()).unwrap();
    for (field, value, words) in [
        ("Kx", 0.0, "coefficients.Kx"),
        ("Kz", 9.8e300, "coefficients.Kz"),
        ("K2y", 1e200, "coefficients.K2y"),
        ("A0x", -1e100, "coefficients.A0x"),
    ] {
        let mut bad = cal.clone();
        bad["coefficients"][field] = serde_json::json!(value);
        fs::write(d.join("t.json"), bad.to_string()).unwrap();
        let o = accelcal(
            d,
            &["simulate", "--truth", "t.json", "--out", "q.csv", "--force"],
        );
        refused(&o, &["t.json", words]);
    }
    assert!(!d.join("q.csv").exists());
}

#[test]
fn every_command_validates_calibration_files_alike() {
    let dir = setup();
    let d = dir.path();
    let cal: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(d.join("c.json")).unwrap()).unwrap();
    let cases: [(&str, serde_json::Value, &str); 4] = [
        ("Kx", serde_json::json!(0.0), "coefficients.Kx"),
        ("Ky", serde_json::json!(1e-300), "coefficients.Ky"),
        ("Kz", serde_json::json!(9.8e300), "coefficients.Kz"),
        ("g_local", serde_json::json!(1e308), "g_local"),
    ];
    for (field, value, words) in cases {
        let mut bad = cal.clone();
        if field == "g_local" {
            bad["g_local"] = value;
        } else {
            bad["coefficients"][field] = value;
        }
        fs::write(
            d.join("bad.json"),
            serde_json::to_string_pretty(&bad).unwrap(),
        )
        .unwrap();
        for args in [
            &["apply", "bad.json", "p.csv", "--out", "a.csv"][..],
            &["verify", "bad.json", "--simulate"][..],
            &["navigate", "--cal", "bad.json", "--hours", "0.01"][..],
            &["export", "bad.json", "--to", "imutk"][..],
            &["export", "bad.json", "--to", "kalibr"][..],
        ] {
            let o = accelcal(d, args);
            refused(&o, &["bad.json", &format!("field '{words}'")]);
            assert!(stdout(&o).is_empty(), "{args:?}");
        }
    }
    assert!(!d.join("a.csv").exists());
    // A key given twice is refused, not silently resolved to the last.
    let text = fs::read_to_string(d.join("c.json")).unwrap().replacen(
        "\"Ky\":",
        "\"Kx\": 700.0,\n    \"Ky\":",
        1,
    );
    fs::write(d.join("dup.json"), text).unwrap();
    let o = accelcal(d, &["apply", "dup.json", "p.csv", "--out", "a.csv"]);
    refused(&o, &["dup.json:", "'coefficients.Kx' is given twice"]);
}

#[test]
fn options_that_do_not_apply_and_out_of_range_values_are_errors() {
    let dir = setup();
    let d = dir.path();
    for extra in [&["--runs", "5"][..], &["--seed", "3"][..]] {
        for method in ["lm", "turntable"] {
            let mut args = vec!["calibrate", "p.csv", "--method", method, "--out", "o.json"];
            args.extend(extra);
            refused(&accelcal(d, &args), &["apply to the swarm methods"]);
        }
    }
    for g in ["0", "1", "1e308", "nan"] {
        let o = accelcal(d, &["calibrate", "p.csv", "--g", g, "--out", "o.json"]);
        refused(&o, &["--g must be the local gravity"]);
    }
    let o = accelcal(d, &["navigate", "--lon", "1e300"]);
    refused(&o, &["--lon must be between -180 and 180"]);
    let o = accelcal(d, &["navigate", "--lat", "95"]);
    refused(&o, &["--lat"]);
    // 3.6 s: the run ends between two whole-second records, and its final error counts.
    let o = accelcal(
        d,
        &[
            "navigate",
            "--hours",
            "0.001",
            "--accel-bias",
            "1e-3,0,0",
            "--json",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let (last, max) = (&v["final_error_nmi"], &v["max_error_nmi"]);
    assert!(max.as_f64().unwrap() >= last.as_f64().unwrap(), "{v}");
    assert!(last.as_f64().unwrap() > 0.0, "{v}");
    let o = accelcal(d, &["verify", "c.json", "--simulate", "--noise", "1e308"]);
    refused(&o, &["--noise must be between 0 and 1"]);
    assert!(!d.join("o.json").exists());
}
