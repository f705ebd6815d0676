//! The report's figures, one function each, named after what it shows.

use super::experiment::{Experiment, Navigated, Verified};
use super::results::find;
use crate::plot::{Chart, Figure, Mark, Marker, Panel, Series};
use accelcal::coefficients::{Category, NAMES};

/// Palette colour of the reference curves (truth, perfect accelerometers): black.
const BLACK: usize = 3;

/// The unit of a category's coefficients.
pub fn unit(category: Category) -> &'static str {
    match category {
        Category::Scale => "pulse/g",
        Category::Bias => "g",
        Category::Misalignment => "rad",
        Category::Quadratic => "pulse/g²",
    }
}

fn category_name(category: Category) -> &'static str {
    match category {
        Category::Scale => "scale factors",
        Category::Bias => "biases",
        Category::Misalignment => "misalignments",
        Category::Quadratic => "quadratic coefficients",
    }
}

fn panel(chart: Chart, x_integer: bool) -> Panel {
    Panel {
        x_integer,
        ..Panel::new(chart)
    }
}

/// Figures 1–4: each coefficient of a category identified in every Monte Carlo run (paper
/// setup with noise, NAFSA started at the truth), as values the way the paper plots them, one
/// panel per coefficient (their scales differ by orders of magnitude), the truth dashed.
pub fn category_estimates(e: &Experiment, category: Category) -> Figure {
    let runs = find(e, "paper_noisy", "nafsa");
    let panels = category
        .indices()
        .map(|k| {
            let n = runs.estimates.len();
            let values: Vec<(f64, f64)> = runs
                .estimates
                .iter()
                .enumerate()
                .map(|(r, c)| ((r + 1) as f64, c.0[k]))
                .collect();
            let truth = runs.truth.0[k];
            panel(
                Chart {
                    title: NAMES[k].to_string(),
                    x_label: "Monte Carlo run".into(),
                    y_label: format!("{} ({})", NAMES[k], unit(category)),
                    series: vec![
                        Series::new("identified", values, Mark::Points),
                        Series::new(
                            "truth (Table 2)",
                            vec![(1.0, truth), (n as f64, truth)],
                            Mark::Dashed,
                        ),
                    ],
                    log_y: false,
                    markers: Vec::new(),
                },
                true,
            )
        })
        .map(|mut p| {
            p.colors = vec![0, BLACK];
            p
        })
        .collect();
    Figure {
        title: format!(
            "MCS-NAFSA {} per run: paper setup with noise, started at the truth",
            category_name(category)
        ),
        panels,
        columns: 3,
        panel_size: (560, 360),
    }
}

/// Figure 5: the indicator σ against the iteration in the scale-factor phase, one panel per
/// swarm: the best σ found so far and the swarm's mean σ of each iteration, for Table 1's 60
/// iterations, with where the default stall rule stops and OAFSA's re-initializations.
pub fn indicator_by_iteration(e: &Experiment) -> Figure {
    let all = e
        .figure5
        .iter()
        .flat_map(|t| t.rows.iter().flat_map(|r| [r.1, r.2]))
        .filter(|v| v.is_finite() && *v > 0.0);
    let (lo, hi) = all.fold((f64::INFINITY, 0.0_f64), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    let panels = e
        .figure5
        .iter()
        .map(|t| {
            let mut markers: Vec<Marker> = t
                .reinit
                .iter()
                .map(|&i| Marker {
                    x: i as f64,
                    label: "re-initialization".into(),
                    color: 2,
                })
                .collect();
            markers.push(Marker {
                x: t.stops_at as f64,
                label: "default stall rule stops".into(),
                color: BLACK,
            });
            Panel {
                x_integer: true,
                markers,
                colors: vec![0, 1],
                y_range: Some((lo / 2.0, hi * 2.0)),
                ..Panel::new(Chart {
                    title: t.method.to_uppercase(),
                    x_label: "iteration".into(),
                    y_label: "σ (g²)".into(),
                    series: vec![
                        Series::new(
                            "best σ so far",
                            t.rows.iter().map(|r| (r.0 as f64, r.1)).collect(),
                            Mark::LinePoints,
                        ),
                        Series::new(
                            "swarm mean σ",
                            t.rows.iter().map(|r| (r.0 as f64, r.2)).collect(),
                            Mark::Dashed,
                        ),
                    ],
                    log_y: true,
                    markers: Vec::new(),
                })
            }
        })
        .collect();
    Figure {
        title: "Indicator σ in the scale-factor phase (paper setup with noise, run 0)".into(),
        panels,
        columns: 1,
        panel_size: (1000, 330),
    }
}

/// Figures 7–9: the verification error of one axis at the 24 positions, per method, as
/// calibrated (above) and with each calibration's frame rotation removed (below).
pub fn verification_errors(e: &Experiment, axis: usize) -> Figure {
    let chart = |title: &str, errors: &dyn Fn(&Verified) -> Vec<f64>| Chart {
        title: title.into(),
        x_label: "position".into(),
        y_label: format!("δA{} (mg)", ["x", "y", "z"][axis]),
        series: e
            .verified
            .iter()
            .map(|v| {
                Series::new(
                    v.method.clone(),
                    errors(v)
                        .into_iter()
                        .enumerate()
                        .map(|(j, d)| ((j + 1) as f64, d))
                        .collect(),
                    Mark::LinePoints,
                )
            })
            .collect(),
        log_y: false,
        markers: Vec::new(),
    };
    let as_calibrated = chart(
        "As calibrated (LM in its gauge12 frame)",
        &|v: &Verified| {
            v.verification
                .positions
                .iter()
                .map(|p| p.error_mg[axis])
                .collect()
        },
    );
    let removed = chart(
        "Each calibration's frame rotation removed",
        &|v: &Verified| {
            v.verification
                .rotation_removed_errors_mg()
                .iter()
                .map(|d| d[axis])
                .collect()
        },
    );
    Figure {
        title: format!(
            "{}-axis measurement errors in the 24 verification positions",
            ["x", "y", "z"][axis]
        ),
        panels: vec![panel(as_calibrated, true), panel(removed, true)],
        columns: 1,
        panel_size: (1000, 380),
    }
}

/// |error vector of `n` − error vector of `perfect`| (m) every minute: what the calibration adds.
pub fn difference_m(n: &Navigated, perfect: &Navigated) -> Vec<(f64, f64)> {
    n.series
        .iter()
        .zip(n.north_east_m.iter().zip(&perfect.north_east_m))
        .map(|((t, _), (a, b))| (*t, (a.0 - b.0).hypot(a.1 - b.1)))
        .collect()
}

/// Figure 10: position error against time in the static navigation test, per calibration
/// (with LM also uncorrected), and below it what each calibration adds to the error of
/// perfect accelerometers.
pub fn navigation_errors(e: &Experiment) -> Figure {
    let perfect = e.navigated.iter().find(|n| n.method == "perfect");
    let calibrations: Vec<&Navigated> = e
        .navigated
        .iter()
        .filter(|n| n.method != "perfect")
        .collect();
    let mut errors: Vec<Series> = Vec::new();
    let mut colors = Vec::new();
    for (i, n) in calibrations.iter().enumerate() {
        errors.push(Series::new(n.method.clone(), n.series.clone(), Mark::Line));
        colors.push(if i >= BLACK { i + 1 } else { i });
    }
    for (i, n) in calibrations.iter().enumerate() {
        if let Some(u) = &n.uncorrected_series {
            errors.push(Series::new(
                format!("{} without rotating back by Q", n.method),
                u.clone(),
                Mark::Dashed,
            ));
            colors.push(colors[i]);
        }
    }
    if let Some(p) = perfect {
        errors.push(Series::new(
            "perfect accelerometers",
            p.series.clone(),
            Mark::Dashed,
        ));
        colors.push(BLACK);
    }
    let top = Panel {
        colors: colors.clone(),
        ..Panel::new(Chart {
            title: "Position error".into(),
            x_label: "time (h)".into(),
            y_label: "position error (nmi)".into(),
            series: errors,
            log_y: false,
            markers: Vec::new(),
        })
    };
    let differences: Vec<Series> = perfect.map_or(Vec::new(), |p| {
        calibrations
            .iter()
            .map(|n| Series::new(n.method.clone(), difference_m(n, p), Mark::Line))
            .collect()
    });
    let bottom = Panel {
        colors: colors[..calibrations.len()].to_vec(),
        ..Panel::new(Chart {
            title: "What each calibration adds: |position error − that of perfect accelerometers|"
                .into(),
            x_label: "time (h)".into(),
            y_label: "difference (m)".into(),
            series: differences,
            log_y: false,
            markers: Vec::new(),
        })
    };
    Figure {
        title: "Static 24-hour navigation with each calibration (same gyros and seed)".into(),
        panels: vec![top, bottom],
        columns: 1,
        panel_size: (1000, 420),
    }
}
