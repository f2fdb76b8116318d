//! The paper protocol, end to end (issue 4 steps 1-9): records, clustering, identification, designs,
//! thresholds, Table 1, Table 2, the explicit fault runs, the regime study, and the output files.
//!
//! Every stage is deterministic: its random streams are derived from the scenario seed
//! ([`crate::seeds`]) and parallel work (rayon) collects its results in a fixed order, so one thread
//! or many give the same bits.

pub mod detection;
pub mod model;
pub mod residuals;
pub mod runs;

use std::path::Path;
use std::time::Instant;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use turbine::SignalMeans;

use self::detection::{Bench, Detection, Layout};
use self::model::Identified;
use self::residuals::{Design, mean_squares};
use self::runs::FaultRunResult;
use crate::output::Staging;
use crate::plant::PlantSetup;
use crate::scenario::Scenario;

/// Progress reporting on stderr (hidden when disabled or when stderr is not a terminal).
#[derive(Debug, Clone, Copy)]
pub struct Progress {
    enabled: bool,
}

impl Progress {
    /// Progress bars if `enabled`.
    #[must_use]
    pub fn new(enabled: bool) -> Self {
        Self { enabled }
    }

    /// No output at all.
    #[must_use]
    pub fn hidden() -> Self {
        Self { enabled: false }
    }

    /// A bar of `len` steps.
    #[must_use]
    pub fn bar(&self, message: &str, len: u64) -> ProgressBar {
        if !self.enabled {
            return ProgressBar::hidden();
        }
        let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
        let style = ProgressStyle::with_template("{msg:<44} [{bar:30}] {pos}/{len} ({elapsed})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> ");
        bar.set_style(style);
        bar.set_message(message.to_owned());
        bar
    }

    /// A one-line note of a finished stage.
    pub fn note(&self, message: &str) {
        if self.enabled {
            eprintln!("gtfdd: {message}");
        }
    }
}

/// Wall time of the named stages, s.
#[derive(Debug, Clone, Default)]
pub struct Timings(pub Vec<(String, f64)>);

impl Timings {
    fn time<T>(&mut self, stage: &str, f: impl FnOnce() -> anyhow::Result<T>) -> anyhow::Result<T> {
        let start = Instant::now();
        let res = f();
        self.0
            .push((stage.to_owned(), start.elapsed().as_secs_f64()));
        res
    }
}

/// Table 1 of one noise scale.
#[derive(Debug, Clone)]
pub struct Table1 {
    /// `mse[design][output]`, %² of the mean, over the validation record after T0.
    pub mse: Vec<Vec<f64>>,
    /// `mse_region[design][region][output]`.
    pub mse_region: Vec<Vec<Vec<f64>>>,
    /// Samples per region (after T0).
    pub region_samples: Vec<usize>,
}

/// Everything of one noise scale.
#[derive(Debug, Clone)]
pub struct ScaleResult {
    /// Noise scale relative to `[noise]`.
    pub scale: f64,
    /// Model and designs.
    pub ident: Identified,
    /// Thresholds, false alarms, Table 2.
    pub detection: Detection,
    /// Table 1.
    pub table1: Table1,
    /// Stage timings.
    pub timings: Timings,
    /// Explicit fault runs (main scale only).
    pub faults: Vec<FaultRunResult>,
    /// Mean IGV position of each fault-free test trajectory, deg.
    pub igv_positions_deg: Vec<f64>,
    /// The IGV's mechanical maximum, deg.
    pub igv_stop_deg: f64,
    /// Mean α over the identification record (the reference of % sizes), deg.
    pub alpha_mean: f64,
}

/// Runs the protocol at noise `scale`; with `main`, also the explicit fault runs.
pub fn protocol(
    scn: &Scenario,
    setup: &PlantSetup,
    means: &SignalMeans,
    scale: f64,
    main: bool,
    progress: &Progress,
) -> anyhow::Result<(ScaleResult, Vec<runs::Logged>)> {
    let mut timings = Timings::default();
    let label = format!("noise x{scale}");
    let (ident, _ident_record, val_record) = timings
        .time("identification", || model::identify(scn, setup, scale))
        .with_context(|| format!("{label}: identification"))?;
    progress.note(&format!("{label}: model identified and observers designed"));
    let sigmas = setup.noise(&scn.noise, scale)?;
    let layout =
        Layout::new(scn, &ident).with_context(|| format!("{label}: test record layout"))?;
    let bench = timings
        .time("test and calibration trajectories", || {
            Bench::new(scn, setup, &ident, sigmas, means, layout)
        })
        .with_context(|| format!("{label}: trajectories"))?;
    let designs = timings
        .time("thresholds and false alarms", || bench.calibrate(progress))
        .with_context(|| format!("{label}: calibration"))?;
    let table1 = timings
        .time("table 1", || {
            table1(&ident, &val_record, layout.t0_idx, scn.clustering.regions)
        })
        .with_context(|| format!("{label}: Table 1"))?;
    let mdf = timings
        .time("table 2", || bench.table2(&designs, progress))
        .with_context(|| format!("{label}: Table 2"))?;
    let detection = Detection {
        layout,
        designs,
        mdf,
    };
    let (faults, logged) = if main {
        timings
            .time("fault runs", || {
                runs::fault_runs(scn, &bench, &ident, &detection, means, progress)
            })
            .with_context(|| format!("{label}: explicit fault runs"))?
    } else {
        (Vec::new(), Vec::new())
    };
    let igv_positions_deg = bench.igv_positions_deg();
    drop(bench);
    Ok((
        ScaleResult {
            scale,
            ident,
            detection,
            table1,
            timings,
            faults,
            igv_positions_deg,
            igv_stop_deg: setup.plant.spec().igv_max_deg,
            alpha_mean: means.get(turbine::Signal::Alpha),
        },
        logged,
    ))
}

fn table1(
    ident: &Identified,
    val_record: &turbine::Record,
    t0_idx: usize,
    n_regions: usize,
) -> anyhow::Result<Table1> {
    let mut mse = Vec::new();
    let mut mse_region = Vec::new();
    let labels = &ident.validation_labels;
    let mut region_samples = vec![0; n_regions];
    for &label in labels.iter().skip(t0_idx) {
        if let Some(count) = region_samples.get_mut(label) {
            *count += 1;
        }
    }
    for design in Design::ALL {
        let residuals = ident.design(design).run_record(val_record)?;
        mse.push(mean_squares(&residuals, t0_idx));
        let mut per_region = vec![vec![0.0; residuals.ncols()]; n_regions];
        for (t, &label) in labels.iter().enumerate().skip(t0_idx) {
            if let Some(acc) = per_region.get_mut(label) {
                for (k, value) in acc.iter_mut().enumerate() {
                    *value += residuals[(t, k)] * residuals[(t, k)];
                }
            }
        }
        for (acc, &count) in per_region.iter_mut().zip(&region_samples) {
            acc.iter_mut().for_each(|v| {
                *v = if count > 0 {
                    *v / count as f64
                } else {
                    f64::NAN
                }
            });
        }
        mse_region.push(per_region);
    }
    Ok(Table1 {
        mse,
        mse_region,
        region_samples,
    })
}

/// `gtfdd run`: the whole scenario, outputs written all-or-nothing into `out_dir`.
pub fn run_and_write(
    scn: &Scenario,
    scenario_path: &Path,
    out_dir: &Path,
    progress: bool,
) -> anyhow::Result<()> {
    let started = Instant::now();
    let progress = Progress::new(progress);
    let mut staging = Staging::new(out_dir)?;
    let mut timings = Timings::default();
    let setup = timings.time("plant", || PlantSetup::new(scn))?;
    let means = timings.time("signal means", || crate::app::reference_means(scn, &setup))?;
    let (main, logged) = protocol(scn, &setup, &means, 1.0, true, &progress)?;
    let mut regimes = Vec::new();
    if let Some(scales) = &scn.regimes {
        let bar = progress.bar("regime study (noise scales)", scales.len() as u64);
        for &scale in scales {
            if (scale - 1.0).abs() < 1e-12 {
                regimes.push(main.clone());
            } else {
                let (result, _) = protocol(scn, &setup, &means, scale, false, &Progress::hidden())?;
                regimes.push(result);
            }
            bar.inc(1);
        }
        bar.finish_and_clear();
    }
    let report_start = Instant::now();
    crate::report::write_all(
        &mut staging,
        scn,
        scenario_path,
        &setup,
        &means,
        &main,
        &regimes,
        &logged,
        &timings,
        started,
    )?;
    let written = staging.commit()?;
    progress.note(&format!(
        "wrote {} files to {} in {:.1} s (reports {:.1} s)",
        written.len(),
        out_dir.display(),
        started.elapsed().as_secs_f64(),
        report_start.elapsed().as_secs_f64()
    ));
    println!("{}", crate::report::console_summary(scn, &main));
    Ok(())
}
