//! The regime study figure: one panel per ratio (Table 1-2, classical / robust) against the
//! measurement-noise scale, both axes logarithmic. The x ticks are the scales the study ran (short
//! labels, `0.1 0.3 1 3`); every signal keeps one colour and marker over all panels; the paper's
//! ratio is black and dashed (a colour no signal uses); ratio 1 is a grey line (above it the robust
//! design wins, the paper's direction); the legend sits right of the panels.

use super::layout::{
    Axis, DataPoint, FigureLayout, Legend, Margins, Mark, Panel, PixelRect, Scale, Swatch, Tick,
    below, distinct_positive, finite_range, log_range, log_ticks, split_at_gaps, title_label,
};
use super::style::{self, BLACK, Dash, Marker, REFERENCE_GREY, SHAPES, Stroke};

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

const WIDTH_PX: u32 = 1250;
const FRAME_H_PX: i32 = 290;
/// The x-axis label of every panel.
pub(crate) const X_LABEL: &str = "measurement-noise scale (log), 1 = turbine-model.md §3.4";
/// The legend entry of the ratio-1 line.
pub(crate) const RATIO_ONE_LABEL: &str = "ratio 1 (above: the paper's direction)";
/// The ratio-1 line.
pub(crate) const RATIO_ONE: Stroke = Stroke {
    colour: REFERENCE_GREY,
    width_px: 2,
    dash: Dash::Solid,
};
const REFERENCE_DASHES: [Dash; 3] = [Dash::Dashed, Dash::DashDot, Dash::Dotted];

/// The layout of the regime figure: one panel per plot, top to bottom.
#[must_use]
pub fn regime_layout(title: &str, plots: &[RatioPlot]) -> FigureLayout {
    let title = title_label(title, WIDTH_PX);
    // One colour (and marker) per signal over the whole figure, one dash per reference line.
    let mut signals: Vec<String> = Vec::new();
    let mut references: Vec<String> = Vec::new();
    for series in plots.iter().flat_map(|p| &p.series) {
        let names = if series.reference {
            &mut references
        } else {
            &mut signals
        };
        if !names.contains(&series.label) {
            names.push(series.label.clone());
        }
    }
    let data_stroke = |idx: usize| Stroke::solid(style::palette(idx), 2);
    let data_marker = |idx: usize| Marker {
        shape: SHAPES[idx % SHAPES.len()],
        colour: style::palette(idx),
        radius_px: 5,
    };
    let reference_stroke =
        |idx: usize| Stroke::dashed(BLACK, 2, REFERENCE_DASHES[idx % REFERENCE_DASHES.len()]);
    let mut entries: Vec<(String, Swatch)> = signals
        .iter()
        .enumerate()
        .map(|(idx, name)| {
            (
                name.clone(),
                Swatch::LineMarker(data_stroke(idx), data_marker(idx)),
            )
        })
        .collect();
    entries.extend(
        references
            .iter()
            .enumerate()
            .map(|(idx, name)| (name.clone(), Swatch::Line(reference_stroke(idx)))),
    );
    entries.push((RATIO_ONE_LABEL.to_owned(), Swatch::Line(RATIO_ONE)));
    let probe = Legend::column(Some("signal"), entries.clone(), 0, 0);
    let legend_left = i32::try_from(WIDTH_PX).unwrap_or(0) - probe.frame.width() - 16;

    let x_axis = x_axis(plots);
    let axes: Vec<(Axis, Axis)> = plots
        .iter()
        .map(|plot| (x_axis.clone(), y_axis(plot)))
        .collect();
    let margins = plots
        .iter()
        .zip(&axes)
        .map(|(p, (x, y))| Panel::margins(&p.title, x, y))
        .reduce(Margins::max);
    let mut top = below(&title) + 10;
    let mut panels = Vec::with_capacity(plots.len());
    for (plot, (x, y)) in plots.iter().zip(axes) {
        let m = margins.unwrap_or_else(|| Panel::margins(&plot.title, &x, &y));
        let frame = PixelRect::new(
            m.left + 10,
            top + m.top,
            legend_left - 24 - m.right,
            top + m.top + FRAME_H_PX,
        );
        top = frame.bottom + m.bottom + 16;
        let mut marks = vec![Mark::HLine {
            y: 1.0,
            stroke: RATIO_ONE,
        }];
        for series in &plot.series {
            let points: Vec<DataPoint> = series
                .points
                .iter()
                .map(|&(x, y)| DataPoint { x, y })
                .collect();
            let pieces = split_at_gaps(&points, &x, &y);
            if series.reference {
                let idx = references
                    .iter()
                    .position(|n| *n == series.label)
                    .unwrap_or(0);
                marks.extend(pieces.into_iter().map(|points| Mark::Line {
                    points,
                    stroke: reference_stroke(idx),
                }));
            } else {
                let idx = signals.iter().position(|n| *n == series.label).unwrap_or(0);
                let finite: Vec<DataPoint> = pieces.iter().flatten().copied().collect();
                marks.extend(pieces.into_iter().filter(|p| p.len() >= 2).map(|points| {
                    Mark::Line {
                        points,
                        stroke: data_stroke(idx),
                    }
                }));
                marks.push(Mark::Markers {
                    points: finite,
                    marker: data_marker(idx),
                });
            }
        }
        panels.push(Panel {
            title: plot.title.clone(),
            frame,
            x,
            y,
            marks,
        });
    }
    let legend_top = panels.first().map_or(below(&title) + 10, |p| p.frame.top);
    let legend = Legend::column(Some("signal"), entries, legend_left, legend_top);
    FigureLayout::assemble(
        i32::try_from(WIDTH_PX).unwrap_or(0),
        title,
        panels,
        vec![legend],
        Vec::new(),
        &[],
    )
}

/// The noise scales of the study (the x values of the measured series), sorted, as ticks.
fn x_axis(plots: &[RatioPlot]) -> Axis {
    let scales = distinct_positive(
        plots
            .iter()
            .flat_map(|p| &p.series)
            .filter(|s| !s.reference)
            .flat_map(|s| s.points.iter().map(|(x, _)| *x)),
    );
    let (lo, hi) = match (scales.first(), scales.last()) {
        (Some(lo), Some(hi)) => log_range(*lo, *hi, 1.35),
        _ => (0.1, 10.0),
    };
    Axis::new(
        X_LABEL,
        Scale::Log10,
        lo,
        hi,
        scales.into_iter().map(Tick::at).collect(),
    )
}

/// A log ratio axis covering the data, the reference lines and ratio 1.
fn y_axis(plot: &RatioPlot) -> Axis {
    let values = plot
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|(_, y)| *y))
        .chain([1.0]);
    let (lo, hi) = finite_range(values, true).unwrap_or((1.0, 1.0));
    let (lo, hi) = log_range(lo, hi, 1.4);
    Axis::new(
        format!("{} (log)", plot.y_label),
        Scale::Log10,
        lo,
        hi,
        log_ticks(lo, hi),
    )
}
