//! The isolation runs (issue 14): every fault class at every size multiple of its Table-2 MDF,
//! at every test load, over the test seeds, plus the fault-free test records (the `no_fault`
//! class), for every design and scheme.
//!
//! **Sizes.** For a design, signal and load, the size of multiple `k` is `k` times the signed MDF
//! of that load's search (`LoadMdf::best`: the detected sign of smaller magnitude). A signal
//! whose search detected nothing up to its cap at a load, or that `[mdf]` did not search, is not
//! evaluable there ([`NotEvaluable`], with the cap's cause).
//!
//! **Residuals**, as the Table-2 searches build them, so that at 1x the runs are the search's own
//! records: open loop, the fault-free test residual of a seed is `r(clean) + r(noise)`; a sensor
//! bias adds `size x` the unit response (superposition), an actuator bias replaces `r(clean)` by
//! the residual of the bench's memoised noise-free faulty trajectory. Closed loop (and the
//! explicit path of the tests), every run is a simulated measured record.
//!
//! **Decision of a run.** The detector of the scenario's rule scans `[T0, onset + horizon]`; no
//! alarm there decides `no_fault`. Otherwise the scheme isolates from the first alarm
//! (`fdd::isolate::Isolator::isolate`, the window cut at the end of the record) and its verdict
//! (a fault or `unknown`) is the decided class. An alarm before the onset is a false alarm: the
//! run is classified as the isolator decides all the same and also counted as a false alarm of
//! its class (for `no_fault`, every alarm is one).

use std::collections::BTreeMap;

use anyhow::Context as _;
use fdd::evaluate::{Detector, Window};
use fdd::isolate::{Decision, Isolator};
use fdd::stats::Class;
use nalgebra::DMatrix;
use rayon::prelude::*;

use super::setup::Setup;
use crate::design::{Design, PerDesign};
use crate::pipeline::Progress;
use crate::pipeline::bench::Bench;
use crate::pipeline::records::{PlantRun, Realisation};
use crate::pipeline::residuals::Residualiser;
use crate::results::{ClassSizes, Layout, MdfAnswer, NotEvaluable, Table2};
use crate::scenario::{IsolationConfig, Scenario};
use crate::seeds::Stream;
use crate::signal::{self, Signal};

/// The sizes of every class: `[design][signal][load]`.
pub type Plan = PerDesign<Vec<Vec<ClassSizes>>>;

/// The sizes of every signal, design and load from Table 2.
#[must_use]
pub fn plan(table2: &Table2, scn: &Scenario, iso: &IsolationConfig) -> Plan {
    PerDesign::from_fn(|design| {
        Signal::ALL
            .iter()
            .map(|&sig| {
                scn.test
                    .loads_pct
                    .iter()
                    .enumerate()
                    .map(|(l, &load_pct)| class_sizes(table2, design, sig, l, load_pct, iso))
                    .collect()
            })
            .collect()
    })
}

fn class_sizes(
    table2: &Table2,
    design: Design,
    sig: Signal,
    load_idx: usize,
    load_pct: f64,
    iso: &IsolationConfig,
) -> ClassSizes {
    let not_evaluable = |reason| ClassSizes {
        load_pct,
        mdf_pct: None,
        sizes_pct: Vec::new(),
        not_evaluable: Some(reason),
    };
    let Some(load) = table2
        .cell(design, sig)
        .and_then(|cell| cell.per_load.get(load_idx))
    else {
        return not_evaluable(NotEvaluable::NotSearched);
    };
    let best = load.best();
    match best.answer {
        MdfAnswer::Detected { size_pct, .. } => ClassSizes {
            load_pct,
            mdf_pct: Some(size_pct),
            sizes_pct: iso.size_multiples.iter().map(|k| k * size_pct).collect(),
            not_evaluable: None,
        },
        MdfAnswer::NotDetected => not_evaluable(NotEvaluable::NotDetected {
            cap_pct: best.cap.size_pct,
            cause: best.cap.cause.clone(),
        }),
    }
}

/// How a faulty residual is built.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ResidualPath {
    /// Open loop: fault-free residual plus the fault's response (sensor: `size x` unit
    /// response; actuator: the memoised noise-free faulty trajectory).
    Superposition,
    /// A simulated, measured record through the residual generator.
    Explicit,
}

/// The detection and the decisions of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunDecision {
    /// The first alarm in `[T0, onset + horizon]`, if any.
    pub alarm_idx: Option<usize>,
    /// One per scheme (`None` without an alarm: decided `no_fault`).
    pub decisions: Vec<Option<Decision>>,
}

/// One run of one design.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// The design.
    pub design: Design,
    /// Test load index.
    pub load_idx: usize,
    /// Seed index.
    pub seed_idx: usize,
    /// True class (`Class::Fault(j)`, `j` in `Signal::ALL` order).
    pub class: Class,
    /// Index of the size multiple (`None` for `no_fault`).
    pub multiple_idx: Option<usize>,
    /// Fault size, % of the mean (0 for `no_fault`).
    pub size_pct: f64,
    /// `None` when the plant left its physical domain.
    pub outcome: Option<RunDecision>,
}

/// The detector's alarm and every scheme's decision on one residual record with its fault onset
/// at `onset_idx` (see the module documentation).
///
/// # Errors
/// Residuals of the wrong shape or with non-finite values.
pub fn decide(
    detector: &Detector,
    isolators: &[Isolator],
    residual: &DMatrix<f64>,
    layout: &Layout,
    onset_idx: usize,
) -> anyhow::Result<RunDecision> {
    let end = onset_idx
        .saturating_add(layout.horizon_samples)
        .saturating_add(1)
        .min(residual.nrows());
    let window = Window::new(layout.t0_idx, end.saturating_sub(layout.t0_idx));
    let alarm_idx = detector.first_alarm(residual, window)?;
    let decisions = isolators
        .iter()
        .map(|isolator| {
            alarm_idx
                .map(|alarm| isolator.isolate(residual, alarm))
                .transpose()
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(RunDecision {
        alarm_idx,
        decisions,
    })
}

/// The residual source of the runs: the bench, the sensor unit responses and the residuals of
/// the noise-free faulty actuator trajectories (open loop).
pub struct Sources<'a> {
    bench: &'a Bench<'a>,
    /// Per design and output: the response to a bias of 1 % of the mean from the onset.
    units: PerDesign<Vec<DMatrix<f64>>>,
    /// `r(noise-free faulty trajectory)` by (design, signal, load, size bits); `None` where the
    /// plant left its domain.
    actuator: BTreeMap<(Design, usize, usize, u64), Option<DMatrix<f64>>>,
}

/// The fault-free residuals of one test seed at one load.
pub struct SeedBase {
    /// `r(clean) + r(noise)` (open loop) or the simulated record's residual, per design.
    pub fault_free: PerDesign<DMatrix<f64>>,
    /// `r(noise)` per design (open loop only).
    pub noise: Option<PerDesign<DMatrix<f64>>>,
}

impl<'a> Sources<'a> {
    /// The unit responses, and (open loop) the faulty actuator residuals of every size of
    /// `plan`.
    ///
    /// # Errors
    /// A plant or generator failure other than leaving the physical domain.
    pub fn new(bench: &'a Bench<'a>, plan: &Plan) -> anyhow::Result<Self> {
        let layout = bench.layout();
        let units = PerDesign::try_from_fn(|d| {
            signal::OUTPUTS
                .iter()
                .enumerate()
                .map(|(k, &sig)| {
                    bench.ident().design(d).sensor_step_response(
                        k,
                        bench.mean(sig).abs(),
                        layout.onset_idx,
                        layout.n_samples,
                    )
                })
                .collect::<anyhow::Result<Vec<_>>>()
        })?;
        let mut jobs = Vec::new();
        // One noise-free faulty trajectory per size serves every seed, unless each seed has its
        // own plant realisation (process disturbances: computed per run).
        if bench.is_open_loop() && !bench.has_process_noise() {
            for (design, per_signal) in plan.iter() {
                for (j, per_load) in per_signal.iter().enumerate() {
                    let Some(&sig) = Signal::ALL.get(j) else {
                        continue;
                    };
                    if !signal::is_input(sig) {
                        continue;
                    }
                    for (l, sizes) in per_load.iter().enumerate() {
                        jobs.extend(sizes.sizes_pct.iter().map(|&size| (design, sig, l, size)));
                    }
                }
            }
        }
        let residuals = jobs
            .par_iter()
            .map(|&(design, sig, l, size)| {
                let run = bench.actuator_trajectory(sig, l, size, 0)?;
                run.as_simulated()
                    .map(|tr| bench.ident().design(design).run_clean(tr))
                    .transpose()
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let actuator = jobs
            .iter()
            .map(|&(design, sig, l, size)| (design, sig.index(), l, size.to_bits()))
            .zip(residuals)
            .collect();
        Ok(Self {
            bench,
            units,
            actuator,
        })
    }

    /// The fault-free residuals of test seed `seed_idx` at `load_idx` (the Table-2 seeds).
    ///
    /// # Errors
    /// A plant or generator failure (a fault-free plant that leaves its domain included).
    pub fn base(&self, load_idx: usize, seed_idx: usize) -> anyhow::Result<SeedBase> {
        let indices = [load_idx as u64, seed_idx as u64];
        if !self.bench.is_open_loop() {
            return Ok(SeedBase {
                fault_free: self.bench.fault_free(
                    load_idx,
                    Realisation::Test,
                    Stream::TestNoise,
                    &indices,
                )?,
                noise: None,
            });
        }
        let noise = self.bench.noise_residuals(Stream::TestNoise, &indices)?;
        let fault_free = if self.bench.has_process_noise() {
            // This seed's own plant realisation, its noise superposed (the same residual).
            self.bench
                .fault_free(load_idx, Realisation::Test, Stream::TestNoise, &indices)?
        } else {
            PerDesign::try_from_fn(|d| {
                self.bench
                    .clean_test(d, load_idx)
                    .map(|clean| clean + &noise[d])
                    .context("missing clean test residual")
            })?
        };
        Ok(SeedBase {
            fault_free,
            noise: Some(noise),
        })
    }

    /// The residual of `design` for a bias of `size_pct` on `sig` at the onset, on test seed
    /// `seed_idx` at `load_idx` (`base` its fault-free residuals), by `path`; `None` when the
    /// plant leaves its physical domain.
    ///
    /// # Errors
    /// The superposition path in closed loop, a plant or generator failure.
    #[allow(clippy::too_many_arguments)]
    pub fn fault_residual(
        &self,
        design: Design,
        load_idx: usize,
        seed_idx: usize,
        sig: Signal,
        size_pct: f64,
        base: &SeedBase,
        path: ResidualPath,
    ) -> anyhow::Result<Option<DMatrix<f64>>> {
        let residualiser: &Residualiser = self.bench.ident().design(design);
        if path == ResidualPath::Explicit {
            let fault = self.bench.table2_fault(sig, size_pct)?;
            return match self.bench.fault_record(load_idx, &[fault], seed_idx)? {
                PlantRun::Simulated(record) => Ok(Some(residualiser.run_record(&record)?)),
                PlantRun::Unphysical { .. } => Ok(None),
            };
        }
        if let Some(k) = signal::output_idx(sig) {
            let unit = self.units[design]
                .get(k)
                .context("missing sensor unit response")?;
            return Ok(Some(&base.fault_free[design] + unit * size_pct));
        }
        let noise = base
            .noise
            .as_ref()
            .context("the superposition path needs the open-loop noise residuals")?;
        let key = (design, sig.index(), load_idx, size_pct.to_bits());
        let faulty = match self.actuator.get(&key) {
            Some(faulty) => faulty.clone(),
            None => self
                .bench
                .actuator_trajectory(sig, load_idx, size_pct, seed_idx)?
                .as_simulated()
                .map(|tr| residualiser.run_clean(tr))
                .transpose()?,
        };
        Ok(faulty.map(|faulty| faulty + &noise[design]))
    }
}

/// Every run of the plan over the test seeds (jobs by load and seed in parallel, collected in
/// that order).
///
/// # Errors
/// A plant, generator or isolation failure.
#[allow(clippy::too_many_arguments)]
pub fn runs(
    setup: &Setup,
    sources: &Sources<'_>,
    detectors: &PerDesign<Detector>,
    plan: &Plan,
    scn: &Scenario,
    layout: &Layout,
    path: ResidualPath,
    progress: &dyn Progress,
) -> anyhow::Result<Vec<Run>> {
    let jobs: Vec<(usize, usize)> = (0..scn.test.loads_pct.len())
        .flat_map(|l| (0..scn.test.seeds).map(move |s| (l, s)))
        .collect();
    let ticker = progress.stage("isolation runs (load, seed)", jobs.len() as u64);
    let per_job = jobs
        .par_iter()
        .map(|&(l, s)| {
            let runs =
                seed_runs(setup, sources, detectors, plan, layout, path, l, s).with_context(|| {
                    format!(
                        "isolation runs at {} % load, seed {s}",
                        scn.test.loads_pct.get(l).copied().unwrap_or(f64::NAN)
                    )
                });
            ticker.tick();
            runs
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    drop(ticker);
    Ok(per_job.into_iter().flatten().collect())
}

/// The runs of one load and seed: per design, the fault-free record, then every signal and size.
#[allow(clippy::too_many_arguments)]
fn seed_runs(
    setup: &Setup,
    sources: &Sources<'_>,
    detectors: &PerDesign<Detector>,
    plan: &Plan,
    layout: &Layout,
    path: ResidualPath,
    load_idx: usize,
    seed_idx: usize,
) -> anyhow::Result<Vec<Run>> {
    let base = sources.base(load_idx, seed_idx)?;
    let mut out = Vec::new();
    for design in Design::ALL {
        let isolators = &setup
            .at(design, load_idx)
            .context("missing isolators")?
            .isolators;
        let detector = &detectors[design];
        out.push(Run {
            design,
            load_idx,
            seed_idx,
            class: Class::NoFault,
            multiple_idx: None,
            size_pct: 0.0,
            outcome: Some(decide(
                detector,
                isolators,
                &base.fault_free[design],
                layout,
                layout.onset_idx,
            )?),
        });
        for (j, &sig) in Signal::ALL.iter().enumerate() {
            let Some(sizes) = plan[design].get(j).and_then(|loads| loads.get(load_idx)) else {
                continue;
            };
            for (k, &size_pct) in sizes.sizes_pct.iter().enumerate() {
                let residual = sources
                    .fault_residual(design, load_idx, seed_idx, sig, size_pct, &base, path)?;
                let outcome = residual
                    .map(|r| decide(detector, isolators, &r, layout, layout.onset_idx))
                    .transpose()?;
                out.push(Run {
                    design,
                    load_idx,
                    seed_idx,
                    class: Class::Fault(j),
                    multiple_idx: Some(k),
                    size_pct,
                    outcome,
                });
            }
        }
    }
    Ok(out)
}
