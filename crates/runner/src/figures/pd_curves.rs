//! Detection probability against fault size (issue 15): P_d on [0, 1] against the size on a log
//! axis, each curve with its Wilson 95 % band shaded in the curve's colour; one panel per signal (or
//! per design), one line style and marker per detector, one colour per design (or signal).

use super::layout::{DataPoint, FigureLayout, Scale, Swatch};
use super::lines::{
    AxisSpec, BAND_OPACITY, CurveSpec, Interval, LinesSpec, Look, PanelSpec, lines_layout,
    probability_axis,
};
use super::style::{BLACK, Stroke};

/// One point of a P_d curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdPoint {
    /// Fault size, in the unit of [`PdCurveFigure::size_label`] (positive: a log axis).
    pub size: f64,
    /// Detection probability, in [0, 1].
    pub p_d: f64,
    /// Lower end of the Wilson 95 % interval.
    pub low: f64,
    /// Upper end of the Wilson 95 % interval.
    pub high: f64,
}

/// One P_d curve.
#[derive(Debug, Clone)]
pub struct PdCurve {
    /// Detector (line style and marker), e.g. `chi2`.
    pub detector: String,
    /// Group (colour): a design, or a signal.
    pub group: String,
    /// Points, by increasing size.
    pub points: Vec<PdPoint>,
}

/// One panel of P_d curves.
#[derive(Debug, Clone)]
pub struct PdPanel {
    /// Title, e.g. `p_ot sensor bias`.
    pub title: String,
    /// Curves.
    pub curves: Vec<PdCurve>,
}

/// P_d against fault size in small multiples.
#[derive(Debug, Clone)]
pub struct PdCurveFigure {
    /// Figure title.
    pub title: String,
    /// The size axis, with its unit, e.g. `fault size [% of mean]` (`(log)` is appended).
    pub size_label: String,
    /// Legend heading of the colours, e.g. `design`.
    pub group_title: String,
    /// Panels.
    pub panels: Vec<PdPanel>,
    /// Notes under the panels.
    pub notes: Vec<String>,
}

/// The y-axis label of a P_d panel.
pub const PD_Y_LABEL: &str = "P_d (detection probability)";
/// The legend entry of the bands.
pub const BAND_LABEL: &str = "Wilson 95 % interval";

/// The layout of a P_d figure.
#[must_use]
pub fn pd_curve_layout(figure: &PdCurveFigure) -> FigureLayout {
    lines_layout(&LinesSpec {
        title: figure.title.clone(),
        x: AxisSpec {
            label: figure.size_label.clone(),
            scale: Scale::Log10,
            range: None,
            ticks: None,
        },
        y: probability_axis(PD_Y_LABEL),
        look: Look {
            line: true,
            markers: true,
        },
        aspect: 0.75,
        diagonal: None,
        group_title: figure.group_title.clone(),
        extra_entries: vec![(
            BAND_LABEL.to_owned(),
            Swatch::Band {
                stroke: Stroke::solid(BLACK, 1),
                fill: BLACK,
                opacity: BAND_OPACITY,
            },
        )],
        panels: figure
            .panels
            .iter()
            .map(|p| PanelSpec {
                title: p.title.clone(),
                curves: p
                    .curves
                    .iter()
                    .map(|c| CurveSpec {
                        detector: c.detector.clone(),
                        group: c.group.clone(),
                        points: c
                            .points
                            .iter()
                            .map(|p| DataPoint {
                                x: p.size,
                                y: p.p_d,
                            })
                            .collect(),
                        band: c
                            .points
                            .iter()
                            .map(|p| Interval {
                                x: p.size,
                                low: p.low,
                                high: p.high,
                            })
                            .collect(),
                        whiskers: Vec::new(),
                    })
                    .collect(),
            })
            .collect(),
        notes: figure.notes.clone(),
    })
}
