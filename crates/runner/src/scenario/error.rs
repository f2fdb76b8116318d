//! The scenario error, and the document being loaded that turns a key path into the file, line
//! and column of a [`ScenarioError::Invalid`].

use crate::locate::{KeyPath, Locator, MAX_SHOWN_CHARS, line_col, shorten};

/// A scenario error with its position in the file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file cannot be read.
    #[error("{path}: cannot read the scenario: {source}")]
    Io {
        /// File path as given.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
    /// The file is malformed or a value is invalid.
    #[error("{path}:{line}:{column}: {key}: {message}")]
    Invalid {
        /// File path as given.
        path: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// Dotted key path (`records.test.seeds`), long keys shortened.
        key: String,
        /// What is wrong (one line, user text in it shortened).
        message: String,
    },
}

/// Result of the loader's steps.
pub(crate) type Res<T> = Result<T, ScenarioError>;

/// Longest message, characters: a backstop, every piece of user text in a message is already
/// shortened where it is quoted (see [`quoted`]).
const MAX_MESSAGE_CHARS: usize = 2_000;

/// The scenario text being loaded: its name in messages, the source and a locator over it.
pub(crate) struct Doc<'s> {
    pub(crate) path: &'s str,
    pub(crate) source: &'s str,
    pub(crate) locator: Locator<'s>,
}

impl<'s> Doc<'s> {
    /// `source`, shown as `path` in messages.
    pub(crate) fn new(path: &'s str, source: &'s str) -> Self {
        Self {
            path,
            source,
            locator: Locator::new(source),
        }
    }

    /// An error at byte `offset` (line 1, column 1 without one), naming `key`.
    pub(crate) fn err_at(
        &self,
        key: &KeyPath,
        offset: Option<usize>,
        message: impl Into<String>,
    ) -> ScenarioError {
        let (line, column) = offset.map_or((1, 1), |off| line_col(self.source, off));
        ScenarioError::Invalid {
            path: self.path.to_owned(),
            line,
            column,
            key: key.to_string(),
            message: one_line(&message.into()),
        }
    }

    /// An error at `key`, or at the deepest part of it written in the file.
    pub(crate) fn err(&self, key: &KeyPath, message: impl Into<String>) -> ScenarioError {
        let offset = self.locator.span(key).map(|span| span.start);
        self.err_at(key, offset, message)
    }
}

/// User text in backticks for a message, shortened when long: `` `text` `` or
/// `` `first characters…` (N characters) ``.
pub(crate) fn quoted(text: &str) -> String {
    let n_chars = text.chars().count();
    if n_chars <= MAX_SHOWN_CHARS {
        format!("`{text}`")
    } else {
        format!(
            "`{}` ({} characters)",
            shorten(text),
            grouped(n_chars as u128)
        )
    }
}

/// `message` on one line and at most [`MAX_MESSAGE_CHARS`] characters.
fn one_line(message: &str) -> String {
    let flat = message.replace(['\n', '\r'], " ");
    if flat.chars().count() <= MAX_MESSAGE_CHARS {
        return flat;
    }
    let mut cut: String = flat.chars().take(MAX_MESSAGE_CHARS).collect();
    cut.push('…');
    cut
}

/// A sample count with thousands separators, exact below 2^53 (`10,001,300`); larger or
/// non-finite counts in scientific notation.
pub(crate) fn count_text(samples: f64) -> String {
    const EXACT: f64 = 9_007_199_254_740_992.0;
    if samples.is_finite() && samples.abs() < EXACT {
        grouped(samples.round() as u128)
    } else {
        format!("{samples:.3e}")
    }
}

/// `n` with thousands separators (`1,000,000`).
pub(crate) fn grouped(n: u128) -> String {
    let digits = n.to_string();
    let mut out = String::with_capacity(digits.len() + digits.len() / 3);
    for (idx, digit) in digits.chars().enumerate() {
        if idx > 0 && (digits.len() - idx).is_multiple_of(3) {
            out.push(',');
        }
        out.push(digit);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_are_grouped_by_thousands() {
        assert_eq!(grouped(0), "0");
        assert_eq!(grouped(999), "999");
        assert_eq!(grouped(1_000), "1,000");
        assert_eq!(grouped(10_001_300), "10,001,300");
        assert_eq!(count_text(1.0e7), "10,000,000");
        assert_eq!(count_text(f64::INFINITY), "inf");
        assert_eq!(count_text(1.0e300), "1.000e300");
    }

    #[test]
    fn long_messages_are_cut_to_one_short_line() {
        let long = "x\ny".repeat(5_000);
        let shown = one_line(&long);
        assert!(!shown.contains('\n'));
        assert_eq!(shown.chars().count(), MAX_MESSAGE_CHARS + 1);
        assert_eq!(quoted("abc"), "`abc`");
        assert!(quoted(&"k".repeat(500_000)).len() < 100);
    }
}
