//! The paper protocol, end to end, as pure computation: records, clustering, identification,
//! designs, thresholds, Table 1, Table 2, the explicit fault runs and the regime study. It returns
//! typed [`RunResults`]; it writes no file and prints nothing (progress goes to the caller's
//! [`Progress`] observer).
//!
//! A run is a list of cells ([`plan`]): the protocol at one noise scale each. The shared stage
//! (the plant and the reference means, [`Context`]) is cheap and deterministic, so any process can
//! rebuild it. Every stage derives its random streams from the scenario seed ([`crate::seeds`]) and
//! parallel work (rayon) collects its results in a fixed order, so one thread or many give the same
//! bits.

pub mod bench;
pub mod calibrate;
pub mod cap;
pub mod convert;
pub mod detection;
pub mod isolation;
pub mod memo;
pub mod model;
pub mod progress;
pub mod records;
pub mod residuals;
pub mod runs;
pub mod table1;
pub mod table2;
pub mod table2_runs;

use std::time::Instant;

use anyhow::Context as _;
use turbine::SignalMeans;

use self::bench::Bench;
use self::model::Identified;
pub use self::progress::{Progress, Silent, Ticker};
use crate::plant::PlantSetup;
use crate::results::{CellResult, IgvFacts, Layout, RunResults, StageTime};
pub use crate::scenario::plan::{Cell, plan, regime_cells, regime_grid};
use crate::scenario::{SAMPLE_SECS, Scenario};

/// What every cell shares: the scenario, the plant built from it and the reference means.
pub struct Context<'s> {
    /// The scenario.
    pub scn: &'s Scenario,
    /// The plant, integrator, disturbances and programmes.
    pub setup: PlantSetup,
    /// The means that "% of the signal mean" refers to.
    pub means: SignalMeans,
    /// Plant samples of the shared stage (the reference means).
    pub shared_plant_samples: u64,
}

impl<'s> Context<'s> {
    /// Builds the plant and computes the reference means (noise-free identification record).
    pub fn new(scn: &'s Scenario) -> anyhow::Result<Self> {
        let setup = PlantSetup::new(scn)?;
        let means = records::reference_means(scn, &setup)?;
        Ok(Self {
            scn,
            shared_plant_samples: setup.simulated_samples(),
            setup,
            means,
        })
    }
}

/// Runs the whole scenario.
pub fn run(scn: &Scenario, progress: &dyn Progress) -> anyhow::Result<RunResults> {
    let started = Instant::now();
    let ctx = Context::new(scn)?;
    let shared_secs = started.elapsed().as_secs_f64();
    let plan = plan(scn);
    let all: Vec<usize> = (0..plan.len()).collect();
    let cells = run_cells(&ctx, &plan, &all, progress)?
        .into_iter()
        .map(|(_, cell)| cell)
        .collect();
    assemble(
        &ctx,
        cells,
        vec![StageTime {
            stage: "plant and signal means".to_owned(),
            secs: shared_secs,
            plant_samples: ctx.shared_plant_samples,
        }],
    )
}

/// Runs the cells of `plan` at the indices `selected` (in that order); progress bars are shown
/// for the main cell, a counter for the others.
pub fn run_cells(
    ctx: &Context<'_>,
    plan: &[Cell],
    selected: &[usize],
    progress: &dyn Progress,
) -> anyhow::Result<Vec<(usize, CellResult)>> {
    let n_other = selected
        .iter()
        .filter(|&&idx| plan.get(idx).is_some_and(|c| !c.main))
        .count();
    let ticker = progress.stage("regime study (noise scales)", n_other as u64);
    let mut out = Vec::with_capacity(selected.len());
    for &idx in selected {
        let cell = plan
            .get(idx)
            .with_context(|| format!("the plan has no cell {idx}"))?;
        let quiet = Silent;
        let cell_progress: &dyn Progress = if cell.main { progress } else { &quiet };
        out.push((idx, run_cell(ctx, cell, cell_progress)?));
        if !cell.main {
            ticker.tick();
        }
    }
    Ok(out)
}

/// The results of a run from its cells (in plan order).
pub fn assemble(
    ctx: &Context<'_>,
    cells: Vec<CellResult>,
    timings: Vec<StageTime>,
) -> anyhow::Result<RunResults> {
    let scn = ctx.scn;
    let main_cell = cells
        .iter()
        .position(|c| c.main)
        .context("the run has no main cell")?;
    let sigmas = ctx.setup.noise(&scn.noise, 1.0)?;
    let plant_samples = cells.iter().fold(ctx.shared_plant_samples, |sum, cell| {
        sum.saturating_add(cell.plant_samples)
    });
    Ok(RunResults {
        scenario: scn.name.clone(),
        signal_means: ctx.means.values.to_vec(),
        noise_sigmas_si: sigmas.sigma.to_vec(),
        signals: crate::signal::Signal::ALL
            .iter()
            .map(|s| s.name().to_owned())
            .collect(),
        regime_cells: regime_cells(scn, &plan(scn)),
        regime_grid: regime_grid(scn, &plan(scn)),
        main_cell,
        cells,
        timings,
        plant_samples,
    })
}

/// Wall times of named stages, and the plant samples each simulated (with a setup to count on).
#[derive(Debug, Default)]
pub(crate) struct Timings<'a>(pub(crate) Vec<StageTime>, Option<&'a PlantSetup>);

impl<'a> Timings<'a> {
    /// Timings that also count the plant samples `setup` simulates in each stage.
    pub(crate) fn counting(setup: &'a PlantSetup) -> Self {
        Self(Vec::new(), Some(setup))
    }

    /// Runs `f`, recording its wall time (and plant samples) under `stage`.
    pub(crate) fn time<T>(
        &mut self,
        stage: &str,
        f: impl FnOnce() -> anyhow::Result<T>,
    ) -> anyhow::Result<T> {
        let start = Instant::now();
        let before = self.1.map_or(0, PlantSetup::simulated_samples);
        let res = f();
        self.0.push(StageTime {
            stage: stage.to_owned(),
            secs: start.elapsed().as_secs_f64(),
            plant_samples: self
                .1
                .map_or(0, PlantSetup::simulated_samples)
                .saturating_sub(before),
        });
        res
    }
}

/// The loader's limit on the plant samples of a run, checked again once a cell's test records
/// have their length (the transient lengthened to the slowest observer's can make them much
/// longer than the file's): the samples simulated so far and the cell's bound
/// (`scenario::limits::cell_work`) must stay within `MAX_PLANT_SAMPLES`.
pub fn within_plant_budget(ctx: &Context<'_>, cell: &Cell, layout: &Layout) -> anyhow::Result<()> {
    use crate::scenario::limits::{MAX_PLANT_SAMPLES, cell_work, window_samples};
    let bound = cell_work(ctx.scn, cell, layout.n_samples)
        .iter()
        .fold(0_u128, |sum, (_, s)| sum.saturating_add(s.plant));
    let total = bound.saturating_add(u128::from(ctx.setup.simulated_samples()));
    if total > MAX_PLANT_SAMPLES {
        anyhow::bail!(
            "with the observers' transient the test records have {} samples (the file's {} \
             with its own transient), so the run would simulate up to {total} plant samples, above \
             the limit of {MAX_PLANT_SAMPLES}: lower the seeds, loads or search sizes of the \
             scenario, or records.test.pre_onset_secs and horizon_secs",
            layout.n_samples,
            window_samples(&ctx.scn.test)
        );
    }
    Ok(())
}

/// Runs the protocol of one cell.
pub fn run_cell(
    ctx: &Context<'_>,
    cell: &Cell,
    progress: &dyn Progress,
) -> anyhow::Result<CellResult> {
    let scn = ctx.scn;
    let simulated_before = ctx.setup.simulated_samples();
    let mut timings = Timings::counting(&ctx.setup);
    let label = format!(
        "noise x{}, process x{}",
        cell.noise_scale, cell.process_scale
    );
    let (ident, _ident_record, val_record) = timings
        .time("identification", || {
            model::identify(
                scn,
                &ctx.setup,
                records::Scales {
                    noise: cell.noise_scale,
                    process: cell.process_scale,
                },
            )
        })
        .with_context(|| format!("{label}: identification"))?;
    progress.note(&format!("{label}: model identified and observers designed"));
    let sigmas = ctx.setup.noise(&scn.noise, cell.noise_scale)?;
    let layout = layout(scn, &ident).with_context(|| format!("{label}: test record layout"))?;
    within_plant_budget(ctx, cell, &layout).with_context(|| format!("{label}: work"))?;
    let bench = timings
        .time("test and calibration trajectories", || {
            Bench::new(ctx, &ident, sigmas, layout, cell.process_scale)
        })
        .with_context(|| format!("{label}: trajectories"))?;
    let keep_seeds = if cell.main {
        isolation::model_file::kept_seeds(scn)
    } else {
        0
    };
    let (calibrated, kept) = timings
        .time("thresholds and false alarms", || {
            calibrate::calibrate_keeping(&bench, scn, progress, keep_seeds)
        })
        .with_context(|| format!("{label}: calibration"))?;
    let mut model = convert::model_file(
        &ident,
        &calibrated.thresholds,
        convert::ModelContext::of_run(scn, &layout),
    );
    let model_isolation_note = if cell.main {
        timings
            .time("models.json isolation", || {
                isolation::model_file::calibrate(&mut model, &ident, &kept, layout.t0_idx, scn)
            })
            .with_context(|| format!("{label}: the isolation of models.json"))?
    } else {
        None
    };
    drop(kept);
    let table1 = timings
        .time("table 1", || {
            table1::table1(&ident, &val_record, layout.t0_idx, scn.clustering.regions)
        })
        .with_context(|| format!("{label}: Table 1"))?;
    let table2 = timings
        .time("table 2", || {
            table2::table2(&bench, scn, &calibrated, progress)
        })
        .with_context(|| format!("{label}: Table 2"))?;
    let detection = if cell.main {
        let (study, stages) = detection::study(&bench, scn, &calibrated, progress)
            .with_context(|| format!("{label}: detection study"))?;
        timings.0.extend(stages);
        study
    } else {
        None
    };
    let fault_runs = if cell.main {
        timings
            .time("fault runs", || {
                runs::fault_runs(&bench, scn, &calibrated, progress)
            })
            .with_context(|| format!("{label}: explicit fault runs"))?
    } else {
        runs::FaultRuns::default()
    };
    let table2_recordings = if cell.main && scn.outputs.rrd_table2 {
        timings
            .time("table 2 recordings", || {
                table2_runs::table2_recordings(&bench, scn, &calibrated, table2.as_ref())
            })
            .with_context(|| format!("{label}: Table-2 recordings"))?
    } else {
        Vec::new()
    };
    let isolation = if cell.main {
        isolation::isolation(
            ctx,
            &bench,
            &calibrated,
            table2.as_ref(),
            &fault_runs.logged,
            progress,
            &mut timings,
        )
        .with_context(|| format!("{label}: isolation"))?
    } else {
        None
    };
    let igv = IgvFacts {
        positions_deg: bench.igv_positions_deg(),
        stop_deg: ctx.setup.plant.spec().igv_max_deg,
        min_stop_deg: ctx.setup.plant.spec().igv_min_deg,
        alpha_mean_deg: ctx.means.get(turbine::Signal::Alpha),
    };
    drop(bench);
    Ok(CellResult {
        noise_scale: cell.noise_scale,
        process_scale: cell.process_scale,
        main: cell.main,
        layout,
        model,
        model_isolation_note,
        identification: convert::identification(&ident),
        e_star: convert::e_star(&ident),
        direct: ident.direct.clone(),
        classical_poles: ident.classical_poles.clone(),
        table1,
        false_alarms: calibrated.false_alarms,
        table2,
        igv,
        faults: fault_runs.results,
        logged: fault_runs.logged,
        detection,
        table2_recordings,
        isolation,
        timings: timings.0,
        // Cells run one after the other: the setup's count since the cell began is its own.
        plant_samples: ctx
            .setup
            .simulated_samples()
            .saturating_sub(simulated_before),
    })
}

impl Layout {
    /// The run window of a fault with onset at `onset_idx`: inspected from T0, detected within the
    /// horizon after the onset.
    #[must_use]
    pub fn run_window(&self, onset_idx: usize) -> fdd::evaluate::RunWindow {
        fdd::evaluate::RunWindow {
            inspect_start_idx: self.t0_idx,
            onset_idx,
            horizon_samples: self.horizon_samples,
        }
    }
}

/// The layout of every test and calibration record of a cell. T0 is `records.test.transient_secs`,
/// and at least the transient rule of method.md §5 of every design: a design with a slow observer
/// mode gets a longer warm-up, while the inspected spans (pre-onset and horizon) keep their lengths.
pub fn layout(scn: &Scenario, ident: &Identified) -> anyhow::Result<Layout> {
    let t0_idx = scn
        .test
        .transient_samples()
        .max(model::observer_transient(&ident.designs)?);
    let pre_onset = (scn.test.pre_onset_secs / SAMPLE_SECS).round() as usize;
    let horizon_samples = (scn.test.horizon_secs / SAMPLE_SECS).round() as usize;
    let onset_idx = t0_idx + pre_onset;
    Ok(Layout {
        t0_idx,
        onset_idx,
        horizon_samples,
        n_samples: onset_idx + horizon_samples,
    })
}
