//! The residual figures (the paper's Figures 2-3): one panel per residual component over a shared
//! time axis, the fault-free band drawn as its upper and lower threshold lines, the fault onset and
//! the first alarm as vertical lines, all four named in one legend above the panels.

use super::layout::{
    Axis, DataPoint, FigureLayout, Legend, Mark, Panel, PixelRect, Scale, Swatch, below,
    finite_range, linear_ticks, padded_range, split_at_gaps, title_label,
};
use super::style::{self, ALARM, BLACK, Dash, Stroke, THRESHOLD};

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

const WIDTH_PX: u32 = 1100;
const FRAME_H_PX: i32 = 120;
/// Space between a panel's tick labels and the next panel's title, px.
const PANEL_GAP_PX: i32 = 10;

/// The residual line.
pub(crate) const RESIDUAL: Stroke = Stroke {
    colour: style::PALETTE[0],
    width_px: 1,
    dash: Dash::Solid,
};
/// The upper and lower threshold lines.
pub(crate) const BAND: Stroke = Stroke {
    colour: THRESHOLD,
    width_px: 2,
    dash: Dash::Dashed,
};
/// The fault onset.
pub(crate) const ONSET: Stroke = Stroke {
    colour: BLACK,
    width_px: 2,
    dash: Dash::Dashed,
};
/// The first alarm.
pub(crate) const ALARM_LINE: Stroke = Stroke {
    colour: ALARM,
    width_px: 2,
    dash: Dash::Solid,
};

/// The layout of a residual figure.
#[must_use]
pub fn residual_layout(figure: &ResidualFigure) -> FigureLayout {
    let title = title_label(&figure.title, WIDTH_PX);
    let (t_first, t_last) =
        finite_range(figure.time_secs.iter().copied(), false).unwrap_or((0.0, 1.0));
    let t_last = t_last.max(t_first + 1e-9);
    let onset_shown = (t_first..=t_last).contains(&figure.onset_secs);
    let alarm_shown = figure
        .detection_secs
        .filter(|t| (t_first..=t_last).contains(t));
    let mut entries = vec![
        ("residual".to_owned(), Swatch::Line(RESIDUAL)),
        (
            "upper and lower thresholds μ ± τ".to_owned(),
            Swatch::Line(BAND),
        ),
    ];
    if onset_shown {
        entries.push((
            format!("fault onset ({} s)", short_time(figure.onset_secs)),
            Swatch::Line(ONSET),
        ));
    }
    entries.push(match alarm_shown {
        Some(t) => (
            format!("alarm ({} s)", short_time(t)),
            Swatch::Line(ALARM_LINE),
        ),
        None => ("no alarm after the onset".to_owned(), Swatch::None),
    });
    let legend = Legend::row(
        entries,
        i32::try_from(WIDTH_PX / 2).unwrap_or(0),
        below(&title) + 10,
        i32::try_from(WIDTH_PX).unwrap_or(0) - 40,
    );

    let n_panels = figure.panels.len();
    let x_ticks = linear_ticks(t_first, t_last, 10);
    let axes: Vec<(Axis, Axis)> = figure
        .panels
        .iter()
        .enumerate()
        .map(|(idx, panel)| {
            let x_label = if idx + 1 == n_panels { "time [s]" } else { "" };
            let x = Axis::new(x_label, Scale::Linear, t_first, t_last, x_ticks.clone());
            let band = [panel.mean - panel.threshold, panel.mean + panel.threshold];
            let (lo, hi) = finite_range(panel.values.iter().copied().chain(band), false)
                .unwrap_or((-1.0, 1.0));
            let (lo, hi) = padded_range(lo, hi, 0.08);
            let y = Axis::new("% of mean", Scale::Linear, lo, hi, linear_ticks(lo, hi, 5));
            (x, y)
        })
        .collect();
    let margins = figure
        .panels
        .iter()
        .zip(&axes)
        .map(|(p, (x, y))| Panel::margins(&p.label, x, y))
        .reduce(super::layout::Margins::max);
    let mut top = legend.frame.bottom + 6;
    let mut panels = Vec::with_capacity(n_panels);
    for (panel, (x, y)) in figure.panels.iter().zip(axes) {
        let own = Panel::margins(&panel.label, &x, &y);
        let m = margins.unwrap_or(own);
        let frame = PixelRect::new(
            m.left + 10,
            top + m.top,
            i32::try_from(WIDTH_PX).unwrap_or(0) - m.right.max(20),
            top + m.top + FRAME_H_PX,
        );
        top = frame.bottom + own.bottom + PANEL_GAP_PX;
        let points: Vec<DataPoint> = figure
            .time_secs
            .iter()
            .zip(&panel.values)
            .map(|(&x, &y)| DataPoint { x, y })
            .collect();
        let mut marks: Vec<Mark> = split_at_gaps(&points, &x, &y)
            .into_iter()
            .map(|points| Mark::Line {
                points,
                stroke: RESIDUAL,
            })
            .collect();
        for level in [panel.mean - panel.threshold, panel.mean + panel.threshold] {
            if level.is_finite() {
                marks.push(Mark::HLine {
                    y: level,
                    stroke: BAND,
                });
            }
        }
        if onset_shown {
            marks.push(Mark::VLine {
                x: figure.onset_secs,
                stroke: ONSET,
            });
        }
        if let Some(t) = alarm_shown {
            marks.push(Mark::VLine {
                x: t,
                stroke: ALARM_LINE,
            });
        }
        panels.push(Panel {
            title: panel.label.clone(),
            frame,
            x,
            y,
            marks,
        });
    }
    FigureLayout::assemble(
        i32::try_from(WIDTH_PX).unwrap_or(0),
        title,
        panels,
        vec![legend],
        Vec::new(),
        &[],
    )
}

fn short_time(t_secs: f64) -> String {
    format!("{t_secs:.1}")
}
