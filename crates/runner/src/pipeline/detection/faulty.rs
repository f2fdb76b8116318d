//! The faulty runs of the study: a fault of a given shape, signal, load and sign at any size and
//! test seed, as residuals of every design, by the cheapest exact path.
//!
//! - Sensor faults in open loop are additive and the residual generators linear:
//!   `r = r(clean) + r(noise) + size · r(unit)`, with `r(unit)` the response to the fault's own
//!   increment profile at 1 % of the mean (1 % per minute for a drift), one per design and group
//!   (superposition, no plant run).
//! - Actuator faults in open loop without process disturbances: one noise-free faulty trajectory
//!   per size serves every seed, `r = r(noise) + r(faulty trajectory)`; the trajectories' residuals
//!   are memoised per size for the lifetime of the group (every detector and design shares them).
//! - Otherwise (closed loop, or an actuator fault on a plant with process disturbances): each run
//!   is its own measured record (the explicit path).

use std::sync::Arc;

use anyhow::Context as _;
use fdd::evaluate::{Detect, MdfConfig, Outcome, RunReduction, RunWindow, Superposed};
use nalgebra::DMatrix;
use turbine::{FaultKind, FaultSize, ResolvedFault};

use super::super::bench::Bench;
use super::super::cap;
use super::super::memo::Memo;
use super::super::records::{self, PlantRun, ProcessDraw, Realisation};
use super::super::table2::TestSeeds;
use crate::design::{Design, PerDesign};
use crate::faults::{Size, plant_fault};
use crate::results::{CapCause, SearchCap};
use crate::scenario::{DetectionStudy, FaultShape, SAMPLE_SECS, SignalFaultKind};
use crate::signal::{self, Signal};

/// A noise-free faulty trajectory's residuals, or what failed when the plant left its domain.
type Faulty = Result<PerDesign<DMatrix<f64>>, String>;

/// Memoised [`Faulty`] runs by size bits.
type Cache = Memo<u64, Faulty>;

/// One fault (shape, signal, load, sign) at any size and seed.
pub struct Group<'a> {
    bench: &'a Bench<'a>,
    seeds: &'a TestSeeds,
    study: &'a DetectionStudy,
    shape: FaultShape,
    signal: Signal,
    load_idx: usize,
    sign: f64,
    path: Path,
    cache: Cache,
}

/// How the group's runs are formed.
enum Path {
    /// Sensor fault by superposition: the unit response per design.
    Superposed(PerDesign<DMatrix<f64>>),
    /// Actuator fault, one noise-free trajectory per size.
    SharedTrajectory,
    /// Every run simulated.
    Explicit,
}

/// The residual of one run, as the detectors take it.
enum Parts<'g> {
    /// `base + scale · unit`.
    Superposed {
        base: &'g DMatrix<f64>,
        unit: Unit<'g>,
        scale: f64,
    },
    /// The residual itself.
    Explicit(DMatrix<f64>),
    /// The plant left its domain.
    Failed,
}

/// A unit response, borrowed or shared from the cache.
enum Unit<'g> {
    Borrowed(&'g DMatrix<f64>),
    Shared(Arc<Faulty>, Design),
}

impl Unit<'_> {
    fn get(&self) -> Option<&DMatrix<f64>> {
        match self {
            Unit::Borrowed(m) => Some(m),
            Unit::Shared(arc, d) => arc.as_ref().as_ref().ok().map(|per| &per[*d]),
        }
    }
}

impl<'a> Group<'a> {
    /// The group of a fault of `shape` on `signal` at load `load_idx`, of sign `sign` (±1).
    pub fn new(
        bench: &'a Bench<'a>,
        seeds: &'a TestSeeds,
        study: &'a DetectionStudy,
        (shape, signal, load_idx): (FaultShape, Signal, usize),
        sign: f64,
    ) -> anyhow::Result<Self> {
        let mut group = Self {
            bench,
            seeds,
            study,
            shape,
            signal,
            load_idx,
            sign,
            path: Path::Explicit,
            cache: Memo::default(),
        };
        if bench.is_open_loop() {
            if let Some(k) = signal::output_idx(signal) {
                let unit = group.fault(1.0)?;
                let layout = bench.layout();
                let increment: Vec<f64> = (0..layout.n_samples)
                    .map(|t| {
                        let t_secs = t as f64 * SAMPLE_SECS;
                        if unit.is_active(t_secs) {
                            unit.apply(t_secs, 0.0, 0.0)
                        } else {
                            0.0
                        }
                    })
                    .collect();
                group.path = Path::Superposed(PerDesign::try_from_fn(|d| {
                    bench.ident().design(d).sensor_response(k, &increment)
                })?);
            } else if !bench.has_process_noise() {
                group.path = Path::SharedTrajectory;
            }
        }
        Ok(group)
    }

    /// The fault at magnitude `size` (% of the mean, or % of the mean per minute for a drift) with
    /// the group's sign, onset at the Table-2 onset.
    pub fn fault(&self, size: f64) -> anyhow::Result<ResolvedFault> {
        let kind = if signal::is_input(self.signal) {
            SignalFaultKind::ActuatorBias
        } else {
            SignalFaultKind::SensorBias
        };
        let onset_secs = self.bench.layout().onset_idx as f64 * SAMPLE_SECS;
        let signed = self.sign * size;
        let mut fault = plant_fault(kind, self.signal, onset_secs, None, Size::Pct(signed));
        match self.shape {
            FaultShape::Abrupt => {}
            FaultShape::Drift => {
                fault.kind = FaultKind::Drift;
                fault.size = FaultSize::PercentOfMean(signed / 60.0);
            }
            FaultShape::Intermittent => {
                fault.kind = FaultKind::Intermittent {
                    period_secs: self.study.intermittent_period_secs,
                    duty: self.study.intermittent_duty,
                };
            }
        }
        fault.resolve(self.bench.means()).with_context(|| {
            format!(
                "resolving a {} fault of size {signed} on {}",
                self.shape.name(),
                self.signal.name()
            )
        })
    }

    /// The effective cap of the group's search under `config` (`cap::effective_cap`, as Table 2):
    /// `max_size_pct` for a sensor fault; for an actuator fault lowered to the actuator's
    /// saturation (for a drift, the rate that reaches the stop at the end of the record) and to
    /// the bisected boundary of the plant's physical domain (the noise-free trajectory in open
    /// loop, test seed 0's record otherwise).
    pub fn cap(&self, config: &MdfConfig) -> anyhow::Result<SearchCap> {
        if !signal::is_input(self.signal) {
            return Ok(SearchCap {
                size_pct: config.max_size_pct,
                cause: CapCause::SearchLimit,
            });
        }
        let sign = if self.sign < 0.0 { -1 } else { 1 };
        let saturation = cap::saturation(self.bench, self.signal, self.load_idx, sign).map(|sat| {
            match self.shape {
                FaultShape::Abrupt | FaultShape::Intermittent => sat,
                FaultShape::Drift => {
                    // The ramp from the onset to the last sample, in minutes.
                    let layout = self.bench.layout();
                    let minutes = layout.n_samples.saturating_sub(layout.onset_idx + 1) as f64
                        * SAMPLE_SECS
                        / 60.0;
                    cap::Saturation {
                        size: sat.size / minutes.max(f64::MIN_POSITIVE),
                        ..sat
                    }
                }
            }
        });
        cap::effective_cap(config, saturation, |size| self.physical(size))
    }

    /// `None` if the fault at magnitude `size` keeps the plant in its domain, else what fails.
    fn physical(&self, size: f64) -> anyhow::Result<Option<String>> {
        if matches!(self.path, Path::SharedTrajectory) {
            return Ok(self.faulty_clean(size)?.as_ref().as_ref().err().cloned());
        }
        let fault = self.fault(size)?;
        Ok(match self.bench.fault_record(self.load_idx, &[fault], 0)? {
            PlantRun::Simulated(_) => None,
            PlantRun::Unphysical { what, .. } => Some(records::failure_name(&what)),
        })
    }

    /// The run window of every run.
    #[must_use]
    pub fn run_window(&self) -> RunWindow {
        let layout = self.bench.layout();
        layout.run_window(layout.onset_idx)
    }

    /// The verdict of `detector` of `design` at magnitude `size`, seed `seed_idx`.
    pub fn verdict<D: Detect>(
        &self,
        design: Design,
        detector: &D,
        size: f64,
        seed_idx: usize,
    ) -> anyhow::Result<Outcome> {
        let run = self.run_window();
        Ok(match self.parts(design, size, seed_idx)? {
            Parts::Superposed { base, unit, scale } => match unit.get() {
                Some(unit) => detector.verdict_superposed(base, unit, scale, &run)?,
                None => Outcome::Failed { sample_idx: None },
            },
            Parts::Explicit(r) => detector.verdict(&r, &run)?,
            Parts::Failed => Outcome::Failed { sample_idx: None },
        })
    }

    /// The superposition fast path of `detector` of `design` on seed `seed_idx`, when the group's
    /// runs superpose a unit response that is zero before the onset (sensor faults in open
    /// loop): the pre-onset part runs once for every size. Its verdicts and reductions at
    /// magnitude `size` are those of [`Group::verdict`] and [`Group::reduce`] at scale
    /// [`Group::scale`]`(size)`, bit for bit.
    pub fn superposed<'s, D: Detect>(
        &'s self,
        design: Design,
        detector: &'s D,
        seed_idx: usize,
    ) -> anyhow::Result<Option<Superposed<'s, D>>> {
        let Path::Superposed(units) = &self.path else {
            return Ok(None);
        };
        let base = self.seeds.base(design, self.load_idx, seed_idx)?;
        Ok(Some(detector.superposed(
            base,
            &units[design],
            &self.run_window(),
        )?))
    }

    /// The superposition scale of magnitude `size`: the signed size.
    #[must_use]
    pub fn scale(&self, size: f64) -> f64 {
        self.sign * size
    }

    /// The run reductions of `detectors` of `design` at magnitude `size`, seed `seed_idx` (`None`:
    /// the plant left its domain).
    pub fn reduce<D: Detect>(
        &self,
        design: Design,
        detectors: &[D],
        size: f64,
        seed_idx: usize,
    ) -> anyhow::Result<Option<Vec<RunReduction>>> {
        let run = self.run_window();
        let parts = self.parts(design, size, seed_idx)?;
        detectors
            .iter()
            .map(|det| {
                Ok(match &parts {
                    Parts::Superposed { base, unit, scale } => match unit.get() {
                        Some(unit) => Some(det.reduce_run_superposed(base, unit, *scale, &run)?),
                        None => None,
                    },
                    Parts::Explicit(r) => Some(det.reduce_run(r, &run)?),
                    Parts::Failed => None,
                })
            })
            .collect::<anyhow::Result<Option<Vec<_>>>>()
    }

    fn parts(&self, design: Design, size: f64, seed_idx: usize) -> anyhow::Result<Parts<'_>> {
        let l = self.load_idx;
        match &self.path {
            Path::Superposed(units) => Ok(Parts::Superposed {
                base: self.seeds.base(design, l, seed_idx)?,
                unit: Unit::Borrowed(&units[design]),
                scale: self.scale(size),
            }),
            Path::SharedTrajectory => Ok(Parts::Superposed {
                base: self.seeds.noise(design, l, seed_idx)?,
                unit: Unit::Shared(self.faulty_clean(size)?, design),
                scale: 1.0,
            }),
            Path::Explicit => {
                let fault = self.fault(size)?;
                match self.bench.fault_record(l, &[fault], seed_idx)? {
                    PlantRun::Simulated(record) => Ok(Parts::Explicit(
                        self.bench.ident().design(design).run_record(&record)?,
                    )),
                    PlantRun::Unphysical { .. } => Ok(Parts::Failed),
                }
            }
        }
    }

    /// `r(noise-free faulty trajectory)` of every design at magnitude `size` (memoised).
    fn faulty_clean(&self, size: f64) -> anyhow::Result<Arc<Faulty>> {
        self.cache.get_or_compute(size.to_bits(), || {
            let fault = self.fault(size)?;
            let ctx = self.bench.context();
            let run = records::steady_trajectory(
                ctx.scn,
                &ctx.setup,
                self.bench.layout().n_samples,
                self.load_idx,
                (Realisation::Test, ProcessDraw::OFF),
                &[fault],
            )?;
            Ok(match &run {
                PlantRun::Simulated(tr) => Ok(PerDesign::try_from_fn(|d| {
                    self.bench.ident().design(d).run_clean(tr)
                })?),
                PlantRun::Unphysical { what, .. } => Err(records::failure_name(what)),
            })
        })
    }
}
