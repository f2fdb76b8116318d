//! ROC curves (issue 15): P_d against P_fa, both on [0, 1], as the threshold sweeps the calibration
//! distribution; one panel per fault, one line style per detector, one colour per design, the
//! chance diagonal dotted grey; the legend names detectors and designs once. The areas under the
//! curves belong in the table beside the figure.

use super::layout::{DataPoint, FigureLayout};
use super::lines::{CurveSpec, LinesSpec, Look, PanelSpec, lines_layout, probability_axis};

/// One point of a ROC curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RocPoint {
    /// False-alarm probability per test window, in [0, 1].
    pub p_fa: f64,
    /// Detection probability, in [0, 1].
    pub p_d: f64,
}

/// One ROC curve.
#[derive(Debug, Clone)]
pub struct RocCurve {
    /// Detector (line style), e.g. `cusum`.
    pub detector: String,
    /// Design (colour), e.g. `classical`.
    pub design: String,
    /// Points, in order of the threshold (from (0, 0) to (1, 1)).
    pub points: Vec<RocPoint>,
}

/// One panel of ROC curves (one fault at one size).
#[derive(Debug, Clone)]
pub struct RocPanel {
    /// Title, e.g. `p_ot sensor bias, 1x MDF`.
    pub title: String,
    /// Curves.
    pub curves: Vec<RocCurve>,
}

/// ROC curves in small multiples.
#[derive(Debug, Clone)]
pub struct RocFigure {
    /// Figure title.
    pub title: String,
    /// Panels.
    pub panels: Vec<RocPanel>,
    /// Notes under the panels.
    pub notes: Vec<String>,
}

/// The x-axis label of a ROC panel.
pub const ROC_X_LABEL: &str = "P_fa per test window";
/// The y-axis label of a ROC panel.
pub const ROC_Y_LABEL: &str = "P_d";
/// The legend entry of the diagonal.
pub const CHANCE_LABEL: &str = "chance (P_d = P_fa)";

/// The layout of a ROC figure.
#[must_use]
pub fn roc_layout(figure: &RocFigure) -> FigureLayout {
    lines_layout(&LinesSpec {
        title: figure.title.clone(),
        x: probability_axis(ROC_X_LABEL),
        y: probability_axis(ROC_Y_LABEL),
        look: Look {
            line: true,
            markers: false,
        },
        aspect: 1.0,
        diagonal: Some(CHANCE_LABEL.to_owned()),
        group_title: "design".to_owned(),
        extra_entries: Vec::new(),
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
                        group: c.design.clone(),
                        points: c
                            .points
                            .iter()
                            .map(|p| DataPoint {
                                x: p.p_fa,
                                y: p.p_d,
                            })
                            .collect(),
                        band: Vec::new(),
                        whiskers: Vec::new(),
                    })
                    .collect(),
            })
            .collect(),
        notes: figure.notes.clone(),
    })
}
