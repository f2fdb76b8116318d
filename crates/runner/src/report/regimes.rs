//! `regimes.md`, `regimes.csv` and the regime figure: the Table 1-2 ratios classical / robust at
//! every noise scale of the regime study (method.md decision 9).

use std::fmt::Write as _;

use super::format::{all_headers, csv_bytes, fmt_num, md_table, output_headers};
use super::paper;
use super::protocol::protocol_text;
use super::ratio::{Ratio, cap_pct, mdf_ratios, ratios};
use super::table2::cause_name;
use crate::design::Design;
use crate::figures::{RatioPlot, Series};
use crate::results::{CellResult, MdfAnswer, MdfCell};
use crate::scenario::Scenario;
use crate::signal::{self, Signal};

/// Ratios of the regime study at one scale: `[T1 classical/decoupled, T1 classical/dead_beat]` per
/// output and `[T2 ...]` per signal.
pub(super) struct RegimeRatios {
    pub(super) scale: f64,
    pub(super) t1: [Vec<Ratio>; 2],
    pub(super) t2: [Vec<Ratio>; 2],
    pub(super) fa: Vec<f64>,
}

pub(super) fn regime_ratios(scn: &Scenario, result: &CellResult) -> RegimeRatios {
    let mse = &result.table1.mse_pct2;
    let t1 = [
        ratios(&mse.classical, &mse.decoupled),
        ratios(&mse.classical, &mse.dead_beat),
    ];
    let t2 = match &result.table2 {
        Some(table) => [
            mdf_ratios(table, Design::Decoupled),
            mdf_ratios(table, Design::DeadBeat),
        ],
        None => [vec![Ratio::Undefined; 8], vec![Ratio::Undefined; 8]],
    };
    let fa = result
        .false_alarms
        .iter()
        .map(|(_, per_rule)| per_rule.get(scn.thresholds.rule).fraction)
        .collect();
    RegimeRatios {
        scale: result.noise_scale,
        t1,
        t2,
        fa,
    }
}

/// `regimes.md`, `regimes.csv` and the data of `figures/regimes.png`: the one-axis study over
/// `regimes` (the noise scales at the main protocol's process scale), then the map when there is
/// one; the CSV holds every cell of the map (`grid`, in `[process][noise]` order) or, without a
/// map, the one-axis cells.
pub fn files(
    scn: &Scenario,
    main: &CellResult,
    regimes: &[&CellResult],
    grid: &[&CellResult],
    map_markdown: Option<&str>,
) -> anyhow::Result<(String, Vec<u8>, Vec<RatioPlot>)> {
    let per_scale: Vec<RegimeRatios> = regimes.iter().map(|r| regime_ratios(scn, r)).collect();
    let mut md = String::from("# Regime study: where the paper's ordering holds\n\n");
    let _ = writeln!(
        md,
        "The whole pipeline (identification included) is repeated with the measurement noise of turbine-model.md §3.4 \
         scaled by {:?}, on the same seeds (common random numbers). Each cell is a ratio classical / robust: above 1 \
         the robust design wins, the paper's direction (a Table-2 cell `< x` or `> x` is a bound, where one design \
         detects nothing up to its effective cap, listed with its cause under Bounds; the count in brackets takes a \
         bound only when it decides the direction; regimes.csv gives every ratio with its kind and both MDFs with \
         their caps and causes). Which design wins depends on whether the equation error is \
         dominated by measurement noise (a parity residual amplifies white noise, a low-pass observer attenuates it) \
         or by low-frequency model mismatch across operating points (a slow observer integrates it, a finite-memory \
         one forgets it) (method.md decision 9).\n\n{}\n",
        regimes.iter().map(|r| r.noise_scale).collect::<Vec<_>>(),
        protocol_text(scn, main)
    );
    if map_markdown.is_some() {
        let _ = writeln!(
            md,
            "The first four tables are the one-axis study at the main protocol's process-disturbance scale x{}; \
             the map over both axes follows them.\n",
            main.process_scale
        );
    }
    md.push_str(&ratio_tables(&per_scale));
    if let Some(map) = map_markdown {
        md.push_str(map);
    }
    md.push_str(
        "## False alarms (Monte Carlo rule, fraction of fault-free test windows with an alarm)\n\n",
    );
    let mut fa_rows = Vec::new();
    for r in &per_scale {
        let mut row = vec![r.scale.to_string()];
        row.extend(r.fa.iter().map(|v| format!("{v:.4}")));
        fa_rows.push(row);
    }
    let fa_header: Vec<String> = std::iter::once("noise scale".to_owned())
        .chain(Design::ALL.iter().map(|d| d.name().to_owned()))
        .collect();
    md.push_str(&md_table(&fa_header, &fa_rows));
    let plots = plots(&per_scale);
    md.push_str("\n## Bounds\n\n");
    let bounds = bound_notes(regimes);
    if bounds.is_empty() {
        md.push_str("- none: every Table-2 ratio above is known exactly.\n");
    } else {
        md.push_str(&bounds.join("\n"));
        md.push('\n');
    }
    let csv_cells = if grid.is_empty() { regimes } else { grid };
    Ok((md, csv(csv_cells)?, plots))
}

/// The MDF cells behind the Table-2 ratio of `robust` on `sig` at one scale.
fn mdf_pair(cell: &CellResult, robust: Design, sig: Signal) -> Option<(&MdfCell, &MdfCell)> {
    let table = cell.table2.as_ref()?;
    Some((
        table.cell(Design::Classical, sig)?,
        table.cell(robust, sig)?,
    ))
}

/// A ratio's kind for the CSV.
fn kind(ratio: Ratio) -> &'static str {
    match ratio {
        Ratio::Exact(_) => "exact",
        Ratio::Below(_) => "below",
        Ratio::Above(_) => "above",
        Ratio::Undefined => "undefined",
    }
}

/// The bound value of a ratio (the exact value, or the bound), empty when undefined.
fn value(ratio: Ratio) -> String {
    match ratio {
        Ratio::Exact(v) | Ratio::Below(v) | Ratio::Above(v) => v.to_string(),
        Ratio::Undefined => String::new(),
    }
}

/// The MDF of a cell and, when undetected, its bounding cap and cause.
fn mdf_columns(cell: Option<&MdfCell>) -> [String; 3] {
    match cell {
        None => [String::new(), String::new(), String::new()],
        Some(cell) => match cell.mdf_pct {
            Some(v) => [v.to_string(), String::new(), String::new()],
            None => {
                let cause = cell
                    .per_load
                    .iter()
                    .map(|l| l.best())
                    .filter(|b| matches!(b.answer, MdfAnswer::NotDetected))
                    .min_by(|a, b| a.cap.size_pct.total_cmp(&b.cap.size_pct))
                    .map_or_else(String::new, |b| cause_name(&b.cap.cause));
                [String::new(), cap_pct(cell).to_string(), cause]
            }
        },
    }
}

/// `regimes.csv`: one row per cell (noise and process scale), table, ratio and signal.
fn csv(regimes: &[&CellResult]) -> anyhow::Result<Vec<u8>> {
    let header: Vec<String> = [
        "noise_scale",
        "process_scale",
        "table",
        "ratio",
        "signal",
        "value",
        "kind",
        "classical_mdf_pct",
        "classical_cap_pct",
        "classical_cap_cause",
        "robust_mdf_pct",
        "robust_cap_pct",
        "robust_cap_cause",
    ]
    .iter()
    .map(|s| (*s).to_owned())
    .collect();
    let mut rows = Vec::new();
    for cell in regimes {
        let mse = &cell.table1.mse_pct2;
        for robust in Design::ROBUST {
            let name = format!("classical/{}", robust.name());
            for (k, ratio) in ratios(&mse.classical, &mse[robust]).into_iter().enumerate() {
                let mut row = vec![
                    cell.noise_scale.to_string(),
                    cell.process_scale.to_string(),
                    "table1".to_owned(),
                    name.clone(),
                    signal::OUTPUTS[k].name().to_owned(),
                    value(ratio),
                    kind(ratio).to_owned(),
                ];
                row.extend(std::iter::repeat_n(String::new(), 6));
                rows.push(row);
            }
            let Some(table) = &cell.table2 else { continue };
            for (sig, ratio) in Signal::ALL.iter().zip(mdf_ratios(table, robust)) {
                let Some((classical, robust_cell)) = mdf_pair(cell, robust, *sig) else {
                    continue;
                };
                let mut row = vec![
                    cell.noise_scale.to_string(),
                    cell.process_scale.to_string(),
                    "table2".to_owned(),
                    name.clone(),
                    sig.name().to_owned(),
                    value(ratio),
                    kind(ratio).to_owned(),
                ];
                row.extend(mdf_columns(Some(classical)));
                row.extend(mdf_columns(Some(robust_cell)));
                rows.push(row);
            }
        }
    }
    csv_bytes(&header, &rows)
}

/// One line per Table-2 ratio that is only a bound: which side was not detected, up to which cap,
/// and why the search stopped there.
fn bound_notes(regimes: &[&CellResult]) -> Vec<String> {
    let mut notes = Vec::new();
    for cell in regimes {
        let Some(table) = &cell.table2 else { continue };
        for robust in Design::ROBUST {
            for (sig, ratio) in Signal::ALL.iter().zip(mdf_ratios(table, robust)) {
                let side = match ratio {
                    Ratio::Below(_) => robust,
                    Ratio::Above(_) => Design::Classical,
                    _ => continue,
                };
                let Some(undetected) = table.cell(side, *sig) else {
                    continue;
                };
                let [_, cap, cause] = mdf_columns(Some(undetected));
                let cap = cap.parse::<f64>().map_or(cap, fmt_num);
                notes.push(format!(
                    "- noise x{}, {}: classical / {} {ratio}: {} detects nothing up to {cap} % ({cause}).",
                    cell.noise_scale,
                    signal::label(*sig),
                    robust.name(),
                    side.name()
                ));
            }
        }
    }
    notes
}

/// The four ratio tables of the regime study, with the paper's ratios.
fn ratio_tables(per_scale: &[RegimeRatios]) -> String {
    let mut md = String::new();
    let paper_t1 = ratios(&paper::TABLE1_CLASSICAL, &paper::TABLE1_ROBUST);
    let paper_t2 = ratios(&paper::TABLE2_CLASSICAL, &paper::TABLE2_ROBUST);
    for (title, t_idx, which, headers, paper) in [
        (
            "Table 1 ratio classical / decoupled",
            1,
            0,
            output_headers("noise scale"),
            &paper_t1,
        ),
        (
            "Table 1 ratio classical / dead_beat",
            1,
            1,
            output_headers("noise scale"),
            &paper_t1,
        ),
        (
            "Table 2 ratio classical / decoupled",
            2,
            0,
            all_headers("noise scale"),
            &paper_t2,
        ),
        (
            "Table 2 ratio classical / dead_beat",
            2,
            1,
            all_headers("noise scale"),
            &paper_t2,
        ),
    ] {
        let mut rows = Vec::new();
        for r in per_scale {
            let values = if t_idx == 1 {
                &r.t1[which]
            } else {
                &r.t2[which]
            };
            let wins = values.iter().filter(|v| v.favours_robust()).count();
            let mut row = vec![format!(
                "{} ({wins}/{} in the paper's direction)",
                r.scale,
                values.len()
            )];
            row.extend(values.iter().map(ToString::to_string));
            rows.push(row);
        }
        let mut paper_row = vec!["paper".to_owned()];
        paper_row.extend(paper.iter().map(ToString::to_string));
        rows.push(paper_row);
        let _ = writeln!(md, "## {title}\n");
        md.push_str(&md_table(&headers, &rows));
        md.push('\n');
    }
    md
}

/// The subplots of `figures/regimes.png`: every ratio against the noise scale, with the median of
/// the paper's ratios as a reference line.
fn plots(per_scale: &[RegimeRatios]) -> Vec<RatioPlot> {
    let paper_t1 = ratios(&paper::TABLE1_CLASSICAL, &paper::TABLE1_ROBUST);
    let paper_t2 = ratios(&paper::TABLE2_CLASSICAL, &paper::TABLE2_ROBUST);
    let series = |t_idx: usize, which: usize, signals: &[Signal]| -> Vec<Series> {
        let mut out: Vec<Series> = signals
            .iter()
            .enumerate()
            .map(|(c, sig)| Series {
                label: signal::label(*sig).to_owned(),
                points: per_scale
                    .iter()
                    .map(|r| {
                        let ratio = if t_idx == 1 {
                            r.t1[which][c]
                        } else {
                            r.t2[which][sig.index()]
                        };
                        (r.scale, ratio.exact().unwrap_or(f64::NAN))
                    })
                    .collect(),
                reference: false,
            })
            .collect();
        let paper = if t_idx == 1 { &paper_t1 } else { &paper_t2 };
        let mut sorted: Vec<f64> = paper.iter().filter_map(|r| r.exact()).collect();
        sorted.sort_by(f64::total_cmp);
        let median = crate::stats::median(&sorted).unwrap_or(f64::NAN);
        let (lo, hi) = (
            per_scale.first().map_or(0.1, |r| r.scale),
            per_scale.last().map_or(3.0, |r| r.scale),
        );
        out.push(Series {
            label: "paper (median over signals)".to_owned(),
            points: vec![(lo, median), (hi, median)],
            reference: true,
        });
        out
    };
    vec![
        RatioPlot {
            title: "Table 1: classical / decoupled (fault-free mean square)".to_owned(),
            y_label: "ratio".to_owned(),
            series: series(1, 0, &signal::OUTPUTS),
        },
        RatioPlot {
            title: "Table 1: classical / dead_beat (fault-free mean square)".to_owned(),
            y_label: "ratio".to_owned(),
            series: series(1, 1, &signal::OUTPUTS),
        },
        RatioPlot {
            title: "Table 2: classical / decoupled (minimal detectable fault)".to_owned(),
            y_label: "ratio".to_owned(),
            series: series(2, 0, &Signal::ALL),
        },
        RatioPlot {
            title: "Table 2: classical / dead_beat (minimal detectable fault)".to_owned(),
            y_label: "ratio".to_owned(),
            series: series(2, 1, &Signal::ALL),
        },
    ]
}
