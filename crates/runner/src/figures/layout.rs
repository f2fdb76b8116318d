//! The layout of a figure as a plain value: panels with their pixel frames, axis ranges, ticks and
//! labels, the marks in data coordinates, legends with their entries and positions, colour bars and
//! notes. Every figure kind turns its data into a [`FigureLayout`]; [`super::draw()`] only paints
//! it, so tests can inspect what a reader will see (tick label strings, legend entries, extents,
//! text boxes) without decoding pixels.
//!
//! Coordinates: pixels from the top-left corner of the image (x right, y down); data coordinates
//! inside a panel map linearly (or logarithmically, base 10) onto its frame.

use super::style::{
    self, AXIS_LABEL_PX, BLACK, LEGEND_PX, Marker, PANEL_TITLE_PX, Rgb, Stroke, TICK_PX,
    short_number, text_size,
};

/// A rectangle in pixels, edges included (`left <= right`, `top <= bottom`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PixelRect {
    /// Left edge, px.
    pub left: i32,
    /// Top edge, px.
    pub top: i32,
    /// Right edge, px.
    pub right: i32,
    /// Bottom edge, px.
    pub bottom: i32,
}

impl PixelRect {
    /// The rectangle with these edges.
    #[must_use]
    pub fn new(left: i32, top: i32, right: i32, bottom: i32) -> Self {
        Self {
            left,
            top,
            right,
            bottom,
        }
    }

    /// Width, px.
    #[must_use]
    pub fn width(&self) -> i32 {
        self.right - self.left
    }

    /// Height, px.
    #[must_use]
    pub fn height(&self) -> i32 {
        self.bottom - self.top
    }

    /// The two rectangles share interior pixels (touching edges do not count).
    #[must_use]
    pub fn overlaps(&self, other: &Self) -> bool {
        self.left < other.right
            && other.left < self.right
            && self.top < other.bottom
            && other.top < self.bottom
    }

    /// `other` lies inside this rectangle.
    #[must_use]
    pub fn contains(&self, other: &Self) -> bool {
        self.left <= other.left
            && other.right <= self.right
            && self.top <= other.top
            && other.bottom <= self.bottom
    }

    /// The smallest rectangle holding both.
    #[must_use]
    pub fn union(&self, other: &Self) -> Self {
        Self::new(
            self.left.min(other.left),
            self.top.min(other.top),
            self.right.max(other.right),
            self.bottom.max(other.bottom),
        )
    }
}

/// Horizontal anchor of a text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HAlign {
    /// The anchor is the left end.
    Left,
    /// The anchor is the middle.
    Center,
    /// The anchor is the right end.
    Right,
}

/// Vertical anchor of a text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VAlign {
    /// The anchor is the top.
    Top,
    /// The anchor is the middle.
    Center,
    /// The anchor is the bottom.
    Bottom,
}

/// A text at a pixel position.
#[derive(Debug, Clone, PartialEq)]
pub struct Label {
    /// The text.
    pub text: String,
    /// Anchor x, px.
    pub x_px: i32,
    /// Anchor y, px.
    pub y_px: i32,
    /// Font size, px.
    pub size_px: u32,
    /// Horizontal anchor (along the text).
    pub h_align: HAlign,
    /// Vertical anchor (across the text).
    pub v_align: VAlign,
    /// Rotated a quarter turn counter-clockwise (reads bottom to top).
    pub vertical: bool,
    /// Colour.
    pub colour: Rgb,
}

impl Label {
    /// A black horizontal text centred on (`x_px`, `y_px`).
    #[must_use]
    pub fn new(text: impl Into<String>, x_px: i32, y_px: i32, size_px: u32) -> Self {
        Self {
            text: text.into(),
            x_px,
            y_px,
            size_px,
            h_align: HAlign::Center,
            v_align: VAlign::Center,
            vertical: false,
            colour: BLACK,
        }
    }

    /// The same text with another anchor.
    #[must_use]
    pub fn anchored(mut self, h_align: HAlign, v_align: VAlign) -> Self {
        self.h_align = h_align;
        self.v_align = v_align;
        self
    }

    /// The same text, rotated to read bottom to top.
    #[must_use]
    pub fn rotated(mut self) -> Self {
        self.vertical = true;
        self
    }

    /// The same text in another colour.
    #[must_use]
    pub fn coloured(mut self, colour: Rgb) -> Self {
        self.colour = colour;
        self
    }

    /// The box the text occupies (the layout box plotters anchors it with).
    #[must_use]
    pub fn bounds(&self) -> PixelRect {
        let (w, h) = text_size(&self.text, self.size_px);
        let (w, h) = (to_i32(w), to_i32(h));
        let du = match self.h_align {
            HAlign::Left => 0,
            HAlign::Center => -w / 2,
            HAlign::Right => -w,
        };
        let dv = match self.v_align {
            VAlign::Top => 0,
            VAlign::Center => -h / 2,
            VAlign::Bottom => -h,
        };
        if self.vertical {
            // plotters' quarter turn maps the text's own (u, v) to (v, -u).
            PixelRect::new(
                self.x_px + dv,
                self.y_px - (du + w),
                self.x_px + dv + h,
                self.y_px - du,
            )
        } else {
            PixelRect::new(
                self.x_px + du,
                self.y_px + dv,
                self.x_px + du + w,
                self.y_px + dv + h,
            )
        }
    }
}

fn to_i32(v: u32) -> i32 {
    i32::try_from(v).unwrap_or(i32::MAX)
}

/// The mapping of an axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// Linear.
    Linear,
    /// Logarithmic, base 10 (positive values only).
    Log10,
}

/// A tick: its position in data units and its label.
#[derive(Debug, Clone, PartialEq)]
pub struct Tick {
    /// Position, data units.
    pub value: f64,
    /// Label text.
    pub label: String,
}

impl Tick {
    /// A tick labelled with [`short_number`].
    #[must_use]
    pub fn at(value: f64) -> Self {
        Self {
            value,
            label: short_number(value),
        }
    }
}

/// One axis of a panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Axis label (with units); empty for none.
    pub label: String,
    /// Linear or logarithmic.
    pub scale: Scale,
    /// Lower end of the range, data units.
    pub min: f64,
    /// Upper end of the range, data units.
    pub max: f64,
    /// Ticks, inside the range.
    pub ticks: Vec<Tick>,
    /// Grid lines at the ticks.
    pub grid: bool,
    /// Tick labels rotated a quarter turn (long category names on an x axis).
    pub rotate_labels: bool,
}

impl Axis {
    /// An axis with a grid and horizontal tick labels.
    #[must_use]
    pub fn new(
        label: impl Into<String>,
        scale: Scale,
        min: f64,
        max: f64,
        ticks: Vec<Tick>,
    ) -> Self {
        Self {
            label: label.into(),
            scale,
            min,
            max,
            ticks,
            grid: true,
            rotate_labels: false,
        }
    }

    /// A categorical axis: `labels[i]` at `i + 0.5` on `[0, n]`, no grid.
    #[must_use]
    pub fn categories(label: impl Into<String>, labels: &[String]) -> Self {
        let ticks = labels
            .iter()
            .enumerate()
            .map(|(i, text)| Tick {
                value: i as f64 + 0.5,
                label: text.clone(),
            })
            .collect();
        Self {
            grid: false,
            ..Self::new(label, Scale::Linear, 0.0, labels.len() as f64, ticks)
        }
    }

    /// The tick labels, in order.
    #[must_use]
    pub fn tick_labels(&self) -> Vec<&str> {
        self.ticks.iter().map(|t| t.label.as_str()).collect()
    }

    /// Position of `value` along the axis, 0 at `min` and 1 at `max`; `None` where the scale is
    /// undefined (non-finite, or not positive on a log axis) or the range is empty.
    #[must_use]
    pub fn fraction(&self, value: f64) -> Option<f64> {
        let (lo, hi, v) = match self.scale {
            Scale::Linear => (self.min, self.max, value),
            Scale::Log10 => {
                if !(value > 0.0 && self.min > 0.0 && self.max > 0.0) {
                    return None;
                }
                (self.min.log10(), self.max.log10(), value.log10())
            }
        };
        let span = hi - lo;
        if !(v.is_finite() && span.is_finite() && span > 0.0) {
            return None;
        }
        Some((v - lo) / span)
    }

    /// `value` lies in the range (within a relative 1e-9 of it).
    #[must_use]
    pub fn contains(&self, value: f64) -> bool {
        self.fraction(value)
            .is_some_and(|f| (-1e-9..=1.0 + 1e-9).contains(&f))
    }

    /// The value at `fraction` of the range (inverse of [`Self::fraction`]).
    #[must_use]
    pub fn value_at(&self, fraction: f64) -> f64 {
        match self.scale {
            Scale::Linear => self.min + fraction * (self.max - self.min),
            Scale::Log10 => {
                let (lo, hi) = (self.min.log10(), self.max.log10());
                10f64.powf(lo + fraction * (hi - lo))
            }
        }
    }
}

/// A point in data coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DataPoint {
    /// x, data units.
    pub x: f64,
    /// y, data units.
    pub y: f64,
}

/// Something drawn inside a panel, in data coordinates.
#[derive(Debug, Clone, PartialEq)]
pub enum Mark {
    /// A polyline (finite points only: a gap in the data is two lines).
    Line {
        /// Vertices.
        points: Vec<DataPoint>,
        /// Line style.
        stroke: Stroke,
    },
    /// Point markers.
    Markers {
        /// Positions.
        points: Vec<DataPoint>,
        /// Marker style.
        marker: Marker,
    },
    /// A filled polygon (a confidence band), drawn translucent.
    Fill {
        /// Vertices, in order around the polygon.
        polygon: Vec<DataPoint>,
        /// Colour.
        colour: Rgb,
        /// Opacity in [0, 1].
        opacity: f64,
    },
    /// A vertical line over the whole panel height.
    VLine {
        /// Position, data units.
        x: f64,
        /// Line style.
        stroke: Stroke,
    },
    /// A horizontal line over the whole panel width.
    HLine {
        /// Position, data units.
        y: f64,
        /// Line style.
        stroke: Stroke,
    },
    /// A vertical whisker from `low` to `high` with short caps.
    Whisker {
        /// Position, data units.
        x: f64,
        /// Lower end, data units.
        low: f64,
        /// Upper end, data units.
        high: f64,
        /// Line style.
        stroke: Stroke,
    },
    /// A filled cell of a heat map or matrix, with an optional centred text.
    Cell {
        /// Lower-left corner.
        from: DataPoint,
        /// Upper-right corner.
        to: DataPoint,
        /// Fill colour.
        fill: Rgb,
        /// Text in the cell.
        text: Option<String>,
        /// Text colour.
        text_colour: Rgb,
        /// A missing value: crossed by a diagonal.
        crossed: bool,
    },
}

impl Mark {
    /// Every data coordinate of the mark: (xs, ys). A vertical line has no y, a horizontal one no x.
    #[must_use]
    pub fn coordinates(&self) -> (Vec<f64>, Vec<f64>) {
        let split = |points: &[DataPoint]| -> (Vec<f64>, Vec<f64>) {
            (
                points.iter().map(|p| p.x).collect(),
                points.iter().map(|p| p.y).collect(),
            )
        };
        match self {
            Self::Line { points, .. } | Self::Markers { points, .. } => split(points),
            Self::Fill { polygon, .. } => split(polygon),
            Self::VLine { x, .. } => (vec![*x], Vec::new()),
            Self::HLine { y, .. } => (Vec::new(), vec![*y]),
            Self::Whisker { x, low, high, .. } => (vec![*x], vec![*low, *high]),
            Self::Cell { from, to, .. } => (vec![from.x, to.x], vec![from.y, to.y]),
        }
    }
}

/// The range of the data of a panel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extent {
    /// Smallest x.
    pub x_min: f64,
    /// Largest x.
    pub x_max: f64,
    /// Smallest y.
    pub y_min: f64,
    /// Largest y.
    pub y_max: f64,
}

/// Tick mark length outside the frame, px.
pub(crate) const TICK_LEN_PX: i32 = 5;
/// Gap between a tick mark and its label, px.
const TICK_GAP_PX: i32 = 4;
/// Gap between tick labels and the axis label, px.
const LABEL_GAP_PX: i32 = 8;
/// Gap between the panel title and the frame, px.
const TITLE_GAP_PX: i32 = 8;

/// One panel: a frame in pixels, two axes and the marks.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Title above the frame; empty for none.
    pub title: String,
    /// The data area, px.
    pub frame: PixelRect,
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// Marks, drawn in order (first at the back).
    pub marks: Vec<Mark>,
}

/// Space a panel needs around its frame for its title, tick labels and axis labels, px.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Margins {
    /// Left of the frame.
    pub left: i32,
    /// Above the frame.
    pub top: i32,
    /// Right of the frame.
    pub right: i32,
    /// Below the frame.
    pub bottom: i32,
}

impl Margins {
    /// The larger of two margins, side by side (to align stacked panels).
    #[must_use]
    pub fn max(self, other: Self) -> Self {
        Self {
            left: self.left.max(other.left),
            top: self.top.max(other.top),
            right: self.right.max(other.right),
            bottom: self.bottom.max(other.bottom),
        }
    }
}

impl Panel {
    /// The margins that fit every one of these titles over the same axes.
    #[must_use]
    pub(crate) fn shared_margins<'a>(
        titles: impl IntoIterator<Item = &'a str>,
        x: &Axis,
        y: &Axis,
    ) -> Margins {
        titles
            .into_iter()
            .map(|title| Self::margins(title, x, y))
            .fold(Self::margins("", x, y), Margins::max)
    }

    /// The margins a panel with this title and these axes needs.
    #[must_use]
    pub fn margins(title: &str, x: &Axis, y: &Axis) -> Margins {
        let y_ticks_w = widest(&y.ticks);
        let x_ticks_h = x_tick_depth(x);
        let label_h = to_i32(text_size("Ag", AXIS_LABEL_PX).1);
        let left = TICK_LEN_PX
            + TICK_GAP_PX
            + y_ticks_w
            + if y.label.is_empty() {
                0
            } else {
                LABEL_GAP_PX + label_h
            }
            + 6;
        let bottom = TICK_LEN_PX
            + TICK_GAP_PX
            + x_ticks_h
            + if x.label.is_empty() {
                0
            } else {
                LABEL_GAP_PX + label_h
            }
            + 6;
        let top = if title.is_empty() {
            8
        } else {
            to_i32(text_size(title, PANEL_TITLE_PX).1) + TITLE_GAP_PX + 6
        };
        let right = if x.rotate_labels {
            8
        } else {
            x.ticks
                .last()
                .map_or(8, |t| to_i32(text_size(&t.label, TICK_PX).0) / 2 + 4)
                .max(8)
        };
        Margins {
            left,
            top,
            right,
            bottom,
        }
    }

    /// Pixel position of a data point (sub-pixel), `None` where a scale is undefined.
    #[must_use]
    pub fn to_px(&self, x: f64, y: f64) -> Option<(f64, f64)> {
        Some((self.x_px(x)?, self.y_px(y)?))
    }

    /// Pixel column of `x`.
    #[must_use]
    pub fn x_px(&self, x: f64) -> Option<f64> {
        let f = self.x.fraction(x)?;
        Some(f64::from(self.frame.left) + f * f64::from(self.frame.width()))
    }

    /// Pixel row of `y` (up is smaller).
    #[must_use]
    pub fn y_px(&self, y: f64) -> Option<f64> {
        let f = self.y.fraction(y)?;
        Some(f64::from(self.frame.bottom) - f * f64::from(self.frame.height()))
    }

    /// The range of every coordinate of the marks; `None` without marks.
    #[must_use]
    pub fn data_extent(&self) -> Option<Extent> {
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for mark in &self.marks {
            let (mx, my) = mark.coordinates();
            xs.extend(mx);
            ys.extend(my);
        }
        let range = |v: &[f64]| {
            v.iter().fold(None, |acc: Option<(f64, f64)>, &x| {
                Some(acc.map_or((x, x), |(a, b)| (a.min(x), b.max(x))))
            })
        };
        let (x_min, x_max) = range(&xs)?;
        let (y_min, y_max) = range(&ys)?;
        Some(Extent {
            x_min,
            x_max,
            y_min,
            y_max,
        })
    }

    /// Every coordinate of every mark lies inside the axis ranges (and is valid on a log axis).
    #[must_use]
    pub fn data_inside_axes(&self) -> bool {
        self.marks.iter().all(|mark| {
            let (xs, ys) = mark.coordinates();
            xs.iter().all(|&v| self.x.contains(v)) && ys.iter().all(|&v| self.y.contains(v))
        })
    }

    /// The panel title, centred above the frame.
    #[must_use]
    pub fn title_label(&self) -> Option<Label> {
        (!self.title.is_empty()).then(|| {
            Label::new(
                self.title.clone(),
                (self.frame.left + self.frame.right) / 2,
                self.frame.top - TITLE_GAP_PX,
                PANEL_TITLE_PX,
            )
            .anchored(HAlign::Center, VAlign::Bottom)
        })
    }

    /// The x tick labels, below the frame.
    #[must_use]
    pub fn x_tick_labels(&self) -> Vec<Label> {
        let y = self.frame.bottom + TICK_LEN_PX + TICK_GAP_PX;
        self.x
            .ticks
            .iter()
            .filter_map(|t| {
                let x = self.x_px(t.value)?.round() as i32;
                let label = Label::new(t.label.clone(), x, y, TICK_PX);
                Some(if self.x.rotate_labels {
                    label.anchored(HAlign::Right, VAlign::Center).rotated()
                } else {
                    label.anchored(HAlign::Center, VAlign::Top)
                })
            })
            .collect()
    }

    /// The y tick labels, left of the frame.
    #[must_use]
    pub fn y_tick_labels(&self) -> Vec<Label> {
        let x = self.frame.left - TICK_LEN_PX - TICK_GAP_PX;
        label_column(&self.y.ticks, x, HAlign::Right, |v| self.y_px(v))
    }

    /// The x axis label, below the tick labels.
    #[must_use]
    pub fn x_axis_label(&self) -> Option<Label> {
        (!self.x.label.is_empty()).then(|| {
            let y = self.frame.bottom
                + TICK_LEN_PX
                + TICK_GAP_PX
                + x_tick_depth(&self.x)
                + LABEL_GAP_PX;
            Label::new(
                self.x.label.clone(),
                (self.frame.left + self.frame.right) / 2,
                y,
                AXIS_LABEL_PX,
            )
            .anchored(HAlign::Center, VAlign::Top)
        })
    }

    /// The y axis label, rotated, left of the tick labels.
    #[must_use]
    pub fn y_axis_label(&self) -> Option<Label> {
        (!self.y.label.is_empty()).then(|| {
            let x =
                self.frame.left - TICK_LEN_PX - TICK_GAP_PX - widest(&self.y.ticks) - LABEL_GAP_PX;
            Label::new(
                self.y.label.clone(),
                x,
                (self.frame.top + self.frame.bottom) / 2,
                AXIS_LABEL_PX,
            )
            .anchored(HAlign::Center, VAlign::Bottom)
            .rotated()
        })
    }

    /// Every text of the panel: title, tick labels and axis labels.
    #[must_use]
    pub fn labels(&self) -> Vec<Label> {
        let mut out: Vec<Label> = self.title_label().into_iter().collect();
        out.extend(self.x_tick_labels());
        out.extend(self.y_tick_labels());
        out.extend(self.x_axis_label());
        out.extend(self.y_axis_label());
        out
    }

    /// The frame with every text of the panel.
    #[must_use]
    pub fn outer_bounds(&self) -> PixelRect {
        self.labels()
            .iter()
            .fold(self.frame, |acc, label| acc.union(&label.bounds()))
    }
}

fn x_tick_depth(x: &Axis) -> i32 {
    x.ticks
        .iter()
        .map(|t| {
            let (w, h) = text_size(&t.label, TICK_PX);
            to_i32(if x.rotate_labels { w } else { h })
        })
        .max()
        .unwrap_or(0)
}

/// The width of the widest tick label, px.
fn widest(ticks: &[Tick]) -> i32 {
    ticks
        .iter()
        .map(|t| to_i32(text_size(&t.label, TICK_PX).0))
        .max()
        .unwrap_or(0)
}

/// Tick labels stacked at the rows `y_px` gives, anchored at column `x`.
fn label_column(
    ticks: &[Tick],
    x: i32,
    h_align: HAlign,
    y_px: impl Fn(f64) -> Option<f64>,
) -> Vec<Label> {
    ticks
        .iter()
        .filter_map(|t| {
            let y = y_px(t.value)?.round() as i32;
            Some(Label::new(t.label.clone(), x, y, TICK_PX).anchored(h_align, VAlign::Center))
        })
        .collect()
}

/// The sample shown beside a legend entry.
#[derive(Debug, Clone, PartialEq)]
pub enum Swatch {
    /// A line.
    Line(Stroke),
    /// A line with a marker on it.
    LineMarker(Stroke, Marker),
    /// A marker.
    Marker(Marker),
    /// A translucent fill with a line through it (a curve with its band).
    Band {
        /// Line style.
        stroke: Stroke,
        /// Band colour.
        fill: Rgb,
        /// Band opacity.
        opacity: f64,
    },
    /// A filled square.
    Fill(Rgb),
    /// No sample (a text-only entry).
    None,
}

/// One legend entry, placed.
#[derive(Debug, Clone, PartialEq)]
pub struct LegendEntry {
    /// Text.
    pub label: String,
    /// Sample.
    pub swatch: Swatch,
    /// Where the sample is drawn, px.
    pub swatch_rect: PixelRect,
    /// The text, placed.
    pub text: Label,
}

/// A legend: a framed box of entries, placed outside the data.
#[derive(Debug, Clone, PartialEq)]
pub struct Legend {
    /// The box, px.
    pub frame: PixelRect,
    /// Heading inside the box.
    pub title: Option<Label>,
    /// Entries, placed.
    pub entries: Vec<LegendEntry>,
}

const LEGEND_PAD_PX: i32 = 10;
const SWATCH_W_PX: i32 = 36;
const SWATCH_GAP_PX: i32 = 8;
const LEGEND_ROW_PX: i32 = 24;
const LEGEND_ENTRY_GAP_PX: i32 = 22;

impl Legend {
    /// A vertical list of entries (with an optional heading) whose top-left corner is at
    /// (`left`, `top`).
    #[must_use]
    pub fn column(
        title: Option<&str>,
        entries: Vec<(String, Swatch)>,
        left: i32,
        top: i32,
    ) -> Self {
        let mut y = top + LEGEND_PAD_PX;
        let mut right = left + 2 * LEGEND_PAD_PX + SWATCH_W_PX;
        let title = title.map(|text| {
            let label = Label::new(text, left + LEGEND_PAD_PX, y, LEGEND_PX)
                .anchored(HAlign::Left, VAlign::Top);
            right = right.max(label.bounds().right + LEGEND_PAD_PX);
            y += LEGEND_ROW_PX;
            label
        });
        let placed = entries
            .into_iter()
            .map(|(label, swatch)| {
                let centre_y = y + LEGEND_ROW_PX / 2;
                let entry = place_entry(label, swatch, left + LEGEND_PAD_PX, centre_y);
                right = right.max(entry.text.bounds().right + LEGEND_PAD_PX);
                y += LEGEND_ROW_PX;
                entry
            })
            .collect();
        Self {
            frame: PixelRect::new(left, top, right, y + LEGEND_PAD_PX - 4),
            title,
            entries: placed,
        }
    }

    /// Entries side by side, wrapped onto new rows within `max_width_px`, the box centred on
    /// `centre_x` with its top at `top`.
    #[must_use]
    pub fn row(entries: Vec<(String, Swatch)>, centre_x: i32, top: i32, max_width_px: i32) -> Self {
        let widths: Vec<i32> = entries
            .iter()
            .map(|(label, swatch)| {
                let text_w = to_i32(text_size(label, LEGEND_PX).0);
                if matches!(swatch, Swatch::None) {
                    text_w
                } else {
                    SWATCH_W_PX + SWATCH_GAP_PX + text_w
                }
            })
            .collect();
        // Greedy wrapping into rows.
        let inner_max = (max_width_px - 2 * LEGEND_PAD_PX).max(1);
        let mut rows: Vec<Vec<usize>> = vec![Vec::new()];
        let mut row_w = 0;
        for (idx, w) in widths.iter().enumerate() {
            let needed = if row_w == 0 {
                *w
            } else {
                row_w + LEGEND_ENTRY_GAP_PX + w
            };
            if needed > inner_max && row_w > 0 {
                rows.push(vec![idx]);
                row_w = *w;
            } else if let Some(row) = rows.last_mut() {
                row.push(idx);
                row_w = needed;
            }
        }
        let row_width = |row: &[usize]| -> i32 {
            let sum: i32 = row.iter().filter_map(|i| widths.get(*i)).sum();
            sum + LEGEND_ENTRY_GAP_PX * (row.len().saturating_sub(1) as i32)
        };
        let box_w = rows.iter().map(|r| row_width(r)).max().unwrap_or(0) + 2 * LEGEND_PAD_PX;
        let left = centre_x - box_w / 2;
        let mut entries: Vec<Option<(String, Swatch)>> = entries.into_iter().map(Some).collect();
        let mut placed = Vec::new();
        let mut y = top + LEGEND_PAD_PX;
        for row in &rows {
            let mut x = left + LEGEND_PAD_PX;
            for idx in row {
                if let Some((label, swatch)) = entries.get_mut(*idx).and_then(Option::take) {
                    let text_only = matches!(swatch, Swatch::None);
                    let entry = if text_only {
                        LegendEntry {
                            swatch_rect: PixelRect::new(x, y, x, y + LEGEND_ROW_PX),
                            text: Label::new(label.clone(), x, y + LEGEND_ROW_PX / 2, LEGEND_PX)
                                .anchored(HAlign::Left, VAlign::Center),
                            label,
                            swatch,
                        }
                    } else {
                        place_entry(label, swatch, x, y + LEGEND_ROW_PX / 2)
                    };
                    x += widths.get(*idx).copied().unwrap_or(0) + LEGEND_ENTRY_GAP_PX;
                    placed.push(entry);
                }
            }
            y += LEGEND_ROW_PX;
        }
        Self {
            frame: PixelRect::new(left, top, left + box_w, y + LEGEND_PAD_PX - 4),
            title: None,
            entries: placed,
        }
    }

    /// The entry texts, in order.
    #[must_use]
    pub fn labels(&self) -> Vec<&str> {
        self.entries.iter().map(|e| e.label.as_str()).collect()
    }
}

fn place_entry(label: String, swatch: Swatch, left: i32, centre_y: i32) -> LegendEntry {
    let swatch_rect = PixelRect::new(left, centre_y - 8, left + SWATCH_W_PX, centre_y + 8);
    let text = Label::new(
        label.clone(),
        left + SWATCH_W_PX + SWATCH_GAP_PX,
        centre_y,
        LEGEND_PX,
    )
    .anchored(HAlign::Left, VAlign::Center);
    LegendEntry {
        label,
        swatch,
        swatch_rect,
        text,
    }
}

/// How values map to colours.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ColourScale {
    /// Diverging on log10 of the value, white at 1, red below, blue above, saturated at
    /// `10^(±half_range_decades)`.
    DivergingLog {
        /// Half the range, decades.
        half_range_decades: f64,
    },
    /// Sequential from white at `min` to dark blue at `max`.
    Sequential {
        /// Value shown white.
        min: f64,
        /// Value shown darkest.
        max: f64,
    },
}

impl ColourScale {
    /// The colour of `value`; `None` where the scale is undefined (not finite, not positive on the
    /// log scale).
    #[must_use]
    pub fn colour(&self, value: f64) -> Option<Rgb> {
        if !value.is_finite() {
            return None;
        }
        match *self {
            Self::DivergingLog { half_range_decades } => (value > 0.0 && half_range_decades > 0.0)
                .then(|| style::diverging(value.log10() / half_range_decades)),
            Self::Sequential { min, max } => {
                let span = max - min;
                Some(style::sequential(if span > 0.0 {
                    (value - min) / span
                } else {
                    0.0
                }))
            }
        }
    }
}

/// A vertical colour bar: a gradient over the value axis, ticks on the right, highlighted
/// reference values (e.g. the paper's ratio) marked across the bar and named on its left.
#[derive(Debug, Clone, PartialEq)]
pub struct ColorBar {
    /// The bar, px.
    pub frame: PixelRect,
    /// The value axis (bottom to top); its label is written right of the tick labels.
    pub axis: Axis,
    /// Colours.
    pub scale: ColourScale,
    /// Marked values with their names.
    pub marks: Vec<Tick>,
}

impl ColorBar {
    /// Pixel row of `value` (up is smaller).
    #[must_use]
    pub fn y_px(&self, value: f64) -> Option<f64> {
        let f = self.axis.fraction(value)?;
        Some(f64::from(self.frame.bottom) - f * f64::from(self.frame.height()))
    }

    /// Tick labels, right of the bar.
    #[must_use]
    pub fn tick_labels(&self) -> Vec<Label> {
        let x = self.frame.right + TICK_LEN_PX + TICK_GAP_PX;
        label_column(&self.axis.ticks, x, HAlign::Left, |v| self.y_px(v))
    }

    /// Names of the marked values, left of the bar.
    #[must_use]
    pub fn mark_labels(&self) -> Vec<Label> {
        let x = self.frame.left - TICK_LEN_PX - 4;
        label_column(&self.marks, x, HAlign::Right, |v| self.y_px(v))
    }

    /// The axis label, rotated, right of the tick labels.
    #[must_use]
    pub fn axis_label(&self) -> Option<Label> {
        (!self.axis.label.is_empty()).then(|| {
            let ticks_w = widest(&self.axis.ticks);
            Label::new(
                self.axis.label.clone(),
                self.frame.right + TICK_LEN_PX + TICK_GAP_PX + ticks_w + LABEL_GAP_PX,
                (self.frame.top + self.frame.bottom) / 2,
                AXIS_LABEL_PX,
            )
            .anchored(HAlign::Center, VAlign::Top)
            .rotated()
        })
    }

    /// Every text of the bar.
    #[must_use]
    pub fn labels(&self) -> Vec<Label> {
        let mut out = self.tick_labels();
        out.extend(self.mark_labels());
        out.extend(self.axis_label());
        out
    }
}

/// A whole figure, ready to paint.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureLayout {
    /// Image width, px.
    pub width_px: u32,
    /// Image height, px.
    pub height_px: u32,
    /// The figure title.
    pub title: Label,
    /// Panels.
    pub panels: Vec<Panel>,
    /// Legends (outside every frame).
    pub legends: Vec<Legend>,
    /// Colour bars.
    pub color_bars: Vec<ColorBar>,
    /// Free texts (notes under the figure).
    pub notes: Vec<Label>,
}

impl FigureLayout {
    /// Every text of the figure.
    #[must_use]
    pub fn labels(&self) -> Vec<Label> {
        let mut out = vec![self.title.clone()];
        for panel in &self.panels {
            out.extend(panel.labels());
        }
        for legend in &self.legends {
            out.extend(legend.title.iter().cloned());
            out.extend(legend.entries.iter().map(|e| e.text.clone()));
        }
        for bar in &self.color_bars {
            out.extend(bar.labels());
        }
        out.extend(self.notes.iter().cloned());
        out
    }

    /// The image rectangle.
    #[must_use]
    pub fn canvas(&self) -> PixelRect {
        PixelRect::new(0, 0, to_i32(self.width_px), to_i32(self.height_px))
    }

    /// A figure `width_px` wide holding these parts, `notes` written under everything else
    /// (wrapped to the width), and as tall as its lowest text or frame plus a margin.
    #[must_use]
    pub(crate) fn assemble(
        width_px: i32,
        title: Label,
        panels: Vec<Panel>,
        legends: Vec<Legend>,
        color_bars: Vec<ColorBar>,
        notes: &[String],
    ) -> Self {
        let content_bottom = panels
            .iter()
            .map(|p| p.outer_bounds().bottom)
            .chain(legends.iter().map(|l| l.frame.bottom))
            .chain(color_bars.iter().flat_map(|b| {
                b.labels()
                    .into_iter()
                    .map(|l| l.bounds().bottom)
                    .chain([b.frame.bottom])
            }))
            .fold(title.bounds().bottom, i32::max);
        let notes = note_labels(notes, 20, content_bottom + 14, width_px - 40);
        let bottom = notes.last().map_or(content_bottom, |n| n.bounds().bottom);
        Self {
            width_px: u32::try_from(width_px).unwrap_or(0),
            height_px: u32::try_from(bottom + 14).unwrap_or(0),
            title,
            panels,
            legends,
            color_bars,
            notes,
        }
    }
}

/// Ticks at round values (steps of 1, 2 or 5 times a power of ten) inside `[min, max]`, about
/// `target` of them, labelled with as many decimals as the step needs.
#[must_use]
pub(crate) fn linear_ticks(min: f64, max: f64, target: usize) -> Vec<Tick> {
    let span = max - min;
    if !(span.is_finite() && span > 0.0) {
        return Vec::new();
    }
    let step = nice_step(span / target.max(2) as f64);
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    let first = (min / step).ceil() as i64;
    let last = (max / step).floor() as i64;
    (first..=last)
        .map(|k| {
            let value = k as f64 * step;
            let text = format!("{value:.decimals$}");
            let text = if text.contains('.') {
                text.trim_end_matches('0').trim_end_matches('.').to_owned()
            } else {
                text
            };
            Tick {
                value,
                label: if text == "-0" { "0".to_owned() } else { text },
            }
        })
        .collect()
}

fn nice_step(raw: f64) -> f64 {
    let decade = 10f64.powf(raw.log10().floor());
    let mantissa = raw / decade;
    // The nearest of 1, 2, 5, 10 (on a log scale).
    let nice = if mantissa < 1.5 {
        1.0
    } else if mantissa < 3.2 {
        2.0
    } else if mantissa < 7.1 {
        5.0
    } else {
        10.0
    };
    nice * decade
}

/// A linear range covering `[lo, hi]` with `pad` of the span added on each side.
#[must_use]
pub(crate) fn padded_range(lo: f64, hi: f64, pad: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    let span = if span > 0.0 {
        span
    } else {
        lo.abs().max(1.0) * 0.1
    };
    (lo - pad * span, hi + pad * span)
}

/// Ticks on a log axis inside `[min, max]`: 1, 2, 5 per decade over at most one decade, 1 and 3
/// up to four decades, powers of ten beyond, every other one beyond eight decades.
#[must_use]
pub(crate) fn log_ticks(min: f64, max: f64) -> Vec<Tick> {
    if !(min > 0.0 && max > min && max.is_finite()) {
        return Vec::new();
    }
    let (lo, hi) = (min.log10(), max.log10());
    let span = hi - lo;
    let mantissas: &[f64] = if span <= 1.2 {
        &[1.0, 2.0, 5.0]
    } else if span <= 4.0 {
        &[1.0, 3.0]
    } else {
        &[1.0]
    };
    let every = if span > 8.0 { 2 } else { 1 };
    let mut out = Vec::new();
    for decade in (lo.floor() as i32)..=(hi.ceil() as i32) {
        if decade.rem_euclid(every) != 0 {
            continue;
        }
        for m in mantissas {
            let value = m * 10f64.powi(decade);
            if value >= min * (1.0 - 1e-12) && value <= max * (1.0 + 1e-12) {
                out.push(Tick::at(value));
            }
        }
    }
    out
}

/// A log range covering `[lo, hi]` widened by `factor` on each side.
#[must_use]
pub(crate) fn log_range(lo: f64, hi: f64, factor: f64) -> (f64, f64) {
    if !(lo > 0.0 && hi >= lo && hi.is_finite()) {
        return (0.1, 10.0);
    }
    (lo / factor, hi * factor)
}

/// The smallest and largest finite (and, with `positive`, positive) value of `values`.
#[must_use]
pub(crate) fn finite_range(
    values: impl IntoIterator<Item = f64>,
    positive: bool,
) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite() && (!positive || *v > 0.0))
        .fold(None, |acc, v| {
            Some(acc.map_or((v, v), |(a, b): (f64, f64)| (a.min(v), b.max(v))))
        })
}

/// The distinct positive finite values, sorted (values within a relative 1e-9 count as one).
#[must_use]
pub(crate) fn distinct_positive(values: impl IntoIterator<Item = f64>) -> Vec<f64> {
    let mut out: Vec<f64> = values
        .into_iter()
        .filter(|v| v.is_finite() && *v > 0.0)
        .collect();
    out.sort_by(f64::total_cmp);
    out.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * b.abs());
    out
}

/// Splits a sequence of points at every point that is not finite (or not positive on a log axis),
/// so a gap in the data stays a gap.
#[must_use]
pub(crate) fn split_at_gaps(points: &[DataPoint], x: &Axis, y: &Axis) -> Vec<Vec<DataPoint>> {
    let mut out = Vec::new();
    let mut run = Vec::new();
    for p in points {
        if x.fraction(p.x).is_some() && y.fraction(p.y).is_some() {
            run.push(*p);
        } else if !run.is_empty() {
            out.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        out.push(run);
    }
    out
}

/// The figure title centred at the top of an image `width_px` wide, its font shrunk (down to
/// 15 px) until it fits with a margin.
#[must_use]
pub(crate) fn title_label(text: &str, width_px: u32) -> Label {
    let max_w = to_i32(width_px) - 40;
    let mut size_px = style::TITLE_PX;
    while size_px > 15 && to_i32(text_size(text, size_px).0) > max_w {
        size_px -= 1;
    }
    Label::new(text, to_i32(width_px) / 2, 14, size_px).anchored(HAlign::Center, VAlign::Top)
}

/// The bottom edge of the title, px.
#[must_use]
pub(crate) fn below(label: &Label) -> i32 {
    label.bounds().bottom
}

/// Notes as left-aligned lines of text from (`left`, `top`) down, each note wrapped at word
/// boundaries to `max_width_px`.
#[must_use]
fn note_labels(notes: &[String], left: i32, top: i32, max_width_px: i32) -> Vec<Label> {
    let line_h = to_i32(text_size("Ag", style::NOTE_PX).1) + 6;
    let mut out = Vec::new();
    let mut y = top;
    for note in notes {
        let mut line = String::new();
        for word in note.split_whitespace() {
            let candidate = if line.is_empty() {
                word.to_owned()
            } else {
                format!("{line} {word}")
            };
            if !line.is_empty() && to_i32(text_size(&candidate, style::NOTE_PX).0) > max_width_px {
                out.push(
                    Label::new(std::mem::take(&mut line), left, y, style::NOTE_PX)
                        .anchored(HAlign::Left, VAlign::Top),
                );
                y += line_h;
                line = word.to_owned();
            } else {
                line = candidate;
            }
        }
        if !line.is_empty() {
            out.push(Label::new(line, left, y, style::NOTE_PX).anchored(HAlign::Left, VAlign::Top));
            y += line_h;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_ticks_are_round_and_inside() {
        let ticks = linear_ticks(-0.043, 0.041, 8);
        let labels: Vec<&str> = ticks.iter().map(|t| t.label.as_str()).collect();
        assert_eq!(
            labels,
            [
                "-0.04", "-0.03", "-0.02", "-0.01", "0", "0.01", "0.02", "0.03", "0.04"
            ]
        );
        let ticks = linear_ticks(0.0, 1.0, 5);
        let labels: Vec<&str> = ticks.iter().map(|t| t.label.as_str()).collect();
        assert_eq!(labels, ["0", "0.2", "0.4", "0.6", "0.8", "1"]);
    }

    #[test]
    fn log_ticks_follow_the_span() {
        let labels =
            |a, b| -> Vec<String> { log_ticks(a, b).into_iter().map(|t| t.label).collect() };
        assert_eq!(labels(0.07, 4.0), ["0.1", "0.3", "1", "3"]);
        assert_eq!(labels(0.9, 6.0), ["1", "2", "5"]);
        assert_eq!(labels(0.5, 2e5), ["1", "10", "100", "1000", "10000", "1e5"]);
    }

    #[test]
    fn vertical_label_bounds_are_a_quarter_turn_of_the_horizontal_ones() {
        let flat = Label::new("ratio", 100, 100, 17);
        let turned = flat.clone().rotated();
        let (a, b) = (flat.bounds(), turned.bounds());
        assert_eq!(a.width(), b.height());
        assert_eq!(a.height(), b.width());
        assert!((b.left + b.right) / 2 - 100 <= 1 && (b.top + b.bottom) / 2 - 100 <= 1);
    }

    #[test]
    fn log_axis_fraction_is_undefined_off_the_domain() {
        let axis = Axis::new("", Scale::Log10, 0.1, 10.0, Vec::new());
        assert_eq!(axis.fraction(1.0), Some(0.5));
        assert_eq!(axis.fraction(0.0), None);
        assert!(axis.contains(10.0) && !axis.contains(10.5));
        assert!((axis.value_at(0.25) - 10f64.powf(-0.5)).abs() < 1e-12);
    }
}
