//! The drift guard's comparison: a directory of committed output files (the snapshot) against a
//! fresh run, cell by cell.
//!
//! The snapshot holds the run's CSV and JSON files (figures, recordings and Markdown are not in
//! it), with the wall-clock `timing` object of `summary.json` removed. Every file of either side
//! is compared: CSV cell by cell (by row and column name), JSON value by value (by path), other
//! files line by line; the `provenance` object of `summary.json` is shown, never compared. A file
//! present on one side only is a difference too.
//!
//! Tolerance: by default a value must keep its exact text (the code promises bit-identical output
//! for the same build on the same platform, and the runner prints every `f64` in its shortest
//! round-trip form, so equal text is equal bits). With a relative tolerance `tol`, two numbers
//! `a`, `b` agree when `|a - b| <= tol * max(|a|, |b|)`; numbers inside text cells (`< 0.03`,
//! `surge between 12.5 and 13.1 %`) are compared the same way, and the rest of the text exactly.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context;

use crate::json::{self, Json};

/// Top-level members of `summary.json` that are not compared: the wall time per stage (no
/// machine repeats it) and the build provenance (it names the commit and the machine).
pub(crate) const SUMMARY_SKIPPED: &[&str] = &["timing", "provenance"];
/// The member of `summary.json` left out of the snapshot.
pub(crate) const SUMMARY_UNSNAPSHOTTED: &str = "timing";

/// How two values must agree.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Tolerance {
    /// The same text (bit-identical numbers, the same formatting).
    Exact,
    /// Numbers within this relative difference, text otherwise exact.
    Relative(f64),
}

/// One value that moved.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Change {
    /// The file, relative to the compared directories.
    pub(crate) file: String,
    /// Where in the file: `row 3 [classical, alpha], column mdf_pct`, a JSON path, a line number.
    pub(crate) place: String,
    /// The snapshot's value (`(absent)` when the place is new).
    pub(crate) old: String,
    /// The run's value (`(absent)` when the place disappeared).
    pub(crate) new: String,
}

const ABSENT: &str = "(absent)";

/// The files a snapshot holds: every CSV and JSON file under `dir` (recursively), as sorted
/// paths relative to `dir` with `/` separators.
pub(crate) fn snapshot_files(dir: &Path) -> anyhow::Result<BTreeSet<String>> {
    let mut files = BTreeSet::new();
    walk(dir, dir, &mut files)?;
    Ok(files)
}

fn walk(root: &Path, dir: &Path, files: &mut BTreeSet<String>) -> anyhow::Result<()> {
    let entries = match std::fs::read_dir(dir) {
        Ok(entries) => entries,
        Err(err) if err.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(err) => return Err(err).with_context(|| format!("reading {}", dir.display())),
    };
    for entry in entries {
        let path = entry?.path();
        if path.is_dir() {
            walk(root, &path, files)?;
        } else if matches!(
            path.extension().and_then(|e| e.to_str()),
            Some("csv" | "json")
        ) {
            let relative = path.strip_prefix(root).unwrap_or(&path);
            let parts: Vec<String> = relative
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            files.insert(parts.join("/"));
        }
    }
    Ok(())
}

/// The content a snapshot keeps of a run's file: `summary.json` without its `timing` object,
/// any other file as it is.
pub(crate) fn snapshot_content(name: &str, text: &str) -> anyhow::Result<String> {
    if name != "summary.json" {
        return Ok(text.to_owned());
    }
    let mut value = json::parse(text).with_context(|| format!("parsing {name}"))?;
    if let Json::Object(members) = &mut value {
        members.retain(|(key, _)| key != SUMMARY_UNSNAPSHOTTED);
    }
    Ok(value.pretty())
}

/// Compares the snapshot directory `old` with the run directory `new`: every moved value, and
/// the files present on one side only.
pub(crate) fn compare_dirs(old: &Path, new: &Path, tol: Tolerance) -> anyhow::Result<Vec<Change>> {
    let old_files = snapshot_files(old)?;
    let new_files = snapshot_files(new)?;
    let mut changes = Vec::new();
    for name in old_files.union(&new_files) {
        let read = |dir: &Path, present: bool| -> anyhow::Result<Option<String>> {
            if !present {
                return Ok(None);
            }
            let path: PathBuf = dir.join(name);
            std::fs::read_to_string(&path)
                .map(Some)
                .with_context(|| format!("reading {}", path.display()))
        };
        let (Some(a), Some(b)) = (
            read(old, old_files.contains(name))?,
            read(new, new_files.contains(name))?,
        ) else {
            changes.push(Change {
                file: name.clone(),
                place: "the file".to_owned(),
                old: if old_files.contains(name) {
                    "present"
                } else {
                    ABSENT
                }
                .to_owned(),
                new: if new_files.contains(name) {
                    "present"
                } else {
                    ABSENT
                }
                .to_owned(),
            });
            continue;
        };
        compare_files(name, &a, &b, tol, &mut changes)?;
    }
    Ok(changes)
}

/// Compares two versions of one file by its kind (CSV, JSON, lines).
pub(crate) fn compare_files(
    name: &str,
    old: &str,
    new: &str,
    tol: Tolerance,
    changes: &mut Vec<Change>,
) -> anyhow::Result<()> {
    if name.ends_with(".json") {
        let parse =
            |text: &str, side: &str| json::parse(text).with_context(|| format!("{side} {name}"));
        let (mut a, mut b) = (parse(old, "snapshot")?, parse(new, "run")?);
        if name == "summary.json" {
            for value in [&mut a, &mut b] {
                if let Json::Object(members) = value {
                    members.retain(|(key, _)| !SUMMARY_SKIPPED.contains(&key.as_str()));
                }
            }
        }
        compare_json(name, "", &a, &b, tol, changes);
    } else if name.ends_with(".csv") {
        compare_csv(name, &parse_csv(old), &parse_csv(new), tol, changes);
    } else {
        let (a, b): (Vec<&str>, Vec<&str>) = (old.lines().collect(), new.lines().collect());
        for i in 0..a.len().max(b.len()) {
            let (x, y) = (a.get(i).copied(), b.get(i).copied());
            if !matches!((x, y), (Some(x), Some(y)) if agree(x, y, tol)) {
                changes.push(Change {
                    file: name.to_owned(),
                    place: format!("line {}", i + 1),
                    old: x.unwrap_or(ABSENT).to_owned(),
                    new: y.unwrap_or(ABSENT).to_owned(),
                });
            }
        }
    }
    Ok(())
}

fn compare_json(file: &str, path: &str, a: &Json, b: &Json, tol: Tolerance, out: &mut Vec<Change>) {
    let place = |path: &str| {
        if path.is_empty() {
            "(the document)".to_owned()
        } else {
            path.to_owned()
        }
    };
    match (a, b) {
        (Json::Object(x), Json::Object(y)) => {
            for (key, xv) in x {
                let sub = if path.is_empty() {
                    key.clone()
                } else {
                    format!("{path}.{key}")
                };
                match b.get(key) {
                    Some(yv) => compare_json(file, &sub, xv, yv, tol, out),
                    None => out.push(change(file, sub, &show(xv), ABSENT)),
                }
            }
            for (key, yv) in y {
                if a.get(key).is_none() {
                    let sub = if path.is_empty() {
                        key.clone()
                    } else {
                        format!("{path}.{key}")
                    };
                    out.push(change(file, sub, ABSENT, &show(yv)));
                }
            }
        }
        (Json::Array(x), Json::Array(y)) => {
            for i in 0..x.len().max(y.len()) {
                let sub = format!("{path}[{i}]");
                match (x.get(i), y.get(i)) {
                    (Some(xv), Some(yv)) => compare_json(file, &sub, xv, yv, tol, out),
                    (Some(xv), None) => out.push(change(file, sub, &show(xv), ABSENT)),
                    (None, Some(yv)) => out.push(change(file, sub, ABSENT, &show(yv))),
                    (None, None) => {}
                }
            }
        }
        (Json::Number(x), Json::Number(y)) | (Json::String(x), Json::String(y)) => {
            if !agree(x, y, tol) {
                out.push(change(file, place(path), &show(a), &show(b)));
            }
        }
        _ if a == b => {}
        _ => out.push(change(file, place(path), &show(a), &show(b))),
    }
}

fn change(file: &str, place: String, old: &str, new: &str) -> Change {
    Change {
        file: file.to_owned(),
        place,
        old: old.to_owned(),
        new: new.to_owned(),
    }
}

/// A value as one line: scalars as written, containers in compact form, cut after 120 characters.
fn show(value: &Json) -> String {
    let mut text = match value {
        Json::String(s) => format!("\"{s}\""),
        Json::Number(n) => n.clone(),
        other => other
            .pretty()
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" "),
    };
    if text.chars().count() > 120 {
        text = text.chars().take(117).collect::<String>() + "...";
    }
    text
}

/// RFC 4180 CSV: fields separated by commas, quoted when they hold a comma, quote or newline
/// (a quote doubled inside). Rows end at `\n` or `\r\n`; a final empty line is no row.
pub(crate) fn parse_csv(text: &str) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    let mut row = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                chars.next();
                field.push('"');
            }
            ('"', true) => quoted = false,
            ('"', false) if field.is_empty() => quoted = true,
            (',', false) => row.push(std::mem::take(&mut field)),
            ('\r', false) if chars.peek() == Some(&'\n') => {}
            ('\n', false) => {
                row.push(std::mem::take(&mut field));
                rows.push(std::mem::take(&mut row));
            }
            (c, _) => field.push(c),
        }
    }
    if !field.is_empty() || !row.is_empty() {
        row.push(field);
        rows.push(row);
    }
    rows
}

/// Compares two CSV tables whose first row is the header: cells are matched by row number and
/// column name; a row is named by its leading text cells (`row 3 [classical, alpha]`).
fn compare_csv(
    file: &str,
    a: &[Vec<String>],
    b: &[Vec<String>],
    tol: Tolerance,
    out: &mut Vec<Change>,
) {
    let empty = Vec::new();
    let (header_a, header_b) = (a.first().unwrap_or(&empty), b.first().unwrap_or(&empty));
    for name in header_a.iter().filter(|n| !header_b.contains(n)) {
        out.push(change(file, format!("column {name}"), "present", ABSENT));
    }
    for name in header_b.iter().filter(|n| !header_a.contains(n)) {
        out.push(change(file, format!("column {name}"), ABSENT, "present"));
    }
    let rows = a.len().max(b.len());
    for r in 1..rows {
        let (row_a, row_b) = (a.get(r), b.get(r));
        let label = row_label(r, row_a.or(row_b).unwrap_or(&empty));
        match (row_a, row_b) {
            (Some(x), Some(y)) => {
                for (ca, name) in header_a.iter().enumerate() {
                    let Some(cb) = header_b.iter().position(|n| n == name) else {
                        continue;
                    };
                    let (va, vb) = (x.get(ca), y.get(cb));
                    if !matches!((va, vb), (Some(va), Some(vb)) if agree(va, vb, tol)) {
                        out.push(change(
                            file,
                            format!("{label}, column {name}"),
                            va.map_or(ABSENT, String::as_str),
                            vb.map_or(ABSENT, String::as_str),
                        ));
                    }
                }
            }
            (Some(x), None) => out.push(change(file, label, &x.join(","), ABSENT)),
            (None, Some(y)) => out.push(change(file, label, ABSENT, &y.join(","))),
            (None, None) => {}
        }
    }
}

fn row_label(index: usize, row: &[String]) -> String {
    let keys: Vec<&str> = row
        .iter()
        .take_while(|cell| cell.parse::<f64>().is_err())
        .take(3)
        .map(String::as_str)
        .collect();
    let mut label = format!("row {index}");
    if !keys.is_empty() {
        let _ = write!(label, " [{}]", keys.join(", "));
    }
    label
}

/// Whether two values agree under `tol` (see the module docs).
pub(crate) fn agree(a: &str, b: &str, tol: Tolerance) -> bool {
    if a == b {
        return true;
    }
    let Tolerance::Relative(tol) = tol else {
        return false;
    };
    let (ta, tb) = (tokens(a), tokens(b));
    ta.len() == tb.len()
        && ta.iter().zip(&tb).all(|(x, y)| match (x, y) {
            (Token::Number(x), Token::Number(y)) => {
                x == y || (x - y).abs() <= tol * x.abs().max(y.abs())
            }
            (Token::Text(x), Token::Text(y)) => x == y,
            _ => false,
        })
}

#[derive(Debug, PartialEq)]
enum Token<'a> {
    Number(f64),
    Text(&'a str),
}

/// Splits text into decimal numbers (`-1.5e-3`, `12`, `.5`) and the text between them.
fn tokens(text: &str) -> Vec<Token<'_>> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let (mut i, mut text_start) = (0, 0);
    while i < bytes.len() {
        let starts_number = bytes[i].is_ascii_digit()
            || (matches!(bytes[i], b'-' | b'+' | b'.')
                && bytes
                    .get(i + 1)
                    .is_some_and(|b| b.is_ascii_digit() || *b == b'.'));
        // A digit glued to a word (`E_1`, `fig2`) is text.
        let after_word = i > 0 && (bytes[i - 1].is_ascii_alphabetic() || bytes[i - 1] == b'_');
        if !starts_number || after_word {
            i += 1;
            continue;
        }
        let mut end = i + 1;
        while end < bytes.len() {
            let b = bytes[end];
            let exponent_sign = matches!(b, b'-' | b'+') && matches!(bytes[end - 1], b'e' | b'E');
            if b.is_ascii_digit() || b == b'.' || matches!(b, b'e' | b'E') || exponent_sign {
                end += 1;
            } else {
                break;
            }
        }
        // Shrink to the longest prefix that parses (`3.` of `3.` at a sentence end, `1e` ...).
        let mut parsed = None;
        while end > i {
            if let Ok(value) = text[i..end].parse::<f64>() {
                parsed = Some(value);
                break;
            }
            end -= 1;
        }
        match parsed {
            Some(value) => {
                if text_start < i {
                    out.push(Token::Text(&text[text_start..i]));
                }
                out.push(Token::Number(value));
                i = end;
                text_start = end;
            }
            None => i += 1,
        }
    }
    if text_start < bytes.len() {
        out.push(Token::Text(&text[text_start..]));
    }
    out
}

/// The changes as a report, one line each, grouped by file, with a count.
pub(crate) fn report(changes: &[Change]) -> String {
    let mut out = String::new();
    let mut file = "";
    for c in changes {
        if c.file != file {
            file = &c.file;
            let _ = writeln!(out, "{file}:");
        }
        let _ = writeln!(out, "  {}: {} -> {}", c.place, c.old, c.new);
    }
    let files: BTreeSet<&str> = changes.iter().map(|c| c.file.as_str()).collect();
    let _ = writeln!(
        out,
        "{} value(s) moved in {} file(s)",
        changes.len(),
        files.len()
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_needs_the_same_text_and_relative_compares_numbers_in_text() {
        assert!(agree("2.87", "2.87", Tolerance::Exact));
        assert!(!agree("2.87", "2.870", Tolerance::Exact));
        assert!(!agree("0.1", "0.10000000000000002", Tolerance::Exact));
        let tol = Tolerance::Relative(1e-9);
        assert!(agree("0.1", "0.10000000000000002", tol));
        assert!(!agree("0.1", "0.1001", tol));
        assert!(agree("< 0.03", "< 0.030000000000000002", tol));
        assert!(!agree("< 0.03", "> 0.03", tol));
        assert!(agree(
            "surge between 12.5 and 13.1 %",
            "surge between 12.5 and 13.1 %",
            tol
        ));
        assert!(!agree(
            "surge between 12.5 and 13.1 %",
            "surge between 12.5 and 13.2 %",
            tol
        ));
        assert!(!agree("E_1", "E_2", tol));
        assert!(agree("-1.5e-3", "-0.0015", tol));
        assert!(!agree("1", "1 2", tol));
    }

    #[test]
    fn splits_numbers_from_text() {
        assert_eq!(
            tokens("a -1.5e-3, E_1 x2 .5"),
            [
                Token::Text("a "),
                Token::Number(-1.5e-3),
                Token::Text(", E_1 x2 "),
                Token::Number(0.5)
            ]
        );
    }

    #[test]
    fn reads_quoted_csv() {
        let rows = parse_csv("a,b\r\n\"x, \"\"y\"\"\",2\n3,\n");
        assert_eq!(rows, [vec!["a", "b"], vec!["x, \"y\"", "2"], vec!["3", ""]]);
    }

    #[test]
    fn reports_moved_cells_by_row_and_column() {
        let old = "design,signal,mdf_pct,delay_secs\nclassical,alpha,2.99,4\nrobust,alpha,1.5,3\n";
        let new = "design,signal,delay_secs,mdf_pct\nclassical,alpha,4,3.01\nrobust,alpha,3,1.5\nx,y,1,1\n";
        let mut changes = Vec::new();
        compare_files("t.csv", old, new, Tolerance::Exact, &mut changes).unwrap();
        assert_eq!(
            changes,
            [
                change(
                    "t.csv",
                    "row 1 [classical, alpha], column mdf_pct".into(),
                    "2.99",
                    "3.01"
                ),
                change("t.csv", "row 3 [x, y]".into(), ABSENT, "x,y,1,1"),
            ]
        );
    }

    #[test]
    fn compares_json_by_path_and_skips_timing_and_provenance() {
        let old = r#"{"table2": {"classical": [1.5, 2]}, "timing": {"total": 1}, "gone": 1}"#;
        let new = r#"{"provenance": {"git_commit": "abc"}, "table2": {"classical": [1.5, 2.5, 3]}, "timing": {"total": 2}}"#;
        let mut changes = Vec::new();
        compare_files("summary.json", old, new, Tolerance::Exact, &mut changes).unwrap();
        assert_eq!(
            changes,
            [
                change("summary.json", "table2.classical[1]".into(), "2", "2.5"),
                change("summary.json", "table2.classical[2]".into(), ABSENT, "3"),
                change("summary.json", "gone".into(), "1", ABSENT),
            ]
        );
        // Elsewhere a `timing` member is compared like any other.
        let mut changes = Vec::new();
        compare_files("models.json", old, new, Tolerance::Exact, &mut changes).unwrap();
        assert!(changes.iter().any(|c| c.place == "timing.total"));
    }

    #[test]
    fn the_snapshot_of_summary_json_drops_timing_only() {
        let run = "{\n  \"a\": 1,\n  \"provenance\": {},\n  \"timing\": {\n    \"total_secs\": 3.2\n  }\n}\n";
        let kept = snapshot_content("summary.json", run).unwrap();
        assert_eq!(kept, "{\n  \"a\": 1,\n  \"provenance\": {}\n}\n");
        assert_eq!(snapshot_content("table1.csv", "x\n").unwrap(), "x\n");
    }

    #[test]
    fn compares_directories_and_reports_files_that_appear_or_disappear() {
        let base = std::env::temp_dir().join(format!("xtask-snapshot-{}", std::process::id()));
        let (old, new) = (base.join("old"), base.join("new"));
        for (dir, files) in [
            (&old, &[("a.csv", "x\n1\n"), ("gone.json", "{}")][..]),
            (
                &new,
                &[
                    ("a.csv", "x\n2\n"),
                    ("figures/new.csv", "y\n"),
                    ("b.png", ""),
                ][..],
            ),
        ] {
            for (name, text) in files {
                let path = dir.join(name);
                std::fs::create_dir_all(path.parent().unwrap()).unwrap();
                std::fs::write(path, text).unwrap();
            }
        }
        let changes = compare_dirs(&old, &new, Tolerance::Exact).unwrap();
        std::fs::remove_dir_all(&base).unwrap();
        assert_eq!(
            changes,
            [
                change("a.csv", "row 1, column x".into(), "1", "2"),
                change("figures/new.csv", "the file".into(), ABSENT, "present"),
                change("gone.json", "the file".into(), "present", ABSENT),
            ]
        );
    }
}
