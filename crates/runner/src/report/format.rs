//! How numbers and tables are written: one number format for the Markdown files, the full
//! precision of `f64` for the CSV files, and the table writers both use.

use std::fmt::Write as _;

use crate::signal::{self, Signal};

/// A number for a Markdown table: four decimals, or three significant digits in scientific
/// notation outside `[1e-3, 1e4)`; `—` for a non-finite value.
#[must_use]
pub fn fmt_num(value: f64) -> String {
    if !value.is_finite() {
        return "—".to_owned();
    }
    let abs = value.abs();
    if abs != 0.0 && !(1e-3..1e4).contains(&abs) {
        format!("{value:.3e}")
    } else {
        format!("{value:.4}")
    }
}

/// A number for a CSV cell: the shortest text that reads back to the same `f64`; empty when
/// missing.
#[must_use]
pub fn csv_num(value: Option<f64>) -> String {
    value.map_or_else(String::new, |v| v.to_string())
}

/// A Markdown table.
#[must_use]
pub fn md_table(header: &[String], rows: &[Vec<String>]) -> String {
    let mut text = format!(
        "| {} |\n|{}|\n",
        header.join(" | "),
        header.iter().map(|_| "---").collect::<Vec<_>>().join("|")
    );
    for row in rows {
        let _ = writeln!(text, "| {} |", row.join(" | "));
    }
    text
}

/// A CSV file.
pub fn csv_bytes(header: &[String], rows: &[Vec<String>]) -> anyhow::Result<Vec<u8>> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    writer.write_record(header)?;
    for row in rows {
        writer.write_record(row)?;
    }
    writer
        .into_inner()
        .map_err(|err| anyhow::anyhow!("formatting a CSV file: {err}"))
}

/// A header: `first`, then the six output labels.
#[must_use]
pub fn output_headers(first: &str) -> Vec<String> {
    std::iter::once(first.to_owned())
        .chain(signal::OUTPUTS.iter().map(|s| signal::label(*s).to_owned()))
        .collect()
}

/// A header: `first`, then the eight signal labels.
#[must_use]
pub fn all_headers(first: &str) -> Vec<String> {
    std::iter::once(first.to_owned())
        .chain(Signal::ALL.iter().map(|s| signal::label(*s).to_owned()))
        .collect()
}

/// A JSON file: pretty-printed, with a final newline.
pub fn json_bytes<T: serde::Serialize>(value: &T) -> anyhow::Result<Vec<u8>> {
    let mut bytes = serde_json::to_vec_pretty(value)
        .map_err(|err| anyhow::anyhow!("serialising JSON: {err}"))?;
    bytes.push(b'\n');
    Ok(bytes)
}
