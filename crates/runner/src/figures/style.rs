//! The shared look of every figure: colours, line styles, markers, font sizes, the embedded font
//! and its text metrics, and the short number format of tick labels and cell values.
//!
//! The palette is the Tableau 10 set without its grey (so a series never looks like the grid or a
//! missing cell) and without black (reserved for reference lines such as the paper's ratio). Line
//! styles encode a second categorical variable (a detector) beside the colour (a design or a
//! signal), so a figure with several detectors stays readable in grey scale too.

use std::sync::Once;

use plotters::style::{FontDesc, FontFamily, FontStyle};

/// The font family name the embedded font is registered under.
pub(crate) const FONT: &str = "sans-serif";
static FONT_BYTES: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// Registers the embedded DejaVu Sans once per process.
pub(crate) fn register_font() {
    REGISTER.call_once(|| {
        // The embedded font is a valid TrueType file; if registration ever failed, text metrics
        // fall back to an estimate and plotters reports the missing font as a drawing error.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES);
    });
}

/// Figure title, px.
pub(crate) const TITLE_PX: u32 = 24;
/// Panel title, px.
pub(crate) const PANEL_TITLE_PX: u32 = 19;
/// Axis label, px.
pub(crate) const AXIS_LABEL_PX: u32 = 17;
/// Tick label, px.
pub(crate) const TICK_PX: u32 = 15;
/// Legend entry, px.
pub(crate) const LEGEND_PX: u32 = 16;
/// Value printed in a heat-map or confusion-matrix cell, px.
pub(crate) const CELL_PX: u32 = 17;
/// Notes under a figure, px.
pub(crate) const NOTE_PX: u32 = 15;

/// An sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// Relative luminance in [0, 1] (sRGB weights, no gamma), to choose a readable text colour.
    #[must_use]
    pub fn luminance(self) -> f64 {
        (0.2126 * f64::from(self.0) + 0.7152 * f64::from(self.1) + 0.0722 * f64::from(self.2))
            / 255.0
    }

    /// Linear interpolation towards `other`, `t` in [0, 1].
    #[must_use]
    pub fn lerp(self, other: Self, t: f64) -> Self {
        let t = t.clamp(0.0, 1.0);
        let mix = |a: u8, b: u8| {
            let v = f64::from(a) + (f64::from(b) - f64::from(a)) * t;
            // Clamped to [0, 255] before the cast, so the conversion is exact.
            v.round().clamp(0.0, 255.0) as u8
        };
        Self(
            mix(self.0, other.0),
            mix(self.1, other.1),
            mix(self.2, other.2),
        )
    }
}

/// Black: reference lines (the paper's ratio, fault onset), frames and text.
pub(crate) const BLACK: Rgb = Rgb(0, 0, 0);
/// White: the background.
pub(crate) const WHITE: Rgb = Rgb(255, 255, 255);
/// Grid lines.
pub(crate) const GRID: Rgb = Rgb(228, 228, 228);
/// Panel frames and tick marks.
pub(crate) const FRAME: Rgb = Rgb(90, 90, 90);
/// Secondary reference lines (ratio 1, the ROC diagonal).
pub(crate) const REFERENCE_GREY: Rgb = Rgb(110, 110, 110);
/// Fill of a missing heat-map cell.
pub(crate) const MISSING: Rgb = Rgb(205, 205, 205);
/// Muted text (zero counts).
pub(crate) const MUTED: Rgb = Rgb(150, 150, 150);
/// Threshold band lines of the residual figures (vermilion, visible on white and distinct from the
/// residual blue and the alarm green).
pub(crate) const THRESHOLD: Rgb = Rgb(213, 94, 0);
/// The alarm line of the residual figures.
pub(crate) const ALARM: Rgb = Rgb(0, 150, 70);

/// Categorical colours, in the order they are handed out (Tableau 10 without grey).
pub(crate) const PALETTE: [Rgb; 9] = [
    Rgb(31, 119, 180),
    Rgb(214, 39, 40),
    Rgb(44, 160, 44),
    Rgb(148, 103, 189),
    Rgb(255, 127, 14),
    Rgb(140, 86, 75),
    Rgb(227, 119, 194),
    Rgb(23, 190, 207),
    Rgb(188, 189, 34),
];

/// The `idx`-th categorical colour (cycles after [`PALETTE`]).
#[must_use]
pub(crate) fn palette(idx: usize) -> Rgb {
    PALETTE[idx % PALETTE.len()]
}

/// A dash pattern.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dash {
    /// Continuous line.
    Solid,
    /// Long dashes.
    Dashed,
    /// Dots.
    Dotted,
    /// Dash, dot.
    DashDot,
}

impl Dash {
    /// On/off lengths in px, repeated along the line; empty for a solid line.
    #[must_use]
    pub fn pattern_px(self) -> &'static [f64] {
        match self {
            Self::Solid => &[],
            Self::Dashed => &[10.0, 6.0],
            Self::Dotted => &[2.5, 4.5],
            Self::DashDot => &[11.0, 4.0, 2.5, 4.0],
        }
    }
}

/// One line style per detector, in the order they are handed out.
pub(crate) const DETECTOR_DASHES: [Dash; 4] =
    [Dash::Solid, Dash::Dashed, Dash::Dotted, Dash::DashDot];

/// How a line is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stroke {
    /// Colour.
    pub colour: Rgb,
    /// Width, px.
    pub width_px: u32,
    /// Dash pattern.
    pub dash: Dash,
}

impl Stroke {
    /// A solid line.
    #[must_use]
    pub fn solid(colour: Rgb, width_px: u32) -> Self {
        Self {
            colour,
            width_px,
            dash: Dash::Solid,
        }
    }

    /// A line with a dash pattern.
    #[must_use]
    pub fn dashed(colour: Rgb, width_px: u32, dash: Dash) -> Self {
        Self {
            colour,
            width_px,
            dash,
        }
    }
}

/// Marker shapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// Filled circle.
    Circle,
    /// Filled square.
    Square,
    /// Filled triangle, apex up.
    Triangle,
    /// Filled diamond.
    Diamond,
}

/// One marker shape per detector (or per signal), in the order they are handed out.
pub(crate) const SHAPES: [Shape; 4] = [
    Shape::Circle,
    Shape::Square,
    Shape::Triangle,
    Shape::Diamond,
];

/// A point marker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Marker {
    /// Shape.
    pub shape: Shape,
    /// Fill colour.
    pub colour: Rgb,
    /// Half-size (radius), px.
    pub radius_px: u32,
}

/// A short label for a number: at most 3 significant digits, no trailing zeros, no binary-float
/// noise (`0.30000000000000004` reads `0.3`, `12.345` reads `12.3`, `1` reads `1`); beyond
/// `[1e-3, 1e5)` in magnitude an exponent (`2e-5`).
#[must_use]
pub fn short_number(value: f64) -> String {
    if !value.is_finite() {
        return "n/a".to_owned();
    }
    if value == 0.0 {
        return "0".to_owned();
    }
    let magnitude = value.abs();
    if !(1e-3..1e5).contains(&magnitude) {
        let text = format!("{value:.2e}");
        return match text.split_once('e') {
            Some((mantissa, exponent)) => format!("{}e{exponent}", trim_zeros(mantissa)),
            None => text,
        };
    }
    // Three significant digits: the number of decimals follows the decade of the value.
    let decade = magnitude.log10().floor();
    let decimals = (2.0 - decade).clamp(0.0, 5.0) as usize;
    let text = format!("{value:.decimals$}");
    let text = trim_zeros(&text).to_owned();
    if text == "-0" { "0".to_owned() } else { text }
}

fn trim_zeros(text: &str) -> &str {
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.')
    } else {
        text
    }
}

/// Text width and height in px when drawn in the embedded font at `size_px` (the layout box
/// plotters anchors text with). If the font is unavailable, an estimate of 0.6 em per character.
#[must_use]
pub(crate) fn text_size(text: &str, size_px: u32) -> (u32, u32) {
    register_font();
    let font = FontDesc::new(
        FontFamily::Name(FONT),
        f64::from(size_px),
        FontStyle::Normal,
    );
    font.box_size(text).unwrap_or_else(|_| {
        let n_chars = u32::try_from(text.chars().count()).unwrap_or(u32::MAX);
        (n_chars.saturating_mul(size_px) * 3 / 5, size_px * 4 / 5)
    })
}

/// A readable text colour on `fill`: black on light fills, white on dark ones.
#[must_use]
pub(crate) fn text_on(fill: Rgb) -> Rgb {
    if fill.luminance() > 0.5 { BLACK } else { WHITE }
}

/// The diverging map (ColorBrewer RdBu, 7 classes): `t` in [-1, 1], -1 red, 0 white, +1 blue.
#[must_use]
pub(crate) fn diverging(t: f64) -> Rgb {
    const STOPS: [Rgb; 7] = [
        Rgb(178, 24, 43),
        Rgb(239, 138, 98),
        Rgb(253, 219, 199),
        Rgb(247, 247, 247),
        Rgb(209, 229, 240),
        Rgb(103, 169, 207),
        Rgb(33, 102, 172),
    ];
    interpolate(&STOPS, 0.5 * (t.clamp(-1.0, 1.0) + 1.0))
}

/// The sequential map (ColorBrewer Blues): `t` in [0, 1], 0 white, 1 dark blue.
#[must_use]
pub(crate) fn sequential(t: f64) -> Rgb {
    const STOPS: [Rgb; 5] = [
        Rgb(255, 255, 255),
        Rgb(198, 219, 239),
        Rgb(107, 174, 214),
        Rgb(33, 113, 181),
        Rgb(8, 48, 107),
    ];
    interpolate(&STOPS, t)
}

fn interpolate(stops: &[Rgb], t: f64) -> Rgb {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.5
    };
    let n_gaps = stops.len().saturating_sub(1);
    let pos = t * n_gaps as f64;
    // `pos` lies in [0, n_gaps], so the floor is a valid index.
    let idx = (pos.floor() as usize).min(n_gaps.saturating_sub(1));
    match (stops.get(idx), stops.get(idx + 1)) {
        (Some(a), Some(b)) => a.lerp(*b, pos - idx as f64),
        (Some(a), None) => *a,
        _ => WHITE,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_numbers_read_as_a_person_writes_them() {
        let cases = [
            (0.1, "0.1"),
            (0.30000000000000004, "0.3"),
            (1.0, "1"),
            (3.0, "3"),
            (12.345, "12.3"),
            (0.031_24, "0.0312"),
            (123.4, "123"),
            (9.996, "10"),
            (-0.5, "-0.5"),
            (0.0, "0"),
            (2.5e-5, "2.5e-5"),
            (f64::NAN, "n/a"),
        ];
        for (value, expected) in cases {
            assert_eq!(short_number(value), expected, "{value}");
        }
    }

    #[test]
    fn maps_end_at_their_stops() {
        assert_eq!(diverging(-1.0), Rgb(178, 24, 43));
        assert_eq!(diverging(0.0), Rgb(247, 247, 247));
        assert_eq!(diverging(1.0), Rgb(33, 102, 172));
        assert_eq!(sequential(0.0), WHITE);
        assert_eq!(sequential(1.0), Rgb(8, 48, 107));
        assert_eq!(text_on(sequential(1.0)), WHITE);
        assert_eq!(text_on(sequential(0.0)), BLACK);
    }

    #[test]
    fn the_palette_has_no_black_grey_or_repeats() {
        for (i, a) in PALETTE.iter().enumerate() {
            assert_ne!(*a, BLACK);
            assert!(!(a.0 == a.1 && a.1 == a.2), "grey in the palette: {a:?}");
            for b in &PALETTE[i + 1..] {
                assert_ne!(a, b);
            }
        }
    }

    #[test]
    fn text_is_measured_with_the_embedded_font() {
        let (w1, h) = text_size("0.1", 15);
        let (w2, _) = text_size("0.1 0.1", 15);
        assert!(w1 > 10 && w1 < 40, "{w1}");
        assert!(w2 > 2 * w1, "{w1} {w2}");
        assert!((10..=15).contains(&h), "{h}");
    }
}
