//! From the `fdd` values of a cell to the plain result types the reports render: the model file,
//! the identification diagnostics and the E* scores.

use fdd::ValidationReport;
use fdd::cluster::Algorithm;
use fdd::evaluate::Thresholds;
use fdd::norms::CandidateId;
use nalgebra::DMatrix;

use super::model::Identified;
use crate::design::PerDesign;
use crate::measured::columns::ColumnMap;
use crate::results::{
    CalibrationInfo, ChannelStatistics, ColumnNames, DataSource, DesignModel, DetectionSettings,
    EStarCandidate, EStarSummary, IdentificationSummary, Layout, MODEL_SCHEMA_VERSION, Matrix,
    ModelFile, NormTriple, NormalisationEntry, OutputValidation, PerRule, Polynomial, RegionFit,
    RegionModel, StageA, ThresholdSet,
};
use crate::scenario::{SAMPLE_SECS, Scenario};

/// What `models.json` says it holds.
pub const MODEL_DESCRIPTION: &str = "Identified model in normalised units (inputs and outputs minus mean, over std, of the identification record) and the residual generators; thresholds in % of the signal means. State space: x(t+1) = A x + B u + E_i d, y = C x + d; generator x̂(t+1) = A x̂ + B u + K (y - C x̂), r = W (y - C x̂).";

/// The assumptions of the simulated calibration of `gtfdd run`.
pub const MONTE_CARLO_ASSUMPTIONS: &str = "fault-free simulated records (calibration seeds at every test load) of the run's plant and noise, each inspected over the window of a test record";

/// A matrix as a list of rows.
#[must_use]
pub fn matrix(m: &DMatrix<f64>) -> Matrix {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

/// What a model file says beyond the model itself: where it comes from, the CSV columns of its
/// channels, how residuals are evaluated, how the thresholds were set and the measured data used.
#[derive(Debug, Clone)]
pub struct ModelContext {
    /// The scenario name, or `measured`.
    pub source: String,
    /// Sample time, s.
    pub sample_secs: f64,
    /// The CSV columns of the channels.
    pub columns: ColumnNames,
    /// How residuals are evaluated.
    pub detection: DetectionSettings,
    /// How the thresholds were calibrated.
    pub calibration: CalibrationInfo,
    /// The measured data files.
    pub data: Vec<DataSource>,
}

impl ModelContext {
    /// The context of a run's main cell: the `gtfdd simulate` columns, the scenario's rule and
    /// persistence in the cell's layout, the simulated calibration.
    #[must_use]
    pub fn of_run(scn: &Scenario, layout: &Layout) -> Self {
        let map = ColumnMap::simulate_record();
        let window = layout.n_samples - layout.t0_idx;
        let thr = &scn.thresholds;
        Self {
            source: scn.name.clone(),
            sample_secs: SAMPLE_SECS,
            columns: column_names(&map),
            detection: DetectionSettings {
                rule: thr.rule.name().to_owned(),
                consecutive_samples: thr.consecutive_samples,
                transient_samples: layout.t0_idx,
                window_samples: window,
            },
            calibration: CalibrationInfo {
                method: "monte_carlo".to_owned(),
                assumptions: MONTE_CARLO_ASSUMPTIONS.to_owned(),
                records: scn.calibration.seeds * scn.test.loads_pct.len(),
                window_samples: window,
                false_alarm_probability: thr.false_alarm_probability,
                kappa: thr.kappa,
                sigma_k: thr.sigma_k,
                block_samples: None,
                replicates: None,
                seed: None,
                held_out_samples: None,
            },
            data: Vec::new(),
        }
    }
}

/// The `columns` of a model file from a mapping.
#[must_use]
pub fn column_names(map: &ColumnMap) -> ColumnNames {
    ColumnNames {
        time: map.time.clone(),
        inputs: map.inputs.iter().map(|c| c.column.clone()).collect(),
        outputs: map.outputs.iter().map(|c| c.column.clone()).collect(),
    }
}

/// The model file of an identified model: the model, the designs, their thresholds and `context`.
#[must_use]
pub fn model_file(
    ident: &Identified,
    thresholds: &PerDesign<PerRule<Thresholds>>,
    context: ModelContext,
) -> ModelFile {
    let sys = &ident.sys;
    let model = ident.model();
    let entry = |s: &fdd::data::ChannelStats| NormalisationEntry {
        mean: s.mean,
        std: s.std,
    };
    let names = |channels: &[fdd::Channel]| channels.iter().map(|c| c.name.clone()).collect();
    let units = |channels: &[fdd::Channel]| channels.iter().map(|c| c.unit.clone()).collect();
    let regions = &ident.regions;
    ModelFile {
        schema_version: MODEL_SCHEMA_VERSION,
        description: MODEL_DESCRIPTION.to_owned(),
        scenario: context.source,
        sample_secs: context.sample_secs,
        inputs: names(&ident.inputs),
        input_units: units(&ident.inputs),
        outputs: names(&ident.outputs),
        output_units: units(&ident.outputs),
        columns: context.columns,
        normalisation: ChannelStatistics {
            inputs: ident.norm.inputs().iter().map(entry).collect(),
            outputs: ident.norm.outputs().iter().map(entry).collect(),
        },
        regions: RegionModel {
            method: match regions.algorithm() {
                Algorithm::Fcm => "fcm",
                Algorithm::Gk(_) => "gk",
            }
            .to_owned(),
            fuzzifier: regions.fuzzifier(),
            feature_mean: regions.standardisation().mean().to_vec(),
            feature_std: regions.standardisation().std().to_vec(),
            centres: matrix(regions.centres()),
            norm_matrices: regions
                .norm_matrices()
                .map(|list| list.iter().map(matrix).collect()),
        },
        polynomial: Polynomial {
            q: model.q().iter().map(matrix).collect(),
            p: model.p().iter().map(matrix).collect(),
            d: (0..model.n_regions())
                .map(|i| {
                    model
                        .d(i)
                        .map_or_else(Vec::new, |d| d.iter().map(matrix).collect())
                })
                .collect(),
            lambda: (0..model.n_regions())
                .map(|i| model.lambda(i).map_or_else(Vec::new, matrix))
                .collect(),
        },
        a: matrix(sys.a()),
        b: matrix(sys.b()),
        c: matrix(sys.c()),
        e: sys.e_all().iter().map(matrix).collect(),
        e_star: ident.selection.e_star().map(matrix),
        designs: PerDesign::from_fn(|d| {
            let generator = &ident.design(d).generator;
            DesignModel {
                k: matrix(generator.k()),
                w: matrix(generator.w()),
                spectral_radius_a_minus_kc: generator.spectral_radius(),
                thresholds: thresholds[d].map(|_, t| ThresholdSet {
                    mean_pct: t.mean().to_vec(),
                    tau_pct: t.tau().to_vec(),
                }),
            }
        }),
        detection: context.detection,
        calibration: context.calibration,
        data: context.data,
        isolation: None,
    }
}

/// The validation report of a model in the results form (`summary.json`'s
/// `identification.validation`), the outputs named by `outputs`.
#[must_use]
pub fn validation(report: &ValidationReport, outputs: &[fdd::Channel]) -> Vec<OutputValidation> {
    report
        .outputs
        .iter()
        .zip(outputs)
        .map(|(v, channel)| OutputValidation {
            signal: channel.name.clone(),
            one_step_fit_pct: v.one_step_fit_pct,
            simulation_fit_pct: v.simulation_fit_pct,
            regions: v
                .regions
                .iter()
                .map(|r| RegionFit {
                    samples: r.n_samples,
                    one_step_fit_pct: r.one_step_fit_pct,
                    simulation_fit_pct: r.simulation_fit_pct,
                })
                .collect(),
            whiteness_max_abs_autocorrelation: v
                .whiteness
                .autocorrelation
                .iter()
                .fold(0.0_f64, |a, b| a.max(b.abs())),
            whiteness_band: v.whiteness.band,
            whiteness_lags_outside: v.whiteness.n_outside,
        })
        .collect()
}

/// The identification diagnostics of a cell.
#[must_use]
pub fn identification(ident: &Identified) -> IdentificationSummary {
    let validation = validation(&ident.validation, &ident.outputs);
    let stage_a = ident
        .fit
        .global
        .outputs
        .iter()
        .map(|o| StageA {
            iterations: o.summary.iterations,
            stop_reason: format!("{:?}", o.summary.stop_reason),
            cost: o.summary.cost,
            lambda: o.summary.lambda,
        })
        .collect();
    IdentificationSummary {
        validation,
        stage_a,
        clustering: ident.clustering.clone(),
    }
}

fn triple(t: &fdd::norms::NormTriple) -> NormTriple {
    NormTriple {
        h2: t.h2,
        hinf: t.hinf,
        dc: t.dc,
    }
}

fn candidate_name(id: CandidateId) -> String {
    match id {
        CandidateId::Region(i) => format!("E_{}", i + 1),
        CandidateId::Mean => "E_mean".to_owned(),
        _ => "other".to_owned(),
    }
}

/// The E* scores of every candidate.
#[must_use]
pub fn e_star(ident: &Identified) -> EStarSummary {
    let sel = &ident.selection;
    EStarSummary {
        criterion: format!("{:?}", sel.criterion),
        chosen: sel.chosen_candidate().map(|c| candidate_name(c.id)),
        max_spectral_radius: fdd::norms::DEFAULT_MAX_SPECTRAL_RADIUS,
        candidates: sel
            .candidates
            .iter()
            .map(|cand| EStarCandidate {
                candidate: candidate_name(cand.id),
                spectral_radius: cand.spectral_radius,
                j_max: cand.score.as_ref().map(|s| triple(&s.j_max)),
                j_weighted: cand
                    .score
                    .as_ref()
                    .and_then(|s| s.j_weighted.as_ref().map(triple)),
                disturbance_norm_per_region: cand
                    .score
                    .as_ref()
                    .map_or_else(Vec::new, |s| s.disturbance.iter().map(triple).collect()),
                fault_norm: cand.score.as_ref().map(|s| triple(&s.fault)),
            })
            .collect(),
    }
}
