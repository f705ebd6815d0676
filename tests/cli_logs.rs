//! The command line on raw logs (issue 7): calibrate, plot, verbose, apply, export, and the
//! bad-input cases, as a user runs them.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_accelcal");

fn data(rel: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/data/")).join(rel)
}

fn run(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .output()
        .expect("the accelcal binary runs")
}

fn text(o: &[u8]) -> String {
    String::from_utf8_lossy(o).into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn mpu9150_log_calibrates_plots_applies_and_exports() {
    let dir = tempfile::tempdir().unwrap();
    let cal = dir.path().join("cal.json");
    let svg = dir.path().join("intervals.svg");
    let log = data("mpu9150/imu0.log");
    let o = run(&[
        "calibrate",
        s(&log),
        "--rate",
        "100",
        "--unit",
        "m/s^2",
        "--g",
        "9.81",
        "--out",
        s(&cal),
        "--plot",
        s(&svg),
        "--verbose",
        "--json",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["model"], "gauge9");
    assert_eq!(v["output_unit"], "m/s^2");
    let m = v["fit"]["positions"].as_u64().unwrap();
    assert!((20..=24).contains(&m), "{m}");
    // --verbose: one line per interval (they start with the interval's number).
    let stderr = text(&o.stderr);
    let lines = stderr
        .lines()
        .filter(|l| l.contains("samples  mean"))
        .count();
    assert_eq!(lines as u64, m, "{stderr}");
    // 1 + S_x = Kx / 9.81 ≈ 1.0036 (the published 0.363 %).
    let kx = v["coefficients"]["Kx"].as_f64().unwrap();
    assert!((kx / 9.81 - 1.00363).abs() < 5e-4, "{kx}");
    assert!(v["std"]["Kx"].as_f64().unwrap() > 0.0);
    let plot = std::fs::read_to_string(&svg).unwrap();
    assert!(plot.starts_with("<svg") && plot.contains("calibrated"));

    // apply: calibrated m/s², with t from --rate.
    let out = dir.path().join("a.csv");
    let o = run(&["apply", s(&cal), s(&log), "--rate", "100", "--out", s(&out)]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let applied = std::fs::read_to_string(&out).unwrap();
    // The log has a gyroscope, which the calibration now has too (issue 12): wx, wy, wz come
    // out calibrated, ω = E⁻¹·((raw − b) ⊘ K), within 1e-3 rad/s of raw − b for this gyroscope.
    assert!(applied.starts_with("t,ax,ay,az,wx,wy,wz\n0,"));
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&cal).unwrap()).unwrap();
    let first: Vec<f64> = applied
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    for (k, raw) in [0.03515, 0.00213, 0.04155].into_iter().enumerate() {
        let b = file["gyroscope"]["bias"][k].as_f64().unwrap();
        assert!((first[4 + k] - (raw - b)).abs() < 1e-3, "{first:?}");
    }
    assert_eq!(applied.lines().count(), 15969 + 1);

    // export: imu_tk's 21 numbers, Kalibr's YAML.
    let o = run(&["export", s(&cal), "--to", "imutk"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let numbers: Vec<f64> = text(&o.stdout)
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(numbers.len(), 21);
    assert!((numbers[9] - 9.81 / kx).abs() < 1e-12);
    let o = run(&["export", s(&cal), "--to", "kalibr"]);
    assert!(o.status.success());
    assert!(text(&o.stdout).contains("model: scale-misalignment"));

    // An existing output is not overwritten.
    let o = run(&[
        "calibrate",
        s(&log),
        "--rate",
        "100",
        "--unit",
        "m/s^2",
        "--out",
        s(&cal),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("already exists"));
}

#[test]
fn bad_logs_are_clear_errors_with_exit_code_2() {
    let dir = tempfile::tempdir().unwrap();
    let cal = dir.path().join("cal.json");
    // A NaN in the log.
    let nan = dir.path().join("nan.txt");
    std::fs::write(&nan, "0.00 0 0 9.8\n0.01 0 nan 9.8\n0.02 0 0 9.8\n").unwrap();
    let o = run(&["calibrate", s(&nan), "--out", s(&cal)]);
    assert_eq!(o.status.code(), Some(2));
    let e = text(&o.stderr);
    assert!(e.contains("nan.txt:2: column 'ay'"), "{e}");
    // A log without motion: one interval at every k.
    let still = dir.path().join("still.txt");
    let rows: String = (0..3000)
        .map(|j| {
            // Deterministic noise of a few mm/s² on every axis (a constant axis would look
            // stuck at full scale).
            let w = |p: usize| ((j * p) % 13) as f64 * 1e-3;
            format!(
                "{} {} {} {}\n",
                j as f64 / 100.0,
                0.01 + w(7919),
                w(104729),
                9.81 + w(1299709)
            )
        })
        .collect();
    std::fs::write(&still, rows).unwrap();
    let o = run(&["calibrate", s(&still), "--out", s(&cal)]);
    assert_eq!(o.status.code(), Some(2));
    let e = text(&o.stderr);
    assert!(
        e.contains("too few static intervals") && e.contains("k=2: 1"),
        "{e}"
    );
    assert!(!cal.exists());
    // No time column and no --rate.
    let o = run(&[
        "calibrate",
        s(&data("mpu9150/imu1.log")),
        "--format",
        "text",
        "--out",
        s(&cal),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("--rate"));
}

/// Writes the benchmark log of issue 7 (51 000 rows, 100 Hz, `t ax ay az`) to the path in
/// ACCELCAL_BENCH_LOG: `ACCELCAL_BENCH_LOG=/tmp/bench.txt cargo test --release --test
/// cli_logs -- --ignored write_benchmark_log`.
#[test]
#[ignore]
fn write_benchmark_log() {
    let path = std::env::var("ACCELCAL_BENCH_LOG").expect("ACCELCAL_BENCH_LOG");
    let text = accelcal::simulate_log::benchmark_log_text();
    assert_eq!(text.lines().count(), accelcal::simulate_log::BENCHMARK_ROWS);
    std::fs::write(path, text).unwrap();
}
