//! The command line end to end: simulate → calibrate → apply, and bad input (exit code 2 with
//! a message naming the file, line and column; never a panic).

use std::path::Path;

mod common;
use common::{accelcal, json, stderr};

#[test]
fn simulate_calibrate_apply_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = accelcal(d, &["simulate", "--noise", "0", "--out", "p.csv"]);
    assert!(o.status.success(), "{}", stderr(&o));
    // Known orientations default to the turntable (issue 10): ask for the gravity-norm fit.
    let o = accelcal(
        d,
        &[
            "calibrate",
            "p.csv",
            "--method",
            "lm",
            "--out",
            "c.json",
            "--json",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let cal = json(&o);
    assert_eq!(cal["format"], "accelcal-calibration");
    assert_eq!(cal["model"], "gauge12");
    assert_eq!(cal["fit"]["positions"], 24);
    // The gauge-mapped Table 2 Kx (reference_values.toml), noise-free: 1e-9 relative.
    let kx = cal["coefficients"]["Kx"].as_f64().unwrap();
    assert!((kx / 701.8875719860443 - 1.0).abs() < 1e-9, "{kx}");
    assert_eq!(
        std::fs::read_to_string(d.join("c.json")).unwrap(),
        String::from_utf8_lossy(&o.stdout)
    );

    let o = accelcal(d, &["apply", "c.json", "p.csv", "--out", "a.csv"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(d.join("a.csv")).unwrap();
    let mut lines = text.lines();
    // The calibrated columns first, then the positions file's others passed through.
    assert!(lines.next().unwrap().starts_with("ax,ay,az,"));
    for line in lines {
        // Every number is the shortest decimal that reads back to it.
        for cell in line.split(',') {
            assert_eq!(cell, cell.parse::<f64>().unwrap().to_string(), "{line}");
        }
        let v: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        let norm = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        // A noise-free gauge12 calibration gives local gravity to rounding.
        assert!((norm - 9.80655).abs() < 1e-8, "{line}");
    }
}

#[test]
fn turntable_and_paper15_through_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    assert!(
        accelcal(d, &["simulate", "--out", "p.csv", "--seed", "3"])
            .status
            .success()
    );
    let o = accelcal(
        d,
        &[
            "calibrate",
            "p.csv",
            "--method",
            "turntable",
            "--model",
            "paper15",
            "--out",
            "t.json",
            "--json",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(json(&o)["model"], "paper15");
    let o = accelcal(
        d,
        &[
            "calibrate",
            "p.csv",
            "--method",
            "lm",
            "--model",
            "paper15",
            "--out",
            "p.json",
            "--json",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("unobservable"), "{}", stderr(&o));
    let not_id: Vec<String> = serde_json::from_value(json(&o)["not_identifiable"].clone()).unwrap();
    for name in ["Exz", "Exy", "Eyz", "Eyx", "Ezy", "Ezx"] {
        assert!(not_id.iter().any(|n| n == name), "{name} in {not_id:?}");
    }
}

fn expect_bad_input(d: &Path, file: &str, content: &str, needle: &str) {
    std::fs::write(d.join(file), content).unwrap();
    let o = accelcal(d, &["calibrate", file, "--out", "c.json"]);
    assert_eq!(o.status.code(), Some(2), "{file}: {}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains(needle), "{file}: expected '{needle}' in: {e}");
    assert!(!e.contains("panicked"), "{e}");
    assert!(!d.join("c.json").exists());
}

#[test]
fn bad_input_is_a_clear_error_with_exit_code_2() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    expect_bad_input(d, "empty.csv", "", "empty.csv: the file is empty");
    expect_bad_input(d, "missing.csv", "ax,ay\n1,2\n", "missing az");
    expect_bad_input(
        d,
        "text.csv",
        "ax,ay,az\n1,2,3\n4,five,6\n",
        "text.csv:3: column 'ay': 'five' is not a number",
    );
    expect_bad_input(
        d,
        "nan.csv",
        "ax,ay,az\n1,2,3\n4,5,NaN\n",
        "nan.csv:3: column 'az'",
    );
    expect_bad_input(
        d,
        "inf.csv",
        "ax,ay,az\ninf,2,3\n",
        "inf.csv:2: column 'ax'",
    );
    let rows = |m: usize| -> String {
        std::iter::once("ax,ay,az\n".to_string())
            .chain((0..m).map(|j| format!("{},{},{}\n", j % 2, (j % 3) as f64 - 1.0, 1 - j % 2)))
            .collect()
    };
    // 13 rows in 6 distinct orientations: gauge12 asked for, but a named model needs p + 1
    // distinct ones.
    std::fs::write(d.join("few.csv"), rows(13)).unwrap();
    let o = accelcal(
        d,
        &[
            "calibrate",
            "few.csv",
            "--model",
            "gauge12",
            "--out",
            "c.json",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("6 distinct orientations (of 13 positions) are too few for gauge12"),
        "{}",
        stderr(&o)
    );
    // m < p: the rank error names what the data cannot fix.
    std::fs::write(d.join("fewer.csv"), rows(10)).unwrap();
    let o = accelcal(
        d,
        &[
            "calibrate",
            "fewer.csv",
            "--model",
            "gauge12",
            "--out",
            "c.json",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("cannot determine"), "{}", stderr(&o));
    // --model auto counts distinct orientations: 10 rows hold 6.
    let o = accelcal(d, &["calibrate", "fewer.csv", "--out", "c.json"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("6 distinct orientations among the 10 positions are too few"),
        "{}",
        stderr(&o)
    );
    let same: String = std::iter::once("ax,ay,az\n".to_string())
        .chain((0..30).map(|j| {
            if j % 2 == 0 {
                "0,0,700\n".to_string()
            } else {
                format!("700,{},0\n", j % 3)
            }
        }))
        .collect();
    // Two orientations repeated 15 times (within 3 mg) are two, however many rows.
    std::fs::write(d.join("same.csv"), &same).unwrap();
    let o = accelcal(d, &["calibrate", "same.csv", "--out", "c.json"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("2 distinct orientations among the 30 positions are too few"),
        "{}",
        stderr(&o)
    );
    let o = accelcal(d, &["calibrate", "nowhere.csv", "--out", "c.json"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("nowhere.csv"));
}

#[test]
fn outputs_are_never_overwritten_without_force() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("p.csv"), "precious").unwrap();
    let o = accelcal(d, &["simulate", "--out", "p.csv"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("already exists"));
    assert_eq!(
        std::fs::read_to_string(d.join("p.csv")).unwrap(),
        "precious"
    );
    assert!(
        accelcal(d, &["simulate", "--out", "p.csv", "--force"])
            .status
            .success()
    );
    assert!(
        std::fs::read_to_string(d.join("p.csv"))
            .unwrap()
            .starts_with("ax,ay,az")
    );
}

#[test]
fn usage_errors_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let o = accelcal(
        dir.path(),
        &["simulate", "--schedule", "random:x", "--out", "p.csv"],
    );
    assert_eq!(o.status.code(), Some(2));
    let o = accelcal(dir.path(), &["simulate", "--noise", "-1", "--out", "p.csv"]);
    assert_eq!(o.status.code(), Some(2));
    let o = accelcal(
        dir.path(),
        &[
            "calibrate",
            "p.csv",
            "--model",
            "gauge13",
            "--out",
            "c.json",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn verify_prints_the_24_position_table_as_json() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    assert!(
        accelcal(d, &["simulate", "--noise", "0", "--out", "p.csv"])
            .status
            .success()
    );
    assert!(
        accelcal(
            d,
            &[
                "calibrate",
                "p.csv",
                "--method",
                "turntable",
                "--model",
                "paper15",
                "--out",
                "t.json"
            ]
        )
        .status
        .success()
    );
    let o = accelcal(d, &["verify", "t.json", "--data", "p.csv", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    assert_eq!(v["positions"].as_array().unwrap().len(), 24);
    // Noise-free data calibrated by the turntable method verify to rounding.
    for axis in 0..3 {
        assert!(v["std_mg"][axis].as_f64().unwrap().abs() < 1e-9);
    }
    // Fresh noisy data: the 1e-5 g noise alone gives ≈ 0.01 mg per axis.
    let o = accelcal(
        d,
        &["verify", "t.json", "--simulate", "--seed", "4", "--json"],
    );
    let v = json(&o);
    for axis in 0..3 {
        let s = v["std_mg"][axis].as_f64().unwrap();
        assert!((0.006..0.016).contains(&s), "{s}");
    }
    std::fs::write(d.join("blind.csv"), "ax,ay,az\n1,2,3\n4,5,6\n").unwrap();
    let o = accelcal(d, &["verify", "t.json", "--data", "blind.csv"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("known orientation"), "{}", stderr(&o));
}

#[test]
fn swarm_methods_record_seed_runs_and_stops() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    assert!(
        accelcal(d, &["simulate", "--out", "p.csv"])
            .status
            .success()
    );
    let o = accelcal(
        d,
        &[
            "calibrate",
            "p.csv",
            "--method",
            "nafsa",
            "--runs",
            "3",
            "--seed",
            "9",
            "--out",
            "n.json",
            "--json",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let cal = json(&o);
    assert_eq!(cal["model"], "paper15");
    assert_eq!(
        (cal["fit"]["seed"].as_u64(), cal["fit"]["runs"].as_u64()),
        (Some(9), Some(3))
    );
    let stops: u64 = cal["fit"]["stopped_by"]
        .as_object()
        .unwrap()
        .values()
        .map(|v| v.as_u64().unwrap())
        .sum();
    assert_eq!(stops, 3);
    assert!(cal["fit"]["evaluations"].as_u64().unwrap() > 3 * 1000);
    // The same seed gives the same calibration.
    let again = accelcal(
        d,
        &[
            "calibrate",
            "p.csv",
            "--method",
            "nafsa",
            "--runs",
            "3",
            "--seed",
            "9",
            "--out",
            "n2.json",
            "--json",
        ],
    );
    assert_eq!(json(&again)["coefficients"], cal["coefficients"]);

    let o = accelcal(
        d,
        &[
            "calibrate",
            "p.csv",
            "--method",
            "nafsa-joint",
            "--out",
            "j.json",
            "--json",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let joint = json(&o);
    assert_eq!(joint["model"], "gauge12");
    // One joint run on the standard case lands within a few CRLB of the gauge12 truth
    // (reference_values.toml): Kx's CRLB is 0.0029 pulse/g.
    let kx = joint["coefficients"]["Kx"].as_f64().unwrap();
    assert!((kx - 701.8875719860443).abs() < 5.0 * 0.0029, "{kx}");
    let o = accelcal(
        d,
        &[
            "calibrate",
            "p.csv",
            "--method",
            "nafsa",
            "--model",
            "gauge12",
            "--out",
            "x.json",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn simulate_and_export_speak_json() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = accelcal(
        d,
        &[
            "simulate",
            "--schedule",
            "random:30",
            "--seed",
            "2",
            "--out",
            "p.csv",
            "--json",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    assert_eq!(
        (v["positions"].as_u64(), v["seed"].as_u64()),
        (Some(30), Some(2))
    );
    assert_eq!(v["schedule"], "random:30");
    assert_eq!(
        std::fs::read_to_string(d.join("p.csv"))
            .unwrap()
            .lines()
            .count(),
        31
    );
    assert!(
        accelcal(
            d,
            &["calibrate", "p.csv", "--method", "lm", "--out", "c.json"]
        )
        .status
        .success()
    );
    let o = accelcal(d, &["export", "c.json", "--to", "imutk", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    assert_eq!(v["to"], "imutk");
    // T (3 rows), blank, K (3 rows), blank, b (3 rows); K2 ≠ 0 in gauge12 is dropped with a warning.
    let text = v["text"].as_str().unwrap();
    assert_eq!(text.lines().filter(|l| !l.trim().is_empty()).count(), 9);
    assert_eq!(text.lines().nth(3), Some(""));
    assert!(!v["warnings"].as_array().unwrap().is_empty());
}
