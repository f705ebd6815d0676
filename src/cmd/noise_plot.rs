//! `accelcal noise --plot`: the Allan deviation of every axis on log–log axes, one panel per
//! sensor, with the 1σ band of each point, the fitted model and the N, B, K it gives marked
//! where they are read (N on the −½ line at τ = 1 s, K on the +½ line at τ = 3 s, B as the
//! floor 0.664·B).

use accelcal::noise::report::Sensor;
use plotters::prelude::*;

const COLORS: [RGBColor; 3] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
];

/// Short text of a parameter: value or "< bound".
fn short(e: accelcal::noise::Estimate) -> String {
    match e.value {
        Some(v) => format!("{v:.2e}"),
        None => format!("<{:.1e}", e.upper),
    }
}

/// The SVG of the Allan deviations of `sensors`.
pub fn render(sensors: &[Sensor], file: &str) -> anyhow::Result<String> {
    crate::plot::register_fonts();
    let mut svg = String::new();
    {
        let height = 560 * sensors.len() as u32;
        let root = SVGBackend::with_string(&mut svg, (1000, height)).into_drawing_area();
        root.fill(&WHITE)?;
        let panels = root.split_evenly((sensors.len(), 1));
        for (panel, sensor) in panels.iter().zip(sensors) {
            draw_panel(panel, sensor, file)?;
        }
        root.present()?;
    }
    Ok(svg)
}

fn draw_panel(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    s: &Sensor,
    file: &str,
) -> anyhow::Result<()> {
    let tau_lo = s.axes[0].tau[0];
    let tau_hi = *s.axes[0].tau.last().expect("at least three points");
    let (mut y_lo, mut y_hi) = (f64::INFINITY, 0.0f64);
    for a in &s.axes {
        for j in 0..a.tau.len() {
            let (lo, hi) = a.interval(j);
            y_lo = y_lo.min(lo);
            y_hi = y_hi.max(hi);
        }
    }
    let (x0, x1) = (tau_lo / 1.5, tau_hi * 1.5);
    let (y0, y1) = (y_lo / 2.0, y_hi * 2.0);
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!("{} Allan deviation — {file}", s.name),
            ("sans-serif", 20),
        )
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(90)
        .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("averaging time τ (s)")
        .y_desc(format!("Allan deviation ({})", s.unit))
        .x_labels(8)
        .y_labels(8)
        .x_label_formatter(&|v| format!("{v:.0e}"))
        .y_label_formatter(&|v| format!("{v:.1e}"))
        .label_style(("sans-serif", 14))
        .draw()?;
    for (i, a) in s.axes.iter().enumerate() {
        let color = COLORS[i];
        // The 1σ band: a polygon along the upper limits and back along the lower ones.
        let band: Vec<(f64, f64)> = (0..a.tau.len())
            .map(|j| (a.tau[j], a.interval(j).1))
            .chain((0..a.tau.len()).rev().map(|j| (a.tau[j], a.interval(j).0)))
            .collect();
        chart.draw_series(std::iter::once(Polygon::new(band, color.mix(0.15))))?;
        // The fitted model, finely sampled.
        let model: Vec<(f64, f64)> = (0..=200)
            .map(|k| {
                let t = tau_lo * (tau_hi / tau_lo).powf(k as f64 / 200.0);
                (t, a.model_adev(t))
            })
            .collect();
        chart.draw_series(LineSeries::new(model, color.stroke_width(1)))?;
        let f = &a.fit;
        let (n, b, k) = (f.noise_density(), f.bias_instability(), f.random_walk());
        chart
            .draw_series(
                a.tau
                    .iter()
                    .zip(&a.adev)
                    .map(|(&t, &d)| Circle::new((t, d), 3, color.filled())),
            )?
            .label(format!(
                "{}: N {}  B {}  K {}",
                ["x", "y", "z"][i],
                short(n),
                short(b),
                short(k)
            ))
            .legend(move |(x, y)| Circle::new((x + 9, y), 4, color.filled()));
        // Where each parameter is read: N at τ = 1 s on the −½ line, K at τ = 3 s on the
        // +½ line, the floor 0.664·B at the model's minimum.
        let marks = [
            n.value.map(|v| (1.0, v, "N")),
            k.value.map(|v| (3.0, v, "K")),
            b.value.map(|v| {
                let t_min = (f.theta[0].max(0.0) / f.theta[2].max(f64::MIN_POSITIVE)).sqrt();
                (
                    t_min.clamp(tau_lo, tau_hi),
                    v * accelcal::noise::fit::FLICKER_FLOOR.sqrt(),
                    "B",
                )
            }),
        ];
        for (t, v, name) in marks.into_iter().flatten() {
            if !(x0..x1).contains(&t) || !(y0..y1).contains(&v) {
                continue;
            }
            chart.draw_series(std::iter::once(TriangleMarker::new(
                (t, v),
                7,
                color.stroke_width(2),
            )))?;
            chart.draw_series(std::iter::once(Text::new(
                name.to_string(),
                (t * 1.12, v),
                ("sans-serif", 15).into_font().color(&color),
            )))?;
        }
        // The −½ and +½ lines through N and K, thin, over the whole span.
        for (line, slope) in [(n.value, -0.5), (k.value, 0.5)] {
            if let Some(v) = line {
                let at = if slope < 0.0 { 1.0 } else { 3.0 };
                // Sampled and kept inside the panel: plotters does not clip a segment whose
                // end lies outside a log axis.
                let pts: Vec<(f64, f64)> = (0..=100)
                    .map(|k| {
                        let t = x0 * (x1 / x0).powf(k as f64 / 100.0);
                        (t, v * (t / at).powf(slope))
                    })
                    .filter(|p| (y0..y1).contains(&p.1))
                    .collect();
                chart.draw_series(LineSeries::new(pts, color.mix(0.35).stroke_width(1)))?;
            }
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    Ok(())
}
