//! Heat maps over two scales (the regime map of method.md decision 11: rows are process-disturbance
//! scales, columns measurement-noise scales), one panel per ratio. Colours are diverging on a log
//! scale centred on 1 (white), blue above 1, red below, symmetric in decades; every cell prints its
//! value; a colour bar beside each panel marks a reference value (the paper's ratio); a missing cell
//! is grey, crossed and reads `n/a`.

use anyhow::ensure;

use super::layout::{
    Axis, ColorBar, ColourScale, DataPoint, FigureLayout, Mark, Panel, PixelRect, Scale, Tick,
    below, log_ticks, title_label,
};
use super::style::{BLACK, MISSING, MUTED, TICK_PX, short_number, text_on, text_size};

/// One cell of a heat map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HeatCell {
    /// A known value.
    Value(f64),
    /// Only a bound is known: the value is below this (printed `< x`, coloured as `x`).
    Below(f64),
    /// Only a bound is known: the value is above this (printed `> x`, coloured as `x`).
    Above(f64),
    /// No value.
    Missing,
}

impl HeatCell {
    /// The value the colour is taken from, if it can be shown on a log scale.
    #[must_use]
    pub fn shade_value(self) -> Option<f64> {
        match self {
            Self::Value(v) | Self::Below(v) | Self::Above(v) => {
                (v.is_finite() && v > 0.0).then_some(v)
            }
            Self::Missing => None,
        }
    }

    /// The text printed in the cell: the value with 3 significant digits, `< x` / `> x` for a
    /// bound, `n/a` when missing.
    #[must_use]
    pub fn text(self) -> String {
        match (self, self.shade_value()) {
            (Self::Value(v), Some(_)) => short_number(v),
            (Self::Below(v), Some(_)) => format!("< {}", short_number(v)),
            (Self::Above(v), Some(_)) => format!("> {}", short_number(v)),
            _ => MISSING_TEXT.to_owned(),
        }
    }
}

/// The text of a missing cell.
pub const MISSING_TEXT: &str = "n/a";

/// One heat map.
#[derive(Debug, Clone)]
pub struct HeatMapPanel {
    /// Title, e.g. `Table 1: classical / decoupled`.
    pub title: String,
    /// `cells[row][column]`, rows in the order of [`HeatMapFigure::rows`] (drawn bottom to top).
    pub cells: Vec<Vec<HeatCell>>,
    /// A value to mark on the colour bar (the paper's ratio).
    pub reference: Option<f64>,
}

/// Heat maps sharing their row and column scales.
#[derive(Debug, Clone)]
pub struct HeatMapFigure {
    /// Figure title.
    pub title: String,
    /// Row axis label, e.g. `process-disturbance scale`.
    pub row_label: String,
    /// Column axis label, e.g. `measurement-noise scale`.
    pub column_label: String,
    /// Row values (the first row at the bottom).
    pub rows: Vec<f64>,
    /// Column values (the first column at the left).
    pub columns: Vec<f64>,
    /// Colour-bar label, e.g. `ratio classical / robust`.
    pub value_label: String,
    /// Name of the reference value on the colour bar, e.g. `paper`.
    pub reference_label: String,
    /// The maps, left to right, top to bottom (two per row).
    pub panels: Vec<HeatMapPanel>,
    /// Notes printed under the maps (after the one explaining colours and marks).
    pub notes: Vec<String>,
}

/// The note that explains the colours and the marks.
pub const HEAT_MAP_NOTE: &str = "Colour: log scale centred on 1 (white), blue above 1, red below. \
     < x, > x: only a bound is known. Grey, crossed, n/a: no value.";

const BAR_W_PX: i32 = 22;

/// The layout of a heat-map figure; an error if a panel's cells do not match the rows and columns.
pub fn heat_map_layout(figure: &HeatMapFigure) -> anyhow::Result<FigureLayout> {
    let (n_rows, n_cols) = (figure.rows.len(), figure.columns.len());
    for panel in &figure.panels {
        ensure!(
            panel.cells.len() == n_rows && panel.cells.iter().all(|r| r.len() == n_cols),
            "heat map `{}`: the cells are not {n_rows} rows x {n_cols} columns",
            panel.title
        );
    }
    let cell_px = (380 / n_rows.max(n_cols).max(1)).clamp(50, 100) as i32;
    let col_labels: Vec<String> = figure.columns.iter().map(|v| short_number(*v)).collect();
    let row_labels: Vec<String> = figure.rows.iter().map(|v| short_number(*v)).collect();
    let x = Axis::categories(figure.column_label.clone(), &col_labels);
    let y = Axis::categories(figure.row_label.clone(), &row_labels);
    let bars: Vec<ColorBar> = figure
        .panels
        .iter()
        .map(|p| colour_bar(figure, p, n_rows as i32 * cell_px))
        .collect();
    let margins = Panel::shared_margins(figure.panels.iter().map(|p| p.title.as_str()), &x, &y);
    // Room between the grid and the bar for the reference name, and right of the bar for its
    // ticks and label.
    let mark_w = bars
        .iter()
        .flat_map(|b| b.marks.iter())
        .map(|m| text_size(&m.label, TICK_PX).0 as i32)
        .max()
        .unwrap_or(0);
    let bar_gap = mark_w + 24;
    let bar_right_w = bars
        .iter()
        .map(|b| {
            b.labels()
                .iter()
                .map(|l| l.bounds().right - b.frame.right)
                .max()
                .unwrap_or(0)
        })
        .max()
        .unwrap_or(60);
    let grid_w = n_cols as i32 * cell_px;
    let grid_h = n_rows as i32 * cell_px;
    let block_w = margins.left + grid_w + bar_gap + BAR_W_PX + bar_right_w + 30;
    let block_h = margins.top + grid_h + margins.bottom + 16;
    let n_panel_cols = figure.panels.len().clamp(1, 2);
    let width = (block_w * n_panel_cols as i32 + 20).max(600);
    let title = title_label(&figure.title, u32::try_from(width).unwrap_or(600));
    let top0 = below(&title) + 10;
    let mut panels = Vec::new();
    let mut color_bars = Vec::new();
    for (idx, (panel, bar)) in figure.panels.iter().zip(bars).enumerate() {
        let (grid_row, grid_col) = ((idx / n_panel_cols) as i32, (idx % n_panel_cols) as i32);
        let left = 10 + grid_col * block_w + margins.left;
        let top = top0 + grid_row * block_h + margins.top;
        let frame = PixelRect::new(left, top, left + grid_w, top + grid_h);
        let mut marks = Vec::new();
        for (r, row) in panel.cells.iter().enumerate() {
            for (c, cell) in row.iter().enumerate() {
                let fill = cell.shade_value().and_then(|v| bar.scale.colour(v));
                let (fill, text_colour, crossed) = match fill {
                    Some(fill) => (fill, text_on(fill), false),
                    None => (MISSING, MUTED.lerp(BLACK, 0.6), true),
                };
                marks.push(Mark::Cell {
                    from: DataPoint {
                        x: c as f64,
                        y: r as f64,
                    },
                    to: DataPoint {
                        x: c as f64 + 1.0,
                        y: r as f64 + 1.0,
                    },
                    fill,
                    text: Some(cell.text()),
                    text_colour,
                    crossed,
                });
            }
        }
        let bar_left = frame.right + bar_gap;
        color_bars.push(ColorBar {
            frame: PixelRect::new(bar_left, frame.top, bar_left + BAR_W_PX, frame.bottom),
            ..bar
        });
        panels.push(Panel {
            title: panel.title.clone(),
            frame,
            x: x.clone(),
            y: y.clone(),
            marks,
        });
    }
    let mut notes = vec![HEAT_MAP_NOTE.to_owned()];
    notes.extend(figure.notes.iter().cloned());
    Ok(FigureLayout::assemble(
        width,
        title,
        panels,
        Vec::new(),
        color_bars,
        &notes,
    ))
}

/// The colour bar of a panel (placed later): symmetric in decades around 1, wide enough for every
/// cell and the reference, rounded up to whole decades (so the end ticks are round numbers).
fn colour_bar(figure: &HeatMapFigure, panel: &HeatMapPanel, height_px: i32) -> ColorBar {
    let largest = panel
        .cells
        .iter()
        .flatten()
        .filter_map(|c| c.shade_value())
        .chain(panel.reference.filter(|r| r.is_finite() && *r > 0.0))
        .map(|v| v.log10().abs())
        .fold(0.0_f64, f64::max);
    let half_range_decades = largest.ceil().max(1.0);
    let (lo, hi) = (
        10f64.powf(-half_range_decades),
        10f64.powf(half_range_decades),
    );
    let marks = panel
        .reference
        .filter(|r| r.is_finite() && *r > 0.0)
        .map(|r| Tick {
            value: r,
            label: format!("{} {}", figure.reference_label, short_number(r)),
        })
        .into_iter()
        .collect();
    ColorBar {
        frame: PixelRect::new(0, 0, BAR_W_PX, height_px),
        axis: Axis::new(
            format!("{} (log)", figure.value_label),
            Scale::Log10,
            lo,
            hi,
            log_ticks(lo, hi),
        ),
        scale: ColourScale::DivergingLog { half_range_decades },
        marks,
    }
}
