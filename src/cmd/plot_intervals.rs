//! `accelcal calibrate LOG --plot F.svg`: |a| − g of every static interval before and after
//! calibration and as predicted with it left out, and beside it the gyroscope's direction error
//! per pair of rests, drawn with the shared chart code.

use crate::plot::{Chart, Mark, Series, render_svg};
use accelcal::gyro::GyroOutcome;
use accelcal::pipeline::Detection;
use std::path::{Path, PathBuf};

/// The SVG of |a| − g (m/s²) per interval, before and after, and by the fit without it where it
/// has one (`left_out`, m/s²), against the interval's mid time.
pub fn render(d: &Detection, left_out: &[Option<f64>], g_local: f64) -> anyhow::Result<String> {
    let (before, after) = (&d.before_m_s2, &d.after_m_s2);
    let mid: Vec<f64> = d
        .intervals
        .iter()
        .map(|i| 0.5 * (i.t_start + i.t_end))
        .collect();
    render_svg(&Chart {
        title: format!("|a| − g per static interval (g = {g_local} m/s²)"),
        x_label: "interval mid time (s)".into(),
        y_label: "|a| − g (m/s²)".into(),
        series: before_after(&mid, [("raw", before), ("calibrated", after)])
            .into_iter()
            .chain([Series::new(
                "calibrated without it",
                mid.iter()
                    .zip(left_out)
                    .filter_map(|(&t, v)| v.map(|v| (t, v)))
                    .collect(),
                Mark::LinePoints,
            )])
            .collect(),
        log_y: false,
        markers: Vec::new(),
    })
}

/// Two named series of values at the times `mid`, drawn as lines with points.
fn before_after(mid: &[f64], named: [(&str, &[f64]); 2]) -> Vec<Series> {
    let zip = |v: &[f64]| mid.iter().copied().zip(v.iter().copied()).collect();
    let series = |(name, v): (&str, &[f64])| Series::new(name, zip(v), Mark::LinePoints);
    named.into_iter().map(series).collect()
}

/// `series` and, when the fit has it, each pair's error predicted by the fit without it.
fn with_loto(mut series: Vec<Series>, o: &GyroOutcome, mid: &[f64]) -> Vec<Series> {
    let loto: Option<Vec<f64>> = o.pairs.iter().map(|p| p.loto_deg).collect();
    if let Some(v) = loto {
        let name = "calibrated without the pair (out of sample)";
        let points = mid.iter().copied().zip(v).collect();
        series.push(Series::new(name, points, Mark::LinePoints));
    }
    series
}

/// The path of the gyroscope's plot beside `plot`: `NAME.svg` → `NAME-gyro.svg`.
pub fn gyro_path(plot: &Path) -> PathBuf {
    let stem = plot
        .file_stem()
        .map_or("plot".into(), |s| s.to_string_lossy());
    plot.with_file_name(format!("{stem}-gyro.svg"))
}

/// The SVG of the per-pair direction error before and after calibration, written at
/// [`gyro_path`] beside the intervals' plot; None without a gyroscope.
pub fn gyro(out: &Option<GyroOutcome>) -> anyhow::Result<Option<String>> {
    let Some(o) = out else { return Ok(None) };
    let mid: Vec<f64> = o.pairs.iter().map(|p| 0.5 * (p.t_from + p.t_to)).collect();
    let before: Vec<f64> = o.pairs.iter().map(|p| p.before_deg).collect();
    let after: Vec<f64> = o.pairs.iter().map(|p| p.after_deg).collect();
    let (method, raw) = (
        &o.calibration.fit.method,
        "raw rate (nominal unit, no bias removed)",
    );
    let svg = render_svg(&Chart {
        title: format!("gyroscope: direction error per pair of rests ({method} fit)"),
        x_label: "middle of the turn (s)".into(),
        y_label: "direction error (deg)".into(),
        series: with_loto(
            before_after(&mid, [(raw, &before), ("calibrated", &after)]),
            o,
            &mid,
        ),
        log_y: true,
        markers: Vec::new(),
    })?;
    Ok(Some(svg))
}
