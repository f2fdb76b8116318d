//! Protocol step 6: the minimal detectable fault of every `[mdf]` signal for every design
//! (Table 2, decision 8), per test load, each search stopped at its effective cap.
//!
//! Sensor biases use superposition (`r = r(clean) + r(noise) + size · r(unit step)`); actuator
//! biases go through the non-linear plant, one noise-free trajectory per size serving every seed in
//! open loop, one simulation per seed and size in closed loop.

use anyhow::Context as _;
use fdd::evaluate::{Detector, MdfConfig, MdfReport, Outcome, RunWindow};
use nalgebra::DMatrix;
use rayon::prelude::*;

use super::Progress;
use super::bench::Bench;
use super::calibrate::Calibrated;
use super::records::{PlantRun, Realisation};
use crate::design::{Design, PerDesign};
use crate::results::{CapCause, LoadMdf, MdfAnswer, MdfCell, SearchCap, SignedSearch, Table2};
use crate::scenario::{SAMPLE_SECS, Scenario};
use crate::seeds::{Stream, derive};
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
    let config = MdfConfig {
        min_size_pct: mdf_cfg.min_pct,
        max_size_pct: mdf_cfg.max_pct,
        n_scan_points: mdf_cfg.scan_points,
        rel_tol: mdf_cfg.bisection_rel_tol,
        required_fraction: mdf_cfg.detection_fraction,
        ..MdfConfig::standard(scn.test.seeds)
    };
    let seeds = TestSeeds::new(bench, scn)?;
    let detectors = calibrated.detectors(scn)?;
    let searcher = Searcher {
        bench,
        scn,
        seeds: &seeds,
        detectors: &detectors,
        config,
    };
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
            let positive = searcher.search(design, sig, l).with_context(|| {
                format!(
                    "minimal detectable fault of {} ({} design, {} % load)",
                    sig.name(),
                    design.name(),
                    scn.test.loads_pct[l]
                )
            })?;
            ticker.tick();
            Ok(LoadMdf {
                load_pct: scn.test.loads_pct[l],
                positive,
                negative: None,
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
struct TestSeeds {
    /// `[load][seed]`, per design.
    noise: Vec<Vec<PerDesign<DMatrix<f64>>>>,
    /// `[load][seed]`, per design.
    base: Vec<Vec<PerDesign<DMatrix<f64>>>>,
}

impl TestSeeds {
    fn new(bench: &Bench<'_>, scn: &Scenario) -> anyhow::Result<Self> {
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
        let base = noise
            .iter()
            .enumerate()
            .map(|(l, seeds)| {
                seeds
                    .iter()
                    .map(|per_design| {
                        PerDesign::try_from_fn(|d| {
                            bench
                                .clean_test(d, l)
                                .map(|clean| clean + &per_design[d])
                                .context("missing clean test residual")
                        })
                    })
                    .collect::<anyhow::Result<Vec<_>>>()
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        Ok(Self { noise, base })
    }

    fn noise(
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

    fn base(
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

/// Runs the searches of one cell.
struct Searcher<'a> {
    bench: &'a Bench<'a>,
    scn: &'a Scenario,
    seeds: &'a TestSeeds,
    detectors: &'a PerDesign<Detector>,
    config: MdfConfig,
}

impl Searcher<'_> {
    fn run_window(&self) -> RunWindow {
        let layout = self.bench.layout();
        layout.run_window(layout.onset_idx)
    }

    /// The search of a positive fault on `sig` at load `load_idx` for `design`.
    fn search(&self, design: Design, sig: Signal, load_idx: usize) -> anyhow::Result<SignedSearch> {
        let (config, cap) = if signal::is_input(sig) {
            self.physical_cap(sig, load_idx)?
        } else {
            (
                self.config,
                SearchCap {
                    size_pct: self.config.max_size_pct,
                    cause: CapCause::SearchLimit,
                },
            )
        };
        let report = if !self.bench.is_open_loop() {
            self.search_explicit(design, sig, load_idx, &config)?
        } else if let Some(k) = signal::output_idx(sig) {
            self.search_sensor(design, k, sig, load_idx, &config)?
        } else {
            self.search_actuator(design, sig, load_idx, &config)?
        };
        Ok(SignedSearch {
            sign: 1,
            answer: answer(&report),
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
            Ok(detector.verdict_superposed(base, &unit, size_pct, &run)?)
        })
    }

    /// An actuator bias: one noise-free faulty trajectory per size, shared by the seeds.
    fn search_actuator(
        &self,
        design: Design,
        sig: Signal,
        load_idx: usize,
        config: &MdfConfig,
    ) -> anyhow::Result<MdfReport> {
        let run = self.run_window();
        let detector = &self.detectors[design];
        let mut last: Option<(u64, Option<DMatrix<f64>>)> = None;
        fdd::minimal_detectable_fault(config, |size_pct, seed_idx| -> anyhow::Result<Outcome> {
            let bits = size_pct.to_bits();
            if last.as_ref().is_none_or(|(b, _)| *b != bits) {
                let faulty = match self
                    .bench
                    .actuator_trajectory(sig, load_idx, size_pct)?
                    .as_simulated()
                {
                    Some(tr) => Some(self.bench.ident().design(design).run_clean(tr)?),
                    None => None,
                };
                last = Some((bits, faulty));
            }
            match last.as_ref().and_then(|(_, f)| f.as_ref()) {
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
        config: &MdfConfig,
    ) -> anyhow::Result<MdfReport> {
        let run = self.run_window();
        let detector = &self.detectors[design];
        fdd::minimal_detectable_fault(config, |size_pct, seed_idx| -> anyhow::Result<Outcome> {
            let fault = self.bench.table2_fault(sig, size_pct)?;
            match self.bench.fault_record(load_idx, &[fault], seed_idx)? {
                PlantRun::Simulated(record) => Ok(detector.verdict(
                    &self.bench.ident().design(design).run_record(&record)?,
                    &run,
                )?),
                PlantRun::Unphysical { .. } => Ok(Outcome::Failed { sample_idx: None }),
            }
        })
    }

    /// The search configuration with its cap lowered to the largest scan size at which an actuator
    /// bias on `sig` keeps the plant in its physical domain at load `load_idx`, and that cap.
    fn physical_cap(&self, sig: Signal, load_idx: usize) -> anyhow::Result<(MdfConfig, SearchCap)> {
        let sizes = fdd::evaluate::scan_sizes(&self.config)?;
        let mut failed: Option<(f64, String)> = None;
        for &size in sizes.iter().rev() {
            match self.physical_run(sig, load_idx, size)? {
                None => {
                    let cap = SearchCap {
                        size_pct: size,
                        cause: match failed.take() {
                            None => CapCause::SearchLimit,
                            Some((failed_pct, what)) => CapCause::Unphysical { what, failed_pct },
                        },
                    };
                    return Ok((
                        MdfConfig {
                            max_size_pct: size,
                            ..self.config
                        },
                        cap,
                    ));
                }
                Some(what) => failed = Some((size, what)),
            }
        }
        // Even the smallest size fails: search that range anyway, every run recorded as failed.
        let cause = failed.map_or(CapCause::SearchLimit, |(failed_pct, what)| {
            CapCause::Unphysical { what, failed_pct }
        });
        Ok((
            self.config,
            SearchCap {
                size_pct: self.config.max_size_pct,
                cause,
            },
        ))
    }

    /// `None` if an actuator bias of `size_pct` keeps the plant in its domain, otherwise what fails.
    fn physical_run(
        &self,
        sig: Signal,
        load_idx: usize,
        size_pct: f64,
    ) -> anyhow::Result<Option<String>> {
        let run = if self.bench.is_open_loop() {
            match self
                .bench
                .actuator_trajectory(sig, load_idx, size_pct)?
                .as_ref()
            {
                PlantRun::Simulated(_) => None,
                PlantRun::Unphysical { what, .. } => Some(what.to_string()),
            }
        } else {
            let fault = self.bench.table2_fault(sig, size_pct)?;
            let seed = derive(self.scn.seed, Stream::TestNoise, &[load_idx as u64, 0]);
            match self
                .bench
                .closed_loop_record(load_idx, Realisation::Test, &[fault], seed)?
            {
                PlantRun::Simulated(_) => None,
                PlantRun::Unphysical { what, .. } => Some(what.to_string()),
            }
        };
        Ok(run)
    }
}

/// The results form of an `fdd` search report.
fn answer(report: &MdfReport) -> MdfAnswer {
    match report.answer {
        fdd::evaluate::MdfAnswer::Detected {
            size_pct,
            undetected_below_pct,
            median_delay_samples,
        } => MdfAnswer::Detected {
            size_pct,
            undetected_below_pct,
            median_delay_secs: Some(median_delay_samples * SAMPLE_SECS),
        },
        fdd::evaluate::MdfAnswer::NotDetected { .. } => MdfAnswer::NotDetected,
    }
}

/// The Table-2 cell: the worst (largest) MDF over the test loads; "not detected" at any load
/// dominates.
fn worst_over_loads(per_load: Vec<LoadMdf>) -> MdfCell {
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
