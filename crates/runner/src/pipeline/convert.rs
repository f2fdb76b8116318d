//! From the `fdd` values of a cell to the plain result types the reports render: the model file,
//! the identification diagnostics and the E* scores.

use fdd::evaluate::Thresholds;
use fdd::norms::CandidateId;
use nalgebra::DMatrix;
use turbine::{INPUT_NAMES, INPUT_UNITS, OUTPUT_NAMES, OUTPUT_UNITS};

use super::model::Identified;
use crate::design::PerDesign;
use crate::results::{
    ChannelStatistics, DesignModel, EStarCandidate, EStarSummary, IdentificationSummary,
    MODEL_SCHEMA_VERSION, Matrix, ModelFile, NormTriple, NormalisationEntry, OutputValidation,
    PerRule, Polynomial, RegionFit, StageA, ThresholdSet,
};
use crate::scenario::SAMPLE_SECS;

/// What `models.json` says it holds.
pub const MODEL_DESCRIPTION: &str = "Identified model in normalised units (inputs and outputs minus mean, over std, of the identification record) and the residual generators; thresholds in % of the signal means. State space: x(t+1) = A x + B u + E_i d, y = C x + d; generator x̂(t+1) = A x̂ + B u + K (y - C x̂), r = W (y - C x̂).";

/// A matrix as a list of rows.
#[must_use]
pub fn matrix(m: &DMatrix<f64>) -> Matrix {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

/// The model file of a cell: the model, the designs and their thresholds.
#[must_use]
pub fn model_file(
    scenario: &str,
    ident: &Identified,
    thresholds: &PerDesign<PerRule<Thresholds>>,
) -> ModelFile {
    let sys = &ident.sys;
    let model = ident.model();
    let entry = |s: &fdd::data::ChannelStats| NormalisationEntry {
        mean: s.mean,
        std: s.std,
    };
    let owned = |names: &[&str]| names.iter().map(|s| (*s).to_owned()).collect();
    ModelFile {
        schema_version: MODEL_SCHEMA_VERSION,
        description: MODEL_DESCRIPTION.to_owned(),
        scenario: scenario.to_owned(),
        sample_secs: SAMPLE_SECS,
        inputs: owned(&INPUT_NAMES),
        input_units: owned(&INPUT_UNITS),
        outputs: owned(&OUTPUT_NAMES),
        output_units: owned(&OUTPUT_UNITS),
        normalisation: ChannelStatistics {
            inputs: ident.norm.inputs().iter().map(entry).collect(),
            outputs: ident.norm.outputs().iter().map(entry).collect(),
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
    }
}

/// The identification diagnostics of a cell.
#[must_use]
pub fn identification(ident: &Identified) -> IdentificationSummary {
    let validation = ident
        .validation
        .outputs
        .iter()
        .zip(OUTPUT_NAMES)
        .map(|(v, name)| OutputValidation {
            signal: name.to_owned(),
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
        .collect();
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
