//! Protocol step 8 (issue 14, the paper's open problem 1): fault isolation of the main cell,
//! scored the way engine-health benchmarks score diagnostics. For every design and scheme of
//! `[isolation]`: every fault class at every size multiple of its Table-2 MDF (per design and
//! load), at every test load over the test seeds, plus the fault-free test records.
//!
//! - [`glr`]: the `glr` calibration of one design on fault-free residuals (also the measured-data
//!   mode's);
//! - [`model_file`]: the `glr` isolator of the run's `models.json`, calibrated as from measured
//!   data on the run's fault-free calibration records;
//! - [`setup`]: signatures, noise models, the calibrated `glr` and `signature` isolators per
//!   design and load, the signature matrices and isolability;
//! - [`runs`]: the sizes from Table 2, the residual of every run (superposition or explicit) and
//!   its decision (detector, then isolator);
//! - [`score`]: confusion matrices and their scores.

pub mod glr;
pub mod model_file;
pub mod runs;
pub mod score;
pub mod setup;

use anyhow::Context as _;

use self::runs::{Plan, ResidualPath, Run, Sources};
use self::setup::Setup;
use super::bench::Bench;
use super::calibrate::Calibrated;
use super::{Context, Progress, Timings};
use crate::design::{Design, PerDesign};
use crate::results::{
    DesignIsolation, IsolationProtocol, IsolationResult, Layout, LoggedIsolation, LoggedRunData,
    RunIsolation, SchemeResult, Table2,
};
use crate::scenario::{IsolationConfig, Scenario};
use crate::signal::Signal;
use fdd::evaluate::Detector;
use fdd::isolate::Decision;
use nalgebra::DMatrix;

/// The isolation study of a cell, when the scenario has `[isolation]` (and the cell Table 2),
/// its three stages timed in `timings` (`isolation: isolators`, `isolation: fault responses`,
/// `isolation: runs`).
///
/// # Errors
/// A plant, generator, calibration or isolation failure.
pub(crate) fn isolation(
    ctx: &Context<'_>,
    bench: &Bench<'_>,
    calibrated: &Calibrated,
    table2: Option<&Table2>,
    logged: &[LoggedRunData],
    progress: &dyn Progress,
    timings: &mut Timings,
) -> anyhow::Result<Option<IsolationResult>> {
    let scn = ctx.scn;
    let (Some(iso), Some(table2)) = (&scn.isolation, table2) else {
        return Ok(None);
    };
    progress.note("isolation: calibrating the isolators");
    let setup = timings.time("isolation: isolators", || {
        Setup::new(ctx, bench, scn, iso).context("isolation setup")
    })?;
    let plan = runs::plan(table2, scn, iso);
    let sources = timings.time("isolation: fault responses", || {
        Sources::new(bench, &plan).context("isolation fault responses")
    })?;
    let detectors = calibrated.detectors(scn)?;
    let layout = bench.layout();
    let path = if bench.is_open_loop() {
        ResidualPath::Superposition
    } else {
        ResidualPath::Explicit
    };
    let runs = timings.time("isolation: runs", || {
        runs::runs(
            &setup, &sources, &detectors, &plan, scn, &layout, path, progress,
        )
    })?;
    let logged = logged_decisions(scn, &setup, &detectors, &layout, logged)?;
    let mut result = result(scn, iso, &layout, bench.is_open_loop(), setup, plan, &runs)?;
    result.logged = logged;
    Ok(Some(result))
}

/// The decisions of every design and scheme on the logged `[[faults]]` runs (their first seed),
/// with the isolators of the run's load (for the Rerun recordings).
fn logged_decisions(
    scn: &Scenario,
    setup: &Setup,
    detectors: &PerDesign<Detector>,
    layout: &Layout,
    logged: &[LoggedRunData],
) -> anyhow::Result<Vec<LoggedIsolation>> {
    logged
        .iter()
        .map(|run| {
            let load_idx = scn
                .test
                .loads_pct
                .iter()
                .position(|&l| l == run.load_pct)
                .with_context(|| format!("logged run `{}`: not a test load", run.id))?;
            let decisions = PerDesign::try_from_fn(|design| -> anyhow::Result<_> {
                let isolators = &setup
                    .at(design, load_idx)
                    .context("missing isolators")?
                    .isolators;
                let columns = &run.residuals[design];
                let n = columns.first().map_or(0, Vec::len);
                let residual = DMatrix::from_fn(n, columns.len(), |i, k| {
                    columns
                        .get(k)
                        .and_then(|c| c.get(i))
                        .copied()
                        .unwrap_or(f64::NAN)
                });
                let decision = runs::decide(
                    &detectors[design],
                    isolators,
                    &residual,
                    layout,
                    run.onset_idx,
                )
                .with_context(|| format!("logged run `{}`", run.id))?;
                Ok(scn
                    .isolation
                    .iter()
                    .flat_map(|iso| iso.schemes.iter())
                    .zip(&decision.decisions)
                    .map(|(scheme, d)| run_isolation(scheme.name(), decision.alarm_idx, d.as_ref()))
                    .collect())
            })?;
            Ok(LoggedIsolation {
                id: run.id.clone(),
                decisions,
            })
        })
        .collect()
}

/// One scheme's decision as the results store it.
fn run_isolation(
    scheme: &str,
    alarm_idx: Option<usize>,
    decision: Option<&Decision>,
) -> RunIsolation {
    let name = |j: usize| Signal::ALL.get(j).map(|s| s.name().to_owned());
    let decided = match (alarm_idx, decision) {
        (None, _) => "no_fault".to_owned(),
        (Some(_), Some(d)) => d
            .hypothesis()
            .and_then(name)
            .unwrap_or_else(|| "unknown".to_owned()),
        (Some(_), None) => "unknown".to_owned(),
    };
    RunIsolation {
        scheme: scheme.to_owned(),
        alarm_idx,
        decided_idx: decision.map(|d| d.decided_idx),
        decided,
        best: decision.and_then(|d| name(d.best.hypothesis_idx)),
        runner_up: decision
            .and_then(|d| d.runner_up)
            .and_then(|c| name(c.hypothesis_idx)),
        size_pct: decision.map(|d| d.size.value),
        size_lower_pct: decision.map(|d| d.size.lower),
        size_upper_pct: decision.map(|d| d.size.upper),
    }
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
        logged: Vec::new(),
    })
}
