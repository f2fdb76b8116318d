//! PNG figures drawn with plotters: the residual figures (the paper's Figures 2-3) and the regime
//! study. The font is embedded (DejaVu Sans, `assets/`), so the pictures do not depend on the
//! fonts of the machine.

use std::path::Path;
use std::sync::Once;

use anyhow::Context;
use plotters::prelude::*;
use plotters::style::FontStyle;

const FONT: &str = "sans-serif";
static FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register_font() {
    REGISTER.call_once(|| {
        // The embedded font is a valid TrueType file; if registration ever failed, plotters would
        // report the missing font as a drawing error, which the callers turn into an error.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES);
    });
}

/// One residual component with its band.
#[derive(Debug, Clone)]
pub struct ResidualPanel {
    /// Panel label, e.g. `r_p_ot`.
    pub label: String,
    /// Residual samples, % of the signal mean.
    pub values: Vec<f64>,
    /// Fault-free mean μ of the component.
    pub mean: f64,
    /// Threshold τ: the band is μ ± τ.
    pub threshold: f64,
}

/// A residual figure: several components over one time axis, a fault onset and a detection time.
#[derive(Debug, Clone)]
pub struct ResidualFigure {
    /// Title line.
    pub title: String,
    /// Time of every sample, s.
    pub time_secs: Vec<f64>,
    /// Fault onset, s.
    pub onset_secs: f64,
    /// First alarm after the onset, s.
    pub detection_secs: Option<f64>,
    /// The panels, top to bottom.
    pub panels: Vec<ResidualPanel>,
}

/// A named curve of the regime figure.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
    /// Dashed reference line rather than measured data.
    pub reference: bool,
}

/// One subplot of the regime figure.
#[derive(Debug, Clone)]
pub struct RatioPlot {
    /// Subplot title.
    pub title: String,
    /// Y-axis label.
    pub y_label: String,
    /// Curves.
    pub series: Vec<Series>,
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

fn draw_err<E: std::fmt::Debug>(path: &Path) -> impl FnOnce(E) -> anyhow::Error + '_ {
    move |err| anyhow::anyhow!("drawing {}: {err:?}", path.display())
}

/// Draws a residual figure as a PNG of `width` x (`panel_height` per panel) pixels.
pub fn draw_residuals(path: &Path, figure: &ResidualFigure) -> anyhow::Result<()> {
    register_font();
    let n_panels = figure.panels.len().max(1);
    let height = 80 + 190 * n_panels as u32;
    let root = BitMapBackend::new(path, (1100, height)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_err(path))?;
    let (title_area, body) = root.split_vertically(50);
    title_area
        .titled(&figure.title, (FONT, 22))
        .map_err(draw_err(path))?;
    let areas = body.split_evenly((n_panels, 1));
    let t_first = figure.time_secs.first().copied().unwrap_or(0.0);
    let t_last = figure
        .time_secs
        .last()
        .copied()
        .unwrap_or(1.0)
        .max(t_first + 1e-9);
    for (panel, area) in figure.panels.iter().zip(areas.iter()) {
        let lo = panel.mean - panel.threshold;
        let hi = panel.mean + panel.threshold;
        let (mut y_min, mut y_max) = panel
            .values
            .iter()
            .filter(|v| v.is_finite())
            .fold((lo, hi), |(a, b), &v| (a.min(v), b.max(v)));
        let pad = 0.08 * (y_max - y_min).max(1e-12);
        y_min -= pad;
        y_max += pad;
        let mut chart = ChartBuilder::on(area)
            .margin(8)
            .x_label_area_size(28)
            .y_label_area_size(80)
            .caption(&panel.label, (FONT, 16))
            .build_cartesian_2d(t_first..t_last, y_min..y_max)
            .map_err(draw_err(path))?;
        chart
            .configure_mesh()
            .x_desc("time [s]")
            .y_desc("% of mean")
            .label_style((FONT, 12))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(draw_err(path))?;
        let points = figure
            .time_secs
            .iter()
            .copied()
            .zip(panel.values.iter().copied())
            .filter(|(_, v)| v.is_finite());
        chart
            .draw_series(LineSeries::new(points, PALETTE[0].stroke_width(1)))
            .map_err(draw_err(path))?;
        for level in [lo, hi] {
            chart
                .draw_series(DashedLineSeries::new(
                    [(t_first, level), (t_last, level)],
                    6,
                    4,
                    PALETTE[1].stroke_width(2),
                ))
                .map_err(draw_err(path))?;
        }
        chart
            .draw_series(std::iter::once(PathElement::new(
                [(figure.onset_secs, y_min), (figure.onset_secs, y_max)],
                BLACK.stroke_width(1),
            )))
            .map_err(draw_err(path))?;
        if let Some(t_det) = figure.detection_secs {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    [(t_det, y_min), (t_det, y_max)],
                    PALETTE[2].stroke_width(2),
                )))
                .map_err(draw_err(path))?;
        }
    }
    root.present()
        .map_err(draw_err(path))
        .with_context(|| format!("writing {}", path.display()))
}

/// Draws the regime study: one subplot per entry of `plots`, x = noise scale (log axis).
pub fn draw_regimes(path: &Path, title: &str, plots: &[RatioPlot]) -> anyhow::Result<()> {
    register_font();
    let n_plots = plots.len().max(1);
    let root = BitMapBackend::new(path, (1100, 60 + 420 * n_plots as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_err(path))?;
    let (title_area, body) = root.split_vertically(50);
    title_area
        .titled(title, (FONT, 22))
        .map_err(draw_err(path))?;
    for (plot, area) in plots.iter().zip(body.split_evenly((n_plots, 1)).iter()) {
        let all = plot
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|(x, y)| x.is_finite() && y.is_finite() && *x > 0.0 && *y > 0.0);
        let (x_min, x_max, y_min, y_max) = all.fold(
            (
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ),
            |(a, b, c, d), &(x, y)| (a.min(x), b.max(x), c.min(y), d.max(y)),
        );
        let (x_min, x_max) = if x_min.is_finite() {
            (x_min / 1.3, x_max * 1.3)
        } else {
            (0.1, 10.0)
        };
        let (y_min, y_max) = if y_min.is_finite() {
            (y_min.min(1.0) / 1.5, y_max.max(1.0) * 1.5)
        } else {
            (0.1, 10.0)
        };
        let mut chart = ChartBuilder::on(area)
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(70)
            .caption(&plot.title, (FONT, 17))
            .build_cartesian_2d((x_min..x_max).log_scale(), (y_min..y_max).log_scale())
            .map_err(draw_err(path))?;
        chart
            .configure_mesh()
            .x_desc("measurement-noise scale (1 = turbine-model.md §3.4)")
            .y_desc(plot.y_label.as_str())
            .label_style((FONT, 13))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(draw_err(path))?;
        chart
            .draw_series(DashedLineSeries::new(
                [(x_min, 1.0), (x_max, 1.0)],
                3,
                3,
                BLACK.stroke_width(1),
            ))
            .map_err(draw_err(path))?;
        for (idx, series) in plot.series.iter().enumerate() {
            let color = PALETTE[idx % PALETTE.len()];
            let points: Vec<(f64, f64)> = series
                .points
                .iter()
                .copied()
                .filter(|(x, y)| x.is_finite() && y.is_finite() && *x > 0.0 && *y > 0.0)
                .collect();
            let style = color.stroke_width(2);
            if series.reference {
                chart
                    .draw_series(DashedLineSeries::new(points, 8, 5, style))
                    .map_err(draw_err(path))?
                    .label(series.label.as_str())
                    .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], style));
            } else {
                chart
                    .draw_series(LineSeries::new(points.clone(), style))
                    .map_err(draw_err(path))?
                    .label(series.label.as_str())
                    .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], style));
                chart
                    .draw_series(points.iter().map(|&p| Circle::new(p, 4, color.filled())))
                    .map_err(draw_err(path))?;
            }
        }
        chart
            .configure_series_labels()
            .label_font((FONT, 13))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(draw_err(path))?;
    }
    root.present()
        .map_err(draw_err(path))
        .with_context(|| format!("writing {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_both_kinds_of_figure() {
        let dir = tempfile::tempdir().unwrap();
        let time_secs: Vec<f64> = (0..500).map(|k| f64::from(k) * 0.1).collect();
        let values: Vec<f64> = time_secs
            .iter()
            .map(|t| (t * 3.0).sin() + if *t > 25.0 { 3.0 } else { 0.0 })
            .collect();
        let figure = ResidualFigure {
            title: "test".to_owned(),
            time_secs,
            onset_secs: 25.0,
            detection_secs: Some(25.3),
            panels: vec![ResidualPanel {
                label: "r".to_owned(),
                values,
                mean: 0.0,
                threshold: 1.5,
            }],
        };
        let png = dir.path().join("r.png");
        draw_residuals(&png, &figure).unwrap();
        assert!(std::fs::metadata(&png).unwrap().len() > 1000);
        let plot = RatioPlot {
            title: "ratios".to_owned(),
            y_label: "ratio".to_owned(),
            series: vec![
                Series {
                    label: "ours".to_owned(),
                    points: vec![(0.1, 3.0), (1.0, 1.5), (3.0, 0.8)],
                    reference: false,
                },
                Series {
                    label: "paper".to_owned(),
                    points: vec![(0.1, 12.0), (3.0, 12.0)],
                    reference: true,
                },
            ],
        };
        let png = dir.path().join("g.png");
        draw_regimes(&png, "regimes", &[plot]).unwrap();
        assert!(std::fs::metadata(&png).unwrap().len() > 1000);
    }
}
