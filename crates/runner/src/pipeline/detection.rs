//! Protocol steps 4-6: thresholds by Monte Carlo calibration (and the paper's single-record rule),
//! the measured false-alarm fractions, and the minimal detectable faults of Table 2.
//!
//! Open loop, the measurement noise lies outside the plant: one noise-free plant trajectory per
//! operating point (and per actuator-fault size) serves every noise seed, and a residual is
//! `r(clean) + r(noise)` (+ `size · unit response` for a sensor bias), exact because the residual
//! generators are linear (see `residuals.rs`). Closed loop, the noise is inside the loop and every
//! seed is a separate simulation of the measured record (the explicit path).

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};

use anyhow::Context;
use fdd::evaluate::{
    Detector, MdfAnswer, MdfConfig, MdfReport, Outcome, RecordSummary, RunWindow,
    ThresholdCalibration, ThresholdRule, Thresholds, Window, minimum_records,
};
use nalgebra::DMatrix;
use rayon::prelude::*;
use turbine::{NoiseSigmas, Operation, ResolvedFault, SignalMeans, Trajectory, TurbineError};

use super::Progress;
use super::model::Identified;
use super::residuals::{Design, NoiseMatrices};
use crate::faults::{Size, plant_fault};
use crate::plant::PlantSetup;
use crate::scenario::{FaultKind, SAMPLE_SECS, Scenario, ThresholdRule as ScenarioRule};
use crate::seeds::{Stream, derive};
use crate::signal::{self, Signal};

/// The threshold rules whose false-alarm fractions are reported.
pub const RULES: [ScenarioRule; 3] = [
    ScenarioRule::MonteCarlo,
    ScenarioRule::Paper,
    ScenarioRule::Sigma,
];

/// Measured false alarms of one design under one rule.
#[derive(Debug, Clone)]
pub struct FalseAlarms {
    /// Fault-free runs with an alarm anywhere in the inspected window.
    pub n_alarmed: usize,
    /// Fault-free runs.
    pub n_runs: usize,
    /// Alarm samples over inspected samples.
    pub sample_rate: f64,
}

impl FalseAlarms {
    /// `n_alarmed / n_runs`.
    #[must_use]
    pub fn fraction(&self) -> f64 {
        self.n_alarmed as f64 / self.n_runs.max(1) as f64
    }
}

/// Thresholds and false alarms of one design.
#[derive(Debug, Clone)]
pub struct DesignDetection {
    /// Thresholds under each rule of [`RULES`] (same order).
    pub thresholds: Vec<Thresholds>,
    /// False alarms under each rule of [`RULES`].
    pub false_alarms: Vec<FalseAlarms>,
}

/// The minimal detectable fault of one signal and design: the worst over the test loads.
#[derive(Debug, Clone)]
pub struct Mdf {
    /// Worst-case answer over the loads: `None` if not detected up to the cap at some load.
    pub size_pct: Option<f64>,
    /// Median detection delay at the worst load, s.
    pub median_delay_secs: Option<f64>,
    /// Per test load: the search report.
    pub per_load: Vec<MdfReport>,
    /// Per test load: the largest size searched. Below `[mdf].max_pct` when a larger actuator fault
    /// drives the plant out of its physical domain (surge, flame-out): the search then stops at the
    /// largest scan size the plant survives.
    pub cap_pct: Vec<f64>,
}

/// The sample layout of every test and calibration record at one noise scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// First inspected sample T0: the end of the observer transient.
    pub t0_idx: usize,
    /// Onset sample of the Table-2 faults (`T0` + the pre-onset span).
    pub onset_idx: usize,
    /// Detection horizon, samples.
    pub horizon_samples: usize,
    /// Samples per record (`onset_idx + horizon_samples`).
    pub n_samples: usize,
}

impl Layout {
    /// T0 is `records.test.transient_secs`, and at least the transient rule of method.md §5,
    /// `max(50, ⌈5 / -ln ρ(A_c)⌉)`, of every design: a design with a slow observer mode gets a
    /// longer warm-up, while the inspected spans (pre-onset and horizon) keep their lengths.
    pub fn new(scn: &Scenario, ident: &Identified) -> anyhow::Result<Self> {
        let mut t0_idx = scn.test.transient_samples();
        for (design, residualiser) in &ident.designs {
            let rho = residualiser.generator.spectral_radius();
            if rho.is_nan() || rho >= 1.0 {
                anyhow::bail!(
                    "the {} design is not stable (spectral radius {rho})",
                    design.name()
                );
            }
            let design_t0 = if rho <= 1e-12 {
                50.0
            } else {
                (5.0 / -rho.ln()).ceil().max(50.0)
            };
            if design_t0 > crate::scenario::limits::MAX_RECORD_SAMPLES {
                anyhow::bail!(
                    "the {} design has an observer mode at {rho} that would need a transient of {design_t0:.3e} samples",
                    design.name()
                );
            }
            t0_idx = t0_idx.max(design_t0 as usize);
        }
        let pre_onset = (scn.test.pre_onset_secs / SAMPLE_SECS).round() as usize;
        let horizon_samples = (scn.test.horizon_secs / SAMPLE_SECS).round() as usize;
        let onset_idx = t0_idx + pre_onset;
        Ok(Self {
            t0_idx,
            onset_idx,
            horizon_samples,
            n_samples: onset_idx + horizon_samples,
        })
    }

    /// The run window of a fault with onset at `onset_idx`.
    #[must_use]
    pub fn run_window(&self, onset_idx: usize) -> RunWindow {
        RunWindow {
            inspect_start_idx: self.t0_idx,
            onset_idx,
            horizon_samples: self.horizon_samples,
        }
    }

    /// Plant time of sample `idx`, s.
    #[must_use]
    pub fn secs(idx: usize) -> f64 {
        idx as f64 * SAMPLE_SECS
    }
}

/// Everything of steps 4-6 at one noise scale.
#[derive(Debug, Clone)]
pub struct Detection {
    /// The record layout (T0, onset, length).
    pub layout: Layout,
    /// Per design, in [`Design::ALL`] order.
    pub designs: Vec<DesignDetection>,
    /// Table 2: `mdf[design][signal]` in `[mdf].signals` order, when requested.
    pub mdf: Option<Vec<Vec<Mdf>>>,
}

impl Detection {
    /// The thresholds of `design` under the scenario's rule.
    #[must_use]
    pub fn thresholds(&self, design: Design, rule: ScenarioRule) -> &Thresholds {
        let rule_idx = RULES.iter().position(|r| *r == rule).unwrap_or(0);
        &self.designs[design as usize].thresholds[rule_idx]
    }
}

/// The fault-free plant trajectories of the test and calibration records (open loop).
#[derive(Debug, Clone)]
pub struct Trajectories {
    /// Per test load.
    pub test: Vec<Trajectory>,
    /// Per test load and excitation realisation.
    pub calibration: Vec<Vec<Trajectory>>,
}

/// Memoised noise-free trajectories of actuator faults by (signal, load, size bits); `None` where
/// the plant left its physical domain.
type ActuatorCache = Mutex<BTreeMap<(usize, usize, u64), Arc<Option<Trajectory>>>>;

/// A source of residuals for the protocol's runs: the fast path in open loop, simulation per seed
/// in closed loop.
pub struct Bench<'a> {
    scn: &'a Scenario,
    setup: &'a PlantSetup,
    ident: &'a Identified,
    sigmas: NoiseSigmas,
    means: &'a SignalMeans,
    layout: Layout,
    /// Fault-free trajectories (open loop only).
    trajectories: Option<Trajectories>,
    /// `r(clean test trajectory)` per design and load (open loop only).
    clean_test: Vec<Vec<DMatrix<f64>>>,
    /// Noise-free faulty trajectories of actuator faults, by (signal, load, size bits).
    actuator_cache: ActuatorCache,
}

impl<'a> Bench<'a> {
    /// Simulates the fault-free trajectories (open loop) of the test and calibration records.
    pub fn new(
        scn: &'a Scenario,
        setup: &'a PlantSetup,
        ident: &'a Identified,
        sigmas: NoiseSigmas,
        means: &'a SignalMeans,
        layout: Layout,
    ) -> anyhow::Result<Self> {
        let open_loop = matches!(setup.operation, Operation::OpenLoop);
        let mut bench = Self {
            scn,
            setup,
            ident,
            sigmas,
            means,
            layout,
            trajectories: None,
            clean_test: Vec::new(),
            actuator_cache: Mutex::new(BTreeMap::new()),
        };
        if open_loop {
            let n_loads = scn.test.loads_pct.len();
            let realisations = scn.calibration.excitation_realisations;
            let jobs: Vec<(usize, Option<usize>)> = (0..n_loads)
                .flat_map(|l| {
                    std::iter::once((l, None)).chain((0..realisations).map(move |q| (l, Some(q))))
                })
                .collect();
            let simulated: Vec<Trajectory> = jobs
                .par_iter()
                .map(|&(l, q)| match q {
                    None => bench.trajectory(l, Stream::TestExcitation, &[l as u64], &[]),
                    Some(q) => {
                        bench.trajectory(l, Stream::CalExcitation, &[l as u64, q as u64], &[])
                    }
                })
                .collect::<anyhow::Result<Vec<_>>>()?;
            let mut test = Vec::with_capacity(n_loads);
            let mut calibration = vec![Vec::with_capacity(realisations); n_loads];
            for (&(l, q), trajectory) in jobs.iter().zip(simulated) {
                match q {
                    None => test.push(trajectory),
                    Some(_) => calibration[l].push(trajectory),
                }
            }
            bench.clean_test = Design::ALL
                .iter()
                .map(|&d| {
                    test.iter()
                        .map(|tr| ident.design(d).run_clean(tr))
                        .collect::<anyhow::Result<Vec<_>>>()
                })
                .collect::<anyhow::Result<Vec<_>>>()?;
            bench.trajectories = Some(Trajectories { test, calibration });
        }
        Ok(bench)
    }

    /// Mean IGV actuator position of each fault-free test trajectory (empty in closed loop).
    #[must_use]
    pub fn igv_positions_deg(&self) -> Vec<f64> {
        self.trajectories.as_ref().map_or_else(Vec::new, |tr| {
            tr.test
                .iter()
                .map(|t| {
                    let igv = &t.actuator_positions[0];
                    igv.iter().sum::<f64>() / igv.len().max(1) as f64
                })
                .collect()
        })
    }

    fn n_samples(&self) -> usize {
        self.layout.n_samples
    }

    fn duration_secs(&self) -> f64 {
        self.n_samples() as f64 * SAMPLE_SECS
    }

    /// A noise-free open-loop trajectory at test load `load_idx` with actuator faults.
    fn trajectory(
        &self,
        load_idx: usize,
        stream: Stream,
        indices: &[u64],
        actuator_faults: &[ResolvedFault],
    ) -> anyhow::Result<Trajectory> {
        let load = self.scn.test.loads_pct[load_idx];
        let programme = self.setup.steady_programme(
            load,
            self.duration_secs(),
            derive(self.scn.seed, stream, indices),
        )?;
        turbine::simulate_trajectory(
            &self.setup.plant,
            &programme,
            &self.setup.disturbances,
            actuator_faults,
            &self.setup.settings,
        )
        .with_context(|| format!("simulating a test trajectory at {load} % load"))
    }

    /// Residuals of every design for a fault-free run: calibration (`realisation` = `Some`) or test
    /// trajectory, noise stream `noise` at `indices`.
    fn fault_free(
        &self,
        load_idx: usize,
        realisation: Option<usize>,
        noise: Stream,
        indices: &[u64],
    ) -> anyhow::Result<Vec<DMatrix<f64>>> {
        let seed = derive(self.scn.seed, noise, indices);
        match &self.trajectories {
            Some(trajectories) => {
                let noise = self.noise_residuals(noise, indices)?;
                Design::ALL
                    .iter()
                    .zip(noise)
                    .map(|(&d, noise)| {
                        let clean = match realisation {
                            Some(q) => self
                                .ident
                                .design(d)
                                .run_clean(&trajectories.calibration[load_idx][q])?,
                            None => self.clean_test[d as usize][load_idx].clone(),
                        };
                        Ok(clean + noise)
                    })
                    .collect()
            }
            None => {
                let (stream, excitation_indices) = match realisation {
                    Some(q) => (Stream::CalExcitation, vec![load_idx as u64, q as u64]),
                    None => (Stream::TestExcitation, vec![load_idx as u64]),
                };
                let record =
                    self.closed_loop_record(load_idx, stream, &excitation_indices, &[], seed)?;
                match record {
                    Some(record) => Design::ALL
                        .iter()
                        .map(|&d| self.ident.design(d).run_record(&record))
                        .collect(),
                    None => anyhow::bail!(
                        "the fault-free closed-loop plant left its physical domain at {} % load",
                        self.scn.test.loads_pct[load_idx]
                    ),
                }
            }
        }
    }

    /// Residuals of every design for the measurement noise of stream `noise` at `indices`.
    fn noise_residuals(&self, noise: Stream, indices: &[u64]) -> anyhow::Result<Vec<DMatrix<f64>>> {
        let seed = derive(self.scn.seed, noise, indices);
        let noise = NoiseMatrices::draw(&self.sigmas, seed, self.n_samples());
        Design::ALL
            .iter()
            .map(|&d| self.ident.design(d).run_noise(&noise))
            .collect()
    }

    /// A measured closed-loop record, or `None` if the plant left its physical domain.
    fn closed_loop_record(
        &self,
        load_idx: usize,
        stream: Stream,
        indices: &[u64],
        faults: &[ResolvedFault],
        noise_seed: u64,
    ) -> anyhow::Result<Option<turbine::Record>> {
        let load = self.scn.test.loads_pct[load_idx];
        let programme = self.setup.steady_programme(
            load,
            self.duration_secs(),
            derive(self.scn.seed, stream, indices),
        )?;
        match turbine::simulate(
            &self.setup.plant,
            &programme,
            &self.setup.disturbances,
            faults,
            &self.sigmas,
            noise_seed,
            &self.setup.settings,
        ) {
            Ok(record) => Ok(Some(record)),
            Err(TurbineError::Unphysical { .. }) => Ok(None),
            Err(err) => Err(err)
                .with_context(|| format!("simulating a closed-loop test record at {load} % load")),
        }
    }

    /// Step 4: thresholds under every rule and the measured false alarms.
    pub fn calibrate(&self, progress: &Progress) -> anyhow::Result<Vec<DesignDetection>> {
        let scn = self.scn;
        let t0_idx = self.layout.t0_idx;
        let n_loads = scn.test.loads_pct.len();
        let n_samples = self.n_samples();
        let window = Window::new(t0_idx, n_samples - t0_idx);
        let realisations = scn.calibration.excitation_realisations;
        let jobs: Vec<(usize, usize)> = (0..n_loads)
            .flat_map(|l| (0..scn.calibration.seeds).map(move |c| (l, c)))
            .collect();
        let bar = progress.bar("calibration (fault-free seeds)", jobs.len() as u64);
        let summaries: Vec<Vec<RecordSummary>> = jobs
            .par_iter()
            .map(|&(l, c)| {
                let residuals = self.fault_free(
                    l,
                    Some(c % realisations),
                    Stream::CalNoise,
                    &[l as u64, c as u64],
                )?;
                bar.inc(1);
                residuals
                    .iter()
                    .map(|r| RecordSummary::new(r, window).context("calibration summary"))
                    .collect::<anyhow::Result<Vec<_>>>()
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        bar.finish_and_clear();
        let thr = &scn.thresholds;
        let m = turbine::N_OUTPUTS;
        let monte_carlo = ThresholdRule::MonteCarlo {
            p_fa: thr.false_alarm_probability,
            kappa: thr.kappa,
            min_records: minimum_records(thr.false_alarm_probability, m)?,
        };
        let mut designs = Vec::with_capacity(Design::ALL.len());
        for d in 0..Design::ALL.len() {
            let mut all = ThresholdCalibration::new();
            let mut single = ThresholdCalibration::new();
            for (&(_, c), per_design) in jobs.iter().zip(&summaries) {
                all.add_summary(per_design[d].clone())?;
                if c == 0 {
                    single.add_summary(per_design[d].clone())?;
                }
            }
            let thresholds = RULES
                .iter()
                .map(|rule| {
                    let fdd_rule = match rule {
                        ScenarioRule::MonteCarlo => monte_carlo,
                        ScenarioRule::Paper => ThresholdRule::SingleRecordMax { kappa: thr.kappa },
                        ScenarioRule::Sigma => ThresholdRule::KSigma { k: thr.sigma_k },
                    };
                    let source = if *rule == ScenarioRule::Paper {
                        &single
                    } else {
                        &all
                    };
                    source.thresholds(&fdd_rule).with_context(|| {
                        format!(
                            "{} thresholds of the {} design",
                            rule.name(),
                            Design::ALL[d].name()
                        )
                    })
                })
                .collect::<anyhow::Result<Vec<_>>>()?;
            designs.push(DesignDetection {
                thresholds,
                false_alarms: Vec::new(),
            });
        }
        // Measured false alarms on separate fault-free seeds of the test trajectories.
        let jobs: Vec<(usize, usize)> = (0..n_loads)
            .flat_map(|l| (0..scn.test.false_alarm_seeds).map(move |f| (l, f)))
            .collect();
        let bar = progress.bar("false alarms (fault-free seeds)", jobs.len() as u64);
        let detectors: Vec<Vec<Detector>> = designs
            .iter()
            .map(|dd| {
                dd.thresholds
                    .iter()
                    .map(|t| {
                        Detector::new(t.clone(), thr.consecutive_samples)
                            .map_err(anyhow::Error::from)
                    })
                    .collect::<anyhow::Result<Vec<_>>>()
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let counts: Vec<Vec<Vec<(bool, usize)>>> = jobs
            .par_iter()
            .map(|&(l, f)| {
                let residuals =
                    self.fault_free(l, None, Stream::FalseAlarmNoise, &[l as u64, f as u64])?;
                bar.inc(1);
                residuals
                    .iter()
                    .zip(&detectors)
                    .map(|(r, dets)| {
                        dets.iter()
                            .map(|det| {
                                let series = det.alarms(r, window)?;
                                Ok((series.n_alarm_samples() > 0, series.n_alarm_samples()))
                            })
                            .collect::<anyhow::Result<Vec<_>>>()
                    })
                    .collect::<anyhow::Result<Vec<_>>>()
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        bar.finish_and_clear();
        for (d, dd) in designs.iter_mut().enumerate() {
            dd.false_alarms = (0..RULES.len())
                .map(|rule_idx| {
                    let n_alarmed = counts.iter().filter(|run| run[d][rule_idx].0).count();
                    let alarm_samples: usize = counts.iter().map(|run| run[d][rule_idx].1).sum();
                    FalseAlarms {
                        n_alarmed,
                        n_runs: counts.len(),
                        sample_rate: alarm_samples as f64
                            / (counts.len() * window.len).max(1) as f64,
                    }
                })
                .collect();
        }
        Ok(designs)
    }

    /// Step 6: the minimal detectable fault of every `[mdf]` signal for every design (Table 2).
    pub fn table2(
        &self,
        detection: &[DesignDetection],
        progress: &Progress,
    ) -> anyhow::Result<Option<Vec<Vec<Mdf>>>> {
        let Some(mdf_cfg) = &self.scn.mdf else {
            return Ok(None);
        };
        let scn = self.scn;
        let n_loads = scn.test.loads_pct.len();
        let onset_idx = self.layout.onset_idx;
        let run = self.layout.run_window(onset_idx);
        let config = MdfConfig {
            min_size_pct: mdf_cfg.min_pct,
            max_size_pct: mdf_cfg.max_pct,
            n_scan_points: mdf_cfg.scan_points,
            rel_tol: mdf_cfg.bisection_rel_tol,
            required_fraction: mdf_cfg.detection_fraction,
            ..MdfConfig::standard(scn.test.seeds)
        };
        // Noise residuals of the S test seeds, per load (every design at once), and the fault-free
        // residuals r(clean) + r(noise).
        let seed_jobs: Vec<(usize, usize)> = (0..n_loads)
            .flat_map(|l| (0..scn.test.seeds).map(move |s| (l, s)))
            .collect();
        let open_loop = self.trajectories.is_some();
        let noise: Vec<Vec<DMatrix<f64>>> = if open_loop {
            seed_jobs
                .par_iter()
                .map(|&(l, s)| self.noise_residuals(Stream::TestNoise, &[l as u64, s as u64]))
                .collect::<anyhow::Result<Vec<_>>>()?
        } else {
            Vec::new()
        };
        let base: Vec<Vec<DMatrix<f64>>> = seed_jobs
            .iter()
            .zip(&noise)
            .map(|(&(l, _), per_design)| {
                per_design
                    .iter()
                    .enumerate()
                    .map(|(d, n)| &self.clean_test[d][l] + n)
                    .collect()
            })
            .collect();
        let rule = scn.thresholds.rule;
        let detectors: Vec<Detector> = Design::ALL
            .iter()
            .map(|&d| {
                let rule_idx = RULES.iter().position(|r| *r == rule).unwrap_or(0);
                Detector::new(
                    detection[d as usize].thresholds[rule_idx].clone(),
                    scn.thresholds.consecutive_samples,
                )
                .map_err(anyhow::Error::from)
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let tasks: Vec<(usize, usize, usize)> = (0..Design::ALL.len())
            .flat_map(|d| {
                (0..mdf_cfg.signals.len()).flat_map(move |s| (0..n_loads).map(move |l| (d, s, l)))
            })
            .collect();
        let bar = progress.bar("Table 2 (minimal detectable faults)", tasks.len() as u64);
        let reports: Vec<(MdfReport, f64)> = tasks
            .par_iter()
            .map(|&(d, s, l)| {
                let design = Design::ALL[d];
                let sig = mdf_cfg.signals[s];
                let detector = &detectors[d];
                let base_of = |seed_idx: usize| &base[l * scn.test.seeds + seed_idx][d];
                let noise_of = |seed_idx: usize| &noise[l * scn.test.seeds + seed_idx][d];
                let config = if signal::is_input(sig) {
                    self.physical_cap(sig, l, &config)?
                } else {
                    config
                };
                let report = if !open_loop {
                    self.mdf_explicit(design, sig, l, detector, &run, &config)
                } else if let Some(k) = signal::output_idx(sig) {
                    let unit = self.ident.design(design).sensor_step_response(
                        k,
                        self.means.get(sig).abs(),
                        onset_idx,
                        self.n_samples(),
                    )?;
                    fdd::minimal_detectable_fault(
                        &config,
                        |size_pct, seed_idx| -> anyhow::Result<Outcome> {
                            Ok(detector.verdict_superposed(
                                base_of(seed_idx),
                                &unit,
                                size_pct,
                                &run,
                            )?)
                        },
                    )
                } else {
                    let mut last: Option<(u64, Option<DMatrix<f64>>)> = None;
                    fdd::minimal_detectable_fault(
                        &config,
                        |size_pct, seed_idx| -> anyhow::Result<Outcome> {
                            let bits = size_pct.to_bits();
                            if last.as_ref().is_none_or(|(b, _)| *b != bits) {
                                let faulty =
                                    match self.actuator_trajectory(sig, l, size_pct)?.as_ref() {
                                        Some(tr) => Some(self.ident.design(design).run_clean(tr)?),
                                        None => None,
                                    };
                                last = Some((bits, faulty));
                            }
                            let faulty = last.as_ref().and_then(|(_, f)| f.as_ref());
                            match faulty {
                                // r = r(noise) + 1 x r(faulty trajectory).
                                Some(faulty) => Ok(detector.verdict_superposed(
                                    noise_of(seed_idx),
                                    faulty,
                                    1.0,
                                    &run,
                                )?),
                                None => Ok(Outcome::Failed { sample_idx: None }),
                            }
                        },
                    )
                };
                bar.inc(1);
                let report = report.with_context(|| {
                    format!(
                        "minimal detectable fault of {} ({} design, {} % load)",
                        sig.name(),
                        design.name(),
                        scn.test.loads_pct[l]
                    )
                })?;
                Ok((report, config.max_size_pct))
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        bar.finish_and_clear();
        let mut table = vec![Vec::with_capacity(mdf_cfg.signals.len()); Design::ALL.len()];
        for (chunk_idx, chunk) in reports.chunks(n_loads).enumerate() {
            let d = chunk_idx / mdf_cfg.signals.len();
            let (per_load, caps): (Vec<MdfReport>, Vec<f64>) = chunk.iter().cloned().unzip();
            table[d].push(worst_over_loads(per_load, caps));
        }
        Ok(Some(table))
    }

    /// `config` with its cap lowered to the largest scan size at which an actuator bias on `sig`
    /// keeps the plant in its physical domain at load `load_idx` (unchanged if the cap does).
    fn physical_cap(
        &self,
        sig: Signal,
        load_idx: usize,
        config: &MdfConfig,
    ) -> anyhow::Result<MdfConfig> {
        let sizes = fdd::evaluate::scan_sizes(config)?;
        for &size in sizes.iter().rev() {
            let physical = if self.trajectories.is_some() {
                self.actuator_trajectory(sig, load_idx, size)?.is_some()
            } else {
                let fault = self.table2_fault(sig, size)?;
                let seed = derive(self.scn.seed, Stream::TestNoise, &[load_idx as u64, 0]);
                self.closed_loop_record(
                    load_idx,
                    Stream::TestExcitation,
                    &[load_idx as u64],
                    &[fault],
                    seed,
                )?
                .is_some()
            };
            if physical {
                return Ok(MdfConfig {
                    max_size_pct: size,
                    ..*config
                });
            }
        }
        // Even the smallest size fails: search that range anyway, every run recorded as failed.
        Ok(*config)
    }

    /// The noise-free faulty trajectory of an actuator bias (memoised; `None` if the plant left its
    /// physical domain).
    fn actuator_trajectory(
        &self,
        sig: Signal,
        load_idx: usize,
        size_pct: f64,
    ) -> anyhow::Result<Arc<Option<Trajectory>>> {
        let key = (sig.index(), load_idx, size_pct.to_bits());
        if let Some(hit) = self
            .actuator_cache
            .lock()
            .map_err(|_| anyhow::anyhow!("cache lock poisoned"))?
            .get(&key)
        {
            return Ok(Arc::clone(hit));
        }
        let fault = self.table2_fault(sig, size_pct)?;
        let simulated = match self.trajectory(
            load_idx,
            Stream::TestExcitation,
            &[load_idx as u64],
            &[fault],
        ) {
            Ok(trajectory) => Some(trajectory),
            Err(err) if is_unphysical(&err) => None,
            Err(err) => return Err(err),
        };
        let value = Arc::new(simulated);
        self.actuator_cache
            .lock()
            .map_err(|_| anyhow::anyhow!("cache lock poisoned"))?
            .insert(key, Arc::clone(&value));
        Ok(value)
    }

    /// The Table-2 fault on `sig`: an abrupt bias of `size_pct` % of the mean at the Table-2 onset,
    /// on the actuator for an input, on the sensor for an output.
    fn table2_fault(&self, sig: Signal, size_pct: f64) -> anyhow::Result<ResolvedFault> {
        let kind = if signal::is_input(sig) {
            FaultKind::ActuatorBias
        } else {
            FaultKind::SensorBias
        };
        let onset_secs = Layout::secs(self.layout.onset_idx);
        plant_fault(kind, sig, onset_secs, None, Size::Pct(size_pct))
            .resolve(self.means)
            .with_context(|| format!("resolving a {size_pct} % fault on {}", sig.name()))
    }

    /// The MDF search by explicit simulation of every run (closed loop).
    fn mdf_explicit(
        &self,
        design: Design,
        sig: Signal,
        load_idx: usize,
        detector: &Detector,
        run: &RunWindow,
        config: &MdfConfig,
    ) -> anyhow::Result<MdfReport> {
        fdd::minimal_detectable_fault(config, |size_pct, seed_idx| -> anyhow::Result<Outcome> {
            let fault = self.table2_fault(sig, size_pct)?;
            let seed = derive(
                self.scn.seed,
                Stream::TestNoise,
                &[load_idx as u64, seed_idx as u64],
            );
            match self.closed_loop_record(
                load_idx,
                Stream::TestExcitation,
                &[load_idx as u64],
                &[fault],
                seed,
            )? {
                Some(record) => {
                    Ok(detector.verdict(&self.ident.design(design).run_record(&record)?, run)?)
                }
                None => Ok(Outcome::Failed { sample_idx: None }),
            }
        })
    }

    /// The measured record of an explicit fault run (any fault kind) at `load_idx`, noise seed index
    /// `seed_idx`; `None` if the plant left its physical domain.
    pub fn fault_record(
        &self,
        load_idx: usize,
        faults: &[ResolvedFault],
        seed_idx: usize,
    ) -> anyhow::Result<Option<turbine::Record>> {
        let seed = derive(
            self.scn.seed,
            Stream::TestNoise,
            &[load_idx as u64, seed_idx as u64],
        );
        if self.trajectories.is_none() {
            return self.closed_loop_record(
                load_idx,
                Stream::TestExcitation,
                &[load_idx as u64],
                faults,
                seed,
            );
        }
        let (actuator, sensor): (Vec<ResolvedFault>, Vec<ResolvedFault>) = faults
            .iter()
            .partition(|f| matches!(f.fault.target, turbine::FaultTarget::Actuator(_)));
        let trajectory = match self.trajectory(
            load_idx,
            Stream::TestExcitation,
            &[load_idx as u64],
            &actuator,
        ) {
            Ok(trajectory) => trajectory,
            Err(err) if is_unphysical(&err) => return Ok(None),
            Err(err) => return Err(err),
        };
        Ok(Some(
            turbine::measure(&trajectory, &sensor, &self.sigmas, seed)
                .context("measuring a test record")?,
        ))
    }
}

fn is_unphysical(err: &anyhow::Error) -> bool {
    err.chain().any(|cause| {
        matches!(
            cause.downcast_ref::<TurbineError>(),
            Some(TurbineError::Unphysical { .. })
        )
    })
}

/// The worst (largest) MDF over the test loads; "not detected" at any load dominates.
fn worst_over_loads(per_load: Vec<MdfReport>, cap_pct: Vec<f64>) -> Mdf {
    let mut size_pct = Some(0.0_f64);
    let mut median_delay_secs = None;
    for report in &per_load {
        match report.answer {
            MdfAnswer::NotDetected { .. } => {
                size_pct = None;
                median_delay_secs = None;
            }
            MdfAnswer::Detected {
                size_pct: s,
                median_delay_samples,
                ..
            } => {
                if let Some(worst) = size_pct
                    && s >= worst
                {
                    size_pct = Some(s);
                    median_delay_secs = Some(median_delay_samples * SAMPLE_SECS);
                }
            }
        }
    }
    if per_load.is_empty() {
        size_pct = None;
    }
    Mdf {
        size_pct,
        median_delay_secs,
        per_load,
        cap_pct,
    }
}
