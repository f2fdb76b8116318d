//! `faults.csv`: the explicit fault runs of the scenario, one row per fault, size and design.

use super::format::{csv_bytes, csv_num};
use crate::results::CellResult;

/// `faults.csv` of the main cell.
pub fn csv(main: &CellResult) -> anyhow::Result<Vec<u8>> {
    let header: Vec<String> = [
        "fault",
        "kind",
        "signal",
        "load_pct",
        "onset_secs",
        "size_pct",
        "size_si",
        "design",
        "runs",
        "detected",
        "pre_onset_alarms",
        "missed",
        "failed",
        "median_delay_secs",
    ]
    .iter()
    .map(|s| (*s).to_owned())
    .collect();
    let mut rows = Vec::new();
    for run in &main.faults {
        for (design, stats) in run.per_design.iter() {
            rows.push(vec![
                run.name.clone(),
                run.kind.clone(),
                run.signal.clone(),
                run.load_pct.to_string(),
                run.onset_secs.to_string(),
                run.size_pct.to_string(),
                run.size_si.to_string(),
                design.name().to_owned(),
                stats.runs.to_string(),
                stats.detected.to_string(),
                stats.pre_onset_alarms.to_string(),
                stats.missed.to_string(),
                stats.failed.to_string(),
                csv_num(stats.median_delay_secs),
            ]);
        }
    }
    csv_bytes(&header, &rows)
}
