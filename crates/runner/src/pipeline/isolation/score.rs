//! Scoring of the isolation runs the way engine-health benchmarks score diagnostics (ProDiMES,
//! Simon et al. 2008): the confusion matrix (true class x decided class, `unknown` a column of
//! its own), the correct classification rate of every class and overall with Wilson 95 %
//! intervals, Cohen's kappa, the isolation delay and the size-estimate error (median and 90th
//! percentile), from `fdd::stats`.
//!
//! Rules: a run without an alarm is decided `no_fault`; a run with one is decided as its scheme
//! names (a fault, or `unknown`). The delay of a run is its decision sample minus the onset; the
//! size error is `f̂ - f` in % of the signal mean. Both are taken over the correctly classified
//! faulty runs whose alarm came after the onset (a false alarm's decision says nothing of the
//! fault). Runs whose plant left its physical domain have no residual: they are counted as
//! `failed` and kept out of the matrix.

use fdd::stats::{Class, ConfusionMatrix, Decided, QuantileSummary, cohen_kappa};

use super::runs::Run;
use crate::design::Design;
use crate::results::{ClassScore, Quantiles, Rate, Scores};
use crate::scenario::SAMPLE_SECS;
use crate::signal::Signal;

/// Confidence level of the correct classification rates.
pub const RATE_CONFIDENCE: f64 = 0.95;

/// The decided class of a scheme in a run.
#[must_use]
pub fn decided(run: &Run, scheme_idx: usize) -> Option<Decided> {
    let outcome = run.outcome.as_ref()?;
    if outcome.alarm_idx.is_none() {
        return Some(Decided::NoFault);
    }
    let decision = outcome.decisions.get(scheme_idx)?.as_ref()?;
    Some(
        decision
            .hypothesis()
            .map_or(Decided::Unknown, Decided::Fault),
    )
}

/// Whether the run's alarm is a false alarm (before the onset; any alarm without a fault).
#[must_use]
pub fn false_alarm(run: &Run, onset_idx: usize) -> bool {
    let Some(alarm) = run.outcome.as_ref().and_then(|o| o.alarm_idx) else {
        return false;
    };
    run.class == Class::NoFault || alarm < onset_idx
}

/// Per true class: runs, false alarms, failures, delays and size errors.
#[derive(Debug, Clone, Default)]
struct ClassTally {
    false_alarms: u64,
    failed: u64,
    delays_secs: Vec<f64>,
    abs_errors: Vec<f64>,
    errors: Vec<f64>,
}

/// The scores of `design` under scheme `scheme_idx` over the faulty runs of size multiple
/// `multiple` (`(index, multiple)`; every size for `None`) and every fault-free run.
///
/// # Errors
/// A class index out of range (not for runs of [`super::runs::runs`]).
pub fn scores(
    runs: &[Run],
    design: Design,
    scheme_idx: usize,
    multiple: Option<(usize, f64)>,
    n_loads: usize,
    onset_idx: usize,
) -> anyhow::Result<Scores> {
    let n_faults = Signal::ALL.len();
    let mut matrix = ConfusionMatrix::new(n_faults);
    let mut per_load = vec![ConfusionMatrix::new(n_faults); n_loads];
    let mut tallies = vec![ClassTally::default(); n_faults + 1];
    let row = |class: Class| match class {
        Class::Fault(j) => j,
        Class::NoFault => n_faults,
    };
    let selected = runs.iter().filter(|run| {
        run.design == design
            && (run.class == Class::NoFault
                || multiple.is_none_or(|(k, _)| run.multiple_idx == Some(k)))
    });
    for run in selected {
        let Some(tally) = tallies.get_mut(row(run.class)) else {
            continue;
        };
        let Some(decided) = decided(run, scheme_idx) else {
            tally.failed += 1;
            continue;
        };
        matrix.add(run.class, decided)?;
        if let Some(load) = per_load.get_mut(run.load_idx) {
            load.add(run.class, decided)?;
        }
        let is_false_alarm = false_alarm(run, onset_idx);
        if is_false_alarm {
            tally.false_alarms += 1;
        }
        let correct =
            matches!((run.class, decided), (Class::Fault(j), Decided::Fault(k)) if j == k);
        if !correct || is_false_alarm {
            continue;
        }
        let decision = run
            .outcome
            .as_ref()
            .and_then(|o| o.decisions.get(scheme_idx))
            .and_then(Option::as_ref);
        if let Some(decision) = decision {
            if let Some(delay) = decision.isolation_delay(onset_idx) {
                tally.delays_secs.push(delay as f64 * SAMPLE_SECS);
            }
            let error = decision.size.value - run.size_pct;
            tally.errors.push(error);
            tally.abs_errors.push(error.abs());
        }
    }
    let classes = matrix
        .classes()
        .into_iter()
        .zip(&tallies)
        .map(|(class, tally)| ClassScore {
            class: match class {
                Class::Fault(j) => Signal::ALL.get(j).map_or("?", |s| s.name()).to_owned(),
                Class::NoFault => "no_fault".to_owned(),
            },
            runs: matrix.row_total(class),
            ccr: matrix.correct_rate(class, RATE_CONFIDENCE).ok().map(rate),
            false_alarms: tally.false_alarms,
            failed: tally.failed,
            delay_secs: quantiles(&tally.delays_secs),
            size_error_pct: quantiles(&tally.abs_errors),
            size_bias_pct: quantiles(&tally.errors).map(|q| q.median),
        })
        .collect();
    let all = |pick: fn(&ClassTally) -> &Vec<f64>| -> Vec<f64> {
        tallies
            .iter()
            .flat_map(|t| pick(t).iter().copied())
            .collect()
    };
    Ok(Scores {
        size_multiple: multiple.map(|(_, k)| k),
        confusion: counts(&matrix),
        classes,
        overall: matrix.overall_correct_rate(RATE_CONFIDENCE).ok().map(rate),
        faults: matrix.fault_correct_rate(RATE_CONFIDENCE).ok().map(rate),
        kappa: cohen_kappa(&matrix),
        delay_secs: quantiles(&all(|t| &t.delays_secs)),
        size_error_pct: quantiles(&all(|t| &t.abs_errors)),
        per_load: per_load.iter().map(counts).collect(),
    })
}

/// `[true][decided]` counts in the matrix's row and column order.
#[must_use]
pub fn counts(matrix: &ConfusionMatrix) -> Vec<Vec<u64>> {
    matrix
        .classes()
        .into_iter()
        .map(|class| {
            matrix
                .decisions()
                .into_iter()
                .map(|decided| matrix.count(class, decided))
                .collect()
        })
        .collect()
}

fn rate(p: fdd::stats::Proportion) -> Rate {
    Rate {
        successes: p.successes,
        trials: p.trials,
        estimate: p.estimate,
        lower: p.lower,
        upper: p.upper,
    }
}

fn quantiles(values: &[f64]) -> Option<Quantiles> {
    QuantileSummary::new(values).ok().map(|q| Quantiles {
        n: q.n,
        median: q.median,
        p90: q.p90,
    })
}
