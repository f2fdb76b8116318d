//! Rules that join sections, checked on the whole [`Scenario`]: fdd's own validation of the
//! minimal detectable fault search and of the Monte Carlo quantile (called, not copied), the
//! recordings this build can write, and the work limits of [`limits`].

use fdd::evaluate::EvalError;

use super::super::error::{Doc, Res, grouped};
use super::super::limits::{self, Samples, Stage, Work};
use super::super::types::Scenario;
use super::records;
use crate::locate::KeyPath;

/// Every check between sections.
pub(super) fn check(doc: &Doc<'_>, scn: &Scenario) -> Res<()> {
    mdf_search(doc, scn)?;
    calibration_seeds(doc, scn)?;
    recordings(doc, scn)?;
    work(doc, scn)
}

/// The search settings fdd builds from `[mdf]` and the test seeds pass fdd's own validation
/// (`fdd::evaluate::scan_sizes`): at least 20 seeds (decision 8) and a valid scan.
fn mdf_search(doc: &Doc<'_>, scn: &Scenario) -> Res<()> {
    let Some(mdf) = &scn.mdf else {
        return Ok(());
    };
    let Err(err) = fdd::evaluate::scan_sizes(&mdf.search_config(scn.test.seeds)) else {
        return Ok(());
    };
    let root = KeyPath::root();
    let (key, message) = match err {
        EvalError::TooFewSeeds { found, minimum } => (
            root.key("records").key("test").key("seeds"),
            format!(
                "the minimal detectable fault search needs at least {minimum} seeds (decision 8), got {found}"
            ),
        ),
        EvalError::Parameter { name, value, valid } => {
            let key = match name {
                "min_size_pct" => "min_pct",
                "max_size_pct" => "max_pct",
                "n_scan_points" => "scan_points",
                "rel_tol" => "bisection_rel_tol",
                "required_fraction" => "detection_fraction",
                _ => name,
            };
            (
                root.key("mdf").key(key),
                format!("the search refuses {value}: it needs {valid}"),
            )
        }
        other => (root.key("mdf"), other.to_string()),
    };
    Err(doc.err(&key, message))
}

/// Enough calibration seeds for the Monte Carlo quantile at level `1 - P_fa / m`
/// (`fdd::evaluate::minimum_records`). Every run computes the thresholds of every rule (the
/// false-alarm table reports each), so this holds whatever `thresholds.rule` is.
fn calibration_seeds(doc: &Doc<'_>, scn: &Scenario) -> Res<()> {
    let key = KeyPath::root()
        .key("records")
        .key("calibration")
        .key("seeds");
    let p_fa = scn.thresholds.false_alarm_probability;
    let m = turbine::N_OUTPUTS;
    let needed = fdd::evaluate::minimum_records(p_fa, m)
        .map_err(|err| doc.err(&key, format!("thresholds.false_alarm_probability: {err}")))?;
    if scn.calibration.seeds < needed {
        return Err(doc.err(
            &key,
            format!(
                "the Monte Carlo quantile at level 1 - P_fa/m (P_fa = {p_fa}, m = {m}), which every run calibrates, \
                 needs at least {needed} calibration seeds, got {}",
                scn.calibration.seeds
            ),
        ));
    }
    Ok(())
}

/// Logged fault runs and the Table-2 recordings ask for recordings only a build with the `rrd`
/// feature writes; the Table-2 recordings show the minimal detectable faults of `[mdf]`.
fn recordings(doc: &Doc<'_>, scn: &Scenario) -> Res<()> {
    if scn.outputs.rrd_table2 {
        let key = KeyPath::root().key("outputs").key("rrd_table2");
        if scn.mdf.is_none() {
            return Err(doc.err(
                &key,
                "the Table-2 recordings need a [mdf] section (the minimal detectable faults they show)",
            ));
        }
        if !crate::recording::ENABLED {
            return Err(doc.err(
                &key,
                "this gtfdd was built without the `rrd` feature: set outputs.rrd_table2 = false or rebuild with default features",
            ));
        }
    }
    if scn.outputs.rrd && !crate::recording::ENABLED && scn.faults.iter().any(|f| f.log) {
        return Err(doc.err(
            &KeyPath::root().key("outputs").key("rrd"),
            "this gtfdd was built without the `rrd` feature: set outputs.rrd = false or rebuild with default features",
        ));
    }
    Ok(())
}

/// The plant and residual samples of [`Work::of`] within their limits; a rejection names the
/// stage that contributes most and the key of its factor furthest above its default.
fn work(doc: &Doc<'_>, scn: &Scenario) -> Res<()> {
    let work = Work::of(scn);
    within(
        doc,
        scn,
        &work,
        "simulate",
        "plant",
        limits::MAX_PLANT_SAMPLES,
        |s| s.plant,
    )?;
    within(
        doc,
        scn,
        &work,
        "compute",
        "residual",
        limits::MAX_RESIDUAL_SAMPLES,
        |s| s.residual,
    )
}

/// The `what` samples of `work` (`part` of each stage) are at most `limit`.
fn within(
    doc: &Doc<'_>,
    scn: &Scenario,
    work: &Work,
    verb: &str,
    what: &str,
    limit: u128,
    part: fn(&Samples) -> u128,
) -> Res<()> {
    let total = work
        .stages
        .iter()
        .fold(0, |sum: u128, (_, s)| sum.saturating_add(part(s)));
    if total <= limit {
        return Ok(());
    }
    let Some((stage, samples)) = work.stages.iter().max_by_key(|(_, s)| part(s)) else {
        return Ok(());
    };
    let scales = if stage.per_noise_scale() && work.n_noise_scales > 1 {
        format!(
            " over {} noise scales (regimes.noise_scales)",
            work.n_noise_scales
        )
    } else {
        String::new()
    };
    Err(doc.err(
        &largest_factor(*stage, scn, work),
        format!(
            "the run would {verb} about {} {what} samples ({}: {}{scales}), more than the limit of {}: \
             use fewer seeds, loads, sizes or scan points, or shorter records",
            grouped(total),
            stage.name(),
            grouped(part(samples)),
            grouped(limit),
        ),
    ))
}

/// The key of the factor of `stage` (see the formulas of [`limits`]) furthest above its default,
/// the first listed on a tie: the value the user most likely has to lower.
fn largest_factor(stage: Stage, scn: &Scenario, work: &Work) -> KeyPath {
    let root = KeyPath::root();
    let records = root.key("records");
    let test = records.key("test");
    let calibration = records.key("calibration");
    let window = (
        test.key(records::longest_test_span(&scn.test)),
        limits::window_samples(&scn.test) as f64,
        1300.0,
    );
    let loads = (test.key("loads_pct"), scn.test.loads_pct.len() as f64, 3.0);
    let seeds = (test.key("seeds"), scn.test.seeds as f64, 20.0);
    let scales = (
        root.key("regimes").key("noise_scales"),
        work.n_noise_scales as f64,
        1.0,
    );
    let identification = (
        records.key("identification"),
        scn.identification_record.n_samples() as f64,
        10_200.0,
    );
    let factors: Vec<(KeyPath, f64, f64)> = match stage {
        Stage::SignalMeans => vec![identification],
        Stage::Records => vec![
            identification,
            (
                records.key("validation"),
                scn.validation_record.n_samples() as f64,
                10_200.0,
            ),
            scales,
        ],
        Stage::Trajectories => vec![
            (
                calibration.key("excitation_realisations"),
                scn.calibration.excitation_realisations as f64,
                1.0,
            ),
            loads,
            window,
            scales,
        ],
        Stage::Calibration => vec![
            (
                calibration.key("seeds"),
                scn.calibration.seeds as f64,
                300.0,
            ),
            loads,
            window,
            scales,
        ],
        Stage::FalseAlarms => vec![
            (
                test.key("false_alarm_seeds"),
                scn.test.false_alarm_seeds as f64,
                300.0,
            ),
            loads,
            window,
            scales,
        ],
        Stage::Table2 => {
            let mdf = scn.mdf.as_ref();
            vec![
                (
                    root.key("mdf").key("scan_points"),
                    mdf.map_or(26.0, |m| m.scan_points as f64),
                    26.0,
                ),
                seeds,
                (
                    root.key("mdf").key("signals"),
                    mdf.map_or(8.0, |m| m.signals.len() as f64),
                    8.0,
                ),
                loads,
                window,
                scales,
            ]
        }
        Stage::Detection => {
            let det = root.key("detection");
            let study = scn.detection.as_ref();
            vec![
                (
                    det.key("far_hours"),
                    study.map_or(24.0, |s| s.far_hours),
                    24.0,
                ),
                (
                    det.key("detectors"),
                    study.map_or(6.0, |s| s.detectors.len() as f64),
                    6.0,
                ),
                (
                    det.key("shapes"),
                    study.map_or(3.0, |s| s.shapes.len() as f64),
                    3.0,
                ),
                seeds,
                loads,
                window,
            ]
        }
        Stage::FaultRuns => {
            let sizes: usize = scn.faults.iter().map(|f| f.size.len()).sum();
            vec![(root.key("faults"), sizes as f64, 2.0), seeds, window]
        }
        Stage::Isolation => {
            let iso = scn.isolation.as_ref();
            let isolation = root.key("isolation");
            vec![
                (
                    isolation.key("size_multiples"),
                    iso.map_or(3.0, |i| i.size_multiples.len() as f64),
                    3.0,
                ),
                seeds,
                (
                    isolation.key("calibration_seeds"),
                    iso.map_or(300.0, |i| i.calibration_seeds as f64),
                    300.0,
                ),
                loads,
                window,
            ]
        }
    };
    let mut best: Option<(KeyPath, f64)> = None;
    for (key, value, default) in factors {
        let ratio = value / default;
        if best.as_ref().is_none_or(|(_, top)| ratio > *top) {
            best = Some((key, ratio));
        }
    }
    best.map_or(root, |(key, _)| key)
}
