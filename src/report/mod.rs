//! `accelcal reproduce`: the paper's experiments end to end, written as a Markdown report,
//! `results.json`, `timing.json` and SVG figures.

pub mod experiment;
pub mod figures;
pub mod format;
pub mod markdown;
pub mod paper;
pub mod results;

use crate::plot::{Figure, render_figure};
use accelcal::coefficients::Category;
use std::path::Path;

/// The files of a report, in the order [`write_report`] produces them.
pub const FILES: [&str; 12] = [
    "report.md",
    "results.json",
    "timing.json",
    "figure1_scale.svg",
    "figure2_bias.svg",
    "figure3_misalignment.svg",
    "figure4_quadratic.svg",
    "figure5_indicator.svg",
    "figure7_x_errors.svg",
    "figure8_y_errors.svg",
    "figure9_z_errors.svg",
    "figure10_navigation.svg",
];

/// The report's outputs in `dir` (created if missing), checked before the experiment runs:
/// existing files are refused unless `force`.
pub fn planned_outputs(dir: &Path, force: bool) -> anyhow::Result<crate::output::Outputs> {
    let mut outputs = crate::output::Outputs::new(force, &[]);
    outputs.add_in_folder(dir, &FILES)?;
    Ok(outputs)
}

/// Writes every output of `e` into the files of `outputs` (from [`planned_outputs`]), all or
/// none.
pub fn write_report(
    e: &experiment::Experiment,
    outputs: crate::output::Outputs,
) -> anyhow::Result<()> {
    let mut files: Vec<(&str, String)> = vec![
        ("report.md", markdown::report(e)),
        (
            "results.json",
            serde_json::to_string_pretty(&results::results_json(e))? + "\n",
        ),
        (
            "timing.json",
            serde_json::to_string_pretty(&e.timing)? + "\n",
        ),
    ];
    let figures: Vec<(&str, Figure)> = vec![
        (
            "figure1_scale.svg",
            figures::category_estimates(e, Category::Scale),
        ),
        (
            "figure2_bias.svg",
            figures::category_estimates(e, Category::Bias),
        ),
        (
            "figure3_misalignment.svg",
            figures::category_estimates(e, Category::Misalignment),
        ),
        (
            "figure4_quadratic.svg",
            figures::category_estimates(e, Category::Quadratic),
        ),
        ("figure5_indicator.svg", figures::indicator_by_iteration(e)),
        ("figure7_x_errors.svg", figures::verification_errors(e, 0)),
        ("figure8_y_errors.svg", figures::verification_errors(e, 1)),
        ("figure9_z_errors.svg", figures::verification_errors(e, 2)),
        ("figure10_navigation.svg", figures::navigation_errors(e)),
    ];
    for (name, figure) in figures {
        files.push((name, render_figure(&figure)?));
    }
    let names: Vec<&str> = files.iter().map(|(name, _)| *name).collect();
    if names != FILES {
        anyhow::bail!(
            "internal error: the report's files are {}, not those of report::FILES",
            names.join(", ")
        );
    }
    let texts: Vec<String> = files.into_iter().map(|(_, text)| text).collect();
    outputs.commit(&texts)
}
