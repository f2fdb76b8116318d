//! Protocol step 6: the minimal detectable fault of every `[mdf]` signal for every design
//! (Table 2, decision 8), per test load, each search stopped at its effective cap.
//!
//! Sensor biases use superposition (`r = r(clean) + r(noise) + size · r(unit step)`); actuator
//! biases go through the non-linear plant, one noise-free trajectory per size serving every seed in
//! open loop, one simulation per seed and size in closed loop.

use std::collections::BTreeMap;

use anyhow::Context as _;
use fdd::evaluate::{Detector, MdfConfig, MdfReport, Outcome, RunWindow};
use nalgebra::DMatrix;
use rayon::prelude::*;

use super::Progress;
use super::bench::Bench;
use super::calibrate::Calibrated;
use super::cap;
use super::records::{self, PlantRun, Realisation};
use crate::design::{Design, PerDesign};
use crate::results::{CapCause, LoadMdf, MdfAnswer, MdfCell, SearchCap, SignedSearch, Table2};
use crate::scenario::{SAMPLE_SECS, Scenario};
use crate::seeds::Stream;
use crate::signal::{self, Signal};

/// Step 6: Table 2, when the scenario asks for it.
pub fn table2(
    bench: &Bench<'_>,
    scn: &Scenario,
    calibrated: &Calibrated,
    progress: &dyn Progress,
) -> anyhow::Result<Option<Table2>> {
    let Some(mdf_cfg) = &scn.mdf else {
        return Ok(None);
    };
    let n_loads = scn.test.loads_pct.len();
    let config = mdf_cfg.search_config(scn.test.seeds);
    let seeds = TestSeeds::new(bench, scn)?;
    let detectors = calibrated.detectors(scn)?;
    let mut searcher = Searcher {
        bench,
        scn,
        seeds: &seeds,
        detectors: &detectors,
        config,
        caps: BTreeMap::new(),
    };
    searcher.caps = searcher.actuator_caps(&mdf_cfg.signals)?;
    let tasks: Vec<(Design, usize, usize)> = Design::ALL
        .iter()
        .flat_map(|&d| {
            (0..mdf_cfg.signals.len()).flat_map(move |s| (0..n_loads).map(move |l| (d, s, l)))
        })
        .collect();
    let ticker = progress.stage("Table 2 (minimal detectable faults)", tasks.len() as u64);
    let searches: Vec<LoadMdf> = tasks
        .par_iter()
        .map(|&(design, s, l)| {
            let sig = mdf_cfg.signals[s];
            let search = |sign| {
                searcher.search(design, sig, l, sign).with_context(|| {
                    format!(
                        "minimal detectable fault of {} ({} design, {} % load, {} sign)",
                        sig.name(),
                        design.name(),
                        scn.test.loads_pct[l],
                        if sign > 0 { "positive" } else { "negative" }
                    )
                })
            };
            let positive = search(1)?;
            // Actuator biases are searched in both signs (an IGV near its stop saturates one way).
            let negative = if signal::is_input(sig) {
                Some(search(-1)?)
            } else {
                None
            };
            ticker.tick();
            Ok(LoadMdf {
                load_pct: scn.test.loads_pct[l],
                positive,
                negative,
            })
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    drop(ticker);
    let mut chunks = searches.chunks(n_loads.max(1));
    let cells = PerDesign::from_fn(|_| {
        (0..mdf_cfg.signals.len())
            .map(|_| worst_over_loads(chunks.next().map(<[LoadMdf]>::to_vec).unwrap_or_default()))
            .collect()
    });
    Ok(Some(Table2 {
        signals: mdf_cfg.signals.clone(),
        loads_pct: scn.test.loads_pct.clone(),
        cells,
    }))
}

/// The residuals of the S test seeds at every load (open loop): the noise part per design, and the
/// fault-free residual `r(clean) + r(noise)`.
pub struct TestSeeds {
    /// `[load][seed]`, per design.
    noise: Vec<Vec<PerDesign<DMatrix<f64>>>>,
    /// `[load][seed]`, per design.
    base: Vec<Vec<PerDesign<DMatrix<f64>>>>,
}

impl TestSeeds {
    /// The test seeds' residuals of `bench` (empty in closed loop).
    pub fn new(bench: &Bench<'_>, scn: &Scenario) -> anyhow::Result<Self> {
        if !bench.is_open_loop() {
            return Ok(Self {
                noise: Vec::new(),
                base: Vec::new(),
            });
        }
        let n_loads = scn.test.loads_pct.len();
        let jobs: Vec<(usize, usize)> = (0..n_loads)
            .flat_map(|l| (0..scn.test.seeds).map(move |s| (l, s)))
            .collect();
        let flat: Vec<PerDesign<DMatrix<f64>>> = jobs
            .par_iter()
            .map(|&(l, s)| bench.noise_residuals(Stream::TestNoise, &[l as u64, s as u64]))
            .collect::<anyhow::Result<Vec<_>>>()?;
        let mut noise = vec![Vec::with_capacity(scn.test.seeds); n_loads];
        for (&(l, _), per_design) in jobs.iter().zip(flat) {
            noise[l].push(per_design);
        }
        // r(clean) + r(noise): the shared test trajectory, or each seed's own plant realisation
        // when the cell has process disturbances.
        let flat_base: Vec<PerDesign<DMatrix<f64>>> = if bench.has_process_noise() {
            jobs.par_iter()
                .map(|&(l, s)| {
                    bench.fault_free(
                        l,
                        Realisation::Test,
                        Stream::TestNoise,
                        &[l as u64, s as u64],
                    )
                })
                .collect::<anyhow::Result<Vec<_>>>()?
        } else {
            jobs.iter()
                .map(|&(l, s)| {
                    PerDesign::try_from_fn(|d| {
                        bench
                            .clean_test(d, l)
                            .map(|clean| clean + &noise[l][s][d])
                            .context("missing clean test residual")
                    })
                })
                .collect::<anyhow::Result<Vec<_>>>()?
        };
        let mut base = vec![Vec::with_capacity(scn.test.seeds); n_loads];
        for (&(l, _), per_design) in jobs.iter().zip(flat_base) {
            base[l].push(per_design);
        }
        Ok(Self { noise, base })
    }

    /// The noise part of the residual of test seed `seed_idx` at load `load_idx`.
    pub fn noise(
        &self,
        design: Design,
        load_idx: usize,
        seed_idx: usize,
    ) -> anyhow::Result<&DMatrix<f64>> {
        self.noise
            .get(load_idx)
            .and_then(|seeds| seeds.get(seed_idx))
            .map(|per_design| &per_design[design])
            .context("missing test noise residual")
    }

    /// The fault-free residual of test seed `seed_idx` at load `load_idx`.
    pub fn base(
        &self,
        design: Design,
        load_idx: usize,
        seed_idx: usize,
    ) -> anyhow::Result<&DMatrix<f64>> {
        self.base
            .get(load_idx)
            .and_then(|seeds| seeds.get(seed_idx))
            .map(|per_design| &per_design[design])
            .context("missing test base residual")
    }
}

/// The effective caps of the actuator searches by (signal index, load index, sign).
type Caps = BTreeMap<(usize, usize, i8), SearchCap>;

/// Runs the searches of one cell.
struct Searcher<'a> {
    bench: &'a Bench<'a>,
    scn: &'a Scenario,
    seeds: &'a TestSeeds,
    detectors: &'a PerDesign<Detector>,
    config: MdfConfig,
    /// Effective caps of the actuator searches (sensor searches stop at `[mdf].max_pct`).
    caps: Caps,
}

impl Searcher<'_> {
    fn run_window(&self) -> RunWindow {
        let layout = self.bench.layout();
        layout.run_window(layout.onset_idx)
    }

    /// The search of a fault of sign `sign` on `sig` at load `load_idx` for `design`, up to its
    /// effective cap.
    fn search(
        &self,
        design: Design,
        sig: Signal,
        load_idx: usize,
        sign: i8,
    ) -> anyhow::Result<SignedSearch> {
        let cap = self
            .caps
            .get(&(sig.index(), load_idx, sign))
            .cloned()
            .unwrap_or(SearchCap {
                size_pct: self.config.max_size_pct,
                cause: CapCause::SearchLimit,
            });
        if cap.size_pct <= self.config.min_size_pct {
            // No size of the scan fits under the cap: nothing can be searched.
            return Ok(SignedSearch {
                sign,
                answer: MdfAnswer::NotDetected,
                cap,
                runs: 0,
            });
        }
        let config = MdfConfig {
            max_size_pct: cap.size_pct,
            ..self.config
        };
        let signed = f64::from(sign);
        let report = if !self.bench.is_open_loop() {
            self.search_explicit(design, sig, load_idx, signed, &config)?
        } else if let Some(k) = signal::output_idx(sig) {
            self.search_sensor(design, k, sig, load_idx, signed, &config)?
        } else {
            self.search_actuator(design, sig, load_idx, signed, &config)?
        };
        Ok(SignedSearch {
            sign,
            answer: answer(&report, signed),
            cap,
            runs: report.n_runs,
        })
    }

    /// A sensor bias by superposition on the fault-free test residuals.
    fn search_sensor(
        &self,
        design: Design,
        output_idx: usize,
        sig: Signal,
        load_idx: usize,
        sign: f64,
        config: &MdfConfig,
    ) -> anyhow::Result<MdfReport> {
        let layout = self.bench.layout();
        let run = self.run_window();
        let unit = self.bench.ident().design(design).sensor_step_response(
            output_idx,
            self.bench.mean(sig).abs(),
            layout.onset_idx,
            layout.n_samples,
        )?;
        let detector = &self.detectors[design];
        fdd::minimal_detectable_fault(config, |size_pct, seed_idx| -> anyhow::Result<Outcome> {
            let base = self.seeds.base(design, load_idx, seed_idx)?;
            Ok(detector.verdict_superposed(base, &unit, sign * size_pct, &run)?)
        })
    }

    /// An actuator bias: one noise-free faulty trajectory per size, shared by the seeds.
    fn search_actuator(
        &self,
        design: Design,
        sig: Signal,
        load_idx: usize,
        sign: f64,
        config: &MdfConfig,
    ) -> anyhow::Result<MdfReport> {
        let run = self.run_window();
        let detector = &self.detectors[design];
        let mut last: Option<(u64, usize, Option<DMatrix<f64>>)> = None;
        // One faulty trajectory per size serves every seed, unless each seed has its own plant
        // realisation (process disturbances).
        let per_seed = self.bench.has_process_noise();
        fdd::minimal_detectable_fault(config, |size_pct, seed_idx| -> anyhow::Result<Outcome> {
            let bits = size_pct.to_bits();
            let realisation = if per_seed { seed_idx } else { 0 };
            if last
                .as_ref()
                .is_none_or(|(b, r, _)| *b != bits || *r != realisation)
            {
                let faulty = match self
                    .bench
                    .actuator_trajectory(sig, load_idx, sign * size_pct, realisation)?
                    .as_simulated()
                {
                    Some(tr) => Some(self.bench.ident().design(design).run_clean(tr)?),
                    None => None,
                };
                last = Some((bits, realisation, faulty));
            }
            match last.as_ref().and_then(|(_, _, f)| f.as_ref()) {
                // r = r(noise) + 1 x r(faulty trajectory).
                Some(faulty) => Ok(detector.verdict_superposed(
                    self.seeds.noise(design, load_idx, seed_idx)?,
                    faulty,
                    1.0,
                    &run,
                )?),
                None => Ok(Outcome::Failed { sample_idx: None }),
            }
        })
    }

    /// Any fault by explicit simulation of every run (closed loop).
    fn search_explicit(
        &self,
        design: Design,
        sig: Signal,
        load_idx: usize,
        sign: f64,
        config: &MdfConfig,
    ) -> anyhow::Result<MdfReport> {
        let run = self.run_window();
        let detector = &self.detectors[design];
        fdd::minimal_detectable_fault(config, |size_pct, seed_idx| -> anyhow::Result<Outcome> {
            let fault = self.bench.table2_fault(sig, sign * size_pct)?;
            match self.bench.fault_record(load_idx, &[fault], seed_idx)? {
                PlantRun::Simulated(record) => Ok(detector.verdict(
                    &self.bench.ident().design(design).run_record(&record)?,
                    &run,
                )?),
                PlantRun::Unphysical { .. } => Ok(Outcome::Failed { sample_idx: None }),
            }
        })
    }

    /// The effective cap of every actuator search, by signal, load and sign (in parallel; the
    /// plant runs are memoised and shared with the searches).
    fn actuator_caps(&self, signals: &[Signal]) -> anyhow::Result<Caps> {
        let n_loads = self.scn.test.loads_pct.len();
        let jobs: Vec<(Signal, usize, i8)> = signals
            .iter()
            .filter(|s| signal::is_input(**s))
            .flat_map(|&sig| (0..n_loads).flat_map(move |l| [(sig, l, 1), (sig, l, -1)]))
            .collect();
        let caps = jobs
            .par_iter()
            .map(|&(sig, l, sign)| {
                self.effective_cap(sig, l, sign).with_context(|| {
                    format!(
                        "the physical limit of a {} bias on {} at {} % load",
                        if sign > 0 { "positive" } else { "negative" },
                        sig.name(),
                        self.scn.test.loads_pct[l]
                    )
                })
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        Ok(jobs
            .iter()
            .map(|&(sig, l, sign)| (sig.index(), l, sign))
            .zip(caps)
            .collect())
    }

    /// The largest size the search of a bias of sign `sign` on `sig` at `load_idx` may try
    /// (`cap::effective_cap`: the search limit, the actuator's saturation, the bisected physical
    /// boundary).
    fn effective_cap(&self, sig: Signal, load_idx: usize, sign: i8) -> anyhow::Result<SearchCap> {
        let signed = |size: f64| f64::from(sign) * size;
        cap::effective_cap(
            &self.config,
            cap::saturation(self.bench, sig, load_idx, sign),
            |size| self.physical_run(sig, load_idx, signed(size)),
        )
    }

    /// `None` if an actuator bias of `size_pct` keeps the plant in its domain, otherwise what fails.
    fn physical_run(
        &self,
        sig: Signal,
        load_idx: usize,
        size_pct: f64,
    ) -> anyhow::Result<Option<String>> {
        // The physical boundary on the plant realisation of test seed 0.
        let run = if self.bench.is_open_loop() {
            match self
                .bench
                .actuator_trajectory(sig, load_idx, size_pct, 0)?
                .as_ref()
            {
                PlantRun::Simulated(_) => None,
                PlantRun::Unphysical { what, .. } => Some(records::failure_name(what)),
            }
        } else {
            let fault = self.bench.table2_fault(sig, size_pct)?;
            match self.bench.fault_record(load_idx, &[fault], 0)? {
                PlantRun::Simulated(_) => None,
                PlantRun::Unphysical { what, .. } => Some(records::failure_name(&what)),
            }
        };
        Ok(run)
    }
}

/// The results form of an `fdd` search report, sizes carrying the fault's sign.
pub(super) fn answer(report: &MdfReport, sign: f64) -> MdfAnswer {
    match report.answer {
        fdd::evaluate::MdfAnswer::Detected {
            size_pct,
            undetected_below_pct,
            median_delay_samples,
        } => MdfAnswer::Detected {
            size_pct: sign * size_pct,
            undetected_below_pct: undetected_below_pct.map(|v| sign * v),
            median_delay_secs: Some(median_delay_samples * SAMPLE_SECS),
        },
        fdd::evaluate::MdfAnswer::NotDetected { .. } => MdfAnswer::NotDetected,
    }
}

/// The Table-2 cell: the worst (largest) MDF over the test loads; "not detected" at any load
/// dominates.
pub(super) fn worst_over_loads(per_load: Vec<LoadMdf>) -> MdfCell {
    let mut mdf_pct = Some(0.0_f64);
    let mut median_delay_secs = None;
    for load in &per_load {
        match load.best().answer {
            MdfAnswer::NotDetected => {
                mdf_pct = None;
                median_delay_secs = None;
            }
            MdfAnswer::Detected {
                size_pct,
                median_delay_secs: delay,
                ..
            } => {
                if let Some(worst) = mdf_pct
                    && size_pct.abs() >= worst.abs()
                {
                    mdf_pct = Some(size_pct);
                    median_delay_secs = delay;
                }
            }
        }
    }
    if per_load.is_empty() {
        mdf_pct = None;
    }
    MdfCell {
        mdf_pct,
        median_delay_secs,
        per_load,
    }
}
