//! From TOML and serde errors to the key the user must edit: the shape checks that run before
//! deserialisation (an array where the schema has a table), and the translation of a
//! deserialisation error (which carries a message and a byte span) into a key path, a position
//! and a message that says what was expected.
//!
//! The span of a `[header]` table is its header only, so an error about such a table is named
//! from the header's own text; a TOML date/time reaches serde as a map, so an error about one is
//! told as a date/time.

use std::ops::Range;

use toml::Spanned;
use toml::de::DeValue;

use super::error::{Doc, Res, ScenarioError, quoted};
use crate::locate::{KeyPath, Seg};

/// The keys whose value is a table of the schema. Serde also reads a struct from an array, by
/// position, so an array given for one of these must be refused before deserialisation (it would
/// otherwise be accepted, `noise = [2.0]` as `noise.scale = 2`, or refused with a misleading message).
const TABLE_KEYS: [&[&str]; 16] = [
    &["plant"],
    &["plant", "disturbances"],
    &["noise"],
    &["programme"],
    &["records"],
    &["records", "identification"],
    &["records", "validation"],
    &["records", "calibration"],
    &["records", "test"],
    &["clustering"],
    &["identification"],
    &["observers"],
    &["thresholds"],
    &["mdf"],
    &["regimes"],
    &["outputs"],
];

/// The keys whose value is a table of user-named keys.
const MAP_KEYS: [&[&str]; 3] = [
    &["plant", "params"],
    &["noise", "sigma"],
    &["noise", "sigma_pct"],
];

/// The keys whose value is an array of tables.
const ARRAY_OF_TABLES_KEYS: [&str; 1] = ["faults"];

/// The key TOML's deserialiser gives a date/time when it hands it over as a map.
const DATETIME_FIELD: &str = "$__toml_private_datetime";

/// Refuses an array where the schema has a table (see [`TABLE_KEYS`]), and a `[[faults]]`
/// element that is an array.
pub(crate) fn check_shapes(doc: &Doc<'_>) -> Res<()> {
    let faults = KeyPath::root().key("faults");
    let n_faults = match doc.locator.value(&faults).map(Spanned::get_ref) {
        Some(DeValue::Array(items)) => items.len(),
        _ => 0,
    };
    let tables = TABLE_KEYS
        .iter()
        .map(|segs| segs.iter().fold(KeyPath::root(), |path, seg| path.key(seg)))
        .chain((0..n_faults).map(|idx| faults.index(idx)));
    for path in tables {
        if let Some(DeValue::Array(_)) = doc.locator.value(&path).map(Spanned::get_ref) {
            return Err(doc.err(&path, "invalid type: array, expected a table"));
        }
    }
    Ok(())
}

/// The located error of a deserialisation error.
pub(crate) fn toml_error(doc: &Doc<'_>, err: &toml::de::Error) -> ScenarioError {
    let span = err.span();
    let message = plain_words(err.message().trim_end_matches('.'));
    let at = span.as_ref().map(|s| s.start);
    // Missing keys: name the key in the table that lacks it (the error spans that table).
    if let Some(name) = between(&message, "missing field `", "`")
        && let Some(table) = span.as_ref().and_then(|s| doc.locator.table_spanning(s))
    {
        return doc.err_at(&table.key(name), at, message);
    }
    let Some(span) = span else {
        return doc.err_at(&KeyPath::root(), None, message);
    };
    // A `[header]` or `[[header]]` where the schema has a value: the header is the key.
    if let Some((path, found)) = header_at(doc, &span)
        && let Some(expected) = expected_instead(&message, found)
    {
        return doc.err_at(&path, at, wrong_shape(&path, &expected, found, true));
    }
    let key = doc.locator.path_at(&span);
    if message == "duplicate key" {
        let (key, name) = duplicate_key(doc, key, &span);
        return doc.err_at(&key, at, format!("duplicate key {}", quoted(name)));
    }
    if let Some(name) = unknown_field(&message) {
        return unknown_key(doc, key, name, &message, &span);
    }
    if let Some(expected) = expected_instead(&message, "a table") {
        let datetime = doc
            .locator
            .value(&key)
            .and_then(|value| match value.get_ref() {
                DeValue::Datetime(datetime) => Some(datetime.to_string()),
                _ => None,
            });
        let text = match datetime {
            Some(datetime) => date_for_a_value(&datetime, &expected_at(&key, &expected)),
            None => wrong_shape(&key, &expected, "a table", false),
        };
        return doc.err_at(&key, at, text);
    }
    // Anything else outside every key (a syntax error): name the table it is written in.
    let key = if key.0.is_empty() {
        doc.locator.header_before(span.start)
    } else {
        key
    };
    doc.err_at(&key, at, message)
}

/// What serde expected where it found `found` (`a table`, which serde calls a map, also for a
/// date/time; or `an array of tables`, a sequence), in words; `an array` stands for an array of
/// tables at one of [`ARRAY_OF_TABLES_KEYS`] (see [`expected_at`]).
fn expected_instead(message: &str, found: &str) -> Option<String> {
    let prefix = match found {
        "a table" => "invalid type: map, expected ",
        _ => "invalid type: sequence, expected ",
    };
    let expected = message.strip_prefix(prefix)?;
    Some(
        match expected {
            "u64" | "u32" | "usize" => "a whole number",
            "f64" => "a number",
            "a boolean" => "`true` or `false`",
            "a sequence" => "an array",
            "a map" => "a table",
            other => other,
        }
        .to_owned(),
    )
}

/// `expected` at `path`, an array of tables where the schema has one.
fn expected_at(path: &KeyPath, expected: &str) -> String {
    if expected == "an array" && is_array_of_tables(path) {
        "an array of tables".to_owned()
    } else {
        expected.to_owned()
    }
}

/// Whether the schema has an array of tables at `path`.
fn is_array_of_tables(path: &KeyPath) -> bool {
    path.0.len() == 1
        && path
            .last_key()
            .is_some_and(|key| ARRAY_OF_TABLES_KEYS.contains(&key))
}

/// Serde's wording with the file-format type names replaced by what they are in the file.
fn plain_words(message: &str) -> String {
    let mut text = message.to_owned();
    while let Some(start) = text.find("struct ") {
        let rest = &text[start + "struct ".len()..];
        let len = rest
            .find(|c: char| !c.is_ascii_alphanumeric() && c != '_')
            .unwrap_or(rest.len());
        text.replace_range(start..start + "struct ".len() + len, "a table");
    }
    text
}

/// The text between `prefix` (at the start of `message`) and the last `end` after it.
fn between<'m>(message: &'m str, prefix: &str, end: &str) -> Option<&'m str> {
    let rest = message.strip_prefix(prefix)?;
    rest.rfind(end).map(|stop| &rest[..stop])
}

/// The name of an unknown key in serde's `unknown field `name`, expected ...` (the name may hold
/// backticks, the list after it does not hold `, expected` or `, there are`).
fn unknown_field(message: &str) -> Option<&str> {
    let rest = message.strip_prefix("unknown field `")?;
    let stop = rest
        .rfind("`, expected")
        .or_else(|| rest.rfind("`, there are"))?;
    Some(&rest[..stop])
}

/// An unknown key: the error at the key itself (the error usually spans it already), with the
/// name shortened.
fn unknown_key(
    doc: &Doc<'_>,
    key: KeyPath,
    name: &str,
    message: &str,
    span: &Range<usize>,
) -> ScenarioError {
    let rest = message
        .get("unknown field `".len() + name.len() + 1..)
        .unwrap_or_default();
    if name == DATETIME_FIELD {
        return doc.err_at(&key, Some(span.start), date_for_a_value("", "a table"));
    }
    let text = format!("unknown field {}{rest}", quoted(name));
    let candidate = if key.last_key() == Some(name) {
        key
    } else {
        key.key(name)
    };
    if let Some(found) = doc.locator.span(&candidate)
        && doc
            .source
            .get(found.clone())
            .is_some_and(|written| written.trim_matches('"') == name)
    {
        return doc.err_at(&candidate, Some(found.start), text);
    }
    doc.err_at(&candidate, Some(span.start), text)
}

/// The message for a date/time (`datetime`, when known) given where `expected` was expected.
fn date_for_a_value(datetime: &str, expected: &str) -> String {
    let shown = if datetime.is_empty() {
        String::new()
    } else {
        format!(" ({})", quoted(datetime))
    };
    format!("a date/time{shown} was given where {expected} was expected")
}

/// The message for `found` (a table, an array of tables) written at `path` where the schema has
/// `expected`; with `header` (the table was written as a `[header]`), the line to write instead.
fn wrong_shape(path: &KeyPath, expected: &str, found: &str, header: bool) -> String {
    if is_array_of_tables(path) && expected == "an array" {
        return format!("`{path}` must be an array of tables: write `[[{path}]]`, not {found}");
    }
    if !header {
        return format!("`{path}` must be {expected}, not {found}");
    }
    if expected == "a table" {
        return format!("`{path}` must be a table: write `[{path}]`, not {found}");
    }
    let parent = KeyPath(path.0[..path.0.len().saturating_sub(1)].to_vec());
    let place = if parent.0.is_empty() {
        "at the top level".to_owned()
    } else {
        format!("in `[{parent}]`")
    };
    match path.last_key() {
        Some(name) => {
            format!("`{path}` must be {expected}, not {found}: write `{name} = ...` {place}")
        }
        None => format!("`{path}` must be {expected}, not {found}"),
    }
}

/// The key that a `[table]` or `[[array]]` header written at `span` makes a table (or an array
/// of tables) against the schema, and what it makes of it. A header `[a.b.c]` makes tables of `a`
/// and `a.b` too: the first of them that is not a table of the schema is the one at fault.
fn header_at(doc: &Doc<'_>, span: &Range<usize>) -> Option<(KeyPath, &'static str)> {
    // The error may span the whole header or a key within it.
    let line_start = doc
        .source
        .get(..span.start)?
        .rfind('\n')
        .map_or(0, |at| at + 1);
    let text = doc.source.get(line_start..)?.trim_start();
    let (inner, last) = if let Some(inner) = text.strip_prefix("[[") {
        (inner.split("]]").next()?, "an array of tables")
    } else {
        (text.strip_prefix('[')?.split(']').next()?, "a table")
    };
    let path = dotted(inner);
    let is_table = |len: usize| {
        let prefix = path.0.get(..len).unwrap_or_default();
        let named = |segs: &[&str]| {
            segs.len() == prefix.len()
                && segs
                    .iter()
                    .zip(prefix)
                    .all(|(seg, key)| matches!(key, Seg::Key(k) if k == seg))
        };
        TABLE_KEYS.iter().chain(&MAP_KEYS).any(|segs| named(segs))
    };
    match (1..=path.0.len()).find(|&len| !is_table(len)) {
        Some(culprit) if culprit < path.0.len() => {
            Some((KeyPath(path.0[..culprit].to_vec()), "a table"))
        }
        Some(_) => Some((path, last)),
        // Every part is a table of the schema: only `[[table]]` is wrong.
        None => (last == "an array of tables" && !path.0.is_empty()).then_some((path, last)),
    }
}

/// The key path of a dotted header text (`records.test`, `"records" . 'test'`).
fn dotted(text: &str) -> KeyPath {
    KeyPath(
        text.split('.')
            .map(|part| Seg::Key(part.trim().trim_matches(['"', '\'']).to_owned()))
            .collect(),
    )
}

/// The key path and name of a repeated key at byte span `dup`, given the path `at` of the
/// deepest entry around it: a repeated `[table]` header is named by its dotted keys, a key
/// inside an inline table within it, any other key within the last header before it.
fn duplicate_key<'s>(doc: &Doc<'s>, at: KeyPath, dup: &Range<usize>) -> (KeyPath, &'s str) {
    let name = doc
        .source
        .get(dup.clone())
        .unwrap_or_default()
        .trim_matches(['"', '\'']);
    let line_start = doc
        .source
        .get(..dup.start)
        .and_then(|text| text.rfind('\n'))
        .map_or(0, |at| at + 1);
    let before = doc.source.get(line_start..dup.end).unwrap_or_default();
    let key = if let Some(header) = before.trim_start().strip_prefix('[') {
        dotted(header.trim_start_matches('['))
    } else if at.last_key() == Some(name) {
        at
    } else if at.0.is_empty() {
        doc.locator.header_before(dup.start).key(name)
    } else {
        at.key(name)
    };
    (key, name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serde_words_become_file_words() {
        assert_eq!(
            plain_words("invalid type: integer `1`, expected struct PlantToml"),
            "invalid type: integer `1`, expected a table"
        );
        assert_eq!(
            expected_instead("invalid type: map, expected u64", "a table").as_deref(),
            Some("a whole number")
        );
        assert_eq!(
            expected_instead("invalid type: sequence, expected f64", "an array of tables")
                .as_deref(),
            Some("a number")
        );
        assert_eq!(
            expected_instead("invalid type: string, expected u64", "a table"),
            None
        );
        assert_eq!(
            unknown_field("unknown field `a`b`, expected one of `x`, `y`"),
            Some("a`b")
        );
        assert_eq!(
            unknown_field("unknown field `k`, there are no fields"),
            Some("k")
        );
        assert_eq!(dotted(" \"records\" . 'test' ").to_string(), "records.test");
    }

    #[test]
    fn wrong_shapes_say_what_to_write() {
        let faults = KeyPath::root().key("faults");
        assert_eq!(
            wrong_shape(&faults, "an array", "a table", true),
            "`faults` must be an array of tables: write `[[faults]]`, not a table"
        );
        let seeds = KeyPath::root().key("records").key("test").key("seeds");
        assert_eq!(
            wrong_shape(&seeds, "a whole number", "a table", true),
            "`records.test.seeds` must be a whole number, not a table: write `seeds = ...` in `[records.test]`"
        );
        let seed = KeyPath::root().key("seed");
        assert!(
            wrong_shape(&seed, "a whole number", "a table", true).ends_with("at the top level")
        );
        assert_eq!(
            wrong_shape(&seed, "a whole number", "a table", false),
            "`seed` must be a whole number, not a table"
        );
    }
}
