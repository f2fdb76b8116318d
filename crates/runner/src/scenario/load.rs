//! Reading a scenario: the file (bounded before it is read), its text (UTF-8), the TOML document
//! (shape checks, then deserialisation into [`crate::spec`]) and the validation into a
//! [`Scenario`].

use std::io::Read as _;
use std::path::Path;

use super::error::{Doc, ScenarioError, grouped};
use super::types::Scenario;
use super::{diagnose, limits, validate};
use crate::locate::{KeyPath, Locator, line_col};
use crate::spec::ScenarioToml;

/// Reads and validates a scenario file.
///
/// # Errors
/// [`ScenarioError::Io`] if the file cannot be read, [`ScenarioError::Invalid`] (file, line,
/// column, key) for a file over [`limits::MAX_FILE_BYTES`], text that is not UTF-8, and anything
/// [`parse`] rejects.
pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
    let shown = path.display().to_string();
    let io_error = |source| ScenarioError::Io {
        path: shown.clone(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io_error)?;
    let file_len = file.metadata().map_or(0, |meta| meta.len());
    // Read at most one byte past the limit: a huge file (or an endless device) is refused unread.
    let mut bytes = Vec::new();
    file.take(limits::MAX_FILE_BYTES as u64 + 1)
        .read_to_end(&mut bytes)
        .map_err(io_error)?;
    if bytes.len() > limits::MAX_FILE_BYTES {
        return Err(too_large(&shown, file_len.max(bytes.len() as u64)));
    }
    let source = match String::from_utf8(bytes) {
        Ok(text) => text,
        Err(err) => return Err(not_utf8(&shown, &err)),
    };
    parse(&shown, &source)
}

/// Validates scenario text; `path` is only used in messages.
///
/// Every rule that depends only on the scenario is checked here (scenarios/README.md lists them
/// next to their keys), including the plant's and fdd's own validation of the settings a run
/// builds from it, and the work limits of [`limits`].
///
/// # Errors
/// [`ScenarioError::Invalid`] naming the file, line, column and key of the first problem.
pub fn parse(path: &str, source: &str) -> Result<Scenario, ScenarioError> {
    if source.len() > limits::MAX_FILE_BYTES {
        return Err(too_large(path, source.len() as u64));
    }
    let doc = Doc::new(path, source);
    diagnose::check_shapes(&doc)?;
    let toml: ScenarioToml =
        toml::from_str(source).map_err(|err| diagnose::toml_error(&doc, &err))?;
    validate::scenario(&doc, toml)
}

/// The error for a file of `len` bytes, over [`limits::MAX_FILE_BYTES`].
fn too_large(path: &str, len: u64) -> ScenarioError {
    ScenarioError::Invalid {
        path: path.to_owned(),
        line: 1,
        column: 1,
        key: KeyPath::root().to_string(),
        message: format!(
            "the file has {} bytes, more than the limit of {} bytes",
            grouped(u128::from(len)),
            grouped(limits::MAX_FILE_BYTES as u128)
        ),
    }
}

/// The error for bytes that are not UTF-8: the position of the first invalid byte, and the key
/// written there (the valid prefix is unchanged by a lossy conversion).
fn not_utf8(path: &str, err: &std::string::FromUtf8Error) -> ScenarioError {
    let offset = err.utf8_error().valid_up_to();
    let text = String::from_utf8_lossy(err.as_bytes()).into_owned();
    let (line, column) = line_col(&text, offset);
    let key = Locator::new(&text).path_at(&(offset..offset + 1));
    ScenarioError::Invalid {
        path: path.to_owned(),
        line,
        column,
        key: key.to_string(),
        message: "the file is not valid UTF-8".to_owned(),
    }
}
