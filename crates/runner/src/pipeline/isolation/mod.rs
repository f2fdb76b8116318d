//! Protocol step 8 (issue 14, the paper's open problem 1): fault isolation of the main cell,
//! scored the way engine-health benchmarks score diagnostics. For every design and scheme of
//! `[isolation]`: every fault class at every size multiple of its Table-2 MDF (per design and
//! load), at every test load over the test seeds, plus the fault-free test records.
//!
//! - [`setup`]: signatures, noise models, the calibrated `glr` and `signature` isolators per
//!   design and load, the signature matrices and isolability;
//! - [`runs`]: the sizes from Table 2, the residual of every run (superposition or explicit) and
//!   its decision (detector, then isolator);
//! - [`score`]: confusion matrices and their scores.

pub mod runs;
pub mod score;
pub mod setup;

use anyhow::Context as _;

use self::runs::{Plan, ResidualPath, Run, Sources};
use self::setup::Setup;
use super::bench::Bench;
use super::calibrate::Calibrated;
use super::{Context, Progress};
use crate::design::{Design, PerDesign};
use crate::results::{
    DesignIsolation, IsolationProtocol, IsolationResult, Layout, SchemeResult, Table2,
};
use crate::scenario::{IsolationConfig, Scenario};
use crate::signal::Signal;

/// The isolation study of a cell, when the scenario has `[isolation]` (and the cell Table 2).
///
/// # Errors
/// A plant, generator, calibration or isolation failure.
pub fn isolation(
    ctx: &Context<'_>,
    bench: &Bench<'_>,
    calibrated: &Calibrated,
    table2: Option<&Table2>,
    progress: &dyn Progress,
) -> anyhow::Result<Option<IsolationResult>> {
    let scn = ctx.scn;
    let (Some(iso), Some(table2)) = (&scn.isolation, table2) else {
        return Ok(None);
    };
    progress.note("isolation: calibrating the isolators");
    let setup = Setup::new(ctx, bench, scn, iso).context("isolation setup")?;
    let plan = runs::plan(table2, scn, iso);
    let sources = Sources::new(bench, &plan).context("isolation fault responses")?;
    let detectors = calibrated.detectors(scn)?;
    let layout = bench.layout();
    let path = if bench.is_open_loop() {
        ResidualPath::Superposition
    } else {
        ResidualPath::Explicit
    };
    let runs = runs::runs(
        &setup, &sources, &detectors, &plan, scn, &layout, path, progress,
    )?;
    Ok(Some(result(
        scn,
        iso,
        &layout,
        bench.is_open_loop(),
        setup,
        plan,
        &runs,
    )?))
}

/// The typed results of the runs.
fn result(
    scn: &Scenario,
    iso: &IsolationConfig,
    layout: &Layout,
    open_loop: bool,
    setup: Setup,
    mut plan: Plan,
    runs: &[Run],
) -> anyhow::Result<IsolationResult> {
    let n_loads = scn.test.loads_pct.len();
    let mut setup = setup;
    let designs = PerDesign::try_from_fn(|design: Design| -> anyhow::Result<DesignIsolation> {
        let schemes = iso
            .schemes
            .iter()
            .enumerate()
            .map(|(k, scheme)| -> anyhow::Result<SchemeResult> {
                Ok(SchemeResult {
                    scheme: scheme.name().to_owned(),
                    all_sizes: score::scores(runs, design, k, None, n_loads, layout.onset_idx)?,
                    by_size: iso
                        .size_multiples
                        .iter()
                        .enumerate()
                        .map(|(m, &multiple)| {
                            score::scores(
                                runs,
                                design,
                                k,
                                Some((m, multiple)),
                                n_loads,
                                layout.onset_idx,
                            )
                        })
                        .collect::<anyhow::Result<Vec<_>>>()?,
                })
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        Ok(DesignIsolation {
            sizes: std::mem::take(&mut plan[design]),
            signatures: std::mem::take(&mut setup.loads[design])
                .into_iter()
                .map(|l| l.summary)
                .collect(),
            firing: setup.firing[design].take(),
            schemes,
        })
    })?;
    Ok(IsolationResult {
        protocol: IsolationProtocol {
            schemes: iso.schemes.iter().map(|s| s.name().to_owned()).collect(),
            size_multiples: iso.size_multiples.clone(),
            loads_pct: scn.test.loads_pct.clone(),
            test_seeds: scn.test.seeds,
            calibration_seeds: iso.calibration_seeds,
            first_inspected_sample: layout.t0_idx,
            onset_sample: layout.onset_idx,
            horizon_samples: layout.horizon_samples,
            record_samples: layout.n_samples,
            window_samples: iso.window_samples(),
            max_onset_lag_samples: iso.max_onset_lag_samples(),
            confidence: iso.confidence,
            reference_pct: iso.reference_pct,
            threshold_rule: scn.thresholds.rule.name().to_owned(),
            margin_alpha: iso.glr.margin_alpha,
            margin_kappa: iso.glr.margin_kappa,
            min_samples: iso.glr.min_samples,
            settle_samples: iso.settle_samples(),
            persistence: iso.signature.persistence,
            zero_fraction: iso.signature.zero_fraction,
            strong_fraction: iso.signature.strong_fraction,
            open_loop,
        },
        classes: Signal::ALL
            .iter()
            .map(|s| s.name().to_owned())
            .chain(std::iter::once("no_fault".to_owned()))
            .collect(),
        decided: Signal::ALL
            .iter()
            .map(|s| s.name().to_owned())
            .chain(["no_fault".to_owned(), "unknown".to_owned()])
            .collect(),
        designs,
    })
}
