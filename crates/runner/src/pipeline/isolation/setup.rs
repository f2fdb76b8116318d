//! The isolators of one cell, per design and test load (issue 14): fault signatures, the residual
//! noise model, the calibrated `glr` scheme and the `signature` scheme, with the signature matrix
//! and the isolability they report.
//!
//! **Hypotheses.** One per signal in `Signal::ALL` order: an actuator bias on each input
//! (`FaultSignal::Actuator`), a sensor bias on each output (`FaultSignal::Sensor`), sizes in % of
//! the signal mean and residuals in % of the output means (`FaultResponse::scale_residuals` with
//! the % per normalised unit of every output, `scale_faults` with the normalised units of 1 % of
//! each signal's mean).
//!
//! **Signatures**, over `L + D` lags from the onset:
//! - open loop, sensor biases: the model's (`FaultResponse::from_generator`), which is exact: the
//!   generator is linear in the measured output, so it equals the unit response of the
//!   superposition path;
//! - open loop, actuator biases: the plant's, measured on the noise-free test trajectory of the
//!   load (`r(trajectory with a bias of reference_pct) - r(fault-free trajectory)`, per unit
//!   size), because the plant is not the identified model (and an IGV at its stop does not move
//!   one way). The reference bias points towards the actuator's larger headroom to its stops;
//! - closed loop, every column is measured the same way on noise-free closed-loop records (the
//!   controller feeds a biased measurement back into the plant).
//!
//! A reference run that leaves the plant's physical domain falls back to the model column.
//!
//! **Calibration** on the first `[isolation].calibration_seeds` fault-free calibration records of
//! each load (the detector's records): the noise model (mean and covariance of the residual over
//! `[T0, N)`), the `glr` margin and the variance inflation of the size intervals (one window per
//! record from a pseudo-alarm at the onset sample, `fdd::isolate::GlrCalibration`), and the
//! firing thresholds of the bank outputs (the scenario's threshold rule on the bank outputs of
//! the records of every load, pooled as the detector's thresholds are). Everything is per load
//! (the operating point is known to the diagnoser) except the firing thresholds.

use anyhow::Context as _;
use fdd::evaluate::{RecordSummary, ThresholdCalibration, Thresholds, Window};
use fdd::isolate::{
    BankConfig, FaultResponse, GainKind, Glr, IncidenceMatrix, IncidenceRule, Isolability,
    IsolabilityConfig, Isolator, NoiseModel, NotIsolable, SignatureConfig, SignatureIsolator,
    StructuredBank,
};
use fdd::observer::FaultSignal;
use nalgebra::DMatrix;
use rayon::prelude::*;

use super::glr::{CalibratedGlr, calibrate_glr, model_response};
use crate::design::{Design, PerDesign};
use crate::measured::columns::DataIsolation;
use crate::pipeline::Context;
use crate::pipeline::bench::Bench;
use crate::pipeline::calibrate::{calibration_record, rule_thresholds};
use crate::pipeline::records::{self, PlantRun, ProcessDraw, Realisation};
use crate::pipeline::residuals::Residualiser;
use crate::results::{
    FiringThresholds, HypothesisIsolability, IsolabilityReason, LoadSignatures, SignatureEntry,
    SignatureSource,
};
use crate::scenario::{IsolationConfig, IsolationScheme, Scenario};
use crate::signal::{self, Signal};

/// The fault hypothesis of `sig`: an actuator bias on an input, a sensor bias on an output.
#[must_use]
pub fn fault_signal(sig: Signal) -> FaultSignal {
    match signal::output_idx(sig) {
        Some(k) => FaultSignal::Sensor(k),
        None => FaultSignal::Actuator(sig.index()),
    }
}

/// The class name of hypothesis `j` (`Signal::ALL` order).
fn class_name(j: usize) -> String {
    Signal::ALL
        .get(j)
        .map_or_else(|| format!("hypothesis {j}"), |s| s.name().to_owned())
}

/// Names of the bank outputs: the six residuals, then one parity residual per input.
#[must_use]
pub fn bank_components() -> Vec<String> {
    signal::OUTPUTS
        .iter()
        .map(|s| s.name().to_owned())
        .chain(
            Signal::ALL
                .iter()
                .filter(|s| signal::is_input(**s))
                .map(|s| format!("parity_{}", s.name())),
        )
        .collect()
}

/// The isolators of one design at one test load.
#[derive(Debug, Clone)]
pub struct LoadIsolators {
    /// The fault signatures on the design residuals (% of mean per % of mean).
    pub response: FaultResponse,
    /// The noise model of the design residuals at this load.
    pub noise: NoiseModel,
    /// One isolator per scheme of `[isolation].schemes`, in that order.
    pub isolators: Vec<Isolator>,
    /// What the report prints: signature matrix, isolability, margin.
    pub summary: LoadSignatures,
}

/// The isolators of a cell.
#[derive(Debug, Clone)]
pub struct Setup {
    /// `[design][load]`.
    pub loads: PerDesign<Vec<LoadIsolators>>,
    /// Firing thresholds of the bank outputs per design (with the `signature` scheme).
    pub firing: PerDesign<Option<FiringThresholds>>,
}

/// Measured signature columns: `(hypothesis, steps per design)`, `None` where the reference
/// run left the plant's physical domain.
type MeasuredColumns = Vec<(usize, Option<PerDesign<DMatrix<f64>>>)>;

/// What one load contributes before the firing thresholds are known.
struct LoadPart {
    response: FaultResponse,
    sources: Vec<SignatureSource>,
    noise: NoiseModel,
    glr: Glr,
    bank: StructuredBank,
    reference_signs: Vec<i8>,
    /// Bank-output summaries of the calibration records, in seed order.
    bank_summaries: Vec<RecordSummary>,
}

/// Everything the setup reads.
struct Inputs<'a> {
    ctx: &'a Context<'a>,
    bench: &'a Bench<'a>,
    scn: &'a Scenario,
    iso: &'a IsolationConfig,
}

impl Setup {
    /// Builds and calibrates every isolator of the cell.
    pub fn new(
        ctx: &Context<'_>,
        bench: &Bench<'_>,
        scn: &Scenario,
        iso: &IsolationConfig,
    ) -> anyhow::Result<Self> {
        let inputs = Inputs {
            ctx,
            bench,
            scn,
            iso,
        };
        let model = PerDesign::try_from_fn(|d| inputs.model_response(d))?;
        let n_loads = scn.test.loads_pct.len();
        let mut parts: PerDesign<Vec<LoadPart>> = PerDesign::default();
        for load_idx in 0..n_loads {
            let load_parts = inputs
                .load_parts(load_idx, &model)
                .with_context(|| format!("isolation at {} % load", scn.test.loads_pct[load_idx]))?;
            for (design, part) in Design::ALL.into_iter().zip(load_parts) {
                parts[design].push(part);
            }
        }
        let signature = iso.schemes.contains(&IsolationScheme::Signature);
        let mut loads = PerDesign::default();
        let mut firing = PerDesign::default();
        for design in Design::ALL {
            let thresholds = if signature {
                Some(inputs.firing(&parts[design]).with_context(|| {
                    format!(
                        "signature firing thresholds of the {} design",
                        design.name()
                    )
                })?)
            } else {
                None
            };
            firing[design] = thresholds.as_ref().map(|t| FiringThresholds {
                mean: t.mean().to_vec(),
                tau: t.tau().to_vec(),
            });
            loads[design] = std::mem::take(&mut parts[design])
                .into_iter()
                .enumerate()
                .map(|(l, part)| inputs.finish(part, thresholds.as_ref(), l))
                .collect::<anyhow::Result<Vec<_>>>()
                .with_context(|| format!("isolators of the {} design", design.name()))?;
        }
        Ok(Self { loads, firing })
    }

    /// The isolators of `design` at `load_idx`.
    #[must_use]
    pub fn at(&self, design: Design, load_idx: usize) -> Option<&LoadIsolators> {
        self.loads[design].get(load_idx)
    }
}

impl Inputs<'_> {
    fn n_taps(&self) -> usize {
        self.iso.window_samples() + self.iso.max_onset_lag_samples()
    }

    fn residualiser(&self, design: Design) -> &Residualiser {
        self.bench.ident().design(design)
    }

    /// % of the output mean per normalised unit of each residual.
    fn residual_scale(&self) -> anyhow::Result<Vec<f64>> {
        let norm = &self.bench.ident().norm;
        (0..turbine::N_OUTPUTS)
            .map(|k| {
                norm.output_pct_per_unit(k)
                    .with_context(|| format!("output {k}"))
            })
            .collect()
    }

    /// Normalised units of 1 % of each signal's mean (`Signal::ALL` order).
    fn fault_scale(&self) -> Vec<f64> {
        let norm = &self.bench.ident().norm;
        Signal::ALL
            .iter()
            .map(|&sig| {
                let std = match signal::output_idx(sig) {
                    Some(k) => norm.outputs()[k].std,
                    None => norm.inputs()[sig.index()].std,
                };
                self.bench.mean(sig).abs() / 100.0 / std
            })
            .collect()
    }

    /// The model signatures of `design`, % of mean per % of mean.
    fn model_response(&self, design: Design) -> anyhow::Result<FaultResponse> {
        let signals: Vec<FaultSignal> = Signal::ALL.iter().map(|&s| fault_signal(s)).collect();
        model_response(
            &self.residualiser(design).generator,
            &self.bench.ident().sys,
            &signals,
            self.n_taps(),
            &self.residual_scale()?,
            &self.fault_scale(),
        )
    }

    /// The sign of the reference bias of `sig` at `load_idx`: towards the larger headroom to the
    /// IGV's stops for α (open loop, where the positions are known), positive otherwise.
    fn reference_sign(&self, sig: Signal, load_idx: usize) -> i8 {
        if sig != Signal::Alpha {
            return 1;
        }
        let Some(&position) = self.bench.igv_positions_deg().get(load_idx) else {
            return 1;
        };
        let spec = self.bench.plant_spec();
        if spec.igv_max_deg - position >= position - spec.igv_min_deg {
            1
        } else {
            -1
        }
    }

    /// The measured signature columns at `load_idx`, per design: `(j, steps)` for the
    /// hypotheses measured, `None` per design where the reference run left the plant's domain.
    fn measured_columns(&self, load_idx: usize, signs: &[i8]) -> anyhow::Result<MeasuredColumns> {
        let layout = self.bench.layout();
        let reference = self.iso.reference_pct;
        let window = |faulty: &DMatrix<f64>, clean: &DMatrix<f64>, size: f64| {
            (faulty.rows(layout.onset_idx, self.n_taps())
                - clean.rows(layout.onset_idx, self.n_taps()))
                / size
        };
        let sign_of = |sig: Signal| signs.get(sig.index()).copied().map_or(1.0, f64::from);
        if self.bench.is_open_loop() {
            // Without process disturbances the shared clean test residuals; with them, the plant
            // realisation of test seed 0 (as the Table-2 search's physical boundary).
            let own_clean = if self.bench.has_process_noise() {
                let Some(trajectory) = self.bench.test_trajectory(load_idx, 0)?.simulated() else {
                    anyhow::bail!(
                        "the fault-free test trajectory of seed 0 left the plant's domain"
                    );
                };
                Some(PerDesign::try_from_fn(|d| {
                    self.residualiser(d).run_clean(&trajectory)
                })?)
            } else {
                None
            };
            let clean = |d: Design| {
                own_clean
                    .as_ref()
                    .map_or_else(|| self.bench.clean_test(d, load_idx), |own| Some(&own[d]))
            };
            return Signal::ALL
                .iter()
                .filter(|s| signal::is_input(**s))
                .map(|&sig| {
                    let size = sign_of(sig) * reference;
                    let run = self.bench.actuator_trajectory(sig, load_idx, size, 0)?;
                    let columns = match run.as_simulated() {
                        Some(trajectory) => Some(PerDesign::try_from_fn(|d| {
                            let clean = clean(d).context("missing clean test residual")?;
                            Ok::<_, anyhow::Error>(window(
                                &self.residualiser(d).run_clean(trajectory)?,
                                clean,
                                size,
                            ))
                        })?),
                        None => None,
                    };
                    Ok((sig.index(), columns))
                })
                .collect();
        }
        // Closed loop: noise-free records, with and without each reference fault.
        let sigmas = self.ctx.setup.noise(&self.scn.noise, 0.0)?;
        let record = |faults: &[turbine::ResolvedFault]| {
            records::steady_record(
                self.scn,
                &self.ctx.setup,
                &sigmas,
                layout.n_samples,
                load_idx,
                (Realisation::Test, ProcessDraw::OFF),
                faults,
                0,
            )
        };
        let Some(fault_free) = record(&[])?.simulated() else {
            anyhow::bail!("the noise-free fault-free closed-loop record left the plant's domain");
        };
        let clean = PerDesign::try_from_fn(|d| self.residualiser(d).run_record(&fault_free))?;
        Signal::ALL
            .par_iter()
            .map(|&sig| {
                let size = sign_of(sig) * reference;
                let fault = self.bench.table2_fault(sig, size)?;
                let columns = match record(&[fault])? {
                    PlantRun::Simulated(faulty) => Some(PerDesign::try_from_fn(|d| {
                        Ok::<_, anyhow::Error>(window(
                            &self.residualiser(d).run_record(&faulty)?,
                            &clean[d],
                            size,
                        ))
                    })?),
                    PlantRun::Unphysical { .. } => None,
                };
                Ok((sig.index(), columns))
            })
            .collect()
    }

    /// Signatures, noise model, `glr` and the bank-output summaries of every design at
    /// `load_idx`, in [`Design::ALL`] order.
    fn load_parts(
        &self,
        load_idx: usize,
        model: &PerDesign<FaultResponse>,
    ) -> anyhow::Result<Vec<LoadPart>> {
        let scn = self.scn;
        let signs: Vec<i8> = Signal::ALL
            .iter()
            .map(|&s| self.reference_sign(s, load_idx))
            .collect();
        let measured = self.measured_columns(load_idx, &signs)?;
        let records: Vec<PerDesign<DMatrix<f64>>> = (0..self.iso.calibration_seeds)
            .into_par_iter()
            .map(|c| calibration_record(self.bench, scn, (load_idx, c)))
            .collect::<anyhow::Result<Vec<_>>>()
            .context("isolation calibration records")?;
        Design::ALL
            .into_iter()
            .map(|design| {
                let (response, sources) = self.response(design, &model[design], &measured)?;
                let part = self
                    .calibrate(design, response, sources, &records, signs.clone())
                    .with_context(|| format!("{} design", design.name()))?;
                Ok(part)
            })
            .collect()
    }

    /// The signatures of `design`: the model's, with the measured columns replacing theirs.
    fn response(
        &self,
        design: Design,
        model: &FaultResponse,
        measured: &MeasuredColumns,
    ) -> anyhow::Result<(FaultResponse, Vec<SignatureSource>)> {
        let n = model.n_hypotheses();
        let mut steps = Vec::with_capacity(n);
        let mut sources = Vec::with_capacity(n);
        let mut dc = model.dc_gain().clone();
        for j in 0..n {
            let model_step = model
                .step_response(j)
                .context("missing model signature")?
                .clone();
            match measured.iter().find(|(idx, _)| *idx == j) {
                Some((_, Some(columns))) => {
                    let step = columns[design].clone();
                    if let Some(last) = step.nrows().checked_sub(1) {
                        dc.set_column(j, &step.row(last).transpose());
                    }
                    steps.push(step);
                    sources.push(SignatureSource::Measured);
                }
                Some((_, None)) => {
                    steps.push(model_step);
                    sources.push(SignatureSource::ModelFallback);
                }
                None => {
                    steps.push(model_step);
                    sources.push(SignatureSource::Model);
                }
            }
        }
        let response = FaultResponse::new(model.signals().to_vec(), steps, dc)?;
        Ok((response, sources))
    }

    /// Noise model, `glr` (margin and variance inflation) and the bank-output summaries of
    /// `design` on the calibration `records` of one load.
    fn calibrate(
        &self,
        design: Design,
        response: FaultResponse,
        sources: Vec<SignatureSource>,
        records: &[PerDesign<DMatrix<f64>>],
        reference_signs: Vec<i8>,
    ) -> anyhow::Result<LoadPart> {
        let layout = self.bench.layout();
        let window = Window::new(layout.t0_idx, layout.n_samples - layout.t0_idx);
        let noise_windows: Vec<_> = records.iter().map(|r| (&r[design], window)).collect();
        let alarms: Vec<_> = records
            .iter()
            .map(|r| (&r[design], layout.onset_idx))
            .collect();
        let settings = DataIsolation::of_scenario(self.iso).glr_settings();
        let CalibratedGlr { noise, glr, .. } =
            calibrate_glr(&response, &noise_windows, &alarms, &settings)?;
        let residualiser = self.residualiser(design);
        let bank = StructuredBank::new(
            &self.bench.ident().sys,
            &residualiser.generator,
            &BankConfig::standard(),
        )?
        .with_input_scale(&self.residual_scale()?)?;
        let bank_summaries = if self.iso.schemes.contains(&IsolationScheme::Signature) {
            records
                .par_iter()
                .map(|record| {
                    Ok::<_, anyhow::Error>(RecordSummary::new(&bank.run(&record[design])?, window)?)
                })
                .collect::<anyhow::Result<Vec<_>>>()?
        } else {
            Vec::new()
        };
        Ok(LoadPart {
            response,
            sources,
            noise,
            glr,
            bank,
            reference_signs,
            bank_summaries,
        })
    }

    /// The firing thresholds of one design's bank outputs: the scenario's threshold rule over
    /// the calibration records of every load (load-major, seed order).
    fn firing(&self, parts: &[LoadPart]) -> anyhow::Result<Thresholds> {
        let mut all = ThresholdCalibration::new();
        let mut single = ThresholdCalibration::new();
        for part in parts {
            for (c, summary) in part.bank_summaries.iter().enumerate() {
                all.add_summary(summary.clone())?;
                if c == 0 {
                    single.add_summary(summary.clone())?;
                }
            }
        }
        let n_components = parts
            .first()
            .map_or(turbine::N_OUTPUTS, |p| p.bank.n_outputs());
        rule_thresholds(
            self.scn,
            self.scn.thresholds.rule,
            &all,
            &single,
            n_components,
        )
    }

    /// The isolators of one load and what the report prints of them.
    fn finish(
        &self,
        part: LoadPart,
        firing: Option<&Thresholds>,
        load_idx: usize,
    ) -> anyhow::Result<LoadIsolators> {
        let LoadPart {
            response,
            sources,
            noise,
            glr,
            bank,
            reference_signs,
            bank_summaries: _,
        } = part;
        let sig = &self.iso.signature;
        let structured = bank.response(&response)?;
        let strong = IncidenceRule::ColumnFraction {
            fraction: sig.strong_fraction,
        };
        let incidence = IncidenceMatrix::new(&structured, GainKind::Peak, &strong)?;
        let isolability = Isolability::new(
            &incidence,
            &response,
            Some(&noise),
            &IsolabilityConfig::standard(),
        )?;
        let summary = LoadSignatures {
            load_pct: self.scn.test.loads_pct[load_idx],
            components: bank_components(),
            residual_dc_gain: rows(response.dc_gain()),
            bank_peak_gain: rows(incidence.gains()),
            entries: entries(&incidence, sig.zero_fraction),
            isolability: hypotheses(&isolability, &sources),
            glr_margin: self
                .iso
                .schemes
                .contains(&IsolationScheme::Glr)
                .then_some(glr.margin()),
            actuator_reference_sign: Signal::ALL
                .iter()
                .filter(|s| signal::is_input(**s))
                .map(|s| reference_signs.get(s.index()).copied().unwrap_or(1))
                .collect(),
        };
        let mut isolators = Vec::with_capacity(self.iso.schemes.len());
        for &scheme in &self.iso.schemes {
            let isolator = match scheme {
                IsolationScheme::Glr => Isolator::Glr(Box::new(glr.clone())),
                IsolationScheme::Signature => {
                    let firing = firing.context("signature scheme without firing thresholds")?;
                    let config = SignatureConfig {
                        window_samples: self.iso.window_samples(),
                        settle_samples: self.iso.settle_samples(),
                        zero_fraction: sig.zero_fraction,
                        strong: strong.clone(),
                        persistence: sig.persistence,
                    };
                    Isolator::Signature(Box::new(SignatureIsolator::new(
                        bank.clone(),
                        &response,
                        firing.clone(),
                        glr.estimator().clone(),
                        config,
                    )?))
                }
            };
            isolators.push(isolator);
        }
        Ok(LoadIsolators {
            response,
            noise,
            isolators,
            summary,
        })
    }
}

/// A matrix as rows.
fn rows(mat: &DMatrix<f64>) -> Vec<Vec<f64>> {
    mat.row_iter()
        .map(|row| row.iter().copied().collect())
        .collect()
}

/// The three-valued signature matrix `[component][class]` of the `signature` scheme: the strong
/// entries of `incidence`, structural zeros at most `zero_fraction` of their column's largest
/// peak gain (the rule of `fdd::isolate::SignatureIsolator`).
fn entries(incidence: &IncidenceMatrix, zero_fraction: f64) -> Vec<Vec<SignatureEntry>> {
    let gains = incidence.gains();
    let column_max: Vec<f64> = gains.column_iter().map(|col| col.max()).collect();
    (0..gains.nrows())
        .map(|i| {
            (0..gains.ncols())
                .map(|j| {
                    if gains[(i, j)] <= zero_fraction * column_max[j] {
                        SignatureEntry::Zero
                    } else if incidence.fires(i, j) {
                        SignatureEntry::Strong
                    } else {
                        SignatureEntry::Weak
                    }
                })
                .collect()
        })
        .collect()
}

/// The isolability of every hypothesis, with class names and the nearest other direction.
fn hypotheses(
    isolability: &Isolability,
    sources: &[SignatureSource],
) -> Vec<HypothesisIsolability> {
    isolability
        .hypotheses()
        .iter()
        .map(|h| {
            let j = h.hypothesis_idx;
            let nearest = isolability
                .pairs()
                .iter()
                .filter(|p| (p.first == j || p.second == j) && p.dynamic_cosine.is_finite())
                .max_by(|a, b| a.dynamic_cosine.total_cmp(&b.dynamic_cosine));
            let reasons = h
                .reasons
                .iter()
                .map(|reason| match *reason {
                    NotIsolable::ZeroColumn => IsolabilityReason::ZeroColumn,
                    NotIsolable::SameIncidence { other } => IsolabilityReason::SameIncidence {
                        other: class_name(other),
                    },
                    NotIsolable::ZeroResponse => IsolabilityReason::ZeroResponse,
                    NotIsolable::ParallelDynamic { other, cosine } => {
                        IsolabilityReason::ParallelDynamic {
                            other: class_name(other),
                            cosine,
                        }
                    }
                    other => IsolabilityReason::Other {
                        description: format!("{other:?}"),
                    },
                })
                .collect();
            HypothesisIsolability {
                class: class_name(j),
                source: sources.get(j).copied().unwrap_or(SignatureSource::Model),
                structurally_isolable: h.structurally_isolable,
                directionally_isolable: h.directionally_isolable,
                reasons,
                nearest: nearest.map(|p| class_name(if p.first == j { p.second } else { p.first })),
                nearest_cosine: nearest.map(|p| p.dynamic_cosine),
                nearest_static_cosine: nearest.map(|p| p.static_cosine),
            }
        })
        .collect()
}
