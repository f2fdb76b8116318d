//! Protocol steps 1-3: the fault-free identification and validation records, clustering into
//! operating regions, identification of common Q, P and regional D_i, validation, realisation,
//! the E* selection and the observer designs (classical, decoupled, dead-beat; direct attempted).

use anyhow::Context;
use fdd::cluster::{Algorithm, GkParams, adjusted_rand_index};
use fdd::data::Channel;
use fdd::ident::RankCause;
use fdd::model::MimoArmax;
use fdd::norms::{RegionAggregate, SelectConfig};
use fdd::observer::{DirectConfig, DirectForm, InputFaultKind, default_poles};
use fdd::{
    ClusterConfig, DesignError, FaultDirections, HardWeightRule, IdentError, IoData, NormKind,
    Normalisation, RegionWeights, RegionalConfig, RegionalFit, Selection, StateSpace,
    ValidationConfig, ValidationReport, classical, cluster, dead_beat, decoupled, direct, realise,
    regional_armax, validate,
};
use nalgebra::DMatrix;
use turbine::{INPUT_NAMES, INPUT_UNITS, OUTPUT_NAMES, OUTPUT_UNITS, Record};

use super::residuals::{Design, Residualiser, columns_to_matrices};
use crate::plant::PlantSetup;
use crate::scenario::{ClusterMethod, EStarNorm, Scenario, WeightKind};
use crate::seeds::{Stream, derive};

/// Clustering of the identification record.
#[derive(Debug, Clone)]
pub struct ClusteringSummary {
    /// Final objective J.
    pub objective: f64,
    /// Iterations of the kept restart.
    pub iterations: usize,
    /// Whether it converged.
    pub converged: bool,
    /// Centres in raw units, `M x 8` (`[u; y]`), regions sorted by increasing P_e.
    pub centres: DMatrix<f64>,
    /// Fraction of samples in each region (hard labels).
    pub fractions: Vec<f64>,
    /// Fraction of samples whose region matches the load dwell they belong to.
    pub load_agreement: f64,
    /// Adjusted Rand index of the labels against the load dwells.
    pub load_ari: f64,
}

/// Outcome of one attempt at the direct design.
#[derive(Debug, Clone)]
pub enum DirectOutcome {
    /// Feasible: residuals of `p` rows, with the achieved coupling norms.
    Feasible {
        /// Rank of Ψ.
        rank: usize,
        /// Residual rows.
        n_residuals: usize,
        /// `||H A_c||_F`.
        h_ac_norm: f64,
        /// `||H E_d||_F`.
        h_ed_norm: f64,
    },
    /// Structurally infeasible (the expected answer for this model class, method.md §3.4).
    Infeasible {
        /// Rank of Ψ found.
        rank: usize,
        /// Largest rank that admits a residual.
        required: usize,
    },
    /// Another numerical failure.
    Failed(String),
}

/// The identified model and the designs built on it.
#[derive(Debug, Clone)]
pub struct Identified {
    /// Normalisation of the identification data.
    pub norm: Normalisation,
    /// Clustering.
    pub clustering: ClusteringSummary,
    /// The regional fit (common Q, P; D_i, Λ_i).
    pub fit: RegionalFit,
    /// Validation on the validation record (labels from the clustering).
    pub validation: ValidationReport,
    /// Realisation (A, B, C, E_i).
    pub sys: StateSpace,
    /// E* scores of every candidate.
    pub selection: Selection,
    /// The designs, in [`Design::ALL`] order.
    pub designs: Vec<(Design, Residualiser)>,
    /// Classical poles used.
    pub classical_poles: Vec<f64>,
    /// Direct design, Chen-Patton form then innovations form.
    pub direct: Vec<(&'static str, DirectOutcome)>,
    /// Region label of every validation sample.
    pub validation_labels: Vec<usize>,
}

impl Identified {
    /// The residualiser of `design`.
    #[must_use]
    pub fn design(&self, design: Design) -> &Residualiser {
        // `designs` always holds the three designs in `Design::ALL` order.
        &self.designs[design as usize].1
    }

    /// The model.
    #[must_use]
    pub fn model(&self) -> &MimoArmax {
        &self.fit.model
    }
}

fn io_data(record: &Record) -> anyhow::Result<IoData> {
    let (u, y) = columns_to_matrices(&record.measured_inputs, &record.measured_outputs);
    let inputs: Vec<Channel> = INPUT_NAMES
        .iter()
        .zip(INPUT_UNITS)
        .map(|(name, unit)| Channel::new(name, unit))
        .collect();
    let outputs: Vec<Channel> = OUTPUT_NAMES
        .iter()
        .zip(OUTPUT_UNITS)
        .map(|(name, unit)| Channel::new(name, unit))
        .collect();
    Ok(IoData::new(
        u,
        y,
        turbine::SAMPLE_TIME_SECS,
        inputs,
        outputs,
    )?)
}

/// `[u; y]` features, one column per channel.
fn features(data: &IoData) -> DMatrix<f64> {
    let n = data.n_samples();
    let r = data.n_inputs();
    DMatrix::from_fn(n, r + data.n_outputs(), |t, j| {
        if j < r {
            data.inputs()[(t, j)]
        } else {
            data.outputs()[(t, j - r)]
        }
    })
}

/// The index of the load dwell nearest to each sample's load set-point (loads sorted ascending).
fn load_labels(record: &Record, loads_pct: &[f64]) -> Vec<usize> {
    let mut sorted: Vec<f64> = loads_pct.to_vec();
    sorted.sort_by(f64::total_cmp);
    sorted.dedup();
    record
        .load_pu
        .iter()
        .map(|&load| {
            let pct = 100.0 * load;
            let mut best = 0;
            for (idx, level) in sorted.iter().enumerate() {
                if (level - pct).abs() < (sorted[best] - pct).abs() {
                    best = idx;
                }
            }
            best
        })
        .collect()
}

/// The signals an identification error refers to by index, by name: ` (output 0 is p_ic, input 1
/// is m_f)`, or nothing when the error names none.
fn ident_scope(err: &IdentError) -> String {
    let output_idx = match err {
        IdentError::TooFewSamples { output_idx, .. }
        | IdentError::RankDeficient { output_idx, .. }
        | IdentError::UnstableInit { output_idx, .. }
        | IdentError::NonFiniteCost { output_idx, .. }
        | IdentError::NotConverged { output_idx, .. } => Some(*output_idx),
        _ => None,
    };
    let mut names: Vec<String> = output_idx
        .and_then(|k| {
            OUTPUT_NAMES
                .get(k)
                .map(|name| format!("output {k} is {name}"))
        })
        .into_iter()
        .collect();
    if let IdentError::RankDeficient {
        cause: RankCause::ConstantInput { input_idx },
        ..
    } = err
        && let Some(name) = INPUT_NAMES.get(*input_idx)
    {
        names.push(format!("input {input_idx} is {name}"));
    }
    if names.is_empty() {
        String::new()
    } else {
        format!(" ({})", names.join(", "))
    }
}

/// Simulates the identification and validation records at noise `scale` and runs steps 1-3.
pub fn identify(
    scn: &Scenario,
    setup: &PlantSetup,
    scale: f64,
) -> anyhow::Result<(Identified, Record, Record)> {
    let sigmas = setup.noise(&scn.noise, scale)?;
    let simulate =
        |programme_cfg, excitation: Stream, noise: Stream, what: &str| -> anyhow::Result<Record> {
            let programme = setup.programme(programme_cfg, derive(scn.seed, excitation, &[]))?;
            turbine::simulate(
                &setup.plant,
                &programme,
                &setup.disturbances,
                &[],
                &sigmas,
                derive(scn.seed, noise, &[]),
                &setup.settings,
            )
            .with_context(|| format!("simulating the {what} record"))
        };
    let ident_record = simulate(
        &scn.identification_record,
        Stream::IdentExcitation,
        Stream::IdentNoise,
        "identification",
    )?;
    let val_record = simulate(
        &scn.validation_record,
        Stream::ValExcitation,
        Stream::ValNoise,
        "validation",
    )?;
    let ident_raw = io_data(&ident_record).context("identification data")?;
    let val_raw = io_data(&val_record).context("validation data")?;
    let norm = Normalisation::fit(&ident_raw).context("normalising the identification data")?;
    let ident = norm.apply(&ident_raw)?;
    let val = norm.apply(&val_raw)?;

    // Step 2a: operating regions (decision 10), regions sorted by increasing P_e.
    let cfg = &scn.clustering;
    let algorithm = match cfg.method {
        ClusterMethod::Fcm => Algorithm::Fcm,
        ClusterMethod::Gk => Algorithm::Gk(GkParams::standard()),
    };
    let cluster_config = ClusterConfig {
        n_clusters: cfg.regions,
        algorithm,
        fuzzifier: cfg.fuzzifier,
        tolerance: cfg.tolerance,
        max_iterations: cfg.max_iterations,
        n_restarts: cfg.restarts,
        seed: derive(scn.seed, Stream::Clustering, &[]),
        sort_feature_idx: ident.n_inputs() + ident.n_outputs() - 1,
    };
    let ident_features = features(&ident);
    let clustering =
        cluster(&ident_features, &cluster_config).context("clustering the identification data")?;
    let labels = clustering.labels();
    let truth = load_labels(&ident_record, &scn.identification_record.loads_pct);
    let load_agreement =
        labels.iter().zip(&truth).filter(|(a, b)| a == b).count() as f64 / labels.len() as f64;
    let load_ari = adjusted_rand_index(labels, &truth).context("comparing regions and loads")?;
    let mut fractions = vec![0.0; cfg.regions];
    for &label in labels {
        fractions[label] += 1.0 / labels.len() as f64;
    }
    let centres_n = clustering.centres_in_feature_units();
    // Centres back to raw units (the clustering ran on normalised data).
    let centres = DMatrix::from_fn(centres_n.nrows(), centres_n.ncols(), |i, j| {
        let stats = if j < ident.n_inputs() {
            &norm.inputs()[j]
        } else {
            &norm.outputs()[j - ident.n_inputs()]
        };
        stats.mean + stats.std * centres_n[(i, j)]
    });
    let summary = ClusteringSummary {
        objective: clustering.objective(),
        iterations: clustering.n_iterations(),
        converged: clustering.converged(),
        centres,
        fractions,
        load_agreement,
        load_ari,
    };

    // Step 2b: common Q, P and regional D_i (§1.4).
    let order = scn.identification.order;
    let weights = match cfg.weights {
        WeightKind::Hard => {
            RegionWeights::hard(clustering.memberships(), &HardWeightRule::standard(order))
        }
        WeightKind::Fuzzy => RegionWeights::fuzzy(clustering.memberships(), cfg.fuzzifier),
    }
    .context("region weights")?;
    let mut regional = RegionalConfig::standard(order);
    regional.pem.max_iterations = scn.identification.max_iterations;
    regional.pem.init_lags = scn.identification.arx_lags;
    regional.joint_refinement = scn.identification.stage_c;
    let fit = regional_armax(&ident, &weights, &regional).map_err(|err| {
        let context = format!("identifying the regional ARMAX model{}", ident_scope(&err));
        anyhow::Error::from(err).context(context)
    })?;
    let validation_labels = clustering
        .predict_labels(&features(&val))
        .context("assigning the validation samples to regions")?;
    let validation = validate(
        &fit.model,
        &val,
        Some(&validation_labels),
        &ValidationConfig::standard(),
    )
    .context("validating the model")?;

    // Step 3: realisation, E* and the designs.
    let sys = realise(&fit.model).context("realising the model")?;
    let faults = FaultDirections::all(&sys, InputFaultKind::Actuator);
    let criterion = match scn.observers.e_star_norm {
        EStarNorm::H2 => NormKind::H2,
        EStarNorm::Hinf => NormKind::HInf,
        EStarNorm::Dc => NormKind::Dc,
    };
    let select = SelectConfig {
        criterion,
        aggregate: RegionAggregate::Max,
        region_weights: Some(summary.fractions.clone()),
    };
    let selection = fdd::select_optimal_e(&sys, &faults, &select).context("selecting E*")?;
    let e_star = selection.e_star().context("no stable E candidate")?.clone();
    let poles = scn
        .observers
        .classical_poles
        .clone()
        .unwrap_or_else(|| default_poles(sys.n_states()));
    if poles.len() != sys.n_states() {
        anyhow::bail!(
            "observers.classical_poles: the model has {} states, so it needs {} poles, got {}",
            sys.n_states(),
            sys.n_states(),
            poles.len()
        );
    }
    let generators = [
        (
            Design::Classical,
            classical(&sys, &poles).context("classical design")?,
        ),
        (
            Design::Decoupled,
            decoupled(&sys, &e_star).context("decoupled design (K = E*)")?,
        ),
        (
            Design::DeadBeat,
            dead_beat(&sys).context("dead-beat design")?,
        ),
    ];
    let designs = generators
        .into_iter()
        .map(|(design, generator)| Ok((design, Residualiser::new(generator, &norm)?)))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let mut direct_outcomes = Vec::new();
    if scn.observers.direct {
        for (name, form) in [
            ("chen_patton", DirectForm::ChenPatton),
            ("innovations", DirectForm::Innovations),
        ] {
            let config = DirectConfig {
                tol: scn.observers.direct_tolerance,
                ..DirectConfig::exact(form)
            };
            let outcome = match direct(&sys, &e_star, &config) {
                Ok(design) => DirectOutcome::Feasible {
                    rank: design.rank,
                    n_residuals: design.generator.n_residuals(),
                    h_ac_norm: design.h_ac_norm,
                    h_ed_norm: design.h_ed_norm,
                },
                Err(DesignError::Infeasible { rank, required }) => {
                    DirectOutcome::Infeasible { rank, required }
                }
                Err(other) => DirectOutcome::Failed(other.to_string()),
            };
            direct_outcomes.push((name, outcome));
        }
    }
    Ok((
        Identified {
            norm,
            clustering: summary,
            fit,
            validation,
            sys,
            selection,
            designs,
            classical_poles: poles,
            direct: direct_outcomes,
            validation_labels,
        },
        ident_record,
        val_record,
    ))
}
