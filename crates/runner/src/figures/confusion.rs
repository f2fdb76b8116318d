//! The confusion matrix of an isolation scheme (issue 14, ProDiMES style): true class down, decided
//! class across with an `unknown` column last, the count printed in every cell, the shade the
//! share of the true class's runs, the diagonal (correct decisions) outlined. Each row label carries
//! its number of runs.

use anyhow::ensure;

use super::layout::{Axis, DataPoint, FigureLayout, Mark, Panel, PixelRect, below, title_label};
use super::style::{self, BLACK, MUTED, Stroke, text_on, text_size};

/// A confusion matrix.
#[derive(Debug, Clone)]
pub struct ConfusionFigure {
    /// Title, e.g. `Isolation, classical design, glr`.
    pub title: String,
    /// The classes, e.g. `no fault`, `α`, `M_f`, ... (rows, and the first columns).
    pub classes: Vec<String>,
    /// `counts[true][decided]`: one row per class, `classes.len() + 1` columns, the last the
    /// `unknown` verdict.
    pub counts: Vec<Vec<u64>>,
    /// Notes printed under the matrix (after the one explaining the shading).
    pub notes: Vec<String>,
}

/// Label of the last decided column.
pub const UNKNOWN: &str = "unknown";
/// The note that explains the shading.
pub const CONFUSION_NOTE: &str =
    "Cell: number of runs. Shade: share of the true class's runs. Outlined: correct decisions.";

/// The layout of a confusion matrix; an error if `counts` is not `classes` x (`classes` + 1).
pub fn confusion_layout(figure: &ConfusionFigure) -> anyhow::Result<FigureLayout> {
    let n = figure.classes.len();
    ensure!(
        figure.counts.len() == n && figure.counts.iter().all(|r| r.len() == n + 1),
        "confusion matrix `{}`: the counts are not {n} x {} (true x decided, `{UNKNOWN}` last)",
        figure.title,
        n + 1
    );
    let n_cols = n + 1;
    let cell_px = (760 / n_cols.max(1)).clamp(48, 84) as i32;
    let mut decided: Vec<String> = figure.classes.clone();
    decided.push(UNKNOWN.to_owned());
    let mut x = Axis::categories("decided class", &decided);
    x.rotate_labels = decided
        .iter()
        .any(|l| text_size(l, style::TICK_PX).0 as i32 > cell_px - 8);
    // Rows top to bottom in class order: the categorical axis runs bottom to top.
    let totals: Vec<u64> = figure.counts.iter().map(|r| r.iter().sum()).collect();
    let row_labels: Vec<String> = figure
        .classes
        .iter()
        .zip(&totals)
        .rev()
        .map(|(class, total)| format!("{class} (n = {total})"))
        .collect();
    let y = Axis::categories("true class", &row_labels);
    let margins = Panel::margins("", &x, &y);
    let grid_w = n_cols as i32 * cell_px;
    let grid_h = n as i32 * cell_px;
    let width = (margins.left + grid_w + margins.right + 40).max(640);
    let title = title_label(&figure.title, u32::try_from(width).unwrap_or(640));
    let left = margins.left + 20;
    let top = below(&title) + 16;
    let frame = PixelRect::new(left, top, left + grid_w, top + grid_h);
    let mut marks = Vec::new();
    let mut outlines = Vec::new();
    for (t, row) in figure.counts.iter().enumerate() {
        let total = totals.get(t).copied().unwrap_or(0);
        let y0 = (n - 1 - t) as f64;
        for (d, count) in row.iter().enumerate() {
            let share = if total > 0 {
                *count as f64 / total as f64
            } else {
                0.0
            };
            let fill = style::sequential(share);
            let text_colour = if *count == 0 { MUTED } else { text_on(fill) };
            let (from, to) = (
                DataPoint { x: d as f64, y: y0 },
                DataPoint {
                    x: d as f64 + 1.0,
                    y: y0 + 1.0,
                },
            );
            marks.push(Mark::Cell {
                from,
                to,
                fill,
                text: Some(count.to_string()),
                text_colour,
                crossed: false,
            });
            if d == t {
                let inset = 0.03;
                outlines.push(Mark::Line {
                    points: vec![
                        DataPoint {
                            x: from.x + inset,
                            y: from.y + inset,
                        },
                        DataPoint {
                            x: to.x - inset,
                            y: from.y + inset,
                        },
                        DataPoint {
                            x: to.x - inset,
                            y: to.y - inset,
                        },
                        DataPoint {
                            x: from.x + inset,
                            y: to.y - inset,
                        },
                        DataPoint {
                            x: from.x + inset,
                            y: from.y + inset,
                        },
                    ],
                    stroke: Stroke::solid(BLACK, 2),
                });
            }
        }
    }
    marks.extend(outlines);
    // The `unknown` column is set apart from the classes.
    marks.push(Mark::VLine {
        x: n as f64,
        stroke: Stroke::solid(style::FRAME, 2),
    });
    let panel = Panel {
        title: String::new(),
        frame,
        x,
        y,
        marks,
    };
    let mut notes = vec![CONFUSION_NOTE.to_owned()];
    notes.extend(figure.notes.iter().cloned());
    Ok(FigureLayout::assemble(
        width,
        title,
        vec![panel],
        Vec::new(),
        Vec::new(),
        &notes,
    ))
}
