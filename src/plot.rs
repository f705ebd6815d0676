//! Line and point charts as SVG, drawn with the embedded DejaVu Sans so that no system font
//! is needed. One generic chart serves every figure of the report and of `--plot`.

use plotters::prelude::*;
use std::sync::Once;

static FONTS: Once = Once::new();

/// Registers DejaVu Sans as plotters' "sans-serif" (once per process).
fn register_fonts() {
    FONTS.call_once(|| {
        // The bytes are a valid TrueType font shipped by the dejavu crate.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mark {
    /// A polyline through the points.
    Line,
    /// A circle at every point.
    Points,
    /// Both.
    LinePoints,
}

/// One named series of (x, y) points.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend label.
    pub name: String,
    /// The points; non-finite ones are skipped.
    pub points: Vec<(f64, f64)>,
    /// How to draw it.
    pub mark: Mark,
}

impl Series {
    /// A series from its parts.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>, mark: Mark) -> Series {
        Series {
            name: name.into(),
            points,
            mark,
        }
    }
}

/// A chart: title, axis labels, series and whether y is logarithmic.
#[derive(Clone, Debug)]
pub struct Chart {
    /// Title above the plot.
    pub title: String,
    /// Label of the x axis.
    pub x_label: String,
    /// Label of the y axis.
    pub y_label: String,
    /// The data.
    pub series: Vec<Series>,
    /// Logarithmic y axis (non-positive values are skipped).
    pub log_y: bool,
    /// Vertical marker lines (x positions), e.g. re-initializations.
    pub markers: Vec<f64>,
}

const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(0, 0, 0),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
];

fn usable(p: &(f64, f64), log_y: bool) -> bool {
    p.0.is_finite() && p.1.is_finite() && (!log_y || p.1 > 0.0)
}

/// The range of the finite values, widened when degenerate.
fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo <= f64::EPSILON * hi.abs().max(1e-300) {
        let pad = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        return (lo - pad, hi + pad);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// A tick label: plain decimals for ordinary magnitudes, scientific otherwise.
fn tick_label(v: &f64) -> String {
    let a = v.abs();
    if a == 0.0 || (1e-2..1e5).contains(&a) {
        format!("{v:.3}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    } else {
        format!("{v:.2e}")
    }
}

/// Renders `chart` as an SVG document.
pub fn render_svg(chart: &Chart) -> anyhow::Result<String> {
    register_fonts();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 520)).into_drawing_area();
        root.fill(&WHITE)?;
        let points = || {
            chart
                .series
                .iter()
                .flat_map(|s| s.points.iter())
                .filter(|p| usable(p, chart.log_y))
        };
        let (x0, x1) = range(points().map(|p| p.0));
        let mut builder = ChartBuilder::on(&root);
        builder
            .caption(&chart.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(90);
        if chart.log_y {
            let (lo, hi) = points().fold((f64::INFINITY, 0.0_f64), |(lo, hi), p| {
                (lo.min(p.1), hi.max(p.1))
            });
            let (lo, hi) = if lo.is_finite() && hi > 0.0 {
                (lo / 2.0, hi * 2.0)
            } else {
                (1e-3, 1.0)
            };
            let mut ctx = builder.build_cartesian_2d(x0..x1, (lo..hi).log_scale())?;
            ctx.configure_mesh()
                .x_desc(&chart.x_label)
                .y_desc(&chart.y_label)
                .y_label_formatter(&|v| format!("{v:.1e}"))
                .draw()?;
            draw_series(&mut ctx, chart, lo..hi)?;
        } else {
            let (y0, y1) = range(points().map(|p| p.1));
            let mut ctx = builder.build_cartesian_2d(x0..x1, y0..y1)?;
            ctx.configure_mesh()
                .x_desc(&chart.x_label)
                .y_desc(&chart.y_label)
                .y_label_formatter(&|v| {
                    // A tick at zero computed as 1e-17 is zero.
                    tick_label(&if v.abs() < 1e-9 * (y1 - y0) { 0.0 } else { *v })
                })
                .draw()?;
            draw_series(&mut ctx, chart, y0..y1)?;
        }
        root.present()?;
    }
    Ok(svg)
}

fn draw_series<'a, Y>(
    ctx: &mut ChartContext<
        'a,
        SVGBackend<'a>,
        Cartesian2d<plotters::coord::types::RangedCoordf64, Y>,
    >,
    chart: &Chart,
    y_span: std::ops::Range<f64>,
) -> anyhow::Result<()>
where
    Y: Ranged<ValueType = f64>,
{
    for (i, s) in chart.series.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|p| usable(p, chart.log_y))
            .collect();
        let legend = |c: RGBColor| move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c);
        if matches!(s.mark, Mark::Line | Mark::LinePoints) {
            ctx.draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))?
                .label(&s.name)
                .legend(legend(color));
        }
        if matches!(s.mark, Mark::Points | Mark::LinePoints) {
            let series = ctx.draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))?;
            if s.mark == Mark::Points {
                series.label(&s.name).legend(legend(color));
            }
        }
    }
    let marker = RGBColor(255, 127, 14);
    for (k, &x) in chart.markers.iter().enumerate() {
        let line = ctx.draw_series(LineSeries::new(
            vec![(x, y_span.start), (x, y_span.end)],
            marker.stroke_width(2),
        ))?;
        if k == 0 {
            line.label("re-initialization").legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], marker.stroke_width(2))
            });
        }
    }
    ctx.configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_text_and_every_series() {
        let chart = Chart {
            title: "σ against iteration".into(),
            x_label: "iteration".into(),
            y_label: "σ (g²)".into(),
            series: vec![
                Series::new(
                    "NAFSA",
                    vec![(0.0, 1e-3), (1.0, 1e-5), (2.0, 1e-6)],
                    Mark::LinePoints,
                ),
                Series::new(
                    "SAFSA",
                    vec![(0.0, 1e-3), (1.0, f64::NAN), (2.0, 2e-4)],
                    Mark::Line,
                ),
            ],
            log_y: true,
            markers: vec![1.0],
        };
        let svg = render_svg(&chart).unwrap();
        assert!(svg.starts_with("<svg"));
        assert!(svg.contains("NAFSA") && svg.contains("SAFSA") && svg.contains("iteration"));
    }
}
