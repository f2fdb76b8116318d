//! `[records.identification]`, `[records.validation]`, `[records.calibration]` and
//! `[records.test]`: load staircases (checked by the plant's own `turbine::LoadProgramme`), seed
//! counts, and record lengths, a too-long record naming the key that makes it long.

use super::super::error::{Doc, Res, grouped};
use super::super::limits;
use super::super::types::{CalibrationConfig, LoadStaircase, SAMPLE_SECS, TestConfig};
use crate::locate::KeyPath;
use crate::spec::{CalibrationToml, StaircaseRecordToml, TestToml};

/// Fewest samples of an identification or validation record.
const MIN_STAIRCASE_SAMPLES: usize = 100;

/// A load staircase record.
pub(super) fn staircase(
    doc: &Doc<'_>,
    key: &KeyPath,
    toml: StaircaseRecordToml,
) -> Res<LoadStaircase> {
    let loads_pct = doc.loads(&key.key("loads_pct"), &toml.loads_pct, false)?;
    let dwell_secs = doc.above(&key.key("dwell_secs"), toml.dwell_secs, 0.0, f64::INFINITY)?;
    let ramp_secs = doc.range(
        &key.key("ramp_secs"),
        toml.ramp_secs.unwrap_or(60.0),
        0.0,
        f64::INFINITY,
    )?;
    let staircase = LoadStaircase {
        loads_pct,
        dwell_secs,
        ramp_secs,
    };
    let n_loads = staircase.loads_pct.len();
    let dwells_secs = n_loads as f64 * dwell_secs;
    let ramps_secs = n_loads.saturating_sub(1) as f64 * ramp_secs;
    let longest = if ramps_secs > dwells_secs {
        "ramp_secs"
    } else {
        "dwell_secs"
    };
    doc.record_length(
        &key.key(longest),
        staircase.duration_secs() / SAMPLE_SECS,
        &format!(
            " (dwells {n_loads} x {dwell_secs} s, ramps {} x {ramp_secs} s)",
            n_loads.saturating_sub(1)
        ),
    )?;
    if staircase.n_samples() < MIN_STAIRCASE_SAMPLES {
        return Err(doc.err(
            &key.key("dwell_secs"),
            format!(
                "the record has {} samples, fewer than the minimum of {MIN_STAIRCASE_SAMPLES}",
                staircase.n_samples()
            ),
        ));
    }
    let loads_pu: Vec<f64> = staircase.loads_pct.iter().map(|pct| pct / 100.0).collect();
    turbine::LoadProgramme::staircase(&loads_pu, dwell_secs, ramp_secs)
        .map_err(|err| doc.err(key, format!("the plant refuses this staircase: {err}")))?;
    Ok(staircase)
}

/// `[records.calibration]`.
pub(super) fn calibration(
    doc: &Doc<'_>,
    key: &KeyPath,
    toml: Option<CalibrationToml>,
) -> Res<CalibrationConfig> {
    let toml = toml.unwrap_or_default();
    let seeds = doc.count(
        &key.key("seeds"),
        toml.seeds.unwrap_or(300),
        1,
        limits::MAX_SEEDS,
        "seeds",
    )?;
    let excitation_realisations = doc.count(
        &key.key("excitation_realisations"),
        // Default: every calibration seed its own trajectory (independent Monte Carlo samples
        // of the input-driven model error as well as of the noise), up to the limit.
        toml.excitation_realisations
            .unwrap_or_else(|| (seeds as u64).min(limits::MAX_REALISATIONS)),
        1,
        limits::MAX_REALISATIONS,
        "realisations",
    )?;
    if excitation_realisations > seeds {
        return Err(doc.err(
            &key.key("excitation_realisations"),
            format!(
                "{excitation_realisations} realisations need at least as many seeds, got {seeds}"
            ),
        ));
    }
    Ok(CalibrationConfig {
        seeds,
        excitation_realisations,
    })
}

/// `[records.test]`.
pub(super) fn test(doc: &Doc<'_>, key: &KeyPath, toml: Option<TestToml>) -> Res<TestConfig> {
    let toml = toml.unwrap_or_default();
    let loads_pct = match toml.loads_pct {
        Some(loads) => doc.loads(&key.key("loads_pct"), &loads, true)?,
        None => vec![100.0, 75.0, 50.0],
    };
    let seeds = |name: &str, value: Option<u64>, default: u64| {
        doc.count(
            &key.key(name),
            value.unwrap_or(default),
            1,
            limits::MAX_SEEDS,
            "seeds",
        )
    };
    let test = TestConfig {
        loads_pct,
        transient_secs: doc.range(
            &key.key("transient_secs"),
            toml.transient_secs.unwrap_or(10.0),
            0.0,
            1.0e6,
        )?,
        pre_onset_secs: doc.span_secs(
            &key.key("pre_onset_secs"),
            toml.pre_onset_secs.unwrap_or(60.0),
            1.0e6,
        )?,
        horizon_secs: doc.span_secs(
            &key.key("horizon_secs"),
            toml.horizon_secs.unwrap_or(60.0),
            1.0e6,
        )?,
        seeds: seeds("seeds", toml.seeds, 20)?,
        false_alarm_seeds: seeds("false_alarm_seeds", toml.false_alarm_seeds, 300)?,
    };
    test_length(doc, key, &test)?;
    Ok(test)
}

/// The test (and calibration) window fits [`limits::MAX_RECORD_SAMPLES`]; a long one names the
/// longest of its three spans.
fn test_length(doc: &Doc<'_>, key: &KeyPath, test: &TestConfig) -> Res<()> {
    let transient = test
        .transient_samples()
        .max(limits::TRANSIENT_FLOOR_SAMPLES);
    let parts = format!(
        " (transient {} + pre-onset {} + horizon {})",
        grouped(transient as u128),
        grouped(test.pre_onset_samples() as u128),
        grouped(test.horizon_samples() as u128)
    );
    doc.record_length(
        &key.key(longest_test_span(test)),
        limits::window_samples(test) as f64,
        &parts,
    )
}

/// The key of the longest of the transient, pre-onset and horizon spans of the test window.
pub(super) fn longest_test_span(test: &TestConfig) -> &'static str {
    let transient = test
        .transient_samples()
        .max(limits::TRANSIENT_FLOOR_SAMPLES);
    [
        ("horizon_secs", test.horizon_samples()),
        ("pre_onset_secs", test.pre_onset_samples()),
        ("transient_secs", transient),
    ]
    .into_iter()
    .fold(("horizon_secs", 0), |best, span| {
        if span.1 > best.1 { span } else { best }
    })
    .0
}
