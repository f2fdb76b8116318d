//! `gtfdd identify` as a library function: measured fault-free records in, a model file out.
//!
//! The records are split into identification data and held-out data (`--holdout` files, or the
//! last `calibration.holdout_fraction` of every `--data` record); the identification data of
//! several files are joined in the order given (the `n` samples after each seam mix two records,
//! a bias of order `n / N` on the fit: prefer few long records). Steps 2-3 of the protocol run
//! through the pipeline's own [`identify_data`] (clustering, common Q, P and regional D_i,
//! validation on the held-out data, realisation, E*, the designs); the thresholds are calibrated
//! on the held-out residuals ([`super::calibrate`]), and so is the `glr` isolator
//! ([`super::isolation`]).

use anyhow::Context as _;
use fdd::IoData;
use nalgebra::DMatrix;

use super::calibrate::{self, DataThresholds};
use super::columns::{ColumnMap, ColumnsConfig};
use super::csv::CsvRecord;
use super::isolation;
use crate::pipeline::convert::{self, ModelContext};
use crate::pipeline::model::{Identified, identify_data, observer_transient};
use crate::results::{DataSource, DetectionSettings, ModelFile};

/// The model file's `scenario` for a model identified from measured data.
pub const MEASURED_SOURCE: &str = "measured";

/// The outcome of `gtfdd identify`.
#[derive(Debug, Clone)]
pub struct IdentifyOutcome {
    /// The identified model and designs.
    pub identified: Identified,
    /// The calibrated thresholds.
    pub thresholds: DataThresholds,
    /// The model file.
    pub model: ModelFile,
    /// Identification samples.
    pub n_identification: usize,
    /// Held-out samples.
    pub n_held_out: usize,
    /// Why the model has no isolation (`None` when it has).
    pub isolation_note: Option<String>,
}

/// Joins records (same mapping) into one data set.
///
/// # Errors
/// When the records are empty or the data are not finite (never after [`super::csv::read`]).
pub fn join(records: &[&CsvRecord], map: &ColumnMap) -> anyhow::Result<IoData> {
    let n: usize = records.iter().map(|r| r.n_samples()).sum();
    let stack = |pick: fn(&CsvRecord) -> &DMatrix<f64>, width: usize| {
        let mut out = DMatrix::zeros(n, width);
        let mut row = 0;
        for record in records {
            let part = pick(record);
            out.rows_mut(row, part.nrows()).copy_from(part);
            row += part.nrows();
        }
        out
    };
    Ok(IoData::new(
        stack(|r| &r.inputs, map.n_inputs()),
        stack(|r| &r.outputs, map.n_outputs()),
        map.sample_secs,
        map.input_channels(),
        map.output_channels(),
    )?)
}

/// The identification and held-out parts: `holdout` records when given, otherwise the head and
/// tail of every `data` record (the tail holds `holdout_fraction` of it).
fn split(
    data: &[CsvRecord],
    holdout: &[CsvRecord],
    fraction: f64,
) -> (Vec<CsvRecord>, Vec<CsvRecord>) {
    if !holdout.is_empty() {
        return (data.to_vec(), holdout.to_vec());
    }
    data.iter()
        .map(|record| {
            let n = record.n_samples();
            let head = ((1.0 - fraction) * n as f64).round() as usize;
            let head = head.clamp(1.min(n), n);
            (record.slice(0..head), record.slice(head..n))
        })
        .unzip()
}

/// Refuses identification data that cannot identify the model: too few samples for the order
/// and the ARX lags, or a constant channel (an input that does not excite the plant).
fn check_identification_data(
    records: &[CsvRecord],
    data: &IoData,
    map: &ColumnMap,
    config: &ColumnsConfig,
) -> anyhow::Result<()> {
    let files = records
        .iter()
        .map(|r| r.path.as_str())
        .collect::<Vec<_>>()
        .join(", ");
    let n = data.n_samples();
    let lags = config.model.identification.arx_lags;
    let order = config.model.identification.order;
    let needed = lags * (1 + map.n_inputs()) + lags + 1;
    if n < needed.max(2 * order + 2) {
        anyhow::bail!(
            "{files}: the identification data have {n} samples, too few for a model of order {order}: \
             the ARX initialiser (identification.arx_lags = {lags}) fits {} coefficients per output \
             from the samples after its lags, which needs at least {needed} samples",
            lags * (1 + map.n_inputs())
        );
    }
    for (kind, matrix, channels) in [
        ("input", data.inputs(), &map.inputs),
        ("output", data.outputs(), &map.outputs),
    ] {
        for (col, channel) in matrix.column_iter().zip(channels.iter()) {
            let mean = col.mean();
            let spread = col.iter().fold(0.0_f64, |acc, v| acc.max((v - mean).abs()));
            if spread <= 1e-12 * mean.abs() || spread == 0.0 {
                anyhow::bail!(
                    "{files}: {kind} `{}` (column `{}`) is constant ({mean} {}) over the identification data: \
                     a constant {kind} does not excite the plant, so the model cannot be identified from it",
                    channel.name,
                    channel.column,
                    channel.unit
                );
            }
        }
    }
    Ok(())
}

/// Identifies, designs and calibrates from measured records (see the module docs).
///
/// # Errors
/// On records too short or constant, on any failure of identification or design (naming the
/// signal), and when the held-out data cannot calibrate the thresholds.
pub fn identify(
    config: &ColumnsConfig,
    data: &[CsvRecord],
    holdout: &[CsvRecord],
) -> anyhow::Result<IdentifyOutcome> {
    let map = &config.map;
    let (ident_parts, held_parts) = split(data, holdout, config.calibration.holdout_fraction);
    let ident_refs: Vec<&CsvRecord> = ident_parts.iter().collect();
    let ident_data = join(&ident_refs, map).context("identification data")?;
    check_identification_data(&ident_parts, &ident_data, map, config)?;
    let held: Vec<&CsvRecord> = held_parts.iter().filter(|r| r.n_samples() > 1).collect();
    if held.is_empty() {
        anyhow::bail!(
            "no held-out data: give --holdout files or a calibration.holdout_fraction that leaves samples"
        );
    }
    let held_data = join(&held, map).context("held-out data")?;
    let identified = identify_data(&config.model, &ident_data, &held_data, None)?;
    let t0 = observer_transient(&identified.designs)?;
    let residuals = crate::design::PerDesign::try_from_fn(|design| {
        held.iter()
            .map(|record| {
                identified
                    .design(design)
                    .run_raw(&record.inputs, &record.outputs)
                    .with_context(|| format!("{}: residuals of the held-out data", record.path))
            })
            .collect::<anyhow::Result<Vec<_>>>()
    })?;
    let thresholds = calibrate::calibrate(
        &residuals,
        t0,
        &config.thresholds,
        &config.calibration,
        config.seed,
    )
    .context("calibrating the thresholds on the held-out data")?;
    let source = |records: &[CsvRecord], role: &str| -> Vec<DataSource> {
        records
            .iter()
            .map(|r| DataSource {
                file: r.path.clone(),
                role: role.to_owned(),
                rows: r.n_samples(),
                interpolated_samples: r.interpolated_samples,
            })
            .collect()
    };
    let mut sources = source(data, "identification");
    if !holdout.is_empty() {
        sources.extend(source(holdout, "held_out"));
    }
    let context = ModelContext {
        source: MEASURED_SOURCE.to_owned(),
        sample_secs: map.sample_secs,
        columns: convert::column_names(map),
        detection: DetectionSettings {
            rule: config.thresholds.rule.name().to_owned(),
            consecutive_samples: config.thresholds.consecutive_samples,
            transient_samples: t0,
            window_samples: config.calibration.window_samples,
        },
        calibration: thresholds.info.clone(),
        data: sources,
    };
    let mut model = convert::model_file(&identified, &thresholds.thresholds, context);
    let isolation_note = match &config.isolation {
        None => Some("not calibrated ([isolation] enabled = false)".to_owned()),
        Some(settings) => isolation::calibrate_model(
            &mut model,
            &identified,
            &residuals,
            t0,
            settings,
            &isolation::HELD_OUT,
        )
        .context("calibrating the isolation on the held-out data")?
        .map(|message| match &settings.required_by {
            Some(columns) => Err(anyhow::anyhow!("{columns}: {message}")),
            None => Ok(format!(
                "not calibrated: {}",
                message.trim_start_matches("isolation: ")
            )),
        })
        .transpose()?,
    };
    Ok(IdentifyOutcome {
        n_identification: ident_data.n_samples(),
        n_held_out: held_data.n_samples(),
        isolation_note,
        identified,
        thresholds,
        model,
    })
}

/// A few lines for the terminal: the data, the fit per output and the thresholds.
#[must_use]
pub fn summary(outcome: &IdentifyOutcome) -> String {
    use std::fmt::Write as _;
    let model = &outcome.model;
    let mut text = format!(
        "identified a model of order {} with {} inputs, {} outputs and {} regions from {} samples; \
         {} held-out samples",
        model.polynomial.q.len(),
        model.inputs.len(),
        model.outputs.len(),
        model.polynomial.d.len(),
        outcome.n_identification,
        outcome.n_held_out
    );
    let interpolated: usize = model.data.iter().map(|d| d.interpolated_samples).sum();
    if interpolated > 0 {
        let _ = write!(
            text,
            "\n  {interpolated} missing samples filled by linear interpolation"
        );
    }
    let _ = write!(
        text,
        "\n  fit on the held-out data (one-step / simulation, %):"
    );
    for (v, channel) in outcome
        .identified
        .validation
        .outputs
        .iter()
        .zip(&outcome.identified.outputs)
    {
        let _ = write!(
            text,
            "\n    {:<16} {:>8.2} / {:>8.2}",
            channel.name,
            v.one_step_fit_pct.unwrap_or(f64::NAN),
            v.simulation_fit_pct.unwrap_or(f64::NAN)
        );
    }
    let info = &model.calibration;
    let _ = write!(
        text,
        "\n  thresholds ({}) from {} {} of {} samples after a transient of {} samples, P_fa = {}",
        model.detection.rule,
        info.records,
        if info.method == "held_out" {
            "held-out windows"
        } else {
            "bootstrap replicates"
        },
        info.window_samples,
        model.detection.transient_samples,
        info.false_alarm_probability
    );
    match &model.isolation {
        Some(iso) => {
            let _ = write!(
                text,
                "\n  isolation ({}, {} hypotheses: a bias on each input and output) from {} held-out windows \
                 of {} + {} samples, margins {}",
                iso.scheme,
                iso.hypotheses.len(),
                iso.calibration_windows,
                iso.max_onset_lag_samples,
                iso.window_samples,
                iso.designs
                    .iter()
                    .map(|(design, d)| format!("{} {:.3}", design.name(), d.margin))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        None => {
            let _ = write!(
                text,
                "\n  isolation: {}",
                outcome
                    .isolation_note
                    .as_deref()
                    .unwrap_or("not calibrated")
            );
        }
    }
    text
}
