//! One pipeline behind every front end (issue 26): the same three logs — accelerometer only,
//! accelerometer + gyroscope, and one too short to calibrate — through the command and through
//! the library's `pipeline::calibrate`, from the file and from arrays in memory (as the Python
//! package passes them), give the same calibration file to the bit, the same warnings and the
//! same refusal. python/tests/test_accelcal.py runs the same logs through Python.

mod common;
use accelcal::io::log::{Log, LogFormat, read_log};
use accelcal::pipeline::{Options, Source, calibrate};
use accelcal::strategy::direct::Units;
use common::{IMU0, accelcal, stderr};
use std::path::{Path, PathBuf};

/// A case: the log file, its column names, and whether the command succeeds.
struct Case {
    file: PathBuf,
    columns: &'static str,
}

/// The first `lines` lines of imu0 (its text kept as is, so every number reads the same).
fn head_of_imu0(dir: &Path, name: &str, lines: usize) -> PathBuf {
    let text = std::fs::read_to_string(IMU0).unwrap();
    let head: String = text
        .lines()
        .take(lines)
        .map(|l| l.to_string() + "\n")
        .collect();
    let path = dir.join(name);
    std::fs::write(&path, head).unwrap();
    path
}

/// The three cases: 60 s of imu0's accelerometer alone (9 rests, so scale-bias and its
/// warning), the whole imu0 with its gyroscope, and 30 s of it (4 rests: refused).
fn cases(dir: &Path) -> Vec<Case> {
    vec![
        Case {
            file: head_of_imu0(dir, "acc.log", 6000),
            columns: "ax,ay,az,-,-,-",
        },
        Case {
            file: PathBuf::from(IMU0),
            columns: "ax,ay,az,wx,wy,wz",
        },
        Case {
            file: head_of_imu0(dir, "short.log", 3000),
            columns: "ax,ay,az,wx,wy,wz",
        },
    ]
}

fn options(source: Source, columns: &str) -> Options {
    Options {
        read: LogFormat {
            rate: Some(100.0),
            columns: columns.split(',').map(String::from).collect(),
            ..LogFormat::default()
        },
        units: Units {
            output_unit: "m/s^2".into(),
            g_local: 9.81,
        },
        ..Options::new(source)
    }
}

/// The log as arrays in memory, named as the Python package names them.
fn in_memory(case: &Case) -> Log {
    let mut log = read_log(
        &case.file,
        &options(Source::Files(vec![]), case.columns).read,
    )
    .unwrap();
    log.file = "<array>".into();
    log.timed = false;
    log
}

/// What one front end gave: the calibration file's text or the error, and the warnings.
#[derive(Debug, PartialEq)]
struct Ran {
    output: std::result::Result<String, String>,
    warnings: Vec<String>,
}

fn command(dir: &Path, case: &Case, n: usize) -> Ran {
    let out = dir.join(format!("cal{n}.json"));
    let o = accelcal(
        dir,
        &[
            "calibrate",
            case.file.to_str().unwrap(),
            "--rate",
            "100",
            "--columns",
            case.columns,
            "--unit",
            "m/s^2",
            "--g",
            "9.81",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    let err = stderr(&o);
    let output = if o.status.success() {
        Ok(std::fs::read_to_string(&out).unwrap())
    } else {
        assert_eq!(o.status.code(), Some(1), "{err}");
        let line = err.lines().find(|l| l.starts_with("accelcal: error: "));
        Err(line.unwrap()["accelcal: error: ".len()..].to_string())
    };
    // A message may take several lines: the warnings are the lines that start one.
    let warnings = err
        .lines()
        .filter_map(|l| l.strip_prefix("accelcal: warning: "))
        .map(String::from)
        .collect();
    Ran { output, warnings }
}

fn library(options: &Options) -> Ran {
    match calibrate(options) {
        Ok(o) => Ran {
            output: Ok(serde_json::to_string_pretty(&o.to_json()).unwrap() + "\n"),
            warnings: o.warnings().map(first_line).collect(),
        },
        Err(f) => Ran {
            output: Err(first_line(&f.error.to_string())),
            warnings: f.warnings().map(first_line).collect(),
        },
    }
}

fn first_line(text: &str) -> String {
    text.lines().next().unwrap_or("").to_string()
}

#[test]
fn command_library_and_arrays_agree_on_three_logs() {
    let dir = tempfile::tempdir().unwrap();
    let cases = cases(dir.path());
    let mut outputs = Vec::new();
    for (n, case) in cases.iter().enumerate() {
        let cmd = command(dir.path(), case, n);
        let lib = library(&options(
            Source::Files(vec![case.file.clone()]),
            case.columns,
        ));
        assert_eq!(cmd, lib, "{}", case.file.display());
        // From memory the numbers are the same; only the file's name in messages differs.
        let name = case.file.display().to_string();
        let arrays = library(&options(Source::Log(in_memory(case)), case.columns));
        let named = Ran {
            output: lib.output.clone().map_err(|e| e.replace(&name, "<array>")),
            warnings: lib
                .warnings
                .iter()
                .map(|w| w.replace(&name, "<array>"))
                .collect(),
        };
        assert_eq!(arrays, named, "{name}");
        outputs.push(cmd);
    }
    // The three cases are what they claim to be: an accelerometer-only calibration with the
    // scale-bias warning, one with a gyroscope, and a refusal.
    let json = |r: &Ran| -> serde_json::Value {
        serde_json::from_str(r.output.as_ref().unwrap()).unwrap()
    };
    let acc = json(&outputs[0]);
    assert_eq!(acc["model"], "scale-bias");
    assert!(acc.get("gyroscope").is_none());
    assert!(
        outputs[0].warnings.iter().any(|w| w.contains("scale-bias")),
        "{:?}",
        outputs[0].warnings
    );
    let both = json(&outputs[1]);
    assert_eq!(both["model"], "gauge9");
    assert_eq!(both["gyroscope"]["unit"], "rad/s");
    let refused = outputs[2].output.as_ref().unwrap_err();
    assert!(
        refused.contains("too few distinct orientations"),
        "{refused}"
    );
}
