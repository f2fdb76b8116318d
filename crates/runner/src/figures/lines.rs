//! The shared engine of the line figures with several series (ROC curves, P_d against fault size,
//! detection delays): small multiples in a grid, one line style and marker shape per detector, one
//! colour per group (a design or a signal), consistent over all panels, and two legends right of
//! the panels (detectors as black line styles, groups as colours) plus the reference marks.

use super::layout::{
    Axis, DataPoint, FigureLayout, Legend, Mark, Panel, PixelRect, Scale, Swatch, Tick, below,
    finite_range, linear_ticks, log_range, log_ticks, padded_range, split_at_gaps, title_label,
};
use super::style::{self, BLACK, DETECTOR_DASHES, Marker, REFERENCE_GREY, SHAPES, Stroke};

/// A vertical interval at an x: a band vertex or a whisker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Interval {
    pub(crate) x: f64,
    pub(crate) low: f64,
    pub(crate) high: f64,
}

/// How the points of a curve are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Look {
    /// A line through the points.
    pub(crate) line: bool,
    /// A marker at every point.
    pub(crate) markers: bool,
}

/// One curve of a panel.
#[derive(Debug, Clone)]
pub(crate) struct CurveSpec {
    pub(crate) detector: String,
    pub(crate) group: String,
    pub(crate) points: Vec<DataPoint>,
    /// A shaded band (drawn behind every line).
    pub(crate) band: Vec<Interval>,
    /// Whiskers (e.g. median to 90th percentile).
    pub(crate) whiskers: Vec<Interval>,
}

/// One panel.
#[derive(Debug, Clone)]
pub(crate) struct PanelSpec {
    pub(crate) title: String,
    pub(crate) curves: Vec<CurveSpec>,
}

/// One axis: label, scale and an optional fixed range (else the data's, padded).
#[derive(Debug, Clone)]
pub(crate) struct AxisSpec {
    pub(crate) label: String,
    pub(crate) scale: Scale,
    pub(crate) range: Option<(f64, f64)>,
    /// Ticks for a fixed range (else automatic).
    pub(crate) ticks: Option<Vec<Tick>>,
}

/// A whole line figure.
#[derive(Debug, Clone)]
pub(crate) struct LinesSpec {
    pub(crate) title: String,
    pub(crate) x: AxisSpec,
    pub(crate) y: AxisSpec,
    pub(crate) look: Look,
    /// Frame height over width.
    pub(crate) aspect: f64,
    /// The diagonal y = x (a ROC's chance line), with its legend text.
    pub(crate) diagonal: Option<String>,
    /// Legend heading of the groups, e.g. `design`.
    pub(crate) group_title: String,
    /// Extra legend entries (e.g. what a band or whisker means).
    pub(crate) extra_entries: Vec<(String, Swatch)>,
    pub(crate) panels: Vec<PanelSpec>,
    pub(crate) notes: Vec<String>,
}

/// A legend to place: its heading and entries.
type LegendSpec<'a> = (Option<&'a str>, Vec<(String, Swatch)>);

/// The line style of the `idx`-th detector.
pub(crate) fn detector_stroke(idx: usize, colour: style::Rgb) -> Stroke {
    Stroke::dashed(colour, 2, DETECTOR_DASHES[idx % DETECTOR_DASHES.len()])
}

/// The marker of the `idx`-th detector.
pub(crate) fn detector_marker(idx: usize, colour: style::Rgb) -> Marker {
    Marker {
        shape: SHAPES[idx % SHAPES.len()],
        colour,
        radius_px: 5,
    }
}

/// The diagonal of a ROC panel.
pub(crate) const DIAGONAL: Stroke = Stroke {
    colour: REFERENCE_GREY,
    width_px: 1,
    dash: style::Dash::Dotted,
};

/// Names in order of first appearance.
fn first_seen<'a>(names: impl Iterator<Item = &'a String>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for name in names {
        if !out.contains(name) {
            out.push(name.clone());
        }
    }
    out
}

/// The grid of panels: up to 4 per row.
fn grid_columns(n_panels: usize) -> usize {
    match n_panels {
        0..=3 => n_panels.max(1),
        4 => 2,
        5 | 6 => 3,
        _ => 4,
    }
}

pub(crate) fn lines_layout(spec: &LinesSpec) -> FigureLayout {
    let curves = || spec.panels.iter().flat_map(|p| &p.curves);
    let detectors = first_seen(curves().map(|c| &c.detector));
    let groups = first_seen(curves().map(|c| &c.group));
    let legend_specs = legend_specs(spec, &detectors, &groups);
    let legend_w = legend_specs
        .iter()
        .map(|(title, entries)| Legend::column(*title, entries.clone(), 0, 0).frame.width())
        .max()
        .unwrap_or(0);

    let n_cols = grid_columns(spec.panels.len());
    let width: i32 = if n_cols >= 4 {
        1600
    } else if n_cols == 3 {
        1400
    } else {
        1200
    };
    let x_axis = axis(&spec.x, curves().flat_map(x_values));
    let y_axis = axis(&spec.y, curves().flat_map(y_values));
    let margins = Panel::shared_margins(
        spec.panels.iter().map(|p| p.title.as_str()),
        &x_axis,
        &y_axis,
    );
    let legend_left = width - legend_w - 16;
    let cell_w = (legend_left - 20) / n_cols as i32;
    let frame_w = (cell_w - margins.left - margins.right).max(120);
    let frame_h = ((f64::from(frame_w) * spec.aspect).round() as i32).clamp(160, 420);
    let cell_h = margins.top + frame_h + margins.bottom + 8;
    let title = title_label(&spec.title, u32::try_from(width).unwrap_or(1200));
    let top0 = below(&title) + 10;

    let mut panels = Vec::new();
    for (idx, panel) in spec.panels.iter().enumerate() {
        let (row, col) = ((idx / n_cols) as i32, (idx % n_cols) as i32);
        let left = 10 + col * cell_w + margins.left;
        let top = top0 + row * cell_h + margins.top;
        let frame = PixelRect::new(left, top, left + frame_w, top + frame_h);
        let mut x = x_axis.clone();
        let mut y = y_axis.clone();
        // Axis labels on the outer panels only (the bottom of each column, the left column).
        if idx + n_cols < spec.panels.len() {
            x.label.clear();
        }
        if col > 0 {
            y.label.clear();
        }
        let marks = panel_marks(spec, panel, &x, &y, &detectors, &groups);
        panels.push(Panel {
            title: panel.title.clone(),
            frame,
            x,
            y,
            marks,
        });
    }
    let mut legends = Vec::new();
    let mut legend_top = panels.first().map_or(top0, |p| p.frame.top);
    for (title, entries) in legend_specs {
        let legend = Legend::column(title, entries, legend_left, legend_top);
        legend_top = legend.frame.bottom + 12;
        legends.push(legend);
    }
    FigureLayout::assemble(width, title, panels, legends, Vec::new(), &spec.notes)
}

/// The legends: detectors (black, by line style and marker), groups (by colour), references.
fn legend_specs<'a>(
    spec: &'a LinesSpec,
    detectors: &[String],
    groups: &[String],
) -> Vec<LegendSpec<'a>> {
    let detector_swatch = |idx: usize| {
        let stroke = detector_stroke(idx, BLACK);
        match (spec.look.line, spec.look.markers) {
            (true, true) => Swatch::LineMarker(stroke, detector_marker(idx, BLACK)),
            (false, true) => Swatch::Marker(detector_marker(idx, BLACK)),
            _ => Swatch::Line(stroke),
        }
    };
    let detector_entries: Vec<(String, Swatch)> = detectors
        .iter()
        .enumerate()
        .map(|(idx, d)| (d.clone(), detector_swatch(idx)))
        .collect();
    let group_entries: Vec<(String, Swatch)> = groups
        .iter()
        .enumerate()
        .map(|(idx, g)| {
            (
                g.clone(),
                Swatch::Line(Stroke::solid(style::palette(idx), 4)),
            )
        })
        .collect();
    let mut reference_entries = spec.extra_entries.clone();
    if let Some(text) = &spec.diagonal {
        reference_entries.push((text.clone(), Swatch::Line(DIAGONAL)));
    }
    [
        (Some("detector"), detector_entries),
        (Some(spec.group_title.as_str()), group_entries),
        (None, reference_entries),
    ]
    .into_iter()
    .filter(|(_, entries)| !entries.is_empty())
    .collect()
}

/// The marks of one panel: the diagonal, the confidence bands under every curve, then each
/// curve's whiskers, line pieces (broken at gaps) and markers.
fn panel_marks(
    spec: &LinesSpec,
    panel: &PanelSpec,
    x: &Axis,
    y: &Axis,
    detectors: &[String],
    groups: &[String],
) -> Vec<Mark> {
    let detector_of = |c: &CurveSpec| detectors.iter().position(|d| *d == c.detector).unwrap_or(0);
    let group_of = |c: &CurveSpec| groups.iter().position(|g| *g == c.group).unwrap_or(0);
    let mut marks = Vec::new();
    if spec.diagonal.is_some() {
        let (lo, hi) = (x.min.max(y.min), x.max.min(y.max));
        marks.push(Mark::Line {
            points: vec![DataPoint { x: lo, y: lo }, DataPoint { x: hi, y: hi }],
            stroke: DIAGONAL,
        });
    }
    for curve in &panel.curves {
        let band: Vec<&Interval> = curve
            .band
            .iter()
            .filter(|b| x.contains(b.x) && y.contains(b.low) && y.contains(b.high))
            .collect();
        if band.len() >= 2 {
            let mut polygon: Vec<DataPoint> = band
                .iter()
                .map(|b| DataPoint { x: b.x, y: b.high })
                .collect();
            polygon.extend(band.iter().rev().map(|b| DataPoint { x: b.x, y: b.low }));
            marks.push(Mark::Fill {
                polygon,
                colour: style::palette(group_of(curve)),
                opacity: BAND_OPACITY,
            });
        }
    }
    for curve in &panel.curves {
        let colour = style::palette(group_of(curve));
        let d = detector_of(curve);
        let pieces = split_at_gaps(&curve.points, x, y);
        for whisker in curve
            .whiskers
            .iter()
            .filter(|w| x.contains(w.x) && y.contains(w.low) && y.contains(w.high))
        {
            marks.push(Mark::Whisker {
                x: whisker.x,
                low: whisker.low,
                high: whisker.high,
                stroke: Stroke::solid(colour, 2),
            });
        }
        if spec.look.line {
            let stroke = if spec.look.markers {
                Stroke {
                    width_px: 1,
                    ..detector_stroke(d, colour)
                }
            } else {
                detector_stroke(d, colour)
            };
            marks.extend(
                pieces
                    .iter()
                    .filter(|p| p.len() >= 2)
                    .map(|points| Mark::Line {
                        points: points.clone(),
                        stroke,
                    }),
            );
        }
        if spec.look.markers {
            marks.push(Mark::Markers {
                points: pieces.into_iter().flatten().collect(),
                marker: detector_marker(d, colour),
            });
        }
    }
    marks
}

/// Opacity of a confidence band.
pub(crate) const BAND_OPACITY: f64 = 0.12;

fn x_values(curve: &CurveSpec) -> Vec<f64> {
    curve
        .points
        .iter()
        .map(|p| p.x)
        .chain(curve.band.iter().map(|b| b.x))
        .chain(curve.whiskers.iter().map(|w| w.x))
        .collect()
}

fn y_values(curve: &CurveSpec) -> Vec<f64> {
    curve
        .points
        .iter()
        .map(|p| p.y)
        .chain(curve.band.iter().flat_map(|b| [b.low, b.high]))
        .chain(curve.whiskers.iter().flat_map(|w| [w.low, w.high]))
        .collect()
}

/// The axis of the figure: the fixed range, or the data's range padded (by 5 % linear, by a factor
/// 1.3 on a log axis).
fn axis(spec: &AxisSpec, values: impl Iterator<Item = f64>) -> Axis {
    let log = spec.scale == Scale::Log10;
    let (lo, hi) = match spec.range {
        Some(range) => range,
        None => {
            let (lo, hi) =
                finite_range(values, log).unwrap_or(if log { (1.0, 10.0) } else { (0.0, 1.0) });
            if log {
                log_range(lo, hi, 1.3)
            } else {
                padded_range(lo, hi, 0.05)
            }
        }
    };
    let ticks = spec.ticks.clone().unwrap_or_else(|| {
        if log {
            log_ticks(lo, hi)
        } else {
            linear_ticks(lo, hi, 6)
        }
    });
    let label = if log {
        format!("{} (log)", spec.label)
    } else {
        spec.label.clone()
    };
    Axis::new(label, spec.scale, lo, hi, ticks)
}

/// Ticks 0, 0.2, ..., 1 on a probability axis drawn over [-0.02, 1.02].
pub(crate) fn probability_axis(label: &str) -> AxisSpec {
    AxisSpec {
        label: label.to_owned(),
        scale: Scale::Linear,
        range: Some((-0.02, 1.02)),
        ticks: Some(linear_ticks(0.0, 1.0, 5)),
    }
}
