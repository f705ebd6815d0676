//! `results.json`: every number of the report except wall times (those go to `timing.json`),
//! so that the same seed gives the same bytes.

use super::experiment::{Experiment, MethodRuns};
use accelcal::coefficients::{COUNT, NAMES};
use serde_json::{Map, Value, json};

/// name → value for the coefficients `indices`.
pub fn keyed(values: &[f64; COUNT], indices: &[usize]) -> Value {
    let mut m = Map::new();
    for &k in indices {
        m.insert(NAMES[k].to_string(), json!(values[k]));
    }
    Value::Object(m)
}

fn method_entry(m: &MethodRuns) -> Value {
    let spread = m.spread();
    json!({
        "frame": m.frame.name(),
        "truth": keyed(&m.truth.0, &m.compared),
        "mean": keyed(&spread.mean.0, &m.compared),
        "std": keyed(&spread.std, &m.compared),
        "relative_error": keyed(&m.relative_error(), &m.compared),
        "rms_error": keyed(&m.rms_error(), &m.compared),
        "evaluations_per_run": m.evaluations_per_run(),
        "stopped_by": m.stopped_by,
    })
}

/// RMS error over CRLB per compared coefficient.
pub fn rms_over_crlb(e: &Experiment, m: &MethodRuns) -> [f64; COUNT] {
    let rms = m.rms_error();
    std::array::from_fn(|k| e.crlb_gauge12[k].map_or(f64::NAN, |c| rms[k] / c))
}

/// The method runs of `setup`/`method`.
pub fn find<'a>(e: &'a Experiment, setup: &str, method: &str) -> &'a MethodRuns {
    e.setups
        .iter()
        .find(|s| s.key == setup)
        .and_then(|s| s.methods.iter().find(|m| m.method == method))
        .expect("the experiment runs every setup and method the report names")
}

/// The whole results document.
pub fn results_json(e: &Experiment) -> Value {
    let mut table3 = Map::new();
    let mut cost = Map::new();
    for s in &e.setups {
        let mut methods = Map::new();
        for m in &s.methods {
            methods.insert(m.method.clone(), method_entry(m));
            cost.insert(
                format!("{}/{}", s.key, m.method),
                json!({
                    "evaluations_total": m.evaluations.iter().sum::<u64>(),
                    "evaluations_per_run": m.evaluations_per_run(),
                }),
            );
        }
        table3.insert(s.key.to_string(), Value::Object(methods));
    }
    let g12: Vec<usize> = accelcal::Model::Gauge12.free().to_vec();
    let mut rms = Map::new();
    for (key, method) in [
        ("honest_nafsa", "nafsa"),
        ("honest_lm", "lm"),
        ("honest_nafsa_joint", "nafsa-joint"),
    ] {
        rms.insert(
            key.to_string(),
            keyed(&rms_over_crlb(e, find(e, "honest", method)), &g12),
        );
    }
    let crlb: [f64; COUNT] = e.crlb_gauge12.map(|c| c.unwrap_or(f64::NAN));
    let crlb15: [f64; COUNT] = e.crlb_paper15.map(|c| c.unwrap_or(f64::NAN));
    let figure5: Map<String, Value> = e
        .figure5
        .iter()
        .map(|t| {
            (
                t.method.to_string(),
                json!({
                    "iteration": t.rows.iter().map(|r| r.0).collect::<Vec<_>>(),
                    "best_sigma": t.rows.iter().map(|r| r.1).collect::<Vec<_>>(),
                    "mean_sigma": t.rows.iter().map(|r| r.2).collect::<Vec<_>>(),
                    "evaluations": t.rows.iter().map(|r| r.3).collect::<Vec<_>>(),
                    "reinit": t.reinit,
                }),
            )
        })
        .collect();
    let v3 = |x: &nalgebra::Vector3<f64>| json!([x.x, x.y, x.z]);
    let table7: Map<String, Value> = e
        .verified
        .iter()
        .map(|v| {
            (
                v.method.clone(),
                json!({
                    "mean_mg": v3(&v.verification.stats.mean_mg),
                    "std_mg": v3(&v.verification.stats.std_mg),
                    "aligned": v.verification.aligned,
                    "rotation_arcsec": v.verification.rotation_arcsec,
                    "error_mg": v.verification.positions.iter().map(|p| v3(&p.error_mg)).collect::<Vec<_>>(),
                }),
            )
        })
        .collect();
    let all: Vec<usize> = (0..COUNT).collect();
    let table8: Map<String, Value> = e
        .navigated
        .iter()
        .map(|n| {
            (
                n.method.clone(),
                json!({
                    "final_error_nmi": n.final_error_nmi,
                    "max_error_nmi": n.max_error.0,
                    "max_error_time_s": n.max_error.1,
                    "uncorrected_final_error_nmi": n.uncorrected_final_nmi,
                }),
            )
        })
        .collect();
    json!({
        "seed": e.settings.seed,
        "runs": e.settings.runs,
        "noise_g": e.settings.noise_g,
        "schedule": "paper24",
        "g_local": super::experiment::G_LOCAL,
        "table3": table3,
        "rms_over_crlb": rms,
        "crlb": {
            "gauge12": keyed(&crlb, &g12),
            "paper15": keyed(&crlb15, &all),
            "paper15_singular_value_ratio": e.paper15_ratio,
        },
        "gauge12_truth": keyed(&e.gauge_truth.0, &g12),
        "gauge_rotation_arcsec": e.gauge_rotation_arcsec,
        "figure5": figure5,
        "cost": cost,
        "table7": table7,
        "table8": table8,
        "navigation_settings": e.navigation_settings,
        "paper_pair_verification": {
            "mean_mg": v3(&e.paper_pair.stats.mean_mg),
            "std_mg": v3(&e.paper_pair.stats.std_mg),
        },
    })
}
