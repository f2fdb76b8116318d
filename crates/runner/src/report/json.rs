//! `summary.json` and `models.json`: the results of a run serialised from typed structures, so that
//! the schema is these definitions (documented field by field) and the result types they embed.

use std::path::Path;

use serde::Serialize;
use serde::ser::SerializeMap as _;

use super::paper;
use super::ratio::Ratio;
use super::regime_map::{RegimeMapJson, regime_map};
use super::regimes::regime_ratios;
use crate::design::PerDesign;
use crate::provenance::Provenance;
use crate::results::{
    CellResult, DirectAttempt, EStarSummary, FalseAlarms, FaultRunResult, IdentificationSummary,
    MdfCell, PerRule, RunResults, StageTime,
};
use crate::scenario::{SAMPLE_SECS, Scenario};
use crate::signal::{self, Signal};

/// Values keyed by name, in a fixed order (a JSON object).
#[derive(Debug, Clone, PartialEq)]
pub struct Named<T>(pub Vec<(String, T)>);

impl<T: Serialize> Serialize for Named<T> {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        let mut map = ser.serialize_map(Some(self.0.len()))?;
        for (key, value) in &self.0 {
            map.serialize_entry(key, value)?;
        }
        map.end()
    }
}

impl<T> Named<T> {
    fn by_signal<'a>(
        signals: impl IntoIterator<Item = &'a Signal>,
        values: impl IntoIterator<Item = T>,
    ) -> Self {
        Self(
            signals
                .into_iter()
                .map(|s| s.name().to_owned())
                .zip(values)
                .collect(),
        )
    }
}

/// The units of the tables.
#[derive(Debug, Serialize)]
pub struct Units {
    /// Table 1.
    pub table1: &'static str,
    /// Table 2.
    pub table2: &'static str,
    /// Detection delays.
    pub delays: &'static str,
}

/// A table as `table[row][signal]`: ours per design, then the paper's two rows.
#[derive(Debug, Serialize)]
pub struct TableJson<T> {
    /// Ours, per design.
    #[serde(flatten)]
    pub ours: PerDesign<Named<T>>,
    /// The paper's classical observer.
    pub paper_classical: Named<f64>,
    /// The paper's robust ("dead-beat") observer.
    pub paper_dead_beat: Named<f64>,
}

/// One scale of the regime study.
#[derive(Debug, Serialize)]
pub struct RegimeJson<'a> {
    /// Noise scale relative to `[noise]`.
    pub noise_scale: f64,
    /// Process-disturbance scale (`[plant.process_noise]`'s sigmas times this; 0 is off).
    pub process_scale: f64,
    /// Table 1 at this scale.
    pub table1: TableJson<f64>,
    /// Table 2 at this scale (`null` where not detected up to the cap).
    pub table2: Option<TableJson<Option<f64>>>,
    /// Table 2 per load and sign with the effective caps and their causes.
    pub table2_detail: Option<PerDesign<Named<&'a MdfCell>>>,
    /// Table 1 classical / decoupled, per output (`null` where not finite).
    pub table1_ratio_classical_over_decoupled: Vec<Option<f64>>,
    /// Table 1 classical / dead_beat.
    pub table1_ratio_classical_over_dead_beat: Vec<Option<f64>>,
    /// Table 2 classical / decoupled, per signal (`null` where only a bound is known).
    pub table2_ratio_classical_over_decoupled: Vec<Option<f64>>,
    /// Table 2 classical / dead_beat.
    pub table2_ratio_classical_over_dead_beat: Vec<Option<f64>>,
    /// Measured false-alarm fraction per design under the scenario's rule.
    pub false_alarm_fraction: Vec<f64>,
}

/// `summary.json` `regime_map`: the summaries per ratio and every cell, `cells[process][noise]`.
#[derive(Debug, Serialize)]
pub struct RegimeMapOut<'a> {
    /// Scales and the summary of each ratio.
    #[serde(flatten)]
    pub summary: RegimeMapJson,
    /// Every cell as the one-axis study gives it.
    pub cells: Vec<Vec<Option<RegimeJson<'a>>>>,
}

/// A record programme in the protocol.
#[derive(Debug, Serialize)]
pub struct ProgrammeJson {
    /// Load dwells, %.
    pub loads_pct: Vec<f64>,
    /// Dwell per load, s.
    pub dwell_secs: f64,
    /// Ramp between loads, s.
    pub ramp_secs: f64,
    /// Samples.
    pub samples: usize,
}

/// The calibration records.
#[derive(Debug, Serialize)]
pub struct CalibrationJson {
    /// C, per test load.
    pub seeds_per_load: usize,
    /// Independent plant trajectories per load.
    pub excitation_realisations_per_load: usize,
    /// Samples per record.
    pub samples: usize,
}

/// The test records.
#[derive(Debug, Serialize)]
pub struct TestJson {
    /// Test loads, %.
    pub loads_pct: Vec<f64>,
    /// Samples per record.
    pub samples: usize,
    /// The scenario's minimum transient, s (lengthened to the slowest observer's).
    pub transient_secs_min: f64,
    /// Inspected span before the onset, s.
    pub pre_onset_secs: f64,
    /// Detection horizon, s.
    pub horizon_secs: f64,
    /// Onset sample of the Table-2 faults.
    pub onset_sample: usize,
    /// First inspected sample T0.
    pub first_inspected_sample: usize,
    /// S, per load.
    pub seeds_per_load: usize,
    /// Fault-free seeds per load for the false-alarm fractions.
    pub false_alarm_seeds_per_load: usize,
}

/// Every record of the protocol.
#[derive(Debug, Serialize)]
pub struct RecordsJson {
    /// Identification.
    pub identification: ProgrammeJson,
    /// Validation.
    pub validation: ProgrammeJson,
    /// Calibration.
    pub calibration: CalibrationJson,
    /// Test.
    pub test: TestJson,
}

/// The measurement noise.
#[derive(Debug, Serialize)]
pub struct NoiseJson {
    /// `[noise].scale`.
    pub scale: f64,
    /// Standard deviations at scale 1, SI units, in `signals` order.
    pub sigma_si: Vec<f64>,
    /// Signal names.
    pub signals: Vec<String>,
}

/// `[mdf]`.
#[derive(Debug, Serialize)]
pub struct MdfJson {
    /// Searched signals.
    pub signals: Vec<String>,
    /// Scan start, %.
    pub min_pct: f64,
    /// Scan end, %.
    pub max_pct: f64,
    /// Scan points.
    pub scan_points: usize,
    /// Bisection stop, relative.
    pub bisection_rel_tol: f64,
    /// Required detection fraction.
    pub detection_fraction: f64,
}

/// The protocol behind every number.
#[derive(Debug, Serialize)]
pub struct ProtocolJson {
    /// Scenario name.
    pub scenario: String,
    /// S.
    pub seeds: usize,
    /// What `seeds` means.
    pub seeds_meaning: &'static str,
    /// Master seed.
    pub master_seed: u64,
    /// Sample time, s.
    pub sample_secs: f64,
    /// The records.
    pub records: RecordsJson,
    /// Measurement noise.
    pub noise: NoiseJson,
    /// Signal means (SI).
    pub signal_means: Named<f64>,
    /// The threshold rule of the tables.
    pub threshold_rule: &'static str,
    /// Target P_fa.
    pub false_alarm_probability: f64,
    /// κ.
    pub kappa: f64,
    /// Alarm persistence, samples.
    pub consecutive_samples: usize,
    /// Measured false alarms per design and rule.
    pub false_alarm_fractions: PerDesign<PerRule<FalseAlarms>>,
    /// Clustering.
    pub clustering: ClusteringJson,
    /// Identification settings.
    pub identification: IdentificationJson,
    /// Classical poles used.
    pub classical_poles: Vec<f64>,
    /// E* selection norm.
    pub e_star_norm: &'static str,
    /// `[mdf]`, if any.
    pub mdf: Option<MdfJson>,
}

/// Clustering settings.
#[derive(Debug, Serialize)]
pub struct ClusteringJson {
    /// FCM or GK.
    pub method: String,
    /// M.
    pub regions: usize,
    /// Region weights.
    pub weights: String,
}

/// Identification settings.
#[derive(Debug, Serialize)]
pub struct IdentificationJson {
    /// Polynomial order n.
    pub order: usize,
    /// High-order ARX lags.
    pub arx_lags: usize,
    /// Joint refinement (stage C).
    pub stage_c: bool,
}

/// Wall time and threads.
#[derive(Debug, Serialize)]
pub struct TimingJson {
    /// Per stage, s.
    pub wall_time_secs: Named<f64>,
    /// Rayon threads.
    pub threads: usize,
    /// Plant samples: the loader's estimate (`scenario::limits::Work`, what the limit applies
    /// to) and the count simulated (a sharded run counts the shared stage once per shard).
    pub plant_samples: PlantSamplesJson,
}

/// The plant samples of a run, estimated and simulated.
#[derive(Debug, Serialize)]
pub struct PlantSamplesJson {
    /// `scenario::limits::Work::of(scenario).plant_samples()`.
    pub estimated: u128,
    /// Counted by the pipeline.
    pub simulated: u64,
}

/// The whole `summary.json`.
#[derive(Debug, Serialize)]
pub struct Summary<'a> {
    /// gtfdd version.
    pub gtfdd_version: &'static str,
    /// The Rerun SDK the recordings are written with.
    pub rerun_sdk_version: &'static str,
    /// Whether recordings were written.
    pub rrd_enabled: bool,
    /// The build and machine that computed the run (the drift guard shows it, never compares it).
    pub provenance: Provenance,
    /// The scenario file as given.
    pub scenario_file: String,
    /// Units.
    pub units: Units,
    /// Table 1, `table1[design][output]`, %².
    pub table1: TableJson<f64>,
    /// Table 2, `table2[design][signal]`, %.
    pub table2: Option<TableJson<Option<f64>>>,
    /// Table 2 per load with the caps, `table2_detail[design][signal]`.
    pub table2_detail: Option<PerDesign<Named<&'a MdfCell>>>,
    /// The regime study along the noise axis (at the main protocol's process scale).
    pub regimes: Vec<RegimeJson<'a>>,
    /// The map over noise x process scales (method.md decision 11), when `[regimes]` has more
    /// than one process scale.
    pub regime_map: Option<RegimeMapOut<'a>>,
    /// The protocol.
    pub protocol: ProtocolJson,
    /// Identification diagnostics.
    pub identification: &'a IdentificationSummary,
    /// The E* scores.
    pub e_star: &'a EStarSummary,
    /// The direct design attempts.
    pub direct_design: &'a [DirectAttempt],
    /// The explicit fault runs.
    pub faults: &'a [FaultRunResult],
    /// The `[detection]` study (issue 15), when run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub detection: Option<serde_json::Value>,
    /// The isolation study (`null` without `[isolation]`): `confusion[design][scheme][true][decided]`,
    /// `ccr`, `kappa`, delays and size errors, per size in `by_size`.
    pub isolation: Option<super::isolation::IsolationJson<'a>>,
    /// The isolator of `models.json`.
    pub models_isolation: ModelsIsolationJson,
    /// Wall time per stage (not reproducible; everything else is).
    pub timing: TimingJson,
}

/// `summary.json` `models_isolation`: whether `models.json` has an `isolation` object (the `glr`
/// isolator, calibrated as `gtfdd identify` does on the run's fault-free calibration records),
/// and why not.
#[derive(Debug, Serialize)]
pub struct ModelsIsolationJson {
    /// `glr`, or `null` when `models.json` has `isolation: null`.
    pub scheme: Option<String>,
    /// Fault-free windows the margin and the inflation were calibrated on (`null`: none).
    pub calibration_windows: Option<usize>,
    /// How it was calibrated, or why there is none.
    pub note: String,
}

impl ModelsIsolationJson {
    /// What the main cell's model file holds for isolation.
    #[must_use]
    pub fn of(main: &CellResult) -> Self {
        match &main.model.isolation {
            Some(iso) => Self {
                scheme: Some(iso.scheme.clone()),
                calibration_windows: Some(iso.calibration_windows),
                note: format!(
                    "calibrated as by `gtfdd identify` on {} fault-free windows of D + L = {} + {} samples \
                     of the calibration records ({} hypotheses: a bias on each input, then each output)",
                    iso.calibration_windows,
                    iso.max_onset_lag_samples,
                    iso.window_samples,
                    iso.hypotheses.len()
                ),
            },
            None => Self {
                scheme: None,
                calibration_windows: None,
                note: main
                    .model_isolation_note
                    .clone()
                    .unwrap_or_else(|| "not calibrated".to_owned()),
            },
        }
    }
}

fn table1_json(cell: &CellResult) -> TableJson<f64> {
    TableJson {
        ours: cell
            .table1
            .mse_pct2
            .map(|_, values| Named::by_signal(&signal::OUTPUTS, values.iter().copied())),
        paper_classical: Named::by_signal(&signal::OUTPUTS, paper::TABLE1_CLASSICAL),
        paper_dead_beat: Named::by_signal(&signal::OUTPUTS, paper::TABLE1_ROBUST),
    }
}

fn table2_json(cell: &CellResult) -> Option<TableJson<Option<f64>>> {
    let table = cell.table2.as_ref()?;
    Some(TableJson {
        ours: table
            .cells
            .map(|_, cells| Named::by_signal(&table.signals, cells.iter().map(|c| c.mdf_pct))),
        paper_classical: Named::by_signal(&Signal::ALL, paper::TABLE2_CLASSICAL),
        paper_dead_beat: Named::by_signal(&Signal::ALL, paper::TABLE2_ROBUST),
    })
}

fn table2_detail(cell: &CellResult) -> Option<PerDesign<Named<&MdfCell>>> {
    cell.table2.as_ref().map(|table| {
        table
            .cells
            .map(|_, cells| Named::by_signal(&table.signals, cells.iter()))
    })
}

fn regime_json<'a>(scn: &Scenario, cell: &'a CellResult) -> RegimeJson<'a> {
    let exact = |values: &[Ratio]| values.iter().map(|r| r.exact()).collect::<Vec<_>>();
    let ratios_t = regime_ratios(scn, cell);
    RegimeJson {
        noise_scale: cell.noise_scale,
        process_scale: cell.process_scale,
        table1: table1_json(cell),
        table2: table2_json(cell),
        table2_detail: table2_detail(cell),
        table1_ratio_classical_over_decoupled: exact(&ratios_t.t1[0]),
        table1_ratio_classical_over_dead_beat: exact(&ratios_t.t1[1]),
        table2_ratio_classical_over_decoupled: exact(&ratios_t.t2[0]),
        table2_ratio_classical_over_dead_beat: exact(&ratios_t.t2[1]),
        false_alarm_fraction: ratios_t.fa,
    }
}

fn programme_json(p: &crate::scenario::LoadStaircase) -> ProgrammeJson {
    ProgrammeJson {
        loads_pct: p.loads_pct.clone(),
        dwell_secs: p.dwell_secs,
        ramp_secs: p.ramp_secs,
        samples: p.n_samples(),
    }
}

fn protocol_json(scn: &Scenario, results: &RunResults, main: &CellResult) -> ProtocolJson {
    let layout = main.layout;
    ProtocolJson {
        scenario: scn.name.clone(),
        seeds: scn.test.seeds,
        seeds_meaning: "S, the noise seeds per test load of every Table-2 detection fraction (decision 8)",
        master_seed: scn.seed,
        sample_secs: SAMPLE_SECS,
        records: RecordsJson {
            identification: programme_json(&scn.identification_record),
            validation: programme_json(&scn.validation_record),
            calibration: CalibrationJson {
                seeds_per_load: scn.calibration.seeds,
                excitation_realisations_per_load: scn.calibration.excitation_realisations,
                samples: layout.n_samples,
            },
            test: TestJson {
                loads_pct: scn.test.loads_pct.clone(),
                samples: layout.n_samples,
                transient_secs_min: scn.test.transient_secs,
                pre_onset_secs: scn.test.pre_onset_secs,
                horizon_secs: scn.test.horizon_secs,
                onset_sample: layout.onset_idx,
                first_inspected_sample: layout.t0_idx,
                seeds_per_load: scn.test.seeds,
                false_alarm_seeds_per_load: scn.test.false_alarm_seeds,
            },
        },
        noise: NoiseJson {
            scale: scn.noise.scale,
            sigma_si: results.noise_sigmas_si.clone(),
            signals: results.signals.clone(),
        },
        signal_means: Named(
            results
                .signals
                .iter()
                .cloned()
                .zip(results.signal_means.iter().copied())
                .collect(),
        ),
        threshold_rule: scn.thresholds.rule.name(),
        false_alarm_probability: scn.thresholds.false_alarm_probability,
        kappa: scn.thresholds.kappa,
        consecutive_samples: scn.thresholds.consecutive_samples,
        false_alarm_fractions: main.false_alarms.clone(),
        clustering: ClusteringJson {
            method: format!("{:?}", scn.clustering.method),
            regions: scn.clustering.regions,
            weights: format!("{:?}", scn.clustering.weights),
        },
        identification: IdentificationJson {
            order: scn.identification.order,
            arx_lags: scn.identification.arx_lags,
            stage_c: scn.identification.stage_c,
        },
        classical_poles: main.classical_poles.clone(),
        e_star_norm: scn.observers.e_star_norm.name(),
        mdf: scn.mdf.as_ref().map(|m| MdfJson {
            signals: m.signals.iter().map(|s| s.name().to_owned()).collect(),
            min_pct: m.min_pct,
            max_pct: m.max_pct,
            scan_points: m.scan_points,
            bisection_rel_tol: m.bisection_rel_tol,
            detection_fraction: m.detection_fraction,
        }),
    }
}

/// The stage wall times of the run: outside the cells, the main cell's, and each other cell's
/// total.
fn timings(results: &RunResults, total_secs: f64) -> Named<f64> {
    let mut out: Vec<(String, f64)> = results
        .timings
        .iter()
        .map(|t| (t.stage.clone(), t.secs))
        .collect();
    for cell in &results.cells {
        if cell.main {
            out.extend(
                cell.timings
                    .iter()
                    .map(|t| (format!("main: {}", t.stage), t.secs)),
            );
        } else {
            let total: f64 = cell.timings.iter().map(|t: &StageTime| t.secs).sum();
            let name = if cell.process_scale == 0.0 {
                format!("regime noise x{}", cell.noise_scale)
            } else {
                format!(
                    "regime noise x{} process x{}",
                    cell.noise_scale, cell.process_scale
                )
            };
            out.push((name, total));
        }
    }
    out.push(("total before writing outputs".to_owned(), total_secs));
    Named(out)
}

/// `summary.json`.
pub fn summary(
    scn: &Scenario,
    scenario_path: &Path,
    results: &RunResults,
    main: &CellResult,
    total_secs: f64,
) -> anyhow::Result<Vec<u8>> {
    let summary = Summary {
        gtfdd_version: env!("CARGO_PKG_VERSION"),
        rerun_sdk_version: crate::recording::RERUN_VERSION,
        rrd_enabled: crate::recording::ENABLED && scn.outputs.rrd,
        provenance: Provenance::current(),
        scenario_file: scenario_path.display().to_string(),
        units: Units {
            table1: "%^2 of the signal mean",
            table2: "% of the signal mean",
            delays: "s",
        },
        table1: table1_json(main),
        table2: table2_json(main),
        table2_detail: table2_detail(main),
        regimes: results
            .regimes()
            .map(|cell| regime_json(scn, cell))
            .collect(),
        regime_map: regime_map(scn, results).map(|map| RegimeMapOut {
            summary: map.json(),
            cells: results
                .regime_grid
                .iter()
                .map(|row| {
                    row.iter()
                        .map(|&idx| results.cells.get(idx).map(|cell| regime_json(scn, cell)))
                        .collect()
                })
                .collect(),
        }),
        protocol: protocol_json(scn, results, main),
        identification: &main.identification,
        e_star: &main.e_star,
        direct_design: &main.direct,
        faults: &main.faults,
        detection: super::detection::json(scn, main),
        isolation: main.isolation.as_ref().map(super::isolation::json),
        models_isolation: ModelsIsolationJson::of(main),
        timing: TimingJson {
            wall_time_secs: timings(results, total_secs),
            threads: rayon::current_num_threads(),
            plant_samples: PlantSamplesJson {
                estimated: crate::scenario::limits::Work::of(scn).plant_samples(),
                simulated: results.plant_samples,
            },
        },
    };
    super::format::json_bytes(&summary)
}

/// `models.json`: the main cell's model file.
pub fn models(main: &CellResult) -> anyhow::Result<Vec<u8>> {
    super::format::json_bytes(&main.model)
}
