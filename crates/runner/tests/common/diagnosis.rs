//! Shared checks of `gtfdd diagnose` outputs (`measured.rs`, `models_isolation.rs`): the onset of
//! an injected fault in a `gtfdd simulate` CSV and the isolator's decision in `summary.json`.

use std::path::Path;

use runner::design::Design;
use serde_json::Value;

/// The time of the first sample where the CSV's column `column` is non-zero.
pub(crate) fn onset_secs(csv_path: &Path, column: &str) -> f64 {
    onset_and_value(csv_path, column).0
}

/// The time of the first sample where the CSV's column `column` is non-zero, and its value.
pub(crate) fn onset_and_value(csv_path: &Path, column: &str) -> (f64, f64) {
    let mut reader = ::csv::Reader::from_path(csv_path).unwrap();
    let header = reader.headers().unwrap().clone();
    let idx = header.iter().position(|h| h == column).unwrap();
    for row in reader.records() {
        let row = row.unwrap();
        let value = row[idx].parse::<f64>().unwrap();
        if value != 0.0 {
            return (row[0].parse().unwrap(), value);
        }
    }
    panic!("{column} is never active");
}

/// The isolator's decision at `design`'s first alarm names `fault`; with `size`, the estimate is
/// within twice its interval's width (about four standard errors: a false failure of order 1e-4
/// per check) of it.
pub(crate) fn assert_isolated(summary: &Value, design: Design, fault: &str, size: Option<f64>) {
    let decision = &summary["designs"][design.name()]["first_alarm_isolation"];
    assert_eq!(
        decision["isolated_fault"].as_str(),
        Some(fault),
        "{}: {decision}",
        design.name()
    );
    if let Some(size) = size {
        let (value, lower, upper) = (
            decision["size"].as_f64().unwrap(),
            decision["size_lower"].as_f64().unwrap(),
            decision["size_upper"].as_f64().unwrap(),
        );
        assert!(
            lower <= value && value <= upper && (value - size).abs() <= 2.0 * (upper - lower),
            "{}: size {value} [{lower}, {upper}], injected {size}",
            design.name()
        );
    }
}
