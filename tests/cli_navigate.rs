//! `accelcal navigate` end to end: the JSON and the error series file, the gauge-fixed
//! calibration's two rows, and bad options (exit code 2 with a message naming the option, never a
//! panic). Runs are 2 h at 10 Hz so the file stays fast: the unit is at rest, so a 10 Hz
//! mechanization integrates the constant inputs as well as 100 Hz for these metre-level checks.

use accelcal::coefficients::{Coefficients, Model, TABLE2, TABLE3};
use accelcal::gauge::to_gauge12;
use accelcal::{Calibration, FitSummary};
use std::path::Path;

mod common;
use common::{accelcal, json, stderr, stdout};

fn num(v: &serde_json::Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing in {v}"))
}

/// Writes a calibration file with these coefficients and model, as `calibrate` would.
fn write_calibration(path: &Path, model: Model, coefficients: Coefficients) {
    write_calibration_with_std(path, model, coefficients, [None; 15]);
}

/// As [`write_calibration`], with these 1σ.
fn write_calibration_with_std(
    path: &Path,
    model: Model,
    coefficients: Coefficients,
    std: [Option<f64>; 15],
) {
    let cal = Calibration {
        model,
        g_local: 9.80655,
        output_unit: "pulse".into(),
        coefficients,
        std,
        fixed: model.fixed(),
        not_identifiable: Vec::new(),
        fit: FitSummary {
            method: "lm".into(),
            positions: 24,
            sigma: 0.0,
            residual_rms_g: 0.0,
            evaluations: 1,
            seed: None,
            runs: 1,
            stopped_by: Default::default(),
            accuracy: None,
        },
    };
    let text = serde_json::to_string_pretty(&accelcal::io::to_json(&cal)).unwrap();
    std::fs::write(path, text).unwrap();
}

#[test]
fn json_and_error_series_for_a_bias_alone() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let args = [
        "navigate",
        "--hours",
        "2",
        "--rate",
        "10",
        "--gyro-bias",
        "0,0,0",
        "--gyro-arw",
        "0",
        "--accel-bias",
        "1e-5,0,0",
        "--seed",
        "5",
        "--json",
        "--out",
        "e.csv",
    ];
    let o = accelcal(d, &args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("seed 5"), "{}", stderr(&o));
    let v = json(&o);
    assert_eq!(num(&v, "hours"), 2.0);
    assert_eq!(num(&v, "rate_hz"), 10.0);
    assert!(v.get("uncorrected_final_error_nmi").is_none());
    // Error theory (docs/navigation.md): a 1e-5 g bias alone gives a Schuler oscillation of peak
    // 2R∇/g = 127.6 m, the first maximum half a Schuler period (84.4/2 min) in. Foucault modulation
    // and the position dependence of R move both by a few %, hence 10 %.
    let max_m = num(&v, "max_error_nmi") * 1852.0;
    assert!((max_m / 127.6 - 1.0).abs() < 0.1, "{max_m} m");
    let t_max = num(&v, "max_error_time_s");
    assert!((t_max / (42.2 * 60.0) - 1.0).abs() < 0.1, "{t_max} s");

    let text = std::fs::read_to_string(d.join("e.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t_s,error_nmi"));
    let rows: Vec<(f64, f64)> = lines
        .map(|l| {
            let (t, e) = l.split_once(',').unwrap();
            (t.parse().unwrap(), e.parse().unwrap())
        })
        .collect();
    // Every second from 0 to 7200 s; the file repeats the JSON's numbers exactly.
    assert_eq!(rows.len(), 7201);
    assert_eq!(rows[0], (0.0, 0.0));
    assert!(rows.iter().enumerate().all(|(i, r)| r.0 == i as f64));
    assert_eq!(rows[7200].1, num(&v, "final_error_nmi"));
    let (t, m) = rows
        .iter()
        .copied()
        .fold((0.0, 0.0), |a, r| if r.1 > a.1 { r } else { a });
    assert_eq!((t, m), (t_max, num(&v, "max_error_nmi")));

    // The series is not overwritten without --force, and the refusal comes before the run.
    let o = accelcal(d, &args);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("already exists"), "{}", stderr(&o));
    let mut forced = args.to_vec();
    forced.push("--force");
    assert!(accelcal(d, &forced).status.success());
}

#[test]
fn gauge_fixed_calibration_reports_the_rotated_and_the_uncorrected_error() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // The truth's own gauge12 form: a perfect gauge-fixed calibration, wrong only by Q.
    let gauged = to_gauge12(&TABLE2).unwrap();
    write_calibration(&d.join("g.json"), Model::Gauge12, gauged.coefficients);
    let common = ["--hours", "2", "--rate", "10", "--seed", "3"];
    let with = |extra: &[&str]| {
        let mut a = vec!["navigate"];
        a.extend_from_slice(&common);
        a.extend_from_slice(extra);
        let o = accelcal(d, &a);
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
        json(&o)
    };

    // With the default (FOG) gyros, rotated back, the calibration is perfect but for K2 in the
    // rotated frame (≲ 1e-9 g, a Schuler amplitude of ~1 cm = 7e-6 nmi): the error of perfect
    // accelerometers with the same gyros and seed.
    let perfect = with(&["--json"]);
    let v = with(&["--cal", "g.json", "--truth", "paper", "--json"]);
    assert!((num(&v, "gauge_rotation_arcsec") - 146.521).abs() < 1e-3);
    let (c, p) = (num(&v, "final_error_nmi"), num(&perfect, "final_error_nmi"));
    assert!((c - p).abs() < 1e-5, "{c} vs {p}");
    assert!(num(&v, "uncorrected_final_error_nmi").is_finite());

    // With perfect gyros the uncorrected error is Q's alone: a level unit's calibrated gravity
    // is tilted by the horizontal part of Q's third column, a horizontal bias ∇ = tilt (g) whose
    // Schuler peak (at ~42 min, inside the 2 h) is 2R∇/g (docs/navigation.md); 1 % covers the
    // Foucault modulation over 2 h. Corrected, the error is numerical noise.
    let v = with(&[
        "--cal",
        "g.json",
        "--truth",
        "paper",
        "--json",
        "--gyro-bias",
        "0,0,0",
        "--gyro-arw",
        "0",
    ]);
    let q = gauged.rotation;
    let peak_nmi = 2.0 * sins::earth::SEMI_MAJOR_AXIS_M * q[(0, 2)].hypot(q[(1, 2)]) / 1852.0;
    let u_max = num(&v, "uncorrected_max_error_nmi");
    assert!(
        (u_max / peak_nmi - 1.0).abs() < 0.01,
        "{u_max} vs {peak_nmi}"
    );
    assert!(num(&v, "max_error_nmi") < 1e-6, "{v}");

    let o = accelcal(
        d,
        &[
            "navigate", "--cal", "g.json", "--truth", "paper", "--hours", "0.1", "--rate", "10",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("uncorrected"), "{text}");
    assert!(
        text.contains("accelerometer-to-gyro misalignment"),
        "{text}"
    );
}

#[test]
fn paper15_calibration_has_no_rotation() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_calibration(&d.join("t3.json"), Model::Paper15, TABLE3);
    let o = accelcal(
        d,
        &[
            "navigate", "--cal", "t3.json", "--truth", "paper", "--hours", "2", "--rate", "10",
            "--json",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    assert!(v.get("uncorrected_final_error_nmi").is_none());
    assert!(v.get("gauge_rotation_arcsec").is_none());
    assert!(num(&v, "final_error_nmi").is_finite());
}

#[test]
fn bad_options_exit_2_with_a_message() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (args, says) in [
        (vec!["--hours", "-1"], "--hours"),
        (vec!["--hours", "nan"], "--hours"),
        (vec!["--rate", "0"], "--rate"),
        (vec!["--lat", "95"], "latitude"),
        (vec!["--lon", "inf"], "--lon"),
        (vec!["--gyro-bias", "1,2"], "three comma-separated"),
        (vec!["--accel-bias", "1,x,3"], "'x'"),
        (vec!["--gyro-arw", "-0.1"], "--gyro-arw"),
        (vec!["--align", "fine"], "--align"),
        (vec!["--truth", "paper"], "--cal"),
        (vec!["--cal", "missing.json"], "missing.json"),
    ] {
        let mut a = vec!["navigate", "--hours", "0.01", "--rate", "10"];
        a.extend_from_slice(&args);
        let o = accelcal(d, &a);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn a_users_calibration_is_its_own_truth_and_its_uncertainty_is_propagated() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // Ideal accelerometers whose only uncertainty is a 1e-5 g bias on x (north): each draw is
    // a north bias error δ, whose Schuler error at half a period (42.2 min) is 2Rδ/g·g = 2Rδ.
    let mut std = [None; 15];
    std[3] = Some(1e-5);
    write_calibration_with_std(
        &d.join("u.json"),
        Model::Gauge12,
        Coefficients::ideal(1.0),
        std,
    );
    let half_schuler_h = "0.7035";
    let run = |seed: &str| {
        // Perfect gyros, so that only the drawn bias moves the position.
        let mut args = vec!["navigate", "--cal", "u.json", "--hours", half_schuler_h];
        args.extend(["--rate", "10", "--draws", "40", "--seed", seed, "--json"]);
        args.extend(["--gyro-bias", "0,0,0", "--gyro-arw", "0"]);
        let o = accelcal(d, &args);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(
            stderr(&o).contains(&format!("seed {seed}")),
            "{}",
            stderr(&o)
        );
        json(&o)
    };
    let v = run("4");
    // The calibration itself is perfect here: no error.
    assert!(num(&v, "reference_final_error_nmi") * 1852.0 < 0.01);
    let added = &v["added_final_error_m"];
    let values: Vec<f64> = added["values"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(values.len(), 40);
    // |z| = added / (2R·1e-5): half-normal, median 0.674; over 40 draws the sample median has
    // a standard error of about 0.11, and 4σ draws do not occur in 40.
    let z: Vec<f64> = values
        .iter()
        .map(|m| m / (2.0 * sins::earth::SEMI_MAJOR_AXIS_M * 1e-5))
        .collect();
    let median = num(added, "median") / (2.0 * sins::earth::SEMI_MAJOR_AXIS_M * 1e-5);
    assert!((0.4..1.0).contains(&median), "median |z| {median}");
    assert!(z.iter().all(|&z| z < 4.0), "{z:?}");
    assert!(num(added, "p95") >= num(added, "median"));
    assert_eq!(v["perturbed"], serde_json::json!(["A0x"]));
    // A seed fixes the draws; another seed draws others.
    assert_eq!(run("4")["added_final_error_m"], v["added_final_error_m"]);
    assert_ne!(run("5")["added_final_error_m"], v["added_final_error_m"]);
}

#[test]
fn a_noise_file_sets_the_gyro_random_walk_as_the_option_would() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let log = accelcal::noise::simulate::static_log_text(100.0, 3000, 3);
    std::fs::write(d.join("still.txt"), log).unwrap();
    let args = [
        "noise",
        "still.txt",
        "--unit",
        "m/s^2",
        "--gyro-unit",
        "rad/s",
        "--out",
        "imu.yaml",
    ];
    let noise = accelcal(d, &args);
    assert!(noise.status.success(), "{}", stderr(&noise));
    let yaml = std::fs::read_to_string(d.join("imu.yaml")).unwrap();
    let density: f64 = yaml
        .lines()
        .find_map(|l| l.strip_prefix("gyroscope_noise_density:"))
        .and_then(|v| v.split('#').next())
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    // rad/s/√Hz is rad/√s; one √s is 1/60 of a √h.
    let arw = density.to_degrees() * 60.0;
    let run = |extra: &[&str]| {
        let mut a = vec!["navigate", "--hours", "2", "--rate", "10", "--json"];
        a.extend_from_slice(extra);
        let o = accelcal(d, &a);
        assert!(o.status.success(), "{}", stderr(&o));
        (json(&o), stderr(&o))
    };
    let (from_file, said) = run(&["--noise", "imu.yaml"]);
    let arw_text = format!("{arw:e}");
    let (given, _) = run(&["--gyro-arw", &arw_text]);
    assert!(
        said.contains("gyro angle random walk from imu.yaml"),
        "{said}"
    );
    for key in ["final_error_nmi", "max_error_nmi"] {
        let (a, b) = (num(&from_file, key), num(&given, key));
        assert!((a / b - 1.0).abs() < 1e-9, "{key}: {a} vs {b}");
    }
    // A MEMS gyroscope's random walk is far from the default FOG's 0.001 °/√h.
    let (fog, _) = run(&[]);
    assert!(num(&from_file, "final_error_nmi") > 10.0 * num(&fog, "final_error_nmi"));
    // The option and the file are one or the other; a file without the key, or with a bad
    // value, is named.
    let both = accelcal(d, &["navigate", "--noise", "imu.yaml", "--gyro-arw", "0.1"]);
    assert_eq!(both.status.code(), Some(2));
    std::fs::write(
        d.join("bad.yaml"),
        "update_rate: 100\ngyroscope_noise_density: -1\n",
    )
    .unwrap();
    let bad = accelcal(d, &["navigate", "--noise", "bad.yaml", "--hours", "0.1"]);
    assert_eq!(bad.status.code(), Some(2), "{}", stderr(&bad));
    assert!(stderr(&bad).contains("bad.yaml:2"), "{}", stderr(&bad));
    std::fs::write(d.join("none.yaml"), "update_rate: 100\n").unwrap();
    let none = accelcal(d, &["navigate", "--noise", "none.yaml", "--hours", "0.1"]);
    assert_eq!(none.status.code(), Some(2), "{}", stderr(&none));
    assert!(
        stderr(&none).contains("none.yaml: no gyroscope_noise_density"),
        "{}",
        stderr(&none)
    );
}
