//! Measured records from CSV files, with every check a user's data needs before it reaches `fdd`.
//!
//! A file is bounded before it is read ([`MAX_CSV_BYTES`]) and while it is read ([`MAX_ROWS`]).
//! The header must name every mapped column once; every row must have the header's number of
//! fields; a mapped cell must be a number. Empty cells and `NaN` are missing values: with the
//! policy `max_gap_samples = k` (COLUMNS.toml, default 0) a run of at most `k` missing samples
//! between two valid ones is filled by linear interpolation, and so are up to `k` missing rows
//! (a time step of `j` sample times, `j - 1 <= k`); anything else is refused. Time stamps (when
//! the mapping has a time column) must increase by the sample time, within `1e-6` of a step.
//!
//! Every error names the file, the row (the line of the file; the header is row 1) and, for a
//! cell, the column, and says what is wrong and what was expected. Nothing is written when
//! reading fails.

use std::io::{BufRead as _, Read as _};
use std::path::Path;

use nalgebra::DMatrix;

use super::columns::ColumnMap;
use crate::scenario::grouped;

/// Largest CSV file read, bytes (checked before reading).
pub const MAX_CSV_BYTES: u64 = 4 << 30;

/// Most data rows of one file (the longest record a scenario may simulate).
pub const MAX_ROWS: usize = crate::scenario::limits::MAX_RECORD_SAMPLES;

/// Most columns of a header.
pub const MAX_COLUMNS: usize = 10_000;

/// A CSV file that cannot be used, with its position.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CsvError {
    /// The file cannot be read.
    #[error("{path}: cannot read the data: {source}")]
    Io {
        /// File as given.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
    /// The whole file is wrong (size, header, length).
    #[error("{path}: {message}")]
    File {
        /// File as given.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A row is wrong (field count, time stamp).
    #[error("{path}: row {row}: {message}")]
    Row {
        /// File as given.
        path: String,
        /// Line of the file (the header is row 1).
        row: u64,
        /// What is wrong.
        message: String,
    },
    /// A cell is wrong.
    #[error("{path}: row {row}, column `{column}`: {message}")]
    Cell {
        /// File as given.
        path: String,
        /// Line of the file (the header is row 1).
        row: u64,
        /// Header text of the column.
        column: String,
        /// What is wrong.
        message: String,
    },
}

/// A bounded read that failed.
#[derive(Debug)]
pub(crate) enum Bounded {
    /// The file cannot be read.
    Io(std::io::Error),
    /// The file is larger than the limit (its length in bytes).
    TooLarge(u64),
}

/// Reads a whole file of at most `limit` bytes: the size is checked before reading, and at most
/// one byte past the limit is ever read (an endless device is refused as well).
pub(crate) fn read_bounded(path: &Path, limit: u64) -> Result<Vec<u8>, Bounded> {
    let file = std::fs::File::open(path).map_err(Bounded::Io)?;
    let len = file.metadata().map_err(Bounded::Io)?.len();
    if len > limit {
        return Err(Bounded::TooLarge(len));
    }
    let mut bytes = Vec::with_capacity(usize::try_from(len).unwrap_or(0));
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(Bounded::Io)?;
    if bytes.len() as u64 > limit {
        return Err(Bounded::TooLarge(bytes.len() as u64));
    }
    Ok(bytes)
}

/// A measured record: the mapped channels in raw units, one row per sample.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvRecord {
    /// The file as given (for messages and reports).
    pub path: String,
    /// Time of every sample, s (the time column, or `k` sample times from 0).
    pub time_secs: Vec<f64>,
    /// Inputs, `N x r`.
    pub inputs: DMatrix<f64>,
    /// Outputs, `N x m`.
    pub outputs: DMatrix<f64>,
    /// Samples (cells) filled by linear interpolation.
    pub interpolated_samples: usize,
    /// Line of the file of every sample (a filled missing row has the line of the row after it).
    pub rows: Vec<u64>,
}

impl CsvRecord {
    /// Number of samples `N`.
    #[must_use]
    pub fn n_samples(&self) -> usize {
        self.time_secs.len()
    }

    /// Samples `range` of this record.
    #[must_use]
    pub fn slice(&self, range: std::ops::Range<usize>) -> Self {
        let len = range.end - range.start;
        Self {
            path: self.path.clone(),
            time_secs: self.time_secs[range.clone()].to_vec(),
            inputs: self.inputs.rows(range.start, len).into_owned(),
            outputs: self.outputs.rows(range.start, len).into_owned(),
            interpolated_samples: self.interpolated_samples,
            rows: self.rows[range].to_vec(),
        }
    }
}

/// Reads the mapped channels of a CSV file.
///
/// # Errors
/// A [`CsvError`] naming the file, row and column: a file over [`MAX_CSV_BYTES`] (unread), more
/// than [`MAX_ROWS`] rows, no header, a duplicate column name, a mapped column missing from the
/// header, a row with another number of fields than the header, a cell that is not a number, a
/// missing value or gap longer than the policy allows (or at the start or end of the record), and
/// time stamps that are not finite, do not increase or are not uniform (with the expected step).
pub fn read(path: &Path, map: &ColumnMap) -> Result<CsvRecord, CsvError> {
    let shown = path.display().to_string();
    let io_err = |source| CsvError::Io {
        path: shown.clone(),
        source,
    };
    let too_large = |len: u64| CsvError::File {
        path: shown.clone(),
        message: format!(
            "the file has {} bytes, more than the limit of {} bytes",
            grouped(u128::from(len)),
            grouped(u128::from(MAX_CSV_BYTES))
        ),
    };
    let file = std::fs::File::open(path).map_err(io_err)?;
    let len = file.metadata().map_err(io_err)?.len();
    if len > MAX_CSV_BYTES {
        return Err(too_large(len));
    }
    // Streamed through the CSV reader's own buffer (no copy of the whole file in memory); at most
    // one byte past the limit is read, so an endless device is refused as well.
    let (record, n_bytes) = parse_reader(&shown, file.take(MAX_CSV_BYTES + 1), len, map)?;
    if n_bytes > MAX_CSV_BYTES {
        return Err(too_large(n_bytes));
    }
    Ok(record)
}

/// Column indices of the mapped channels in the header.
struct Layout {
    time: Option<usize>,
    channels: Vec<usize>,
    n_fields: usize,
}

/// Parses CSV bytes (see [`read`]); `path` is only used in messages.
///
/// # Errors
/// As [`read`].
pub fn parse(path: &str, bytes: &[u8], map: &ColumnMap) -> Result<CsvRecord, CsvError> {
    parse_reader(path, bytes, bytes.len() as u64, map).map(|(record, _)| record)
}

/// Buffer of the streamed CSV reader, bytes.
const READ_BUFFER_BYTES: usize = 1 << 20;

/// Parses a CSV stream (see [`read`]): the record and the bytes read.
///
/// `size_hint` is the stream's length in bytes if known (it sizes the columns), or 0.
fn parse_reader(
    path: &str,
    source: impl std::io::Read,
    size_hint: u64,
    map: &ColumnMap,
) -> Result<(CsvRecord, u64), CsvError> {
    let file_err = |message: String| CsvError::File {
        path: path.to_owned(),
        message,
    };
    let mut source = std::io::BufReader::with_capacity(READ_BUFFER_BYTES, source);
    // A UTF-8 byte-order mark is skipped (its 3 bytes are in the first buffer of any file that
    // has one).
    let buffered = source.fill_buf().map_err(|source| CsvError::Io {
        path: path.to_owned(),
        source,
    })?;
    let bom = if buffered.starts_with(b"\xEF\xBB\xBF") {
        3
    } else {
        0
    };
    source.consume(bom);
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .buffer_capacity(READ_BUFFER_BYTES)
        .from_reader(source);
    let mut record = csv::ByteRecord::new();
    let header = match reader.read_byte_record(&mut record) {
        Ok(true) => record.clone(),
        Ok(false) => {
            return Err(file_err(
                "the file is empty: it needs a header row".to_owned(),
            ));
        }
        Err(err) => return Err(csv_error(path, err)),
    };
    let layout = header_layout(path, &header, map)?;
    let n_channels = layout.channels.len();
    let columns: Vec<&str> = map
        .inputs
        .iter()
        .chain(&map.outputs)
        .map(|c| c.column.as_str())
        .collect();
    let mut values: Vec<Vec<f64>> = vec![Vec::new(); n_channels];
    let mut time_secs: Vec<f64> = Vec::new();
    let mut rows: Vec<u64> = Vec::new();
    let step = map.sample_secs;
    let header_bytes = reader.position().byte();
    loop {
        match reader.read_byte_record(&mut record) {
            Ok(true) => {}
            Ok(false) => break,
            Err(err) => return Err(csv_error(path, err)),
        }
        if rows.is_empty() {
            // The columns sized once from the first row's length (no reallocation and copy of
            // long records as they grow). Only a hint: a reservation refused (a first row much
            // shorter than the others) leaves the columns to grow as they are filled.
            let row_bytes = reader.position().byte().saturating_sub(header_bytes).max(1);
            let expected = usize::try_from(size_hint / row_bytes)
                .unwrap_or(MAX_ROWS)
                .saturating_add(2)
                .min(MAX_ROWS);
            let _ = time_secs.try_reserve_exact(expected);
            let _ = rows.try_reserve_exact(expected);
            for column in &mut values {
                let _ = column.try_reserve_exact(expected);
            }
        }
        let row = record.position().map_or(0, csv::Position::line);
        if record.len() == 1 && record.get(0).is_some_and(<[u8]>::is_empty) {
            // A blank line (e.g. the file's last one).
            continue;
        }
        if record.len() != layout.n_fields {
            return Err(CsvError::Row {
                path: path.to_owned(),
                row,
                message: format!(
                    "has {} fields, the header has {}",
                    record.len(),
                    layout.n_fields
                ),
            });
        }
        if rows.len() >= MAX_ROWS {
            return Err(CsvError::Row {
                path: path.to_owned(),
                row,
                message: format!(
                    "the file has more than the limit of {} data rows",
                    grouped(MAX_ROWS as u128)
                ),
            });
        }
        // The time stamp first: a gap of missing rows is filled before this row.
        let t = match layout.time {
            None => rows.len() as f64 * step,
            Some(col) => {
                let name = map.time.as_deref().unwrap_or_default();
                let t = match cell(&record, col) {
                    Cell::Number(t) => t,
                    other => {
                        return Err(cell_error(
                            path,
                            row,
                            name,
                            &other,
                            "a time stamp in seconds",
                        ));
                    }
                };
                if let Some(&previous) = time_secs.last() {
                    let n_missing = missing_rows(path, row, name, previous, t, map)?;
                    for k in 1..=n_missing {
                        time_secs.push(previous + k as f64 * step);
                        rows.push(row);
                        for column in &mut values {
                            column.push(f64::NAN);
                        }
                    }
                }
                t
            }
        };
        time_secs.push(t);
        rows.push(row);
        for (channel_idx, &col) in layout.channels.iter().enumerate() {
            let value = match cell(&record, col) {
                Cell::Number(v) => v,
                Cell::Missing => f64::NAN,
                other => {
                    return Err(cell_error(
                        path,
                        row,
                        columns[channel_idx],
                        &other,
                        "a number",
                    ));
                }
            };
            values[channel_idx].push(value);
        }
    }
    if rows.is_empty() {
        return Err(file_err(
            "the file has a header but no data rows".to_owned(),
        ));
    }
    let mut interpolated_samples = 0;
    for (channel_idx, column) in values.iter_mut().enumerate() {
        interpolated_samples += interpolate(
            path,
            column,
            &rows,
            columns[channel_idx],
            map.max_gap_samples,
        )?;
    }
    let n = rows.len();
    let r = map.n_inputs();
    let (input_values, output_values) = values.split_at(r);
    let n_bytes = reader.position().byte() + bom as u64;
    let record = CsvRecord {
        path: path.to_owned(),
        time_secs,
        inputs: column_major(n, input_values),
        outputs: column_major(n, output_values),
        interpolated_samples,
        rows,
    };
    Ok((record, n_bytes))
}

/// The `n x columns.len()` matrix of `columns` (each `n` long), copied slice by slice.
fn column_major(n: usize, columns: &[Vec<f64>]) -> DMatrix<f64> {
    let mut data = Vec::with_capacity(n * columns.len());
    for column in columns {
        data.extend_from_slice(column);
    }
    DMatrix::from_vec(n, columns.len(), data)
}

/// The positions of the mapped columns, after checking the header.
fn header_layout(
    path: &str,
    header: &csv::ByteRecord,
    map: &ColumnMap,
) -> Result<Layout, CsvError> {
    let file_err = |message: String| CsvError::File {
        path: path.to_owned(),
        message,
    };
    if header.len() > MAX_COLUMNS {
        return Err(file_err(format!(
            "the header has {} columns, more than the limit of {MAX_COLUMNS}",
            header.len()
        )));
    }
    let mut names: Vec<String> = Vec::with_capacity(header.len());
    for (idx, field) in header.iter().enumerate() {
        let Ok(name) = std::str::from_utf8(field) else {
            return Err(CsvError::Row {
                path: path.to_owned(),
                row: 1,
                message: format!("header column {} is not valid UTF-8", idx + 1),
            });
        };
        let name = name.trim();
        if let Some(first) = names.iter().position(|n| n == name) {
            return Err(CsvError::Row {
                path: path.to_owned(),
                row: 1,
                message: format!(
                    "duplicate column name `{}` (columns {} and {})",
                    crate::locate::shorten(name),
                    first + 1,
                    idx + 1
                ),
            });
        }
        names.push(name.to_owned());
    }
    let find = |column: &str, role: &str| -> Result<usize, CsvError> {
        names.iter().position(|n| n == column).ok_or_else(|| {
            let mut shown: Vec<String> = names
                .iter()
                .take(12)
                .map(|n| format!("`{}`", crate::locate::shorten(n)))
                .collect();
            if names.len() > 12 {
                shown.push(format!("… ({} columns)", names.len()));
            }
            CsvError::Row {
                path: path.to_owned(),
                row: 1,
                message: format!(
                    "unknown column `{}` ({role}): the header has {}",
                    crate::locate::shorten(column),
                    shown.join(", ")
                ),
            }
        })
    };
    let time = map
        .time
        .as_deref()
        .map(|column| find(column, "the time column"))
        .transpose()?;
    let mut channels = Vec::with_capacity(map.n_inputs() + map.n_outputs());
    for (role, list) in [("input", &map.inputs), ("output", &map.outputs)] {
        for channel in list {
            channels.push(find(
                &channel.column,
                &format!("{role} `{}`", channel.name),
            )?);
        }
    }
    Ok(Layout {
        time,
        channels,
        n_fields: header.len(),
    })
}

/// A parsed cell.
enum Cell<'a> {
    /// A finite number.
    Number(f64),
    /// Empty or `NaN`.
    Missing,
    /// `inf` or `-inf`.
    Infinite,
    /// Anything else.
    Text(&'a [u8]),
}

fn cell(record: &csv::ByteRecord, col: usize) -> Cell<'_> {
    let Some(raw) = record.get(col) else {
        return Cell::Missing;
    };
    let trimmed = raw.trim_ascii();
    if trimmed.is_empty() {
        return Cell::Missing;
    }
    // `fast-float2` reads the bytes as `str::parse::<f64>` reads the text (the same accepted
    // forms, `inf` and `NaN` included, the same correctly rounded value; tested below), without
    // the UTF-8 check and about 1.5x faster.
    match fast_float2::parse::<f64, _>(trimmed) {
        Ok(v) if v.is_finite() => Cell::Number(v),
        Ok(v) if v.is_nan() => Cell::Missing,
        Ok(_) => Cell::Infinite,
        Err(_) => Cell::Text(trimmed),
    }
}

fn cell_error(path: &str, row: u64, column: &str, cell: &Cell<'_>, expected: &str) -> CsvError {
    let message = match cell {
        Cell::Missing => format!("missing value, expected {expected}"),
        Cell::Infinite => format!("infinite value, expected {expected}"),
        Cell::Text(text) => {
            let text = String::from_utf8_lossy(text);
            format!(
                "`{}` is not a number, expected {expected}",
                crate::locate::shorten(&text)
            )
        }
        Cell::Number(v) => format!("{v} is not {expected}"),
    };
    CsvError::Cell {
        path: path.to_owned(),
        row,
        column: crate::locate::shorten(column).into_owned(),
        message,
    }
}

/// The rows missing between stamps `previous` and `t` (0 for one step), or the error of a time
/// step that is not a whole number of sample times within the policy.
fn missing_rows(
    path: &str,
    row: u64,
    column: &str,
    previous: f64,
    t: f64,
    map: &ColumnMap,
) -> Result<usize, CsvError> {
    let step = map.sample_secs;
    let dt = t - previous;
    let tol = 1e-6 * step + 4.0 * f64::EPSILON * t.abs().max(previous.abs());
    let err = |message: String| CsvError::Cell {
        path: path.to_owned(),
        row,
        column: crate::locate::shorten(column).into_owned(),
        message,
    };
    if dt <= tol {
        return Err(err(format!(
            "time stamps do not increase: {t} s after {previous} s (expected {} s)",
            previous + step
        )));
    }
    let steps = (dt / step).round();
    if (dt - steps * step).abs() > tol * steps.max(1.0) {
        return Err(err(format!(
            "non-uniform time step: {dt} s after {previous} s, expected the sample time {step} s"
        )));
    }
    let n_missing = steps as usize - 1;
    if n_missing > map.max_gap_samples {
        return Err(err(format!(
            "{n_missing} missing samples between {previous} s and {t} s (a step of {dt} s, expected {step} s); \
             max_gap_samples = {} allows gaps of at most that many samples",
            map.max_gap_samples
        )));
    }
    Ok(n_missing)
}

/// Fills the missing samples (NaN) of one column by linear interpolation between the valid
/// samples around each gap; returns the samples filled.
fn interpolate(
    path: &str,
    column: &mut [f64],
    rows: &[u64],
    name: &str,
    max_gap: usize,
) -> Result<usize, CsvError> {
    let mut filled = 0;
    let mut idx = 0;
    let n = column.len();
    while idx < n {
        if !column[idx].is_nan() {
            idx += 1;
            continue;
        }
        let start = idx;
        while idx < n && column[idx].is_nan() {
            idx += 1;
        }
        let len = idx - start;
        let err = |message: String| CsvError::Cell {
            path: path.to_owned(),
            row: rows[start],
            column: crate::locate::shorten(name).into_owned(),
            message,
        };
        if max_gap == 0 {
            return Err(err(
                "missing value (empty or NaN), expected a number; set max_gap_samples in COLUMNS.toml \
                 to fill short gaps by linear interpolation"
                    .to_owned(),
            ));
        }
        if len > max_gap {
            return Err(err(format!(
                "{len} missing samples in a row, more than max_gap_samples = {max_gap}"
            )));
        }
        if start == 0 || idx == n {
            return Err(err(format!(
                "{len} missing samples at the {} of the record: only gaps between two values are interpolated",
                if start == 0 { "start" } else { "end" }
            )));
        }
        let (before, after) = (column[start - 1], column[idx]);
        for (k, value) in column[start..idx].iter_mut().enumerate() {
            let w = (k + 1) as f64 / (len + 1) as f64;
            *value = before + w * (after - before);
        }
        filled += len;
    }
    Ok(filled)
}

/// A located error of the CSV reader (malformed quoting, invalid UTF-8 in a field).
fn csv_error(path: &str, err: csv::Error) -> CsvError {
    let row = err.position().map_or(0, csv::Position::line);
    let message = err.to_string();
    match err.into_kind() {
        csv::ErrorKind::Io(source) => CsvError::Io {
            path: path.to_owned(),
            source,
        },
        _ => CsvError::Row {
            path: path.to_owned(),
            row,
            message,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measured::columns::ChannelColumn;

    fn map(max_gap: usize, time: bool) -> ColumnMap {
        let channel = |column: &str| ChannelColumn {
            column: column.to_owned(),
            name: column.to_owned(),
            unit: "-".to_owned(),
        };
        ColumnMap {
            time: time.then(|| "t".to_owned()),
            sample_secs: 0.5,
            inputs: vec![channel("u")],
            outputs: vec![channel("y1"), channel("y2")],
            max_gap_samples: max_gap,
        }
    }

    #[test]
    fn columns_are_found_by_name_in_any_order() {
        let text = b"y2,extra,t,u,y1\n20,x,0.0,1,10\n21,y,0.5,2,11\n22,z,1.0,3,12\n";
        let rec = parse("d.csv", text, &map(0, true)).unwrap();
        assert_eq!(rec.time_secs, vec![0.0, 0.5, 1.0]);
        assert_eq!(rec.inputs.as_slice(), &[1.0, 2.0, 3.0]);
        assert_eq!(
            rec.outputs.as_slice(),
            &[10.0, 11.0, 12.0, 20.0, 21.0, 22.0]
        );
        assert_eq!(rec.rows, vec![2, 3, 4]);
        assert_eq!(rec.interpolated_samples, 0);
    }

    #[test]
    fn short_gaps_are_interpolated_and_counted() {
        // A missing cell, a NaN and a missing row (t jumps by two samples).
        let text = b"t,u,y1,y2\n0.0,1,10,0\n0.5,,NaN,0\n1.0,3,12,0\n2.0,5,14,0\n2.5,6,15,0\n";
        let rec = parse("d.csv", text, &map(1, true)).unwrap();
        assert_eq!(rec.time_secs, vec![0.0, 0.5, 1.0, 1.5, 2.0, 2.5]);
        assert_eq!(rec.inputs.as_slice(), &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        assert_eq!(
            rec.outputs.column(0).as_slice(),
            &[10.0, 11.0, 12.0, 13.0, 14.0, 15.0]
        );
        // u and y1: one cell and the missing row each, y2: the missing row.
        assert_eq!(rec.interpolated_samples, 5);
        let err = parse("d.csv", text, &map(0, true)).unwrap_err().to_string();
        assert_eq!(
            err,
            "d.csv: row 5, column `t`: 1 missing samples between 1 s and 2 s (a step of 1 s, expected 0.5 s); \
             max_gap_samples = 0 allows gaps of at most that many samples"
        );
    }

    #[test]
    fn without_a_time_column_samples_are_uniform() {
        let text = b"u,y1,y2\n1,2,3\n4,5,6\n";
        let rec = parse("d.csv", text, &map(0, false)).unwrap();
        assert_eq!(rec.time_secs, vec![0.0, 0.5]);
    }

    /// The cell parser accepts, refuses and rounds exactly as `str::parse::<f64>` does.
    #[test]
    fn cells_parse_as_str_parse_does() {
        let texts = [
            "1",
            "-1",
            "+1",
            ".5",
            "5.",
            "-.5e-3",
            "1e5",
            "1E5",
            "1e+5",
            "1e-5",
            "00012",
            "0",
            "-0",
            "0.30000000000000004",
            "1.7976931348623157e308",
            "4.9e-324",
            "2.5e-324",
            "1e400",
            "-1e400",
            "1e-400",
            "123456789012345678901234567890",
            "inf",
            "-inf",
            "+inf",
            "Inf",
            "infinity",
            "INFINITY",
            "nan",
            "NaN",
            "-nan",
            "NAN",
            "1e",
            "e5",
            "1_0",
            "0x10",
            "1.2.3",
            "1,5",
            "-",
            "+",
            ".",
            "++1",
            "1d5",
            "1f",
            "--1",
            "1e5.0",
            "\u{661}",
            "one",
        ];
        for text in texts {
            let std = text.parse::<f64>().ok();
            let ours = fast_float2::parse::<f64, _>(text.as_bytes()).ok();
            match (std, ours) {
                (Some(a), Some(b)) => assert!(
                    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                    "{text}: {a} vs {b}"
                ),
                (None, None) => {}
                _ => panic!("{text}: std {std:?}, fast-float2 {ours:?}"),
            }
        }
        // And on many shortest forms of random values and their 15-digit roundings.
        let mut x = 0x2545_f491_4f6c_dd1d_u64;
        for _ in 0..20_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let value = f64::from_bits(x);
            if !value.is_finite() {
                continue;
            }
            for text in [format!("{value}"), format!("{value:.15e}")] {
                let std = text.parse::<f64>().ok();
                let ours = fast_float2::parse::<f64, _>(text.as_bytes()).ok();
                assert_eq!(std.map(f64::to_bits), ours.map(f64::to_bits), "{text}");
            }
        }
    }
}
