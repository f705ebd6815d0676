//! Line and point charts as SVG, drawn with the embedded DejaVu Sans so that no system font
//! is needed. One generic chart serves every figure of the report and of `--plot`.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::sync::Once;

static FONTS: Once = Once::new();

/// Registers DejaVu Sans as plotters' "sans-serif" (once per process).
pub(crate) fn register_fonts() {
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
    /// A dashed polyline (reference values, secondary curves).
    Dashed,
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

/// Colours that stay apart from each other in print and for the common colour-vision
/// deficiencies (Okabe–Ito), black first for reference curves.
const COLORS: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(0, 0, 0),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
];

/// Colour number `i` of the palette (wrapping).
pub fn color(i: usize) -> RGBColor {
    COLORS[i % COLORS.len()]
}

/// A vertical marker line with its legend label.
#[derive(Clone, Debug)]
pub struct Marker {
    /// Where (x).
    pub x: f64,
    /// Legend label (markers with the same label share one legend entry).
    pub label: String,
    /// Palette colour number.
    pub color: usize,
}

/// One panel of a figure: a chart plus the options the report's figures need.
#[derive(Clone, Debug)]
pub struct Panel {
    /// Title above the panel, x and y labels, series, log y.
    pub chart: Chart,
    /// The x axis counts things (runs, positions, iterations): integer tick labels only.
    pub x_integer: bool,
    /// Labelled vertical lines.
    pub markers: Vec<Marker>,
    /// Palette colour of each series (by default its index).
    pub colors: Vec<usize>,
    /// Fixed y range (e.g. the same for every panel of a figure); None fits the data.
    pub y_range: Option<(f64, f64)>,
}

impl Panel {
    /// A panel of `chart` with the default options (its markers unlabelled as
    /// "re-initialization", as `render_svg` always drew them).
    pub fn new(chart: Chart) -> Panel {
        let markers = chart
            .markers
            .iter()
            .map(|&x| Marker {
                x,
                label: "re-initialization".into(),
                color: 5,
            })
            .collect();
        Panel {
            chart,
            x_integer: false,
            markers,
            colors: Vec::new(),
            y_range: None,
        }
    }

    fn color_of(&self, i: usize) -> RGBColor {
        color(self.colors.get(i).copied().unwrap_or(i))
    }
}

/// A figure: a title and panels laid out in a grid.
#[derive(Clone, Debug)]
pub struct Figure {
    /// Title above all panels.
    pub title: String,
    /// The panels, row by row.
    pub panels: Vec<Panel>,
    /// Panels per row.
    pub columns: usize,
    /// Size of one panel in pixels (width, height).
    pub panel_size: (u32, u32),
}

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

/// Tick labels of a linear axis over [lo, hi] in one notation for the whole axis: plain
/// decimals with a fixed number of places for ordinary magnitudes, otherwise mantissas of one
/// common power of ten; zero is "0". With `integer`, only whole numbers are labelled.
pub fn axis_labels(lo: f64, hi: f64, integer: bool) -> impl Fn(&f64) -> String {
    // plotters puts ten to twenty ticks on an axis; the places follow the finest step it
    // may choose, so that no two ticks read the same.
    let raw = ((hi - lo) / 20.0).abs().max(f64::MIN_POSITIVE);
    // The tick step plotters picks: 1, 2 or 5 times a power of ten, at least `raw`.
    let decade = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * decade)
        .find(|s| *s >= raw * (1.0 - 1e-9))
        .unwrap_or(10.0 * decade);
    let magnitude = lo.abs().max(hi.abs());
    let scientific = !(1e-3..1e5).contains(&magnitude);
    let exponent = if scientific {
        magnitude.log10().floor() as i32
    } else {
        0
    };
    let unit = 10f64.powi(exponent);
    let places = ((-(step / unit).log10() - 1e-9).ceil().max(0.0) as usize).min(9);
    move |v: &f64| {
        let v = *v;
        if v.abs() < 1e-9 * step {
            return "0".into();
        }
        if integer {
            return if (v - v.round()).abs() < 1e-6 {
                format!("{}", v.round() as i64)
            } else {
                String::new()
            };
        }
        if scientific {
            format!("{:.*}e{exponent}", places, v / unit)
        } else {
            format!("{v:.places$}")
        }
    }
}

/// Renders `chart` as an SVG document (one panel, legend beside it).
pub fn render_svg(chart: &Chart) -> anyhow::Result<String> {
    render_figure(&Figure {
        title: String::new(),
        panels: vec![Panel::new(chart.clone())],
        columns: 1,
        panel_size: (900, 520),
    })
}

/// Width of the legend strip right of a panel (px): room for its longest label.
fn legend_width(panel: &Panel) -> u32 {
    let longest = panel
        .chart
        .series
        .iter()
        .map(|s| s.name.chars().count())
        .chain(panel.markers.iter().map(|m| m.label.chars().count()))
        .max()
        .unwrap_or(0);
    (50 + 8 * longest as u32).min(320)
}

/// Renders a figure of one or more panels as an SVG document. Each panel's legend sits in a
/// strip to its right, so that it never hides data.
pub fn render_figure(figure: &Figure) -> anyhow::Result<String> {
    register_fonts();
    let columns = figure.columns.max(1);
    let rows = figure.panels.len().div_ceil(columns).max(1);
    let title_height = if figure.title.is_empty() { 0 } else { 36 };
    let size = (
        figure.panel_size.0 * columns as u32,
        figure.panel_size.1 * rows as u32 + title_height,
    );
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE)?;
        let body = if figure.title.is_empty() {
            root.clone()
        } else {
            root.titled(&figure.title, ("sans-serif", 22))?
        };
        for (panel, area) in figure.panels.iter().zip(body.split_evenly((rows, columns))) {
            draw_panel(&area, panel)?;
        }
        root.present()?;
    }
    Ok(svg)
}

fn draw_panel(area: &DrawingArea<SVGBackend, Shift>, panel: &Panel) -> anyhow::Result<()> {
    let chart = &panel.chart;
    let (width, _) = area.dim_in_pixel();
    let has_legend = chart.series.iter().any(|s| !s.name.is_empty()) || !panel.markers.is_empty();
    let (plot_area, legend_area) = if has_legend {
        area.split_horizontally(width.saturating_sub(legend_width(panel)))
    } else {
        area.split_horizontally(width)
    };
    let points = || {
        chart
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|p| usable(p, chart.log_y))
    };
    let (x0, x1) = range(points().map(|p| p.0));
    let mut builder = ChartBuilder::on(&plot_area);
    builder
        .caption(&chart.title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(42)
        .y_label_area_size(80);
    let x_format = axis_labels(x0, x1, panel.x_integer);
    if chart.log_y {
        let (lo, hi) = panel.y_range.unwrap_or_else(|| {
            let (lo, hi) = points().fold((f64::INFINITY, 0.0_f64), |(lo, hi), p| {
                (lo.min(p.1), hi.max(p.1))
            });
            if lo.is_finite() && hi > 0.0 {
                (lo / 2.0, hi * 2.0)
            } else {
                (1e-3, 1.0)
            }
        });
        let mut ctx = builder.build_cartesian_2d(x0..x1, (lo..hi).log_scale())?;
        ctx.configure_mesh()
            .x_desc(&chart.x_label)
            .y_desc(&chart.y_label)
            .x_label_formatter(&x_format)
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()?;
        draw_series(&mut ctx, panel, lo..hi)?;
    } else {
        let (y0, y1) = panel
            .y_range
            .unwrap_or_else(|| range(points().map(|p| p.1)));
        let mut ctx = builder.build_cartesian_2d(x0..x1, y0..y1)?;
        ctx.configure_mesh()
            .x_desc(&chart.x_label)
            .y_desc(&chart.y_label)
            .x_label_formatter(&x_format)
            .y_label_formatter(&axis_labels(y0, y1, false))
            .draw()?;
        draw_series(&mut ctx, panel, y0..y1)?;
    }
    if has_legend {
        draw_legend(&legend_area, panel)?;
    }
    Ok(())
}

fn draw_series<'a, Y>(
    ctx: &mut ChartContext<
        'a,
        SVGBackend<'a>,
        Cartesian2d<plotters::coord::types::RangedCoordf64, Y>,
    >,
    panel: &Panel,
    y_span: std::ops::Range<f64>,
) -> anyhow::Result<()>
where
    Y: Ranged<ValueType = f64>,
{
    let chart = &panel.chart;
    for (i, s) in chart.series.iter().enumerate() {
        let color = panel.color_of(i);
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|p| usable(p, chart.log_y))
            .collect();
        match s.mark {
            Mark::Line | Mark::LinePoints => {
                ctx.draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))?;
            }
            Mark::Dashed => {
                ctx.draw_series(DashedLineSeries::new(
                    pts.clone(),
                    8,
                    5,
                    color.stroke_width(2),
                ))?;
            }
            Mark::Points => {}
        }
        if matches!(s.mark, Mark::Points | Mark::LinePoints) {
            ctx.draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))?;
        }
    }
    for m in &panel.markers {
        ctx.draw_series(DashedLineSeries::new(
            vec![(m.x, y_span.start), (m.x, y_span.end)],
            6,
            4,
            color(m.color).stroke_width(2),
        ))?;
    }
    Ok(())
}

/// The legend: one row per named series and per marker label, the swatch drawn as the series
/// is (same colour, width and marks).
fn draw_legend(area: &DrawingArea<SVGBackend, Shift>, panel: &Panel) -> anyhow::Result<()> {
    let mut y = 44;
    let text = ("sans-serif", 14).into_font().color(&BLACK);
    let mut row = |label: &str, c: RGBColor, mark: Mark| -> anyhow::Result<()> {
        let (x0, x1) = (6, 34);
        match mark {
            Mark::Dashed => {
                for k in 0..2 {
                    area.draw(&PathElement::new(
                        vec![(x0 + k * 16, y), (x0 + k * 16 + 10, y)],
                        c.stroke_width(2),
                    ))?;
                }
            }
            Mark::Points => {}
            _ => area.draw(&PathElement::new(vec![(x0, y), (x1, y)], c.stroke_width(2)))?,
        }
        if matches!(mark, Mark::Points | Mark::LinePoints) {
            area.draw(&Circle::new(((x0 + x1) / 2, y), 3, c.filled()))?;
        }
        area.draw(&Text::new(label.to_string(), (x1 + 8, y - 7), text.clone()))?;
        y += 22;
        Ok(())
    };
    for (i, s) in panel.chart.series.iter().enumerate() {
        if !s.name.is_empty() {
            row(&s.name, panel.color_of(i), s.mark)?;
        }
    }
    let mut seen: Vec<&str> = Vec::new();
    for m in &panel.markers {
        if !seen.contains(&m.label.as_str()) {
            seen.push(&m.label);
            row(&m.label, color(m.color), Mark::Dashed)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_notation_per_axis_and_distinct_ticks() {
        // The mixed "0.015, 1.00e-2, 5.00e-3" of the old labels: now one notation.
        let f = axis_labels(-0.031, 0.018, false);
        let ticks: Vec<String> = [-0.03, -0.025, -0.005, 0.0, 0.005, 0.01, 0.015]
            .iter()
            .map(&f)
            .collect();
        assert_eq!(
            ticks,
            ["-0.030", "-0.025", "-0.005", "0", "0.005", "0.010", "0.015"]
        );
        // Small magnitudes: mantissas of one power of ten.
        let f = axis_labels(3.8e-4, 4.25e-4, false);
        assert_eq!(f(&4.0e-4), "4.00e-4");
        assert_eq!(f(&4.05e-4), "4.05e-4");
        // Counts: whole numbers only.
        let f = axis_labels(0.0, 60.0, true);
        assert_eq!(f(&10.0), "10");
        assert_eq!(f(&2.5), "");
    }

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
