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
                    "evaluations_min": m.evaluations.iter().min(),
                    "evaluations_max": m.evaluations.iter().max(),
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
                    "stops_at": t.stops_at,
                    "levels_off_at": t.levels_off_at(),
                    "level_sigma": t.best_at(t.levels_off_at()),
                    "best_sigma_last": t.rows.last().map(|r| r.1),
                    "mean_over_best_last": t.rows.last().map(|r| r.2 / r.1),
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
                    "gauge_fixed": v.gauge_fixed,
                    "rotation_arcsec": v.verification.rotation_arcsec,
                    "rotation_removed": {
                        "mean_mg": v3(&v.verification.rotation_removed.mean_mg),
                        "std_mg": v3(&v.verification.rotation_removed.std_mg),
                    },
                    "error_mg": v.verification.positions.iter().map(|p| v3(&p.error_mg)).collect::<Vec<_>>(),
                }),
            )
        })
        .collect();
    let all: Vec<usize> = (0..COUNT).collect();
    let perfect = e.navigated.iter().find(|n| n.method == "perfect");
    let table8: Map<String, Value> = e
        .navigated
        .iter()
        .map(|n| {
            let diff = perfect.map(|p| super::figures::difference_m(n, p));
            (
                n.method.clone(),
                json!({
                    "final_error_nmi": n.final_error_nmi,
                    "max_error_nmi": n.max_error.0,
                    "max_error_time_s": n.max_error.1,
                    "max_error_time_h": n.max_error.1 / 3600.0,
                    "uncorrected_final_error_nmi": n.uncorrected_final_nmi,
                    "difference_from_perfect_max_m": diff.as_ref().map(|d| d.iter().map(|p| p.1).fold(0.0, f64::max)),
                    "difference_from_perfect_final_m": diff.as_ref().and_then(|d| d.last().map(|p| p.1)),
                }),
            )
        })
        .collect();
    let largest_difference_m = table8
        .values()
        .filter_map(|v| v["difference_from_perfect_max_m"].as_f64())
        .fold(0.0, f64::max);
    let t = &e.navigation_theory;
    let paper_table8: Map<String, Value> = super::paper::TABLE8
        .iter()
        .map(|(m, v)| (m.to_string(), json!(v)))
        .collect();
    let paper8 = super::paper::TABLE8.iter().map(|p| p.1);
    let paper8_spread =
        paper8.clone().fold(f64::NEG_INFINITY, f64::max) - paper8.fold(f64::INFINITY, f64::min);
    let honest_nafsa = find(e, "honest", "nafsa");
    let nafsa_spread = honest_nafsa.spread();
    let ratio_to_crlb = |values: &[f64; COUNT]| -> [f64; COUNT] {
        std::array::from_fn(|k| e.crlb_gauge12[k].map_or(f64::NAN, |c| values[k] / c))
    };
    let truth_abs: [f64; COUNT] = honest_nafsa.truth.0.map(f64::abs);
    let k2_ratio = |bounds: &[Option<f64>; COUNT], truth: &[f64; COUNT]| -> Vec<f64> {
        (12..15)
            .map(|k| bounds[k].unwrap_or(f64::NAN) / truth[k].abs())
            .collect()
    };
    let min_max = |v: &[f64]| {
        json!([
            v.iter().copied().fold(f64::INFINITY, f64::min),
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        ])
    };
    let misalignment_crlb15: Vec<f64> = (6..12).filter_map(|k| e.crlb_paper15[k]).collect();
    let four = accelcal::strategy::four_phase::FourPhaseConfig::default();
    let joint = accelcal::strategy::joint::JointConfig::default();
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
        "table8_largest_difference_from_perfect_m": largest_difference_m,
        "navigation_settings": e.navigation_settings,
        "navigation_theory": {
            "latitude_deg": t.latitude_deg,
            "heading_deg": t.heading_deg,
            "gyro_bias_ned_deg_h": t.gyro_bias_ned_deg_h,
            "polar_drift_deg_h": t.polar_drift_deg_h,
            "perpendicular_drift_deg_h": t.perpendicular_drift_deg_h,
            "polar_secular_nmi": t.polar_secular_nmi,
            "polar_secular_per_0_01_deg_h_nmi": t.polar_secular_per_0_01_nmi,
            "schuler_period_min": t.schuler_period_min,
            "earth_rate_period_h": t.earth_period_h,
            "hours": t.hours,
            "rate_hz": t.rate_hz,
            "longitude_deg": t.longitude_deg,
            "gyro_bias_body_deg_h": t.gyro_bias_body_deg_h,
            "gyro_arw_deg_sqrt_h": t.gyro_arw_deg_sqrt_h,
        },
        "honest_nafsa_below_bound": {
            "std_over_crlb": keyed(&ratio_to_crlb(&nafsa_spread.std), &g12),
            "truth_over_crlb": keyed(&ratio_to_crlb(&truth_abs), &g12),
        },
        "identifiability": {
            "k2_crlb_over_value_gauge12": min_max(&k2_ratio(&e.crlb_gauge12, &e.gauge_truth.0)),
            "k2_crlb_over_value_paper15": min_max(&k2_ratio(&e.crlb_paper15, &accelcal::coefficients::TABLE2.0)),
            "paper15_misalignment_crlb_rad": min_max(&misalignment_crlb15),
        },
        "positions": accelcal::schedule::paper24().len(),
        "noise_floor_mg": e.settings.noise_g * 1e3,
        "four_phase_settings": {
            "fish": four.fish,
            "g_max": four.g_max,
            "max_rounds": four.max_rounds,
            "patience": four.patience,
        },
        "nafsa_joint_settings": {
            "fish": joint.fish,
            "visual": joint.visual,
            "sigma_ref": joint.sigma_ref,
            "cf": [joint.cf.0, joint.cf.1],
            "g_max": joint.g_max,
            "try_number": joint.try_number,
        },
        "paper": {
            "table8": paper_table8,
            "table8_spread_nmi": paper8_spread,
            "figure5_safsa_plateau": super::paper::FIGURE5_SAFSA_PLATEAU,
        },
        "paper_pair_verification": {
            "mean_mg": v3(&e.paper_pair.stats.mean_mg),
            "std_mg": v3(&e.paper_pair.stats.std_mg),
        },
    })
}
