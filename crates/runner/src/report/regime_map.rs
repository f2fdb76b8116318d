//! The regime map of method.md decision 11: the Table 1-2 ratios classical / robust over the grid
//! of measurement-noise scales (columns) and process-disturbance scales (rows), as Markdown
//! tables, the heat maps of `figures/regime_map.png` and the `regime_map` object of
//! `summary.json`. Each cell of a map summarises one ratio over the outputs (Table 1) or the 8
//! signals (Table 2) by its median and by how many of them lie in the paper's direction; every
//! single ratio of every cell is in `regimes.csv`.

use std::fmt::Write as _;

use serde::Serialize;

use super::format::md_table;
use super::paper;
use super::ratio::{Ratio, ratios};
use super::regimes::{RegimeRatios, regime_ratios};
use crate::figures::{HeatCell, HeatMapFigure, HeatMapPanel};
use crate::results::RunResults;
use crate::scenario::Scenario;
use crate::signal::{self, Signal};

/// The four ratios of a map, in the order of [`RegimeMap::ratios`].
const TITLES: [&str; 4] = [
    "Table 1: classical / decoupled",
    "Table 1: classical / dead_beat",
    "Table 2: classical / decoupled",
    "Table 2: classical / dead_beat",
];

/// One ratio at one cell of the map, summarised over its outputs or signals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Summary {
    /// Median of the ratios known exactly (`None` when none is).
    pub(super) median: Option<f64>,
    /// The ratios known to lie in the paper's direction (robust better), bounds included.
    pub(super) favour: usize,
    /// The ratios known to lie against it.
    pub(super) against: usize,
    /// Outputs (6) or signals (8).
    pub(super) count: usize,
    /// The largest exact ratio and the output or signal it belongs to.
    pub(super) max: Option<(f64, &'static str)>,
}

impl Summary {
    fn of(values: &[Ratio], names: &[&'static str]) -> Self {
        let mut exact: Vec<f64> = values.iter().filter_map(|r| r.exact()).collect();
        exact.sort_by(f64::total_cmp);
        let max = values
            .iter()
            .zip(names)
            .filter_map(|(r, name)| r.exact().map(|v| (v, *name)))
            .max_by(|a, b| a.0.total_cmp(&b.0));
        Self {
            median: crate::stats::median(&exact),
            favour: values.iter().filter(|r| r.favours_robust()).count(),
            against: values.iter().filter(|r| r.against_robust()).count(),
            count: values.len(),
            max,
        }
    }

    /// The paper's ordering holds on every output or signal.
    fn holds(&self) -> bool {
        self.count > 0 && self.favour == self.count
    }

    /// The Markdown cell: `median (k/n)`.
    fn text(&self) -> String {
        let median = self
            .median
            .map_or_else(|| "—".to_owned(), |m| format!("{m:.2}"));
        format!("{median} ({}/{})", self.favour, self.count)
    }
}

/// One cell of the map.
pub(super) struct MapCell {
    pub(super) noise_scale: f64,
    pub(super) process_scale: f64,
    /// The ratios of the cell, as the one-axis study computes them.
    pub(super) ratios: RegimeRatios,
    /// [`TITLES`] order.
    pub(super) summaries: [Summary; 4],
}

/// The map: `cells[row][column]`, rows the process scales and columns the noise scales of
/// `[regimes]`, in the scenario's orders (`None` where a cell is missing from the results).
pub(super) struct RegimeMap {
    pub(super) noise_scales: Vec<f64>,
    pub(super) process_scales: Vec<f64>,
    pub(super) cells: Vec<Vec<Option<MapCell>>>,
}

/// The map of a run, when its regime study spans more than one process scale (with a single one
/// the one-axis study says everything).
pub(super) fn regime_map(scn: &Scenario, results: &RunResults) -> Option<RegimeMap> {
    let regimes = scn.regimes.as_ref()?;
    if regimes.process_scales.len() < 2 {
        return None;
    }
    let outputs: Vec<&'static str> = signal::OUTPUTS.iter().map(|s| s.name()).collect();
    let all: Vec<&'static str> = Signal::ALL.iter().map(|s| s.name()).collect();
    let cells = results
        .regime_grid
        .iter()
        .map(|row| {
            row.iter()
                .map(|&idx| {
                    let cell = results.cells.get(idx)?;
                    let ratios = regime_ratios(scn, cell);
                    let summaries = [
                        Summary::of(&ratios.t1[0], &outputs),
                        Summary::of(&ratios.t1[1], &outputs),
                        Summary::of(&ratios.t2[0], &all),
                        Summary::of(&ratios.t2[1], &all),
                    ];
                    Some(MapCell {
                        noise_scale: cell.noise_scale,
                        process_scale: cell.process_scale,
                        ratios,
                        summaries,
                    })
                })
                .collect()
        })
        .collect();
    Some(RegimeMap {
        noise_scales: regimes.noise_scales.clone(),
        process_scales: regimes.process_scales.clone(),
        cells,
    })
}

/// The paper's median ratio for each of the four maps.
fn paper_medians() -> [Option<f64>; 4] {
    let median = |values: Vec<Ratio>| {
        let mut exact: Vec<f64> = values.iter().filter_map(|r| r.exact()).collect();
        exact.sort_by(f64::total_cmp);
        crate::stats::median(&exact)
    };
    let t1 = median(ratios(&paper::TABLE1_CLASSICAL, &paper::TABLE1_ROBUST));
    let t2 = median(ratios(&paper::TABLE2_CLASSICAL, &paper::TABLE2_ROBUST));
    [t1, t1, t2, t2]
}

impl RegimeMap {
    fn flat(&self) -> impl Iterator<Item = &MapCell> {
        self.cells.iter().flatten().flatten()
    }

    /// The Markdown section of `regimes.md`.
    pub(super) fn markdown(&self) -> String {
        let paper = paper_medians();
        let mut md = String::from("## Map over measurement noise x process disturbance\n\n");
        let _ = writeln!(
            md,
            "The whole pipeline (identification included) at every pair of a measurement-noise scale (columns, \
             turbine-model.md §3.4) and a process-disturbance scale (rows: the sigmas of `[plant.process_noise]`, \
             turbine-model.md §4.1, times the scale; 0 turns the stochastic unknown inputs off), on the same seeds \
             (common random numbers) (method.md decision 11). A cell reads `median (k/n)`: the median of the ratios \
             classical / robust known exactly over the n outputs (Table 1) or signals (Table 2), and the number k \
             of them known to lie in the paper's direction (a bound counts where it decides the direction). \
             regimes.csv gives every ratio of every cell; figures/regime_map.png shows the medians.\n"
        );
        let header: Vec<String> = std::iter::once("process \\ noise".to_owned())
            .chain(self.noise_scales.iter().map(|s| format!("x{s}")))
            .collect();
        for (k, title) in TITLES.iter().enumerate() {
            let rows: Vec<Vec<String>> = self
                .process_scales
                .iter()
                .zip(&self.cells)
                .map(|(process, row)| {
                    std::iter::once(format!("x{process}"))
                        .chain(row.iter().map(|cell| {
                            cell.as_ref()
                                .map_or_else(|| "—".to_owned(), |c| c.summaries[k].text())
                        }))
                        .collect()
                })
                .collect();
            let paper_note = paper[k].map_or_else(String::new, |m| {
                format!(" (the paper's median ratio: {m:.2})")
            });
            let _ = writeln!(md, "### {title}{paper_note}\n");
            md.push_str(&md_table(&header, &rows));
            md.push('\n');
        }
        md.push_str("### Where the paper's orderings hold\n\n");
        for (k, title) in TITLES.iter().enumerate() {
            md.push_str(&self.finding(k, title));
            md.push('\n');
        }
        md.push('\n');
        md
    }

    /// One line per ratio: the cells where the paper's ordering holds on every output or signal,
    /// those where a majority agrees, and the largest ratio of the map.
    fn finding(&self, k: usize, title: &str) -> String {
        let name =
            |c: &MapCell| format!("(noise x{}, process x{})", c.noise_scale, c.process_scale);
        let list = |cells: Vec<&MapCell>| {
            if cells.is_empty() {
                "none".to_owned()
            } else {
                cells.into_iter().map(name).collect::<Vec<_>>().join(", ")
            }
        };
        let holds: Vec<&MapCell> = self.flat().filter(|c| c.summaries[k].holds()).collect();
        let majority: Vec<&MapCell> = self
            .flat()
            .filter(|c| {
                let s = &c.summaries[k];
                !s.holds() && 2 * s.favour > s.count
            })
            .collect();
        let total = self.flat().count();
        let largest = self
            .flat()
            .filter_map(|c| c.summaries[k].max.map(|(v, sig)| (v, sig, c)))
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .map_or_else(
                || "no ratio is known exactly".to_owned(),
                |(v, sig, c)| format!("the largest ratio is {v:.2} ({sig} at {})", name(c)),
            );
        let medians: Vec<f64> = self.flat().filter_map(|c| c.summaries[k].median).collect();
        let range = match (
            medians.iter().copied().reduce(f64::min),
            medians.iter().copied().reduce(f64::max),
        ) {
            (Some(lo), Some(hi)) => format!("; the medians range from {lo:.2} to {hi:.2}"),
            _ => String::new(),
        };
        format!(
            "- {title}: the ordering holds on every {} in {} of {total} cells: {}; on a majority only in {}: {}; \
             {largest}{range}.",
            if k < 2 { "output" } else { "signal" },
            holds.len(),
            list(holds.clone()),
            majority.len(),
            list(majority.clone()),
        )
    }

    /// `figures/regime_map.png`: one heat map per ratio, the medians in the cells.
    pub(super) fn figure(&self) -> HeatMapFigure {
        let paper = paper_medians();
        let panels = TITLES
            .iter()
            .enumerate()
            .map(|(k, title)| HeatMapPanel {
                title: (*title).to_owned(),
                cells: self
                    .cells
                    .iter()
                    .map(|row| {
                        row.iter()
                            .map(|cell| {
                                cell.as_ref()
                                    .and_then(|c| c.summaries[k].median)
                                    .map_or(HeatCell::Missing, HeatCell::Value)
                            })
                            .collect()
                    })
                    .collect(),
                reference: paper[k],
            })
            .collect();
        HeatMapFigure {
            title: "Regime map: ratio classical / robust, median over outputs (Table 1) or signals (Table 2)"
                .to_owned(),
            row_label: "process-disturbance scale".to_owned(),
            column_label: "measurement-noise scale".to_owned(),
            rows: self.process_scales.clone(),
            columns: self.noise_scales.clone(),
            value_label: "ratio classical / robust (median)".to_owned(),
            reference_label: "paper (median)".to_owned(),
            panels,
            notes: vec![
                "Above 1 the robust design wins (the paper's direction). Every ratio of every cell is in regimes.csv."
                    .to_owned(),
            ],
        }
    }

    /// The `regime_map` object of `summary.json`.
    pub(super) fn json(&self) -> RegimeMapJson {
        let maps = TITLES
            .iter()
            .enumerate()
            .map(|(k, title)| RatioMapJson {
                ratio: (*title).to_owned(),
                paper_median: paper_medians()[k],
                median: self
                    .cells
                    .iter()
                    .map(|row| {
                        row.iter()
                            .map(|c| c.as_ref().and_then(|c| c.summaries[k].median))
                            .collect()
                    })
                    .collect(),
                in_paper_direction: self
                    .cells
                    .iter()
                    .map(|row| {
                        row.iter()
                            .map(|c| c.as_ref().map(|c| c.summaries[k].favour))
                            .collect()
                    })
                    .collect(),
                against_paper_direction: self
                    .cells
                    .iter()
                    .map(|row| {
                        row.iter()
                            .map(|c| c.as_ref().map(|c| c.summaries[k].against))
                            .collect()
                    })
                    .collect(),
                of: if k < 2 {
                    signal::OUTPUTS.len()
                } else {
                    Signal::ALL.len()
                },
            })
            .collect();
        let false_alarm_fraction = self
            .cells
            .iter()
            .map(|row| {
                row.iter()
                    .map(|c| c.as_ref().map(|c| c.ratios.fa.clone()))
                    .collect()
            })
            .collect();
        RegimeMapJson {
            noise_scales: self.noise_scales.clone(),
            process_scales: self.process_scales.clone(),
            maps,
            false_alarm_fraction,
        }
    }
}

/// `summary.json` `regime_map`: the map's summaries; the cells themselves (tables and every
/// ratio) are in `regime_map_cells`, in the same `[process][noise]` order.
#[derive(Debug, Serialize)]
pub struct RegimeMapJson {
    /// Column scales (measurement noise), in the scenario's order.
    pub noise_scales: Vec<f64>,
    /// Row scales (process disturbance), in the scenario's order.
    pub process_scales: Vec<f64>,
    /// One summary per ratio.
    pub maps: Vec<RatioMapJson>,
    /// Measured false-alarm fraction per design under the scenario's rule,
    /// `[process][noise][design]`.
    pub false_alarm_fraction: Vec<Vec<Option<Vec<f64>>>>,
}

/// One ratio over the map, `[process][noise]`.
#[derive(Debug, Serialize)]
pub struct RatioMapJson {
    /// Which ratio, e.g. `Table 1: classical / decoupled`.
    pub ratio: String,
    /// The paper's median of the same ratio.
    pub paper_median: Option<f64>,
    /// Median of the exactly known ratios (`null` when none is).
    pub median: Vec<Vec<Option<f64>>>,
    /// How many outputs or signals are known to lie in the paper's direction.
    pub in_paper_direction: Vec<Vec<Option<usize>>>,
    /// How many are known to lie against it.
    pub against_paper_direction: Vec<Vec<Option<usize>>>,
    /// Out of how many (6 outputs or 8 signals).
    pub of: usize,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_counts_bounds_where_they_decide_and_takes_the_median_of_exact_ratios() {
        let values = [
            Ratio::Exact(4.0),
            Ratio::Exact(0.5),
            Ratio::Above(2.0),
            Ratio::Below(3.0),
            Ratio::Exact(2.0),
            Ratio::Undefined,
        ];
        let names = ["a", "b", "c", "d", "e", "f"];
        let s = Summary::of(&values, &names);
        assert_eq!(s.median, Some(2.0));
        assert_eq!((s.favour, s.against, s.count), (3, 1, 6));
        assert_eq!(s.max, Some((4.0, "a")));
        assert!(!s.holds());
        assert_eq!(s.text(), "2.00 (3/6)");
        let all = Summary::of(&[Ratio::Exact(1.5), Ratio::Above(1.0)], &["a", "b"]);
        assert!(all.holds());
        let none = Summary::of(&[Ratio::Undefined], &["a"]);
        assert_eq!(none.text(), "— (0/1)");
    }
}
