//! `accelcal reproduce` (issue 4's "must show"): computed, reproducible, and honest.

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
    let results = reproduce(tmp.path(), &[]);
    assert_eq!(results["runs"], 100);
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
    // LM is efficient: over 100 runs an RMS scatters by ≈ 7 %, so [0.75, 1.3] is > 3σ.
    for (name, r) in &lm {
        assert!((0.75..=1.3).contains(r), "LM {name}: {r}");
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
