//! The measured-data commands: `gtfdd identify`, `gtfdd diagnose` and `gtfdd validate`. Each reads
//! and checks all of its inputs before it writes anything, and writes atomically.

use std::path::{Path, PathBuf};

use anyhow::Context as _;

use crate::measured::columns::{self, ColumnsConfig};
use crate::measured::diagnose::{self, DiagnoseOutputs};
use crate::measured::{self as data, Model, identify as ident, validate as val};
use crate::output::{Staging, stage_all, write_atomic};

/// `gtfdd identify`: identifies, designs and calibrates from the `data` records (and the
/// `holdout` records, when given) and writes the model file `out`. Returns the summary for the
/// terminal.
///
/// # Errors
/// On unreadable or bad inputs (file, row, column or key named) and on identification failures;
/// nothing is written then.
pub fn identify(
    data_files: &[PathBuf],
    holdout_files: &[PathBuf],
    columns_file: Option<&Path>,
    out: &Path,
) -> anyhow::Result<String> {
    if data_files.is_empty() {
        anyhow::bail!("identify needs at least one --data file");
    }
    let config = match columns_file {
        Some(path) => columns::load(path)?,
        None => ColumnsConfig::defaults()?,
    };
    let read = |files: &[PathBuf]| {
        files
            .iter()
            .map(|path| data::csv::read(path, &config.map).map_err(anyhow::Error::from))
            .collect::<anyhow::Result<Vec<_>>>()
    };
    let records = read(data_files)?;
    let holdout = read(holdout_files)?;
    let outcome = ident::identify(&config, &records, &holdout)?;
    let json = crate::report::format::json_bytes(&outcome.model)?;
    write_atomic(out, &json).with_context(|| format!("writing {}", out.display()))?;
    Ok(format!(
        "wrote {}: {}",
        out.display(),
        ident::summary(&outcome)
    ))
}

/// `gtfdd diagnose`: residuals, alarms, figures and a recording of `model` on the `data` record,
/// written into `out_dir`. Returns the one-line verdict.
///
/// # Errors
/// On unreadable or bad inputs; nothing is written then.
pub fn diagnose(
    model_file: &Path,
    data_file: &Path,
    columns_file: Option<&Path>,
    out_dir: &Path,
    outputs: DiagnoseOutputs,
) -> anyhow::Result<String> {
    let model = Model::load(model_file)?;
    let map = data::mapping_for(&model, columns_file)?;
    let record = data::csv::read(data_file, &map)?;
    let diagnosis = diagnose::diagnose(&model, record)?;
    let artifacts = diagnose::artifacts(
        &model,
        &model_file.display().to_string(),
        &diagnosis,
        outputs,
    )?;
    let mut staging = Staging::new(out_dir)?;
    if outputs.residuals {
        staging.write_with("residuals.csv", |out| {
            diagnose::write_residuals_csv(&model, &diagnosis, out)
        })?;
    }
    stage_all(&mut staging, &artifacts)?;
    // The optional files not written this time go, so that the directory holds one diagnosis.
    for stale in diagnose::optional_files() {
        staging.remove_on_commit(&stale);
    }
    staging.commit()?;
    Ok(diagnose::verdict_line(&model, &diagnosis))
}

/// `gtfdd validate`: the fits and whiteness of `model` on the `data` record, as a table; with
/// `json_out`, also as JSON (the form of `summary.json`'s `identification.validation`).
///
/// # Errors
/// On unreadable or bad inputs.
pub fn validate(
    model_file: &Path,
    data_file: &Path,
    columns_file: Option<&Path>,
    json_out: Option<&Path>,
) -> anyhow::Result<String> {
    let model = Model::load(model_file)?;
    let map = data::mapping_for(&model, columns_file)?;
    let record = data::csv::read(data_file, &map)?;
    let validation = val::validate_record(&model, &record, &map)?;
    if let Some(path) = json_out {
        write_atomic(path, &crate::report::format::json_bytes(&validation)?)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(val::table(&record.path, &validation))
}
