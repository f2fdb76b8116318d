//! `gtfdd validate` as a library function: the one-step and simulation fit of a model per output
//! and operating region, and the whiteness of its one-step errors, on a measured record, exactly
//! as a run validates its model (the record normalised with the model's statistics, its samples
//! labelled with the model's regions, fdd's `validate` with the standard settings).

use anyhow::Context as _;
use fdd::{IoData, ValidationConfig, validate};

use super::columns::ColumnMap;
use super::csv::CsvRecord;
use super::model::Model;
use crate::pipeline::convert;
use crate::pipeline::model::features;
use crate::results::OutputValidation;

/// The validation of `model` on `record` (read with `map`), in the form of `summary.json`'s
/// `identification.validation`.
///
/// # Errors
/// On data the model cannot take (shapes) or a numerical failure.
pub fn validate_record(
    model: &Model,
    record: &CsvRecord,
    map: &ColumnMap,
) -> anyhow::Result<Vec<OutputValidation>> {
    let raw = IoData::new(
        record.inputs.clone(),
        record.outputs.clone(),
        map.sample_secs,
        map.input_channels(),
        map.output_channels(),
    )?;
    let norm = model.designs.classical.normalisation();
    let data = norm
        .apply(&raw)
        .context("normalising the data with the model's statistics")?;
    let labels = model
        .regions
        .predict_labels(&features(&data))
        .context("assigning the samples to the model's regions")?;
    let report = validate(
        &model.polynomial,
        &data,
        Some(&labels),
        &ValidationConfig::standard(),
    )
    .context("validating the model")?;
    Ok(convert::validation(&report, &map.output_channels()))
}

/// The validation as a table for the terminal.
#[must_use]
pub fn table(path: &str, validation: &[OutputValidation]) -> String {
    use std::fmt::Write as _;
    let fit = |v: Option<f64>| v.map_or_else(|| "—".to_owned(), |v| format!("{v:.2}"));
    let mut text = format!(
        "{path}: fit of the model (%, one-step / simulation), per region, and whiteness of the one-step errors\n"
    );
    let _ = writeln!(
        text,
        "  {:<16} {:>9} {:>9}   {:<40} whiteness max |acf| (band, lags outside)",
        "output", "one-step", "sim", "regions (samples: one-step / sim)"
    );
    for v in validation {
        let regions: Vec<String> = v
            .regions
            .iter()
            .map(|r| {
                format!(
                    "{}: {} / {}",
                    r.samples,
                    fit(r.one_step_fit_pct),
                    fit(r.simulation_fit_pct)
                )
            })
            .collect();
        let _ = writeln!(
            text,
            "  {:<16} {:>9} {:>9}   {:<40} {:.3} ({:.3}, {})",
            v.signal,
            fit(v.one_step_fit_pct),
            fit(v.simulation_fit_pct),
            regions.join("; "),
            v.whiteness_max_abs_autocorrelation,
            v.whiteness_band,
            v.whiteness_lags_outside
        );
    }
    text
}
