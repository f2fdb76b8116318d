//! Protocol steps 1-3: the fault-free identification and validation records, clustering into
//! operating regions, identification of common Q, P and regional D_i, validation, realisation,
//! the E* selection and the observer designs (classical, decoupled, dead-beat; direct attempted).
//!
//! Steps 2-3 ([`identify_data`]) work on any `fdd::IoData` (`r >= 1` inputs, `m >= 1` outputs)
//! under [`ModelSettings`]: the turbine records of a run ([`identify_records`]) and the CSV records
//! of `gtfdd identify` take this one path, so a model identified from a user's CSV export of a
//! record equals the one the run identifies from the record in memory.

use anyhow::Context as _;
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

use super::residuals::{Residualiser, columns_to_matrices};
use crate::design::{Design, PerDesign};
use crate::plant::PlantSetup;
use crate::results::{ClusteringSummary, DirectAttempt};
use crate::scenario::{
    ClusterMethod, ClusteringConfig, EStarNorm, IdentificationConfig, ObserverConfig, Scenario,
    WeightKind,
};
use crate::seeds::{Stream, derive};

/// The identified model and the designs built on it.
#[derive(Debug, Clone)]
pub struct Identified {
    /// Normalisation of the identification data.
    pub norm: Normalisation,
    /// Clustering.
    pub clustering: ClusteringSummary,
    /// The operating regions themselves (centres, to label new samples).
    pub regions: fdd::Clustering,
    /// The regional fit (common Q, P; D_i, Λ_i).
    pub fit: RegionalFit,
    /// Validation on the validation record (labels from the clustering).
    pub validation: ValidationReport,
    /// Realisation (A, B, C, E_i).
    pub sys: StateSpace,
    /// E* scores of every candidate.
    pub selection: Selection,
    /// The designs.
    pub designs: PerDesign<Residualiser>,
    /// Classical poles used.
    pub classical_poles: Vec<f64>,
    /// Direct design, Chen-Patton form then innovations form.
    pub direct: Vec<DirectAttempt>,
    /// Region label of every validation sample.
    pub validation_labels: Vec<usize>,
    /// The input channels (names and units).
    pub inputs: Vec<Channel>,
    /// The output channels (names and units).
    pub outputs: Vec<Channel>,
}

impl Identified {
    /// The residualiser of `design`.
    #[must_use]
    pub fn design(&self, design: Design) -> &Residualiser {
        &self.designs[design]
    }

    /// The model.
    #[must_use]
    pub fn model(&self) -> &MimoArmax {
        &self.fit.model
    }
}

/// The settings of steps 2-3: the scenario's `[clustering]`, `[identification]` and
/// `[observers]`, and the seed of the clustering restarts. `gtfdd run` takes them from the
/// scenario ([`ModelSettings::of`]), `gtfdd identify` from COLUMNS.toml (the same keys).
#[derive(Debug, Clone, PartialEq)]
pub struct ModelSettings {
    /// `[clustering]`.
    pub clustering: ClusteringConfig,
    /// `[identification]`.
    pub identification: IdentificationConfig,
    /// `[observers]`.
    pub observers: ObserverConfig,
    /// Seed of the clustering restarts (derived from the master seed).
    pub clustering_seed: u64,
}

impl ModelSettings {
    /// The settings of a scenario.
    #[must_use]
    pub fn of(scn: &Scenario) -> Self {
        Self::new(
            scn.seed,
            scn.clustering,
            scn.identification,
            scn.observers.clone(),
        )
    }

    /// The settings with the clustering seed derived from `master_seed` as a run derives it.
    #[must_use]
    pub fn new(
        master_seed: u64,
        clustering: ClusteringConfig,
        identification: IdentificationConfig,
        observers: ObserverConfig,
    ) -> Self {
        Self {
            clustering,
            identification,
            observers,
            clustering_seed: derive(master_seed, Stream::Clustering, &[]),
        }
    }
}

/// The turbine's measured inputs and outputs of a record as `fdd` data (SI units, the signal
/// names and units of `turbine`).
pub fn io_data(record: &Record) -> anyhow::Result<IoData> {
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
#[must_use]
pub fn features(data: &IoData) -> DMatrix<f64> {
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
fn ident_scope(err: &IdentError, data: &IoData) -> String {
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
            data.output_channels()
                .get(k)
                .map(|channel| format!("output {k} is {}", channel.name))
        })
        .into_iter()
        .collect();
    if let IdentError::RankDeficient {
        cause: RankCause::ConstantInput { input_idx },
        ..
    } = err
        && let Some(channel) = data.input_channels().get(*input_idx)
    {
        names.push(format!("input {input_idx} is {}", channel.name));
    }
    if names.is_empty() {
        String::new()
    } else {
        format!(" ({})", names.join(", "))
    }
}

/// The identification and validation records at the cell's scales (step 1), then steps 2-3 on
/// them.
pub fn identify(
    scn: &Scenario,
    setup: &PlantSetup,
    scales: super::records::Scales,
) -> anyhow::Result<(Identified, Record, Record)> {
    let ident_record = super::records::identification(scn, setup, scales)?;
    let val_record = super::records::validation(scn, setup, scales)?;
    let identified = identify_records(scn, &ident_record, &val_record)?;
    Ok((identified, ident_record, val_record))
}

/// Steps 2-3 on given turbine identification and validation records (their measured inputs and
/// outputs) under the scenario's settings: [`identify_data`] on the records' data, with the load
/// dwells of the identification programme to score the clustering.
pub fn identify_records(
    scn: &Scenario,
    ident_record: &Record,
    val_record: &Record,
) -> anyhow::Result<Identified> {
    let ident_raw = io_data(ident_record).context("identification data")?;
    let val_raw = io_data(val_record).context("validation data")?;
    let truth = load_labels(ident_record, &scn.identification_record.loads_pct);
    identify_data(&ModelSettings::of(scn), &ident_raw, &val_raw, Some(&truth))
}

/// Steps 2-3 on any input-output data (`r >= 1` inputs, `m >= 1` outputs, raw units): clustering,
/// identification of common Q, P and regional D_i, validation on `val_raw`, realisation, E* and
/// the designs. `load_truth` (one label per identification sample) scores the clustering
/// against known operating points when there are any.
pub fn identify_data(
    settings: &ModelSettings,
    ident_raw: &IoData,
    val_raw: &IoData,
    load_truth: Option<&[usize]>,
) -> anyhow::Result<Identified> {
    let norm = Normalisation::fit(ident_raw).context("normalising the identification data")?;
    let ident = norm.apply(ident_raw)?;
    let val = norm.apply(val_raw)?;
    let (clustering, summary) = regions(settings, &ident, &norm, load_truth)?;
    let fit = regional_fit(settings, &ident, &clustering)?;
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
    let sys = realise(&fit.model).context("realising the model")?;
    let selection = select_e_star(settings, &sys, &summary.region_fractions)?;
    let e_star = selection.e_star().context("no stable E candidate")?.clone();
    let (designs, poles) = designs(settings, &sys, &e_star, &norm)?;
    let direct = if settings.observers.direct {
        direct_attempts(settings, &sys, &e_star)
    } else {
        Vec::new()
    };
    Ok(Identified {
        norm,
        clustering: summary,
        regions: clustering,
        fit,
        validation,
        sys,
        selection,
        designs,
        classical_poles: poles,
        direct,
        validation_labels,
        inputs: ident_raw.input_channels().to_vec(),
        outputs: ident_raw.output_channels().to_vec(),
    })
}

/// The observer transient of method.md §5 over every design: the largest
/// [`fdd::ResidualGenerator::transient_samples`] (`max(50, ⌈5 / -ln ρ⌉)` for the slowest observer).
///
/// # Errors
/// When a design is not stable (`ρ >= 1` or NaN) or its transient exceeds the longest record.
pub fn observer_transient(designs: &PerDesign<Residualiser>) -> anyhow::Result<usize> {
    let mut t0_idx = 0;
    for (design, residualiser) in designs.iter() {
        let generator = &residualiser.generator;
        let design_t0 = generator.transient_samples().map_err(|_| {
            anyhow::anyhow!(
                "the {} design is not stable (spectral radius {})",
                design.name(),
                generator.spectral_radius()
            )
        })?;
        if design_t0 > crate::scenario::limits::MAX_RECORD_SAMPLES {
            anyhow::bail!(
                "the {} design has an observer mode at {} that would need a transient of {design_t0} samples",
                design.name(),
                generator.spectral_radius()
            );
        }
        t0_idx = t0_idx.max(design_t0);
    }
    Ok(t0_idx)
}

/// Step 2a: operating regions (decision 10), regions sorted by increasing P_e.
fn regions(
    settings: &ModelSettings,
    ident: &IoData,
    norm: &Normalisation,
    load_truth: Option<&[usize]>,
) -> anyhow::Result<(fdd::Clustering, ClusteringSummary)> {
    let cfg = &settings.clustering;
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
        seed: settings.clustering_seed,
        sort_feature_idx: ident.n_inputs() + ident.n_outputs() - 1,
    };
    let clustering =
        cluster(&features(ident), &cluster_config).context("clustering the identification data")?;
    let labels = clustering.labels();
    let (load_agreement, load_ari) = match load_truth {
        None => (None, None),
        Some(truth) => (
            Some(
                labels.iter().zip(truth).filter(|(a, b)| a == b).count() as f64
                    / labels.len() as f64,
            ),
            Some(adjusted_rand_index(labels, truth).context("comparing regions and loads")?),
        ),
    };
    let mut fractions = vec![0.0; cfg.regions];
    for &label in labels {
        if let Some(fraction) = fractions.get_mut(label) {
            *fraction += 1.0 / labels.len() as f64;
        }
    }
    // Centres back to raw units (the clustering ran on normalised data).
    let centres_n = clustering.centres_in_feature_units();
    let stats: Vec<_> = norm.inputs().iter().chain(norm.outputs()).collect();
    let centres = (0..centres_n.nrows())
        .map(|i| {
            stats
                .iter()
                .enumerate()
                .map(|(j, s)| s.mean + s.std * centres_n[(i, j)])
                .collect()
        })
        .collect();
    let summary = ClusteringSummary {
        objective: clustering.objective(),
        iterations: clustering.n_iterations(),
        converged: clustering.converged(),
        region_fractions: fractions,
        agreement_with_load_dwells: load_agreement,
        adjusted_rand_index_vs_loads: load_ari,
        centres_raw_units: centres,
        centre_columns: ident
            .input_channels()
            .iter()
            .chain(ident.output_channels())
            .map(|channel| channel.name.clone())
            .collect(),
    };
    Ok((clustering, summary))
}

/// Step 2b: common Q, P and regional D_i (§1.4).
fn regional_fit(
    settings: &ModelSettings,
    ident: &IoData,
    clustering: &fdd::Clustering,
) -> anyhow::Result<RegionalFit> {
    let order = settings.identification.order;
    let weights = match settings.clustering.weights {
        WeightKind::Hard => {
            RegionWeights::hard(clustering.memberships(), &HardWeightRule::standard(order))
        }
        WeightKind::Fuzzy => {
            RegionWeights::fuzzy(clustering.memberships(), settings.clustering.fuzzifier)
        }
    }
    .context("region weights")?;
    let mut regional = RegionalConfig::standard(order);
    regional.pem.max_iterations = settings.identification.max_iterations;
    regional.pem.init_lags = settings.identification.arx_lags;
    regional.joint_refinement = settings.identification.stage_c;
    regional_armax(ident, &weights, &regional).map_err(|err| {
        let context = format!(
            "identifying the regional ARMAX model{}",
            ident_scope(&err, ident)
        );
        anyhow::Error::from(err).context(context)
    })
}

/// Step 3a: the E* scores of every candidate under the scenario's norm (eq. 10).
fn select_e_star(
    settings: &ModelSettings,
    sys: &StateSpace,
    region_fractions: &[f64],
) -> anyhow::Result<Selection> {
    let faults = FaultDirections::all(sys, InputFaultKind::Actuator);
    let criterion = match settings.observers.e_star_norm {
        EStarNorm::H2 => NormKind::H2,
        EStarNorm::Hinf => NormKind::HInf,
        EStarNorm::Dc => NormKind::Dc,
    };
    let select = SelectConfig {
        criterion,
        aggregate: RegionAggregate::Max,
        region_weights: Some(region_fractions.to_vec()),
        max_spectral_radius: fdd::norms::DEFAULT_MAX_SPECTRAL_RADIUS,
    };
    fdd::select_optimal_e(sys, &faults, &select).context("selecting E*")
}

/// Step 3b: the three designs (decision 4) and the classical poles used.
fn designs(
    settings: &ModelSettings,
    sys: &StateSpace,
    e_star: &DMatrix<f64>,
    norm: &Normalisation,
) -> anyhow::Result<(PerDesign<Residualiser>, Vec<f64>)> {
    let poles = settings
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
    let designs = PerDesign::try_from_fn(|design| -> anyhow::Result<Residualiser> {
        let generator = match design {
            Design::Classical => classical(sys, &poles).context("classical design")?,
            Design::Decoupled => decoupled(sys, e_star).context("decoupled design (K = E*)")?,
            Design::DeadBeat => dead_beat(sys).context("dead-beat design")?,
        };
        Residualiser::new(generator, norm)
    })?;
    Ok((designs, poles))
}

/// Step 3c: the direct design in both forms, with its existence test (§3.3-3.4).
fn direct_attempts(
    settings: &ModelSettings,
    sys: &StateSpace,
    e_star: &DMatrix<f64>,
) -> Vec<DirectAttempt> {
    [
        ("chen_patton", DirectForm::ChenPatton),
        ("innovations", DirectForm::Innovations),
    ]
    .into_iter()
    .map(|(name, form)| {
        let config = DirectConfig {
            tol: settings.observers.direct_tolerance,
            ..DirectConfig::exact(form)
        };
        let mut attempt = DirectAttempt {
            form: name.to_owned(),
            feasible: false,
            rank: None,
            required_rank_at_most: None,
            residuals: None,
            h_ac_norm: None,
            h_ed_norm: None,
            reason: None,
        };
        match direct(sys, e_star, &config) {
            Ok(design) => {
                attempt.feasible = true;
                attempt.rank = Some(design.rank);
                attempt.residuals = Some(design.generator.n_residuals());
                attempt.h_ac_norm = Some(design.h_ac_norm);
                attempt.h_ed_norm = Some(design.h_ed_norm);
            }
            Err(DesignError::Infeasible { rank, required }) => {
                attempt.rank = Some(rank);
                attempt.required_rank_at_most = Some(required);
                attempt.reason = Some(
                    "no residual row H = W C satisfies H A_c = 0 and H E_d = 0: rank(Psi) = 2m (method.md §3.4)"
                        .to_owned(),
                );
            }
            Err(other) => attempt.reason = Some(other.to_string()),
        }
        attempt
    })
    .collect()
}
