//! The report's figures, one function each, named after what it shows.

use super::experiment::Experiment;
use super::results::find;
use crate::plot::{Chart, Mark, Series};
use accelcal::coefficients::{Category, NAMES};

/// Figures 1–4: each category's estimates over the MCS runs (paper setup, noisy, NAFSA), as
/// the relative deviation from the Table 2 truth.
pub fn category_estimates(e: &Experiment, category: Category) -> Chart {
    let runs = find(e, "paper_noisy", "nafsa");
    let series = category
        .indices()
        .map(|k| {
            let truth = runs.truth.0[k];
            Series::new(
                NAMES[k],
                runs.estimates
                    .iter()
                    .enumerate()
                    .map(|(r, c)| ((r + 1) as f64, (c.0[k] - truth) / truth.abs()))
                    .collect(),
                Mark::LinePoints,
            )
        })
        .collect();
    let name = match category {
        Category::Scale => "scale factors",
        Category::Bias => "biases",
        Category::Misalignment => "misalignments",
        Category::Quadratic => "quadratic coefficients",
    };
    Chart {
        title: format!("MCS-NAFSA {name}: (estimate − truth)/|truth| per run"),
        x_label: "Monte Carlo run".into(),
        y_label: "relative deviation".into(),
        series,
        log_y: false,
        markers: Vec::new(),
    }
}

/// Figure 5: the indicator σ against the iteration in the scale-factor phase.
pub fn indicator_by_iteration(e: &Experiment) -> Chart {
    let markers = e
        .figure5
        .iter()
        .flat_map(|t| t.reinit.iter().map(|&i| i as f64))
        .collect();
    Chart {
        title: "Indicator σ in the scale-factor phase (OAFSA re-initialization marked)".into(),
        x_label: "iteration".into(),
        y_label: "best σ (g²)".into(),
        series: e
            .figure5
            .iter()
            .map(|t| {
                Series::new(
                    t.method.to_uppercase(),
                    t.rows.iter().map(|r| (r.0 as f64, r.1)).collect(),
                    Mark::LinePoints,
                )
            })
            .collect(),
        log_y: true,
        markers,
    }
}

/// Figures 7–9: the verification error of one axis at the 24 positions, per method.
pub fn verification_errors(e: &Experiment, axis: usize) -> Chart {
    Chart {
        title: format!(
            "{}-axis measurement errors in 24 positions",
            ["x", "y", "z"][axis]
        ),
        x_label: "position".into(),
        y_label: "δA (mg)".into(),
        series: e
            .verified
            .iter()
            .map(|v| {
                Series::new(
                    v.method.clone(),
                    v.verification
                        .positions
                        .iter()
                        .enumerate()
                        .map(|(j, p)| ((j + 1) as f64, p.error_mg[axis]))
                        .collect(),
                    Mark::LinePoints,
                )
            })
            .collect(),
        log_y: false,
        markers: Vec::new(),
    }
}

/// Figure 10: position error against time in the static navigation test, per calibration.
pub fn navigation_errors(e: &Experiment) -> Chart {
    Chart {
        title: "Static navigation: position error".into(),
        x_label: "time (h)".into(),
        y_label: "position error (nmi)".into(),
        series: e
            .navigated
            .iter()
            .map(|n| Series::new(n.method.clone(), n.series.clone(), Mark::Line))
            .collect(),
        log_y: false,
        markers: Vec::new(),
    }
}
