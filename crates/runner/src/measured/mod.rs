//! Measured-data mode (the paper's open problem 2): the whole `fdd` chain on a user's own CSV
//! records of any process with `r >= 1` inputs and `m >= 1` outputs, without a simulator.
//!
//! - [`columns`]: COLUMNS.toml, the mapping of CSV columns to channels with units, the sample
//!   time, the time column, the interpolation policy and the settings of `gtfdd identify`.
//! - [`csv`]: reading records, with every bad-data check (file, row, column).
//! - [`identify`]: identification, designs, [`calibrate`]d thresholds and the [`isolation`]
//!   scheme from fault-free data, through the pipeline's own code path; the result is a
//!   [`crate::results::ModelFile`].
//! - [`model`]: a model file checked and rebuilt for use.
//! - [`diagnose`] and [`validate`]: residuals, alarms and fits of a model on new records.

pub mod calibrate;
pub mod columns;
pub mod csv;
pub mod diagnose;
pub mod identify;
pub mod isolation;
pub mod model;
mod spec;
pub mod validate;

use std::path::Path;

pub use self::columns::{ColumnMap, ColumnsConfig};
pub use self::csv::CsvRecord;
pub use self::model::Model;

/// The mapping to read data for `model`: COLUMNS.toml when given (checked against the model's
/// channels, units and sample time), the model's own columns otherwise.
///
/// # Errors
/// When COLUMNS.toml cannot be read or does not describe the model's channels.
pub fn mapping_for(model: &Model, columns: Option<&Path>) -> anyhow::Result<ColumnMap> {
    match columns {
        None => Ok(ColumnMap::of_model(&model.file)),
        Some(path) => {
            let config = columns::load(path)?;
            diagnose::check_mapping(model, &config.map, &path.display().to_string())?;
            Ok(config.map)
        }
    }
}
