//! The minimal detectable fault of every shape, detector, design and `[mdf]` signal: fdd's log
//! scan and bisection (decision 8) with the `[mdf]` settings, per test load, actuator faults in
//! both signs; the cell is the worst load's answer of the better sign, as in Table 2. Abrupt and
//! intermittent sizes are % of the mean, scanned over `[mdf]` `min_pct..max_pct`; drift rates are %
//! of the mean per minute, scanned over `drift_min_pct_per_min..drift_max_pct_per_min`. Actuator
//! searches stop at the effective cap of Table 2 (`faulty::Group::cap`, `pipeline::cap`: the
//! actuator's saturation and the bisected boundary of the plant's physical domain); a seed whose
//! run still leaves the physical domain counts as failed (undetected).

use std::collections::BTreeMap;
use std::collections::btree_map::Entry;

use anyhow::Context as _;
use fdd::evaluate::{AnyDetector, MdfConfig, Outcome, Superposed};
use rayon::prelude::*;

use super::super::Progress;
use super::super::bench::Bench;
use super::super::table2::{TestSeeds, answer, worst_over_loads};
use super::detectors::Detectors;
use super::faulty::Group;
use crate::design::{Design, PerDesign};
use crate::results::{LoadMdf, MdfAnswer, MdfCell, SearchCap, ShapeMdf, SignedSearch};
use crate::scenario::{DetectionStudy, FaultShape, MdfSearch, Scenario};
use crate::signal::{self, Signal};

/// The search settings of `shape`.
#[must_use]
pub fn config(
    scn: &Scenario,
    mdf: &MdfSearch,
    study: &DetectionStudy,
    shape: FaultShape,
) -> MdfConfig {
    let base = mdf.search_config(scn.test.seeds);
    match shape {
        FaultShape::Drift => MdfConfig {
            min_size_pct: study.drift_min_pct_per_min,
            max_size_pct: study.drift_max_pct_per_min,
            ..base
        },
        FaultShape::Abrupt | FaultShape::Intermittent => base,
    }
}

/// The searches of one shape for every detector, design and signal.
pub fn shape_mdf(
    bench: &Bench<'_>,
    seeds: &TestSeeds,
    (scn, mdf, study): (&Scenario, &MdfSearch, &DetectionStudy),
    detectors: &Detectors,
    shape: FaultShape,
    progress: &dyn Progress,
) -> anyhow::Result<ShapeMdf> {
    let config = config(scn, mdf, study, shape);
    let n_loads = scn.test.loads_pct.len();
    let n_det = detectors.choices.len();
    // (signal index, load index, sign): one group each, run one after the other so that only one
    // group's memoised trajectories are alive; its searches run in parallel.
    let groups: Vec<(usize, usize, i8)> = (0..mdf.signals.len())
        .flat_map(|s| {
            let signs: &[i8] = if signal::is_input(mdf.signals[s]) {
                &[1, -1]
            } else {
                &[1]
            };
            (0..n_loads).flat_map(move |l| signs.iter().map(move |&sign| (s, l, sign)))
        })
        .collect();
    let ticker = progress.stage(
        &format!("detection: {} faults (minimal detectable)", shape.name()),
        groups.len() as u64,
    );
    let tasks: Vec<(Design, usize)> = Design::ALL
        .iter()
        .flat_map(|&d| (0..n_det).map(move |k| (d, k)))
        .collect();
    // [group][task]
    let mut searches: Vec<Vec<SignedSearch>> = Vec::with_capacity(groups.len());
    for &(s, l, sign) in &groups {
        let sig = mdf.signals[s];
        let group = Group::new(bench, seeds, study, (shape, sig, l), f64::from(sign))?;
        let cap = group.cap(&config)?;
        let per_task = tasks
            .par_iter()
            .map(|&(d, k)| {
                search(&group, detectors, (d, k), (sign, &cap), &config).with_context(|| {
                    format!(
                        "minimal detectable {} fault of {} ({} detector, {} design, {} % load)",
                        shape.name(),
                        sig.name(),
                        detectors.choices[k].name(),
                        d.name(),
                        scn.test.loads_pct[l]
                    )
                })
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        searches.push(per_task);
        ticker.tick();
    }
    drop(ticker);
    let rows = (0..n_det)
        .map(|k| {
            PerDesign::from_fn(|d| {
                let task = tasks.iter().position(|t| *t == (d, k)).unwrap_or(0);
                mdf.signals
                    .iter()
                    .enumerate()
                    .map(|(s, &sig)| cell(scn, &groups, &searches, (s, sig), task))
                    .collect::<Vec<MdfCell>>()
            })
        })
        .collect();
    Ok(ShapeMdf {
        shape: shape.name().to_owned(),
        unit: shape.unit().to_owned(),
        rows,
    })
}

/// One search of the group for task `(design, detector index)`.
fn search(
    group: &Group<'_>,
    detectors: &Detectors,
    (design, k): (Design, usize),
    (sign, cap): (i8, &SearchCap),
    config: &MdfConfig,
) -> anyhow::Result<SignedSearch> {
    if cap.size_pct <= config.min_size_pct {
        // No size of the scan fits under the cap: nothing can be searched.
        return Ok(SignedSearch {
            sign,
            answer: MdfAnswer::NotDetected,
            cap: cap.clone(),
            runs: 0,
        });
    }
    let config = MdfConfig {
        max_size_pct: cap.size_pct,
        ..*config
    };
    let detector = detectors.per_design[design]
        .get(k)
        .context("missing detector")?;
    // The fast path per seed (sensor faults), built on first use.
    let mut fast: BTreeMap<usize, Option<Superposed<'_, AnyDetector>>> = BTreeMap::new();
    let report = fdd::minimal_detectable_fault(&config, |size, seed| -> anyhow::Result<Outcome> {
        let sp = match fast.entry(seed) {
            Entry::Occupied(e) => e.into_mut(),
            Entry::Vacant(e) => e.insert(group.superposed(design, detector, seed)?),
        };
        match sp {
            Some(sp) => Ok(sp.verdict(group.scale(size))?),
            None => group.verdict(design, detector, size, seed),
        }
    })?;
    Ok(SignedSearch {
        sign,
        answer: answer(&report, f64::from(sign)),
        cap: cap.clone(),
        runs: report.n_runs,
    })
}

/// The cell of signal `s` for one task: the worst load of the better sign.
fn cell(
    scn: &Scenario,
    groups: &[(usize, usize, i8)],
    searches: &[Vec<SignedSearch>],
    (s, sig): (usize, Signal),
    task: usize,
) -> MdfCell {
    let per_load = (0..scn.test.loads_pct.len())
        .filter_map(|l| {
            let find = |sign: i8| {
                groups
                    .iter()
                    .position(|g| *g == (s, l, sign))
                    .and_then(|g| searches.get(g))
                    .and_then(|per_task| per_task.get(task))
                    .cloned()
            };
            Some(LoadMdf {
                load_pct: scn.test.loads_pct[l],
                positive: find(1)?,
                negative: if signal::is_input(sig) {
                    find(-1)
                } else {
                    None
                },
            })
        })
        .collect();
    worst_over_loads(per_load)
}
