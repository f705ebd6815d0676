//! `accelcal reproduce` (issue 4's "must show"): computed, reproducible, and honest; and its
//! report (issue 14): prose free of internal names, every quoted number from results.json, the
//! paper's columns only beside the method the paper reports. Table 8 runs at 10 Hz
//! (`--nav-rate`) to keep the tests quick; nothing here depends on its absolute errors.

use accelcal::coefficients::{COUNT, NAMES, TABLE2};
use accelcal::schedule::paper24;
use accelcal::simulate::{STANDARD_NOISE_G, noise_rng, simulate_positions};
use accelcal::strategy::four_phase::{FourPhaseConfig, four_phase};
use serde_json::Value;
use std::path::Path;
use std::process::Command;

fn reproduce(dir: &Path, args: &[&str]) -> Value {
    reproduce_on(dir, args, None)
}

/// Runs reproduce, on `threads` rayon threads when given.
fn reproduce_on(dir: &Path, args: &[&str], threads: Option<&str>) -> Value {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_accelcal"));
    if let Some(t) = threads {
        cmd.env("RAYON_NUM_THREADS", t);
    }
    let o = cmd
        .arg("reproduce")
        .arg("--out")
        .arg(dir)
        .args(["--nav-rate", "10"])
        .args(args)
        .output()
        .expect("the binary runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "report.md",
        "results.json",
        "timing.json",
        "figure5_indicator.svg",
        "figure10_navigation.svg",
    ] {
        assert!(dir.join(f).exists(), "{f} missing");
    }
    serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap()).unwrap()
}

#[test]
fn same_seed_gives_byte_identical_results_on_any_thread_count_and_table3_is_computed() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let results = reproduce_on(&a, &["--runs", "3", "--seed", "5"], Some("2"));
    reproduce_on(&b, &["--runs", "3", "--seed", "5"], Some("1"));
    assert_eq!(
        std::fs::read(a.join("results.json")).unwrap(),
        std::fs::read(b.join("results.json")).unwrap()
    );
    assert_eq!(results["seed"], 5);
    assert_eq!(results["runs"], 3);

    // Recompute the paper setup's noisy NAFSA runs here: fresh noise per run (stream 2^32 + r)
    // and the optimizer stream r, start = Table 2, and average by hand.
    let mut sum = [0.0; COUNT];
    for r in 0..3 {
        let data = simulate_positions(&TABLE2, &paper24(), STANDARD_NOISE_G, &mut noise_rng(5, r));
        let run = four_phase(
            &data.readings(),
            &TABLE2,
            &FourPhaseConfig::default(),
            &mut afsa::run_rng(5, r),
        )
        .unwrap();
        for k in 0..COUNT {
            sum[k] += run.coefficients.0[k];
        }
    }
    let table = &results["table3"]["paper_noisy"]["nafsa"];
    for k in 0..COUNT {
        let ours = table["mean"][NAMES[k]].as_f64().unwrap();
        let want = sum[k] / 3.0;
        assert!(
            (ours - want).abs() <= 1e-12 * want.abs().max(1e-9),
            "{}: {ours} vs {want}",
            NAMES[k]
        );
        let rel = table["relative_error"][NAMES[k]].as_f64().unwrap();
        assert!((rel - ((want - TABLE2.0[k]) / TABLE2.0[k]).abs()).abs() <= 1e-9 * rel.max(1e-12));
    }
    let other = reproduce(
        &tmp.path().join("c"),
        &["--runs", "3", "--seed", "6", "--json"],
    );
    assert_ne!(other["table3"], results["table3"]);
}

#[test]
fn the_honest_setup_shows_what_the_numbers_are() {
    let tmp = tempfile::tempdir().unwrap();
    // 30 runs keep the test quick; an RMS over 30 runs scatters by about 13 %.
    let results = reproduce(tmp.path(), &["--runs", "30"]);
    assert_eq!(results["runs"], 30);
    let rms = &results["rms_over_crlb"];
    let ratios = |key: &str| -> Vec<(String, f64)> {
        rms[key]
            .as_object()
            .unwrap()
            .iter()
            .map(|(k, v)| (k.clone(), v.as_f64().unwrap()))
            .collect()
    };
    let nafsa = ratios("honest_nafsa");
    let lm = ratios("honest_lm");
    let joint = ratios("honest_nafsa_joint");
    assert_eq!(lm.len(), 12);
    // The paper-faithful NAFSA from a data-derived start stays well above the bound somewhere.
    assert!(nafsa.iter().any(|(_, r)| *r >= 2.0), "{nafsa:?}");
    // LM is efficient: over 30 runs an RMS scatters by ≈ 13 %, so [0.6, 1.4] is ≈ 3σ.
    for (name, r) in &lm {
        assert!((0.6..=1.4).contains(r), "LM {name}: {r}");
    }
    for ((name, j), (_, l)) in joint.iter().zip(&lm) {
        assert!(*j <= 1.25 * l, "nafsa-joint {name}: {j} vs LM {l}");
    }
    let table7 = results["table7"].as_object().unwrap();
    for m in ["conventional", "oafsa", "nafsa", "lm"] {
        assert!(table7.contains_key(m), "table7 lacks {m}");
    }
    let table8 = results["table8"].as_object().unwrap();
    for m in ["conventional", "oafsa", "nafsa", "lm"] {
        assert!(table8[m]["final_error_nmi"].as_f64().unwrap() > 0.0);
    }
}

/// The lines of `report` that are prose: not headings, tables, images or HTML.
fn prose(report: &str) -> Vec<&str> {
    report
        .lines()
        .map(str::trim)
        .filter(|l| {
            !l.is_empty()
                && !l.starts_with('#')
                && !l.starts_with('|')
                && !l.starts_with("![")
                && !l.starts_with('<')
        })
        .collect()
}

/// `line` without `code spans` and without references to the paper's tables and figures
/// ("Table 2", "Tables 5–7", "Figure 10"), whose numbers are names, not results.
fn strip_names(line: &str) -> String {
    let mut out = String::new();
    for (i, part) in line.split('`').enumerate() {
        if i % 2 == 0 {
            out.push_str(part);
        }
    }
    for word in ["Tables ", "Table ", "Figures ", "Figure "] {
        while let Some(at) = out.find(word) {
            let rest = &out[at + word.len()..];
            let end = rest
                .char_indices()
                .find(|(_, c)| !(c.is_ascii_digit() || *c == '–'))
                .map_or(rest.len(), |(i, _)| i);
            out = format!("{}§{}", &out[..at], &rest[end..]);
        }
    }
    out
}

/// Every number written in `text` as (value, half a unit of its last digit): digit runs not
/// glued to a letter, digit or underscore (so K2z, gauge12, 1σ are not numbers).
fn numbers(text: &str) -> Vec<(String, f64, f64)> {
    let c: Vec<char> = text.chars().collect();
    let glued = |ch: char| ch.is_alphanumeric() || ch == '_' || ch == '.';
    let mut out = Vec::new();
    let mut i = 0;
    while i < c.len() {
        if !c[i].is_ascii_digit() || (i > 0 && glued(c[i - 1])) {
            i += 1;
            continue;
        }
        let negative = i > 0 && (c[i - 1] == '-' || c[i - 1] == '−') && (i < 2 || !glued(c[i - 2]));
        let start = i;
        while i < c.len() && c[i].is_ascii_digit() {
            i += 1;
        }
        let mut places = 0i32;
        if i + 1 < c.len() && c[i] == '.' && c[i + 1].is_ascii_digit() {
            i += 1;
            while i < c.len() && c[i].is_ascii_digit() {
                i += 1;
                places += 1;
            }
        }
        let mut exponent = 0i32;
        if i + 1 < c.len() && c[i] == 'e' {
            let mut j = i + 1;
            if j < c.len() && (c[j] == '-' || c[j] == '+') {
                j += 1;
            }
            if j < c.len() && c[j].is_ascii_digit() {
                while j < c.len() && c[j].is_ascii_digit() {
                    j += 1;
                }
                exponent = c[i + 1..j].iter().collect::<String>().parse().unwrap();
                i = j;
            }
        }
        if i < c.len() && (c[i].is_alphabetic() || c[i] == '_') {
            // A name such as 24h or 2R.
            i += 1;
            continue;
        }
        let token: String = c[start..i].iter().collect();
        let value: f64 = token.parse().unwrap();
        let value = if negative { -value } else { value };
        out.push((token, value, 0.5 * 10f64.powi(exponent - places)));
    }
    out
}

/// Every number of `v`, except inside long arrays (per-iteration traces, per-position errors),
/// which would match almost anything.
fn json_numbers(v: &Value, out: &mut Vec<f64>) {
    match v {
        Value::Number(n) => out.push(n.as_f64().unwrap()),
        Value::Array(a) if a.len() <= 3 => a.iter().for_each(|x| json_numbers(x, out)),
        Value::Object(m) => m.values().for_each(|x| json_numbers(x, out)),
        _ => {}
    }
}

#[test]
fn the_report_quotes_results_json_and_shows_the_papers_columns_only_beside_its_method() {
    let tmp = tempfile::tempdir().unwrap();
    let results = reproduce(tmp.path(), &["--runs", "4", "--seed", "2"]);
    let report = std::fs::read_to_string(tmp.path().join("report.md")).unwrap();
    let prose = prose(&report);
    assert!(prose.len() > 20, "{report}");

    // No internal names, no raw JSON, no negative zero.
    for line in &prose {
        let text = strip_names(line);
        for bad in [
            "SPEC",
            "paper_noise_free",
            "paper_noisy",
            "MCS mode",
            "{",
            "}",
            "\":",
        ] {
            assert!(!text.contains(bad), "'{bad}' in prose: {line}");
        }
        for word in text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_')) {
            assert!(
                !(word.contains('_') && word.chars().any(|c| c.is_ascii_lowercase())),
                "snake_case name '{word}' in prose: {line}"
            );
        }
    }
    for cell in report.split(|c: char| c == '|' || c.is_whitespace()) {
        let zero = cell
            .strip_prefix('-')
            .is_some_and(|rest| rest.parse::<f64>() == Ok(0.0));
        assert!(!zero, "negative zero '{cell}' in the report");
    }

    // Every number of the prose is one of results.json, to the digits it is written with.
    let mut pool = Vec::new();
    json_numbers(&results, &mut pool);
    for line in &prose {
        for (token, value, half) in numbers(&strip_names(line)) {
            assert!(
                pool.iter()
                    .any(|v| (v - value).abs() <= half * (1.0 + 1e-9) + 1e-300),
                "'{token}' is in no field of results.json: {line}"
            );
        }
    }

    // The statements the issue found wrong, recomputed from results.json.
    let cost = &results["cost"]["honest/lm"];
    let lm = format!(
        "{:.2} evaluations per run on average ({}–{})",
        cost["evaluations_per_run"].as_f64().unwrap(),
        cost["evaluations_min"],
        cost["evaluations_max"]
    );
    assert!(report.contains(&lm), "{lm}");
    let safsa = &results["figure5"]["safsa"];
    let iterations = safsa["iteration"].as_array().unwrap();
    assert_eq!(
        iterations.len(),
        61,
        "Figure 5 runs Table 1's 60 iterations"
    );
    let stall = format!(
        "the rule stops it at iteration {}",
        safsa["stops_at"].as_u64().unwrap()
    );
    assert!(report.contains(&stall), "{stall}");
    let perfect = &results["table8"]["perfect"];
    let peak = format!(
        "peak of {:.4} nmi at {:.2} h",
        perfect["max_error_nmi"].as_f64().unwrap(),
        perfect["max_error_time_s"].as_f64().unwrap() / 3600.0
    );
    assert!(report.contains(&peak), "{peak}");
    assert!(!report.contains("10 nmi per day"));

    // The paper's Table 3 columns stand beside NAFSA (MCS-NAFSA) in the two paper setups only.
    let mut method = "";
    let mut beside = Vec::new();
    for line in report.lines() {
        if let Some(rest) = line.strip_prefix("**")
            && let Some(end) = rest.find("**")
        {
            method = &rest[..end];
        }
        if line.starts_with('|') && line.contains("paper: identified") {
            beside.push(method);
        }
    }
    assert_eq!(beside, ["nafsa", "nafsa"]);
    // Table 8: the paper's 24-hour errors only for the three calibrations it lists.
    let table8 = report
        .split("## Table 8")
        .nth(1)
        .and_then(|rest| rest.split("\n## ").next())
        .unwrap();
    let rows: Vec<Vec<&str>> = table8
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| calibration"))
        .map(|l| l.split('|').map(str::trim).collect())
        .collect();
    assert_eq!(rows.len(), 5);
    for r in rows {
        let published = ["conventional", "oafsa", "nafsa"].contains(&r[1]);
        assert_eq!(r[2] != "–", published, "{r:?}");
    }
}
