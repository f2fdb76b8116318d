//! `[[faults]]` and `[outputs]`: explicit fault runs (kind against signal, load among the test
//! loads, onset and end within the test window in whole samples, sizes of either sign) and what
//! the run writes.

use super::super::error::{Doc, Res, quoted};
use super::super::limits;
use super::super::types::{
    FaultRun, FaultSizes, OutputConfig, SAMPLE_SECS, SignalFaultKind, TestConfig, samples_in,
};
use crate::locate::KeyPath;
use crate::signal::{self, Signal};
use crate::spec::{FaultToml, OutputsToml};

/// Largest fault size, % (of the mean, per second, or of gain).
const MAX_SIZE_PCT: f64 = 1.0e4;

/// Every `[[faults]]` entry, at most [`limits::MAX_FAULTS`], names unique.
pub(super) fn faults(
    doc: &Doc<'_>,
    key: &KeyPath,
    toml: Vec<FaultToml>,
    test: &TestConfig,
) -> Res<Vec<FaultRun>> {
    doc.list_limit(key, toml.len(), limits::MAX_FAULTS, "[[faults]] entries")?;
    let mut faults: Vec<FaultRun> = Vec::with_capacity(toml.len());
    for (idx, entry) in toml.into_iter().enumerate() {
        let fault = fault(doc, &key.index(idx), entry, test)?;
        if faults.iter().any(|other| other.name == fault.name) {
            return Err(doc.err(
                &key.index(idx).key("name"),
                format!("fault name `{}` is used twice", fault.name),
            ));
        }
        faults.push(fault);
    }
    Ok(faults)
}

/// One `[[faults]]` entry.
fn fault(doc: &Doc<'_>, key: &KeyPath, toml: FaultToml, test: &TestConfig) -> Res<FaultRun> {
    doc.identifier(&key.key("name"), &toml.name)?;
    let kind = SignalFaultKind::from_name(&toml.kind).ok_or_else(|| {
        let names: Vec<String> = SignalFaultKind::ALL
            .iter()
            .map(|(_, n)| format!("`{n}`"))
            .collect();
        doc.err(
            &key.key("kind"),
            format!(
                "unknown fault kind {}, expected one of {}",
                quoted(&toml.kind),
                names.join(", ")
            ),
        )
    })?;
    let sig = fault_signal(doc, &key.key("signal"), kind, &toml.signal)?;
    let load_pct = match toml.load_pct {
        Some(load) => test_load(doc, &key.key("load_pct"), load, test)?,
        None => test.loads_pct.first().copied().unwrap_or(100.0),
    };
    let (onset_secs, end_secs) = timing(doc, key, &toml, test)?;
    Ok(FaultRun {
        size: sizes(doc, key, kind, &toml)?,
        name: toml.name,
        kind,
        signal: sig,
        load_pct,
        onset_secs,
        end_secs,
        log: toml.log.unwrap_or(false),
    })
}

/// The signal of a fault: an actuator for an actuator kind, a sensor for a sensor kind.
fn fault_signal(doc: &Doc<'_>, key: &KeyPath, kind: SignalFaultKind, name: &str) -> Res<Signal> {
    let sig = doc.signal(key, name)?;
    if kind.is_actuator() != signal::is_input(sig) {
        let expected = if kind.is_actuator() {
            "an actuator (alpha, m_f)"
        } else {
            "a sensor (p_ic, p_oc, p_ot, t_oc, t_ot, p_e)"
        };
        return Err(doc.err(
            key,
            format!(
                "a `{}` fault needs {expected}, got `{}`",
                kind.name(),
                sig.name()
            ),
        ));
    }
    Ok(sig)
}

/// A fault's load: one of the test loads.
fn test_load(doc: &Doc<'_>, key: &KeyPath, load: f64, test: &TestConfig) -> Res<f64> {
    let load = doc.range(key, load, 20.0, 100.0)?;
    if !test.loads_pct.iter().any(|&l| (l - load).abs() < 1e-9) {
        return Err(doc.err(
            key,
            format!(
                "load {load} % is not one of the test loads {:?} (records.test.loads_pct)",
                test.loads_pct
            ),
        ));
    }
    Ok(load)
}

/// Onset and end, s from the start of the inspected span (the end of the observer transient),
/// as the pipeline places them: the onset at a whole sample before the end of the window, the end
/// at least one sample after it.
fn timing(
    doc: &Doc<'_>,
    key: &KeyPath,
    toml: &FaultToml,
    test: &TestConfig,
) -> Res<(f64, Option<f64>)> {
    let inspected_samples = test.pre_onset_samples() + test.horizon_samples();
    let onset_key = key.key("onset_secs");
    let onset_secs = match toml.onset_secs {
        Some(onset) => doc.range(&onset_key, onset, 0.0, f64::INFINITY)?,
        None => test.pre_onset_secs,
    };
    let onset_samples = samples_in(onset_secs);
    if onset_samples >= inspected_samples {
        return Err(doc.err(
            &onset_key,
            format!(
                "onset {onset_secs} s is not before the end of the {} s inspected span \
                 (records.test.pre_onset_secs + horizon_secs)",
                inspected_samples as f64 * SAMPLE_SECS
            ),
        ));
    }
    let end_secs = match toml.end_secs {
        None => None,
        Some(end) => {
            let end = doc.finite(&key.key("end_secs"), end)?;
            if end <= onset_secs || samples_in(end.max(0.0)) <= onset_samples {
                return Err(doc.err(
                    &key.key("end_secs"),
                    format!(
                        "end {end} s is not after the onset {onset_secs} s (a fault lasts at least one {SAMPLE_SECS} s sample)"
                    ),
                ));
            }
            Some(end)
        }
    };
    Ok((onset_secs, end_secs))
}

/// Exactly one of `size_pct`, `size` and `sizes_pct`; sizes of either sign, non-zero for biases
/// and drifts (see [`SignalFaultKind::needs_nonzero_size`]).
fn sizes(doc: &Doc<'_>, key: &KeyPath, kind: SignalFaultKind, toml: &FaultToml) -> Res<FaultSizes> {
    let given = [
        toml.size_pct.is_some(),
        toml.size.is_some(),
        toml.sizes_pct.is_some(),
    ];
    if given.iter().filter(|&&set| set).count() != 1 {
        return Err(doc.err(key, "give exactly one of `size_pct`, `size` or `sizes_pct`"));
    }
    let nonzero = |size_key: &KeyPath, size: f64| -> Res<f64> {
        let size = doc.finite(size_key, size)?;
        if kind.needs_nonzero_size() && size == 0.0 {
            return Err(doc.err(
                size_key,
                format!(
                    "a `{}` fault needs a non-zero size (of either sign), got 0",
                    kind.name()
                ),
            ));
        }
        Ok(size)
    };
    let pct = |pct_key: &KeyPath, pct: f64| -> Res<f64> {
        let pct = nonzero(pct_key, pct)?;
        if pct.abs() > MAX_SIZE_PCT {
            return Err(doc.err(
                pct_key,
                format!("fault size {pct} % exceeds the limit of {MAX_SIZE_PCT} %"),
            ));
        }
        Ok(pct)
    };
    if let Some(size_pct) = toml.size_pct {
        return Ok(FaultSizes::Pct(vec![pct(&key.key("size_pct"), size_pct)?]));
    }
    if let Some(size) = toml.size {
        return Ok(FaultSizes::Absolute(nonzero(&key.key("size"), size)?));
    }
    let sweep = toml.sizes_pct.as_deref().unwrap_or_default();
    let sweep_key = key.key("sizes_pct");
    doc.list_length(
        &sweep_key,
        sweep.len(),
        limits::MAX_FAULTS,
        ("one size", "sizes"),
    )?;
    sweep
        .iter()
        .enumerate()
        .map(|(idx, &size)| pct(&sweep_key.index(idx), size))
        .collect::<Res<Vec<_>>>()
        .map(FaultSizes::Pct)
}

/// `[outputs]`; `figure_fault` names one of `faults`.
pub(super) fn outputs(
    doc: &Doc<'_>,
    key: &KeyPath,
    toml: Option<OutputsToml>,
    faults: &[FaultRun],
) -> Res<OutputConfig> {
    let toml = toml.unwrap_or_default();
    if let Some(name) = &toml.figure_fault
        && !faults.iter().any(|fault| &fault.name == name)
    {
        let names: Vec<String> = faults.iter().map(|f| format!("`{}`", f.name)).collect();
        return Err(doc.err(
            &key.key("figure_fault"),
            format!(
                "no [[faults]] entry is named {} (known: {})",
                quoted(name),
                if names.is_empty() {
                    "none".to_owned()
                } else {
                    names.join(", ")
                }
            ),
        ));
    }
    Ok(OutputConfig {
        rrd: toml.rrd.unwrap_or(true),
        rrd_table2: toml.rrd_table2.unwrap_or(false),
        decimation: doc.count(
            &key.key("decimation"),
            toml.decimation.unwrap_or(1),
            1,
            1_000_000,
            "samples",
        )?,
        figures: toml.figures.unwrap_or(true),
        figure_fault: toml.figure_fault,
    })
}
