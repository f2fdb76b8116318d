//! `table2.md` and `table2.csv`: the minimal detectable fault of every signal and design, ours
//! beside the paper's, with the ratios, the false alarms of every rule and the per-load searches.

use std::fmt::Write as _;

use super::format::{all_headers, csv_bytes, csv_num, fmt_num, md_table};
use super::paper;
use super::protocol::protocol_text;
use super::ratio::{Ratio, cap_pct, mdf_ratios, ratio_rows, ratios};
use crate::design::Design;
use crate::results::{CellResult, MdfAnswer, MdfCell, PerRule};
use crate::scenario::Scenario;
use crate::signal::{self, Signal};

/// `table2.md` and `table2.csv` of the main cell, when the scenario has `[mdf]`.
pub fn files(scn: &Scenario, main: &CellResult) -> anyhow::Result<Option<(String, Vec<u8>)>> {
    let (Some(mdf_cfg), Some(table)) = (&scn.mdf, &main.table2) else {
        return Ok(None);
    };
    let mut rows = Vec::new();
    for design in Design::ALL {
        let mut row = vec![format!("ours: {}", design.name())];
        row.extend(
            Signal::ALL
                .iter()
                .map(|&sig| table.cell(design, sig).map_or("—".to_owned(), fmt_mdf)),
        );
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
    let ours_dec = mdf_ratios(table, Design::Decoupled);
    let ours_db = mdf_ratios(table, Design::DeadBeat);
    let paper = ratios(&paper::TABLE2_CLASSICAL, &paper::TABLE2_ROBUST);
    let ratio_rows = ratio_rows(&ours_dec, &ours_db, &paper);
    let mut notes = Vec::new();
    for (idx, sig) in Signal::ALL.iter().enumerate() {
        for (design, values, reason) in [
            (
                Design::Decoupled,
                &ours_dec,
                "the decoupled residual matches the innovations of one region only; where E* fits the test regions poorly, or where the fault direction is itself the decoupled one (K = E* lets a sensor step pass through its D*-filter with a large direct term that the thresholds also see), the classical observer's band is no wider",
            ),
            (
                Design::DeadBeat,
                &ours_db,
                "the finite-memory residual forgets a step fault after n = 2 samples (it sees the difference, not the level) and its thresholds are set by amplified white noise (decision 9)",
            ),
        ] {
            if values[idx].against_robust() {
                notes.push(format!(
                    "- {}: the {} MDF is not below the classical one (ratio {}): {reason}.",
                    signal::label(*sig),
                    design.name(),
                    values[idx]
                ));
            } else if values[idx] == Ratio::Undefined && table.cell(design, *sig).is_some() {
                notes.push(format!(
                    "- {}: neither classical nor {} detects this fault up to the search cap, so the two cannot be \
                     ordered.",
                    signal::label(*sig),
                    design.name()
                ));
            }
        }
    }
    // Plant limits: searches capped below [mdf].max_pct, and the IGV's headroom at each test load.
    for (c, &sig) in mdf_cfg.signals.iter().enumerate() {
        for (l, load) in scn.test.loads_pct.iter().enumerate() {
            let cap = table.cells.classical[c]
                .per_load
                .get(l)
                .map_or(mdf_cfg.max_pct, |load| load.best().cap.size_pct);
            if cap < mdf_cfg.max_pct {
                notes.push(format!(
                    "- {} at {load} % load: an actuator bias above {} % of the mean drives the plant out of its \
                     physical domain (surge or flame-out), so the search stops at that size.",
                    signal::label(sig),
                    fmt_num(cap)
                ));
            }
        }
    }
    if let Some((alpha_idx, headroom)) = igv_headroom(scn, main) {
        for (l, load) in scn.test.loads_pct.iter().enumerate() {
            let (head_deg, head_pct) = headroom[l];
            let limited = Design::ALL.iter().any(|&d| {
                match table.cells[d][alpha_idx].per_load[l].best().answer {
                    MdfAnswer::Detected { size_pct, .. } => size_pct > head_pct,
                    MdfAnswer::NotDetected => true,
                }
            });
            if limited {
                notes.push(format!(
                    "- α at {load} % load: the IGV sits {head_deg:.2}° below its mechanical stop, so a positive \
                     actuator bias saturates at {} % of the mean; larger biases act as that step.",
                    fmt_num(head_pct)
                ));
            }
        }
    }
    let mut md = String::from("# Table 2: minimal detectable faults\n\n");
    let _ = writeln!(md, "{}\n", protocol_text(scn, main));
    let _ = writeln!(
        md,
        "Smallest abrupt fault, in % of the signal's mean, detected in at least {:.0} % of the S = {} seeds at every \
         test load (the worst load is reported), a seed alarming before the onset counting as a miss; detection: some \
         residual component leaves its band within {} s of the onset. Search: {} logarithmic scan points from {} % to \
         {} %, then bisection to {} relative (decision 8). Sensor faults are output biases (superposition path); the \
         α and M_f faults are actuator biases through the non-linear plant. In brackets: the median detection delay at \
         that size.\n",
        100.0 * mdf_cfg.detection_fraction,
        scn.test.seeds,
        scn.test.horizon_secs,
        mdf_cfg.scan_points,
        mdf_cfg.min_pct,
        mdf_cfg.max_pct,
        mdf_cfg.bisection_rel_tol
    );
    md.push_str(&md_table(&all_headers("minimal detectable fault"), &rows));
    md.push_str(
        "\nRatios classical / robust (above 1: the robust design detects smaller faults, the paper's direction; \
         `< x`: the robust design detects nothing up to its search cap, so the ratio is below x = classical MDF / cap; \
         `> x`: the classical one detects nothing up to its cap; `—`: neither does):\n\n",
    );
    md.push_str(&md_table(&all_headers("ratio"), &ratio_rows));
    md.push_str("\nFalse alarms measured on fault-free seeds (fraction of test windows with an alarm; target P_fa for the Monte Carlo rule):\n\n");
    let mut fa_rows = Vec::new();
    for design in Design::ALL {
        let mut row = vec![design.name().to_owned()];
        for (_, fa) in main.false_alarms[design].iter() {
            row.push(format!(
                "{:.4} ({}/{})",
                fa.fraction, fa.alarmed_runs, fa.runs
            ));
        }
        fa_rows.push(row);
    }
    let fa_header: Vec<String> = std::iter::once("design".to_owned())
        .chain(
            PerRule::<()>::RULES
                .iter()
                .map(|r| format!("{} rule", r.name())),
        )
        .collect();
    md.push_str(&md_table(&fa_header, &fa_rows));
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
    md.push_str("Per test load (MDF in %, `>` = not detected up to the cap):\n\n");
    let mut load_rows = Vec::new();
    for design in Design::ALL {
        for (l, load) in scn.test.loads_pct.iter().enumerate() {
            let mut row = vec![format!("{} at {load} %", design.name())];
            for &sig in &Signal::ALL {
                row.push(table.cell(design, sig).map_or("—".to_owned(), |cell| {
                    cell.per_load.get(l).map_or("—".to_owned(), |load| {
                        let best = load.best();
                        match best.answer {
                            MdfAnswer::Detected { size_pct, .. } => fmt_num(size_pct),
                            MdfAnswer::NotDetected => format!("> {}", best.cap.size_pct),
                        }
                    })
                }));
            }
            load_rows.push(row);
        }
    }
    md.push_str(&md_table(&all_headers("design, load"), &load_rows));
    md.push_str("\nNotes where ours goes against the paper's direction:\n\n");
    if notes.is_empty() {
        md.push_str("- none: every signal follows the paper's ordering.\n");
    } else {
        md.push_str(&notes.join("\n"));
        md.push('\n');
    }
    let mut header = vec![
        "design".to_owned(),
        "signal".to_owned(),
        "mdf_pct".to_owned(),
        "detected".to_owned(),
        "median_delay_secs".to_owned(),
    ];
    header.extend(scn.test.loads_pct.iter().map(|l| format!("mdf_pct_at_{l}")));
    header.push("paper_classical_pct".to_owned());
    header.push("paper_dead_beat_pct".to_owned());
    let mut csv_rows = Vec::new();
    for design in Design::ALL {
        for (c, &sig) in mdf_cfg.signals.iter().enumerate() {
            let mdf = &table.cells[design][c];
            let mut row = vec![
                design.name().to_owned(),
                sig.name().to_owned(),
                csv_num(mdf.mdf_pct),
                mdf.mdf_pct.is_some().to_string(),
                csv_num(mdf.median_delay_secs),
            ];
            row.extend(
                mdf.per_load
                    .iter()
                    .map(|load| csv_num(load.best().answer.size_pct())),
            );
            row.push(paper::TABLE2_CLASSICAL[sig.index()].to_string());
            row.push(paper::TABLE2_ROBUST[sig.index()].to_string());
            csv_rows.push(row);
        }
    }
    Ok(Some((md, csv_bytes(&header, &csv_rows)?)))
}

/// Per test load, the IGV headroom to its mechanical stop in degrees and in % of the mean α, with
/// α's column in the Table-2 signals.
fn igv_headroom(scn: &Scenario, main: &CellResult) -> Option<(usize, Vec<(f64, f64)>)> {
    let alpha_idx = scn
        .mdf
        .as_ref()?
        .signals
        .iter()
        .position(|s| *s == Signal::Alpha)?;
    let headroom = main
        .igv
        .positions_deg
        .iter()
        .map(|&igv| {
            let head = (main.igv.stop_deg - igv).max(0.0);
            (head, 100.0 * head / main.igv.alpha_mean_deg.abs())
        })
        .collect();
    Some((alpha_idx, headroom))
}

fn fmt_mdf(mdf: &MdfCell) -> String {
    match (mdf.mdf_pct, mdf.median_delay_secs) {
        (Some(size), Some(delay)) => format!("{} % ({delay:.1} s)", fmt_num(size)),
        (Some(size), None) => format!("{} %", fmt_num(size)),
        (None, _) => format!("> {} % (not detected)", fmt_num(cap_pct(mdf))),
    }
}
