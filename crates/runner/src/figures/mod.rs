//! PNG figures drawn with plotters. Each figure kind is a plain data struct (filled by
//! [`crate::report`]) and a pure function from it to a [`FigureLayout`] (panels, axis ranges, tick
//! labels, legend entries and their positions, colour bars, notes); [`draw()`] paints a layout with
//! plotters' bitmap backend and the embedded DejaVu Sans (`assets/`), so the pictures depend on
//! neither the fonts of the machine nor anything but the data: the same data gives the same bytes.
//!
//! Kinds: the residual figures (the paper's Figures 2-3, [`residual_layout`]), the regime study
//! ([`regime_layout`]), heat maps over two scales ([`heat_map_layout`]), confusion matrices
//! ([`confusion_layout`]), ROC curves ([`roc_layout`]), P_d against fault size
//! ([`pd_curve_layout`]) and detection delays ([`delay_layout`]). The shared look (palette, line
//! styles, fonts, number format) is in `style`, the layout types in `layout`.

mod confusion;
mod delays;
mod draw;
mod heat_map;
mod layout;
mod lines;
mod pd_curves;
mod regimes;
mod residuals;
mod roc;
mod style;

#[cfg(test)]
mod tests;

pub use self::confusion::{CONFUSION_NOTE, ConfusionFigure, UNKNOWN, confusion_layout};
pub use self::delays::{
    DELAY_Y_LABEL, DelayFigure, DelayPanel, DelayPoint, DelaySeries, WHISKER_NOTE, delay_layout,
};
pub use self::draw::draw;
pub use self::heat_map::{
    HEAT_MAP_NOTE, HeatCell, HeatMapFigure, HeatMapPanel, MISSING_TEXT, heat_map_layout,
};
pub use self::layout::{
    Axis, ColorBar, ColourScale, DataPoint, Extent, FigureLayout, HAlign, Label, Legend,
    LegendEntry, Margins, Mark, Panel, PixelRect, Scale, Swatch, Tick, VAlign,
};
pub use self::pd_curves::{
    BAND_LABEL, PD_Y_LABEL, PdCurve, PdCurveFigure, PdPanel, PdPoint, pd_curve_layout,
};
pub use self::regimes::{RatioPlot, Series, regime_layout};
pub use self::residuals::{ResidualFigure, ResidualPanel, residual_layout};
pub use self::roc::{
    CHANCE_LABEL, ROC_X_LABEL, ROC_Y_LABEL, RocCurve, RocFigure, RocPanel, RocPoint, roc_layout,
};
pub use self::style::{Dash, Marker, Rgb, Shape, Stroke, short_number};
