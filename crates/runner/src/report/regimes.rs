//! `regimes.md`, `regimes.csv` and the regime figure: the Table 1-2 ratios classical / robust at
//! every noise scale of the regime study (method.md decision 9).

use std::fmt::Write as _;

use super::format::{all_headers, csv_bytes, md_table, output_headers};
use super::paper;
use super::protocol::protocol_text;
use super::ratio::{Ratio, mdf_ratios, ratios};
use crate::design::Design;
use crate::figures::{RatioPlot, Series};
use crate::results::CellResult;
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

/// `regimes.md`, `regimes.csv` and the data of `figures/regimes.png`.
pub fn files(
    scn: &Scenario,
    main: &CellResult,
    regimes: &[&CellResult],
) -> anyhow::Result<(String, Vec<u8>, Vec<RatioPlot>)> {
    let per_scale: Vec<RegimeRatios> = regimes.iter().map(|r| regime_ratios(scn, r)).collect();
    let mut md = String::from("# Regime study: where the paper's ordering holds\n\n");
    let _ = writeln!(
        md,
        "The whole pipeline (identification included) is repeated with the measurement noise of turbine-model.md §3.4 \
         scaled by {:?}, on the same seeds (common random numbers). Each cell is a ratio classical / robust: above 1 \
         the robust design wins, the paper's direction (a Table-2 cell `< x` or `> x` is a bound, where one design \
         detects nothing up to its search cap; the count in brackets takes a bound only when it decides the \
         direction; regimes.csv and summary.json leave a bound empty, and the MDF cells of summary.json carry the \
         caps). Which design wins depends on whether the equation error is \
         dominated by measurement noise (a parity residual amplifies white noise, a low-pass observer attenuates it) \
         or by low-frequency model mismatch across operating points (a slow observer integrates it, a finite-memory \
         one forgets it) (method.md decision 9).\n\n{}\n",
        regimes.iter().map(|r| r.noise_scale).collect::<Vec<_>>(),
        protocol_text(scn, main)
    );
    let paper_t1 = ratios(&paper::TABLE1_CLASSICAL, &paper::TABLE1_ROBUST);
    let paper_t2 = ratios(&paper::TABLE2_CLASSICAL, &paper::TABLE2_ROBUST);
    let mut csv_rows = Vec::new();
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
        for r in &per_scale {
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
            let mut csv_row = vec![
                format!("table{t_idx}"),
                if which == 0 {
                    "classical/decoupled"
                } else {
                    "classical/dead_beat"
                }
                .to_owned(),
                r.scale.to_string(),
            ];
            csv_row.extend(values.iter().map(|v| v.csv()));
            if t_idx == 1 {
                csv_row.extend([String::new(), String::new()]);
            }
            csv_rows.push(csv_row);
        }
        let mut paper_row = vec!["paper".to_owned()];
        paper_row.extend(paper.iter().map(ToString::to_string));
        rows.push(paper_row);
        let _ = writeln!(md, "## {title}\n");
        md.push_str(&md_table(&headers, &rows));
        md.push('\n');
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
    let mut header = vec![
        "table".to_owned(),
        "ratio".to_owned(),
        "noise_scale".to_owned(),
    ];
    header.extend(Signal::ALL.iter().map(|s| s.name().to_owned()));
    // Table 1 rows have six outputs: shift them under the output columns.
    let csv_rows: Vec<Vec<String>> = csv_rows
        .into_iter()
        .map(|row| {
            if row[0] == "table1" {
                let mut shifted = row[..3].to_vec();
                shifted.extend([String::new(), String::new()]);
                shifted.extend(row[3..9].iter().cloned());
                shifted
            } else {
                row
            }
        })
        .collect();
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
    let plots = vec![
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
    ];
    Ok((md, csv_bytes(&header, &csv_rows)?, plots))
}
