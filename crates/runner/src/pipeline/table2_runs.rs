//! The data of the Table-2 recordings (`[outputs] rrd_table2`): for every `[mdf]` signal and
//! every design, the faulty record of the first test seed at that design's minimal detectable
//! fault, with every design's residuals and verdicts on it.
//!
//! The size and load are those of the design's Table-2 cell: the worst test load (the one whose
//! minimal detectable size the cell reports) at its signed size; when a load detects nothing up to
//! its effective cap, that load at the cap (the record then shows the miss). The fault is the
//! Table-2 fault of [`Bench::table2_fault`] (an abrupt bias at the Table-2 onset, on the actuator
//! for an input, on the sensor for an output), simulated by the explicit path
//! ([`Bench::fault_record`]) with the test noise of seed 0.

use anyhow::Context as _;
use rayon::prelude::*;

use super::bench::Bench;
use super::calibrate::Calibrated;
use super::records::PlantRun;
use super::runs::{record_series, residual_columns, verdict};
use crate::design::{Design, PerDesign};
use crate::results::{LoggedRunData, MdfAnswer, MdfCell, Table2, Table2DesignRun, Table2Recording};
use crate::scenario::Scenario;
use crate::signal::{self, Signal};

/// The size (signed, % of the mean), test load index and whether it is the MDF, of the record
/// that shows `cell`: the worst load at its MDF, or the first undetected load at its cap.
fn shown_size(cell: &MdfCell, loads_pct: &[f64]) -> Option<(f64, usize, bool)> {
    let load_idx = |load_pct: f64| loads_pct.iter().position(|&l| (l - load_pct).abs() < 1e-9);
    if let Some(mdf) = cell.mdf_pct {
        return cell.per_load.iter().find_map(|load| {
            let best = load.best();
            (best.answer.size_pct().map(f64::to_bits) == Some(mdf.to_bits()))
                .then_some(())
                .and_then(|()| load_idx(load.load_pct))
                .map(|l| (mdf, l, true))
        });
    }
    cell.per_load.iter().find_map(|load| {
        let best = load.best();
        matches!(best.answer, MdfAnswer::NotDetected)
            .then(|| load_idx(load.load_pct))
            .flatten()
            .map(|l| (f64::from(best.sign) * best.cap.size_pct, l, false))
    })
}

/// The Table-2 recordings of a cell: one per signal of `table`, in its order (empty unless the
/// scenario asks for them).
pub fn table2_recordings(
    bench: &Bench<'_>,
    scn: &Scenario,
    calibrated: &Calibrated,
    table: Option<&Table2>,
) -> anyhow::Result<Vec<Table2Recording>> {
    let Some(table) = table.filter(|_| scn.outputs.rrd_table2) else {
        return Ok(Vec::new());
    };
    let detectors = calibrated.detectors(scn)?;
    let layout = bench.layout();
    let window = layout.run_window(layout.onset_idx);
    let jobs: Vec<(Signal, Design)> = table
        .signals
        .iter()
        .flat_map(|&sig| Design::ALL.into_iter().map(move |d| (sig, d)))
        .collect();
    let runs: Vec<Option<Table2DesignRun>> = jobs
        .par_iter()
        .map(
            |&(sig, design)| -> anyhow::Result<Option<Table2DesignRun>> {
                let Some(cell) = table.cell(design, sig) else {
                    return Ok(None);
                };
                let Some((size_pct, load_idx, at_mdf)) = shown_size(cell, &table.loads_pct) else {
                    return Ok(None);
                };
                let fault = bench.table2_fault(sig, size_pct)?;
                let PlantRun::Simulated(record) = bench.fault_record(load_idx, &[fault], 0)? else {
                    return Ok(None);
                };
                let residuals =
                    PerDesign::try_from_fn(|d| bench.ident().design(d).run_record(&record))?;
                let verdicts = PerDesign::try_from_fn(|d| {
                    detectors[d]
                        .verdict(&residuals[d], &window)
                        .map(verdict)
                        .map_err(anyhow::Error::from)
                })?;
                let load_pct = table.loads_pct.get(load_idx).copied().unwrap_or(f64::NAN);
                Ok(Some(Table2DesignRun {
                    at_mdf,
                    run: LoggedRunData {
                        id: format!("{}-table2-{}-{}", scn.name, sig.name(), design.name()),
                        fault: format!("table2_{}", sig.name()),
                        kind: kind(sig).to_owned(),
                        signal: sig.name().to_owned(),
                        size_pct,
                        load_pct,
                        onset_idx: layout.onset_idx,
                        write_recording: true,
                        figures: false,
                        record: record_series(&record),
                        residuals: residual_columns(&residuals),
                        verdicts,
                    },
                }))
            },
        )
        .collect::<anyhow::Result<Vec<_>>>()
        .context("the Table-2 recordings")?;
    let mut runs = runs.into_iter();
    Ok(table
        .signals
        .iter()
        .map(|&sig| Table2Recording {
            id: format!("{}-table2-{}", scn.name, sig.name()),
            signal: sig.name().to_owned(),
            kind: kind(sig).to_owned(),
            per_design: PerDesign::from_fn(|_| runs.next().flatten()),
        })
        .collect())
}

/// The fault kind of the Table-2 fault on `sig`.
fn kind(sig: Signal) -> &'static str {
    if signal::is_input(sig) {
        "actuator_bias"
    } else {
        "sensor_bias"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::results::{CapCause, LoadMdf, SearchCap, SignedSearch};

    fn search(sign: i8, answer: MdfAnswer, cap_pct: f64) -> SignedSearch {
        SignedSearch {
            sign,
            answer,
            cap: SearchCap {
                size_pct: cap_pct,
                cause: CapCause::SearchLimit,
            },
            runs: 1,
        }
    }

    fn detected(size_pct: f64) -> MdfAnswer {
        MdfAnswer::Detected {
            size_pct,
            undetected_below_pct: None,
            median_delay_secs: Some(1.0),
        }
    }

    #[test]
    fn the_shown_record_is_the_worst_load_at_its_mdf() {
        let cell = MdfCell {
            mdf_pct: Some(-3.0),
            median_delay_secs: Some(1.0),
            per_load: vec![
                LoadMdf {
                    load_pct: 100.0,
                    positive: search(1, detected(2.0), 50.0),
                    negative: None,
                },
                LoadMdf {
                    load_pct: 60.0,
                    positive: search(1, detected(4.0), 50.0),
                    negative: Some(search(-1, detected(-3.0), 50.0)),
                },
            ],
        };
        assert_eq!(shown_size(&cell, &[100.0, 60.0]), Some((-3.0, 1, true)));
    }

    #[test]
    fn an_undetected_cell_shows_its_cap() {
        let cell = MdfCell {
            mdf_pct: None,
            median_delay_secs: None,
            per_load: vec![
                LoadMdf {
                    load_pct: 100.0,
                    positive: search(1, detected(2.0), 50.0),
                    negative: None,
                },
                LoadMdf {
                    load_pct: 60.0,
                    positive: search(1, MdfAnswer::NotDetected, 25.0),
                    negative: None,
                },
            ],
        };
        assert_eq!(shown_size(&cell, &[100.0, 60.0]), Some((25.0, 1, false)));
        // A load that is not a test load shows nothing.
        assert_eq!(shown_size(&cell, &[100.0]), None);
    }
}
