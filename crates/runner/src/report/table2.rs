//! `table2.md`, `table2.csv` and `table2_detail.csv`: the minimal detectable fault of every signal
//! and design, ours beside the paper's, with the ratios, the false alarms of every rule, every
//! search per load and sign with its effective cap, and notes per cause.

use std::fmt::Write as _;

use super::format::{all_headers, csv_bytes, csv_num, fmt_num, md_table};
use super::notes;
use super::paper;
use super::protocol::protocol_text;
use super::ratio::{cap_pct, mdf_ratios, ratio_rows, ratios};
use crate::design::Design;
use crate::results::{CapCause, CellResult, MdfAnswer, MdfCell, PerRule, SignedSearch, Table2};
use crate::scenario::Scenario;
use crate::signal::{self, Signal};

/// The files of Table 2.
#[derive(Debug, Clone)]
pub struct Files {
    /// `table2.md`.
    pub markdown: String,
    /// `table2.csv`: one row per design and signal (the Table-2 cell).
    pub cells_csv: Vec<u8>,
    /// `table2_detail.csv`: one row per design, signal, load and sign.
    pub detail_csv: Vec<u8>,
}

/// A signed size: `+2.99` for an actuator search, plain for a sensor one.
fn signed(size: f64, actuator: bool) -> String {
    if actuator && size >= 0.0 {
        format!("+{}", fmt_num(size))
    } else {
        fmt_num(size)
    }
}

/// The short name of a cap's cause.
#[must_use]
pub fn cause_name(cause: &CapCause) -> String {
    match cause {
        CapCause::SearchLimit => "search limit".to_owned(),
        CapCause::Saturation { .. } => "saturation".to_owned(),
        CapCause::Unphysical { what, .. } => what.clone(),
    }
}

/// The cause of the cap an undetected cell is bounded by (at the load with the smallest cap).
fn bounding_cause(cell: &MdfCell) -> Option<&CapCause> {
    cell.per_load
        .iter()
        .map(|load| load.best())
        .filter(|best| matches!(best.answer, MdfAnswer::NotDetected))
        .min_by(|a, b| a.cap.size_pct.total_cmp(&b.cap.size_pct))
        .map(|best| &best.cap.cause)
}

fn fmt_mdf(cell: &MdfCell, actuator: bool) -> String {
    match (cell.mdf_pct, cell.median_delay_secs) {
        (Some(size), Some(delay)) => format!("{} % ({delay:.1} s)", signed(size, actuator)),
        (Some(size), None) => format!("{} %", signed(size, actuator)),
        (None, _) => format!(
            "> {} % (not detected; {})",
            fmt_num(cap_pct(cell)),
            bounding_cause(cell).map_or_else(|| "cap".to_owned(), cause_name)
        ),
    }
}

/// One search of the detail table: the signed MDF, or the cap it was not detected up to.
fn fmt_search(search: &SignedSearch, actuator: bool) -> String {
    match search.answer {
        MdfAnswer::Detected { size_pct, .. } => signed(size_pct, actuator),
        MdfAnswer::NotDetected => {
            let sign = if search.sign > 0 { "+" } else { "-" };
            let sign = if actuator { sign } else { "" };
            format!(
                "{sign}> {} ({})",
                fmt_num(search.cap.size_pct),
                cause_name(&search.cap.cause)
            )
        }
    }
}

fn main_rows(table: &Table2) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    for design in Design::ALL {
        let mut row = vec![format!("ours: {}", design.name())];
        row.extend(Signal::ALL.iter().map(|&sig| {
            table
                .cell(design, sig)
                .map_or("—".to_owned(), |c| fmt_mdf(c, signal::is_input(sig)))
        }));
        rows.push(row);
    }
    for (label, values) in [
        ("paper: classical observer", paper::TABLE2_CLASSICAL),
        (
            "paper: \"dead-beat\" observer (its robust design)",
            paper::TABLE2_ROBUST,
        ),
    ] {
        let mut row = vec![label.to_owned()];
        row.extend(values.iter().map(|v| format!("{} %", fmt_num(*v))));
        rows.push(row);
    }
    rows
}

fn false_alarm_table(main: &CellResult) -> String {
    let mut rows = Vec::new();
    for design in Design::ALL {
        let mut row = vec![design.name().to_owned()];
        for (_, fa) in main.false_alarms[design].iter() {
            row.push(format!(
                "{:.4} ({}/{})",
                fa.fraction, fa.alarmed_runs, fa.runs
            ));
        }
        rows.push(row);
    }
    let header: Vec<String> = std::iter::once("design".to_owned())
        .chain(
            PerRule::<()>::RULES
                .iter()
                .map(|r| format!("{} rule", r.name())),
        )
        .collect();
    md_table(&header, &rows)
}

fn detail_rows(table: &Table2) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    for design in Design::ALL {
        for (l, load) in table.loads_pct.iter().enumerate() {
            let mut row = vec![format!("{} at {load} %", design.name())];
            for &sig in &Signal::ALL {
                let actuator = signal::is_input(sig);
                row.push(table.cell(design, sig).map_or("—".to_owned(), |cell| {
                    cell.per_load.get(l).map_or("—".to_owned(), |load| {
                        std::iter::once(&load.positive)
                            .chain(load.negative.as_ref())
                            .map(|s| fmt_search(s, actuator))
                            .collect::<Vec<_>>()
                            .join(" / ")
                    })
                }));
            }
            rows.push(row);
        }
    }
    rows
}

fn cells_csv(table: &Table2) -> anyhow::Result<Vec<u8>> {
    let header: Vec<String> = [
        "design",
        "signal",
        "mdf_pct",
        "detected",
        "median_delay_secs",
        "bound_cap_pct",
        "bound_cause",
        "paper_classical_pct",
        "paper_dead_beat_pct",
    ]
    .iter()
    .map(|s| (*s).to_owned())
    .collect();
    let mut rows = Vec::new();
    for (design, cells) in table.cells.iter() {
        for (cell, &sig) in cells.iter().zip(&table.signals) {
            let (cap, cause) = if cell.mdf_pct.is_some() {
                (String::new(), String::new())
            } else {
                (
                    cap_pct(cell).to_string(),
                    bounding_cause(cell).map_or_else(String::new, cause_name),
                )
            };
            rows.push(vec![
                design.name().to_owned(),
                sig.name().to_owned(),
                csv_num(cell.mdf_pct),
                cell.mdf_pct.is_some().to_string(),
                csv_num(cell.median_delay_secs),
                cap,
                cause,
                paper::TABLE2_CLASSICAL[sig.index()].to_string(),
                paper::TABLE2_ROBUST[sig.index()].to_string(),
            ]);
        }
    }
    csv_bytes(&header, &rows)
}

fn detail_csv(table: &Table2) -> anyhow::Result<Vec<u8>> {
    let header: Vec<String> = [
        "design",
        "signal",
        "load_pct",
        "sign",
        "mdf_pct",
        "detected",
        "undetected_below_pct",
        "median_delay_secs",
        "cap_pct",
        "cap_cause",
        "cap_failed_pct",
        "runs",
    ]
    .iter()
    .map(|s| (*s).to_owned())
    .collect();
    let mut rows = Vec::new();
    for (design, cells) in table.cells.iter() {
        for (cell, &sig) in cells.iter().zip(&table.signals) {
            for load in &cell.per_load {
                for search in std::iter::once(&load.positive).chain(load.negative.as_ref()) {
                    let (size, below, delay) = match search.answer {
                        MdfAnswer::Detected {
                            size_pct,
                            undetected_below_pct,
                            median_delay_secs,
                        } => (Some(size_pct), undetected_below_pct, median_delay_secs),
                        MdfAnswer::NotDetected => (None, None, None),
                    };
                    let failed = match &search.cap.cause {
                        CapCause::Unphysical { failed_pct, .. } => Some(*failed_pct),
                        _ => None,
                    };
                    rows.push(vec![
                        design.name().to_owned(),
                        sig.name().to_owned(),
                        load.load_pct.to_string(),
                        search.sign.to_string(),
                        csv_num(size),
                        size.is_some().to_string(),
                        csv_num(below),
                        csv_num(delay),
                        search.cap.size_pct.to_string(),
                        cause_name(&search.cap.cause),
                        csv_num(failed),
                        search.runs.to_string(),
                    ]);
                }
            }
        }
    }
    csv_bytes(&header, &rows)
}

/// The Table-2 files of the main cell, when the scenario has `[mdf]`.
pub fn files(scn: &Scenario, main: &CellResult) -> anyhow::Result<Option<Files>> {
    let (Some(mdf_cfg), Some(table)) = (&scn.mdf, &main.table2) else {
        return Ok(None);
    };
    let ours_dec = mdf_ratios(table, Design::Decoupled);
    let ours_db = mdf_ratios(table, Design::DeadBeat);
    let paper = ratios(&paper::TABLE2_CLASSICAL, &paper::TABLE2_ROBUST);
    let ours = [
        (Design::Decoupled, ours_dec.clone()),
        (Design::DeadBeat, ours_db.clone()),
    ];
    let mut md = String::from("# Table 2: minimal detectable faults\n\n");
    let _ = writeln!(md, "{}\n", protocol_text(scn, main));
    let _ = writeln!(
        md,
        "Smallest abrupt fault, in % of the signal's mean, detected in at least {:.0} % of the S = {} seeds at every \
         test load (the worst load is reported), a seed alarming before the onset counting as a miss; detection: some \
         residual component leaves its band within {} s of the onset. Search: {} logarithmic scan points from {} % up to \
         the effective cap, then bisection to {} relative (decision 8). The effective cap of a search is `[mdf].max_pct` \
         = {} %, lowered to the size at which the actuator saturates and to the boundary of the plant's physical domain \
         (surge, flame-out: found by bisection between the last size the plant survives and the first it does not). \
         Sensor faults are output biases (superposition path), searched with positive sizes; the α and M_f faults are \
         actuator biases through the non-linear plant, searched in both signs, and the cell gives the sign of smaller \
         magnitude. In brackets: the median detection delay at that size.\n",
        100.0 * mdf_cfg.detection_fraction,
        scn.test.seeds,
        scn.test.horizon_secs,
        mdf_cfg.scan_points,
        mdf_cfg.min_pct,
        mdf_cfg.bisection_rel_tol,
        mdf_cfg.max_pct,
    );
    md.push_str(&md_table(
        &all_headers("minimal detectable fault"),
        &main_rows(table),
    ));
    md.push_str(
        "\nRatios classical / robust of the magnitudes (above 1: the robust design detects smaller faults, the paper's \
         direction; `< x`: the robust design detects nothing up to its effective cap, so the ratio is below x = classical \
         MDF / cap; `> x`: the classical one detects nothing up to its cap; `—`: neither does):\n\n",
    );
    md.push_str(&md_table(
        &all_headers("ratio"),
        &ratio_rows(&ours_dec, &ours_db, &paper),
    ));
    md.push_str("\nFalse alarms measured on fault-free seeds (fraction of test windows with an alarm; target P_fa for the Monte Carlo rule):\n\n");
    md.push_str(&false_alarm_table(main));
    let _ = writeln!(
        md,
        "\nThe paper's rule ((1 + κ) max over one fault-free record) is shown for comparison: on test windows as long as \
         its calibration record a large fraction of fault-free seeds cross it, so it cannot define a minimal \
         detectable fault (decision 7). The Monte Carlo rule's measured fraction lies below its target by design: \
         the quantile is taken at 1 - P_fa / m (a Bonferroni split over the m components, exact only for \
         independent ones) and then multiplied by 1 + κ, so P_fa is an upper bound, not a rate met exactly. Without \
         the margin (κ = 0) the calibration meets its target within the binomial band (the fdd test \
         `monte_carlo_false_alarm_fraction_is_within_the_binomial_band_of_its_target`).\n"
    );
    md.push_str(
        "Every search per test load (MDF in %; actuator faults `positive / negative`; `> x (cause)`: not detected up to \
         the effective cap x; table2_detail.csv has every number):\n\n",
    );
    md.push_str(&md_table(&all_headers("design, load"), &detail_rows(table)));
    let caps = notes::table2_caps(table);
    md.push_str("\nWhere a search stopped at its cap without detection:\n\n");
    if caps.is_empty() {
        md.push_str("- nowhere: every search detected its fault below its cap.\n");
    } else {
        md.push_str(&caps.join("\n"));
        md.push('\n');
    }
    let order = notes::table2_order(scn, main, table, &ours);
    md.push_str("\nWhere ours goes against the paper's direction:\n\n");
    if order.is_empty() {
        md.push_str("- nowhere: every signal follows the paper's ordering.\n");
    } else {
        md.push_str(&order.join("\n"));
        md.push('\n');
    }
    Ok(Some(Files {
        markdown: md,
        cells_csv: cells_csv(table)?,
        detail_csv: detail_csv(table)?,
    }))
}
