//! Detection-delay distributions (issue 15): at every fault size a marker at the median delay and a
//! whisker up to the 90th percentile; sizes on a log axis, delays in seconds; one panel per signal,
//! one marker shape and line style per detector, one colour per design (or signal). Series that
//! share a size are spread sideways by a few per cent of a decade so their whiskers do not hide each
//! other; the layout's x values are those spread positions.

use super::layout::{DataPoint, FigureLayout, Scale, Tick, distinct_positive};
use super::lines::{AxisSpec, CurveSpec, Interval, LinesSpec, Look, PanelSpec, lines_layout};

/// The delay statistics at one fault size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DelayPoint {
    /// Fault size, in the unit of [`DelayFigure::size_label`] (positive: a log axis).
    pub size: f64,
    /// Median delay from the onset to the first alarm, s.
    pub median_secs: f64,
    /// 90th percentile of the delay, s.
    pub p90_secs: f64,
}

/// The delays of one detector and group over the sizes.
#[derive(Debug, Clone)]
pub struct DelaySeries {
    /// Detector (marker and line style).
    pub detector: String,
    /// Group (colour): a design, or a signal.
    pub group: String,
    /// Points, by increasing size.
    pub points: Vec<DelayPoint>,
}

/// One panel of delays.
#[derive(Debug, Clone)]
pub struct DelayPanel {
    /// Title, e.g. `T_ot sensor bias`.
    pub title: String,
    /// Series.
    pub series: Vec<DelaySeries>,
}

/// Detection delays in small multiples.
#[derive(Debug, Clone)]
pub struct DelayFigure {
    /// Figure title.
    pub title: String,
    /// The size axis, with its unit, e.g. `fault size [x MDF]` (`(log)` is appended).
    pub size_label: String,
    /// Legend heading of the colours, e.g. `design`.
    pub group_title: String,
    /// Panels.
    pub panels: Vec<DelayPanel>,
    /// Notes under the panels.
    pub notes: Vec<String>,
}

/// The y-axis label of a delay panel.
pub const DELAY_Y_LABEL: &str = "detection delay [s]";
/// The note that explains markers and whiskers.
pub const WHISKER_NOTE: &str = "Marker: median delay; whisker: up to the 90th percentile.";
/// Up to this many distinct sizes are the x ticks.
const MAX_SIZE_TICKS: usize = 6;
/// Sideways spread between neighbouring series, decades.
const DODGE_DECADES: f64 = 0.025;

/// The layout of a delay figure.
#[must_use]
pub fn delay_layout(figure: &DelayFigure) -> FigureLayout {
    let longest_secs = figure
        .panels
        .iter()
        .flat_map(|p| &p.series)
        .flat_map(|s| &s.points)
        .flat_map(|p| [p.median_secs, p.p90_secs])
        .filter(|v| v.is_finite())
        .fold(0.0_f64, f64::max);
    let top_secs = if longest_secs > 0.0 {
        longest_secs * 1.08
    } else {
        1.0
    };
    // A few sizes (1x, 2x, 4x MDF) are ticks themselves; a scan gets round ticks.
    let sizes = distinct_positive(
        figure
            .panels
            .iter()
            .flat_map(|p| &p.series)
            .flat_map(|s| s.points.iter().map(|p| p.size)),
    );
    let size_ticks =
        (sizes.len() <= MAX_SIZE_TICKS).then(|| sizes.into_iter().map(Tick::at).collect());
    let panels = figure
        .panels
        .iter()
        .map(|p| {
            let n = p.series.len() as f64;
            PanelSpec {
                title: p.title.clone(),
                curves: p
                    .series
                    .iter()
                    .enumerate()
                    .map(|(k, s)| {
                        let factor = 10f64.powf(DODGE_DECADES * (k as f64 - 0.5 * (n - 1.0)));
                        let (points, whiskers) = s
                            .points
                            .iter()
                            .map(|p| {
                                let x = p.size * factor;
                                let y = p.median_secs;
                                let whisker = Interval {
                                    x,
                                    low: y,
                                    high: p.p90_secs,
                                };
                                (DataPoint { x, y }, whisker)
                            })
                            .unzip();
                        CurveSpec {
                            detector: s.detector.clone(),
                            group: s.group.clone(),
                            points,
                            band: Vec::new(),
                            whiskers,
                        }
                    })
                    .collect(),
            }
        })
        .collect();
    lines_layout(&LinesSpec {
        title: figure.title.clone(),
        x: AxisSpec {
            label: figure.size_label.clone(),
            scale: Scale::Log10,
            range: None,
            ticks: size_ticks,
        },
        y: AxisSpec {
            label: DELAY_Y_LABEL.to_owned(),
            scale: Scale::Linear,
            range: Some((0.0, top_secs)),
            ticks: None,
        },
        look: Look {
            line: true,
            markers: true,
        },
        aspect: 0.75,
        diagonal: None,
        group_title: figure.group_title.clone(),
        extra_entries: Vec::new(),
        panels,
        notes: std::iter::once(WHISKER_NOTE.to_owned())
            .chain(figure.notes.iter().cloned())
            .collect(),
    })
}
