//! `accelcal calibrate LOG --plot F.svg`: |a| − g of every static interval before and after
//! calibration, and as predicted with the interval left out, drawn with the shared chart code.

use crate::plot::{Chart, Mark, Series, render_svg};
use accelcal::detect::Interval;

/// The SVG of |a| − g (m/s²) per interval, before and after, and by the fit without it (where
/// it has one), against the interval's mid time.
pub fn render(
    intervals: &[Interval],
    before: &[f64],
    after: &[f64],
    left_out: &[Option<f64>],
    g_local: f64,
) -> anyhow::Result<String> {
    let mid: Vec<f64> = intervals
        .iter()
        .map(|i| 0.5 * (i.t_start + i.t_end))
        .collect();
    let series = |name: &str, v: &[f64]| {
        Series::new(
            name,
            mid.iter().copied().zip(v.iter().copied()).collect(),
            Mark::LinePoints,
        )
    };
    render_svg(&Chart {
        title: format!("|a| − g per static interval (g = {g_local} m/s²)"),
        x_label: "interval mid time (s)".into(),
        y_label: "|a| − g (m/s²)".into(),
        series: vec![
            series("raw", before),
            series("calibrated", after),
            Series::new(
                "calibrated without it",
                mid.iter()
                    .zip(left_out)
                    .filter_map(|(&t, v)| v.map(|v| (t, v)))
                    .collect(),
                Mark::LinePoints,
            ),
        ],
        log_y: false,
        markers: Vec::new(),
    })
}
