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

/// Writes every output of `e` into `dir` (created if missing), each file written new and
/// renamed into place; existing files are refused unless `force`.
pub fn write_report(e: &experiment::Experiment, dir: &Path, force: bool) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).map_err(|error| accelcal::Error::Io {
        path: dir.to_path_buf(),
        error,
    })?;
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
    for (name, _) in &files {
        let path = dir.join(name);
        if path.exists() && !force {
            return Err(accelcal::Error::Exists(path).into());
        }
    }
    for (name, text) in files {
        crate::output::write_file(&dir.join(name), &text, force)?;
    }
    Ok(())
}
