//! Source positions for scenario errors: turns a key path (`records.test.seeds`, `faults[2].kind`)
//! or a byte span into the line and column a user can jump to, and shows keys short and on one
//! line.

use std::borrow::Cow;
use std::ops::Range;

use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// One step of a key path: a table key or an array index.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Seg {
    /// A key of a table.
    Key(String),
    /// An element of an array (0-based).
    Index(usize),
}

/// A dotted key path such as `faults[1].size_pct`.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub(crate) struct KeyPath(pub(crate) Vec<Seg>);

impl KeyPath {
    /// The root (the whole file).
    #[must_use]
    pub(crate) fn root() -> Self {
        Self(Vec::new())
    }

    /// This path extended by a key.
    #[must_use]
    pub(crate) fn key(&self, key: &str) -> Self {
        let mut segs = self.0.clone();
        segs.push(Seg::Key(key.to_owned()));
        Self(segs)
    }

    /// This path extended by an array index.
    #[must_use]
    pub(crate) fn index(&self, idx: usize) -> Self {
        let mut segs = self.0.clone();
        segs.push(Seg::Index(idx));
        Self(segs)
    }
}

impl std::fmt::Display for KeyPath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.0.is_empty() {
            return write!(f, "(top level)");
        }
        for (seg_idx, seg) in self.0.iter().enumerate() {
            if seg_idx > 0 && matches!(seg, Seg::Key(_)) {
                write!(f, ".")?;
            }
            match seg {
                // A key that is not bare (empty, dotted, spaces, control characters) is shown
                // quoted and escaped, so that the path stays unambiguous and on one line; a long
                // key is shortened (and quoted, as it is no longer the key itself).
                Seg::Key(key) if is_bare(key) && key.chars().count() <= MAX_SHOWN_CHARS => {
                    write!(f, "{key}")?;
                }
                Seg::Key(key) => write!(f, "{:?}", shorten(key))?,
                Seg::Index(idx) => write!(f, "[{idx}]")?,
            }
        }
        Ok(())
    }
}

impl KeyPath {
    /// The last segment, when it is a key.
    #[must_use]
    pub(crate) fn last_key(&self) -> Option<&str> {
        match self.0.last() {
            Some(Seg::Key(key)) => Some(key),
            _ => None,
        }
    }
}

/// Longest user text (a key, a name, a value) shown whole in a message, characters.
pub(crate) const MAX_SHOWN_CHARS: usize = 48;

/// Characters kept of a text longer than [`MAX_SHOWN_CHARS`].
const SHORTENED_CHARS: usize = 32;

/// `text` itself if it has at most [`MAX_SHOWN_CHARS`] characters, else its first characters and
/// `…`, so that a 500,000-character key gives a short message.
#[must_use]
pub(crate) fn shorten(text: &str) -> Cow<'_, str> {
    if text.chars().count() <= MAX_SHOWN_CHARS {
        return Cow::Borrowed(text);
    }
    let mut short: String = text.chars().take(SHORTENED_CHARS).collect();
    short.push('…');
    Cow::Owned(short)
}

/// Whether `key` is a TOML bare key (`A-Za-z0-9_-`, not empty).
fn is_bare(key: &str) -> bool {
    !key.is_empty()
        && key
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

/// 1-based line and column of a byte offset (columns count characters).
#[must_use]
pub(crate) fn line_col(source: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(source.len());
    let mut line = 1;
    let mut line_start = 0;
    for (idx, ch) in source.char_indices() {
        if idx >= offset {
            break;
        }
        if ch == '\n' {
            line += 1;
            line_start = idx + 1;
        }
    }
    let column = source
        .get(line_start..offset)
        .map_or(1, |prefix| prefix.chars().count() + 1);
    (line, column)
}

/// A parsed document that answers "where is this key".
pub(crate) struct Locator<'s> {
    source: &'s str,
    root: Spanned<DeTable<'s>>,
}

impl<'s> Locator<'s> {
    /// Parses `source`; a document with syntax errors is parsed with the parser's best-effort
    /// recovery, so that the key around a syntax error can still be named.
    #[must_use]
    pub(crate) fn new(source: &'s str) -> Self {
        let (root, _errors) = DeTable::parse_recoverable(source);
        Self { source, root }
    }

    /// Byte span of the deepest part of `path` present in the document: the value of the key if
    /// it exists, else its nearest existing parent; `None` for the root.
    #[must_use]
    pub(crate) fn span(&self, path: &KeyPath) -> Option<Range<usize>> {
        let root = &self.root;
        let mut best: Option<Range<usize>> = None;
        let mut table: Option<&DeTable<'s>> = Some(root.get_ref());
        let mut value: Option<&Spanned<DeValue<'s>>> = None;
        for seg in &path.0 {
            let next = match (seg, table, value) {
                (Seg::Key(key), Some(tab), _) => tab
                    .iter()
                    .find(|(k, _)| k.get_ref().as_ref() == key.as_str())
                    .map(|(k, v)| {
                        best = Some(k.span());
                        v
                    }),
                (Seg::Index(idx), _, Some(val)) => val.get_ref().get(*idx).inspect(|v| {
                    best = Some(v.span());
                }),
                _ => None,
            };
            let Some(next) = next else { break };
            value = Some(next);
            table = match next.get_ref() {
                DeValue::Table(tab) => Some(tab),
                _ => None,
            };
        }
        best
    }

    /// The value at exactly `path`, if the document has one (`None` for the root).
    #[must_use]
    pub(crate) fn value(&self, path: &KeyPath) -> Option<&Spanned<DeValue<'s>>> {
        let (first, rest) = path.0.split_first()?;
        let Seg::Key(first) = first else { return None };
        let mut value = self
            .root
            .get_ref()
            .iter()
            .find(|(k, _)| k.get_ref().as_ref() == first.as_str())
            .map(|(_, v)| v)?;
        for seg in rest {
            value = match (seg, value.get_ref()) {
                (Seg::Key(key), DeValue::Table(table)) => table
                    .iter()
                    .find(|(k, _)| k.get_ref().as_ref() == key.as_str())
                    .map(|(_, v)| v)?,
                (Seg::Index(idx), DeValue::Array(items)) => items.get(*idx)?,
                _ => return None,
            };
        }
        Some(value)
    }

    /// The key path of the deepest key whose key or value contains the byte span `span` (used to
    /// name the key of a deserialisation error that only carries a span). Table values only span
    /// their header, so the search visits every entry rather than descending by containment; and
    /// only an inline table contains what lies inside it (a recovered document after a broken
    /// header can give the next table a span from that header on).
    #[must_use]
    pub(crate) fn path_at(&self, span: &Range<usize>) -> KeyPath {
        let mut best = (0, KeyPath::root());
        visit_table(
            self.root.get_ref(),
            &KeyPath::root(),
            &mut |path, key_span, value| {
                let key_hit = key_span.is_some_and(|key_span| contains(&key_span, span));
                let value_hit = contains(&value.span(), span)
                    && (!matches!(value.get_ref(), DeValue::Table(_))
                        || self.text(value).starts_with('{'));
                if (key_hit || value_hit) && path.0.len() >= best.0 {
                    best = (path.0.len(), path.clone());
                }
            },
        );
        best.1
    }

    /// The path of the deepest table (or array-of-tables element) whose value spans exactly
    /// `span`, the root for the root's (empty) span: the table a "missing field" error is about.
    #[must_use]
    pub(crate) fn table_spanning(&self, span: &Range<usize>) -> Option<KeyPath> {
        let mut found = (self.root.span() == *span).then(KeyPath::root);
        visit_table(
            self.root.get_ref(),
            &KeyPath::root(),
            &mut |path, _, value| {
                if matches!(value.get_ref(), DeValue::Table(_)) && value.span() == *span {
                    found = Some(path.clone());
                }
            },
        );
        found
    }

    /// The path of the last `[table]` or `[[array]]` header that ends before `offset` (the root if
    /// none): the table that a key written at `offset` belongs to, unless it is inline.
    #[must_use]
    pub(crate) fn header_before(&self, offset: usize) -> KeyPath {
        let mut best: (usize, KeyPath) = (0, KeyPath::root());
        visit_table(
            self.root.get_ref(),
            &KeyPath::root(),
            &mut |path, _, value| {
                let span = value.span();
                let is_header = matches!(value.get_ref(), DeValue::Table(_))
                    && self.text(value).starts_with('[');
                if is_header && span.end <= offset && span.start >= best.0 {
                    best = (span.start, path.clone());
                }
            },
        );
        best.1
    }

    /// The source text of a value (empty if its span is not a valid range of the source).
    fn text(&self, value: &Spanned<DeValue<'s>>) -> &'s str {
        self.source.get(value.span()).unwrap_or_default()
    }
}

/// Calls `f(path, key span, value)` on every value below `table` (depth-first, at most
/// [`MAX_DEPTH`] levels; array elements have no key span).
fn visit_table<'s>(table: &DeTable<'s>, path: &KeyPath, f: &mut Visitor<'_, 's>) {
    for (key, value) in table {
        visit_value(value, &path.key(key.get_ref()), Some(key.span()), f);
    }
}

type Visitor<'f, 's> = dyn FnMut(&KeyPath, Option<Range<usize>>, &Spanned<DeValue<'s>>) + 'f;

fn visit_value<'s>(
    value: &Spanned<DeValue<'s>>,
    path: &KeyPath,
    key_span: Option<Range<usize>>,
    f: &mut Visitor<'_, 's>,
) {
    if path.0.len() > MAX_DEPTH {
        return;
    }
    f(path, key_span, value);
    match value.get_ref() {
        DeValue::Table(table) => visit_table(table, path, f),
        DeValue::Array(items) => {
            for (idx, item) in items.iter().enumerate() {
                visit_value(item, &path.index(idx), None, f);
            }
        }
        _ => {}
    }
}

/// Scenario files are shallow; a hostile, deeply nested document is not searched past this depth.
const MAX_DEPTH: usize = 64;

fn contains(outer: &Range<usize>, inner: &Range<usize>) -> bool {
    outer.start <= inner.start && inner.end <= outer.end && outer.start < outer.end
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str = "a = 1\n[b]\nc = [1, 2, 3]\n[[f]]\nk = \"x\"\n[[f]]\nk = \"y\"\n";

    #[test]
    fn line_col_counts_from_one() {
        assert_eq!(line_col(DOC, 0), (1, 1));
        assert_eq!(line_col(DOC, 6), (2, 1));
        assert_eq!(line_col(DOC, 8), (2, 3));
    }

    #[test]
    fn spans_of_nested_keys_and_indices() {
        let loc = Locator::new(DOC);
        let span = loc
            .span(&KeyPath::root().key("b").key("c").index(1))
            .unwrap();
        assert_eq!(&DOC[span.clone()], "2");
        assert_eq!(line_col(DOC, span.start), (3, 9));
        let span = loc
            .span(&KeyPath::root().key("f").index(1).key("k"))
            .unwrap();
        assert_eq!(line_col(DOC, span.start).0, 7);
        // A missing key falls back to its parent.
        let span = loc.span(&KeyPath::root().key("b").key("zz")).unwrap();
        assert_eq!(&DOC[span], "b");
    }

    #[test]
    fn values_tables_and_headers() {
        let loc = Locator::new(DOC);
        let path = KeyPath::root().key("f").index(1).key("k");
        let value = loc.value(&path).unwrap();
        assert_eq!(&DOC[value.span()], "\"y\"");
        assert!(loc.value(&KeyPath::root().key("b").key("zz")).is_none());
        assert!(loc.value(&KeyPath::root()).is_none());
        // The table whose value spans exactly a header; the root spans nothing.
        let header = DOC.find("[b]").unwrap();
        assert_eq!(
            loc.table_spanning(&(header..header + 3)),
            Some(KeyPath::root().key("b"))
        );
        assert_eq!(loc.table_spanning(&(0..0)), Some(KeyPath::root()));
        // The last header that ends before an offset.
        let at = DOC.find("k = \"y\"").unwrap();
        assert_eq!(loc.header_before(at).to_string(), "f[1]");
        assert_eq!(loc.header_before(2).to_string(), "(top level)");
    }

    #[test]
    fn keys_that_are_not_bare_are_quoted() {
        let path = KeyPath::root()
            .key("a")
            .key("")
            .key("b.c")
            .key("d\ne")
            .index(0);
        assert_eq!(path.to_string(), "a.\"\".\"b.c\".\"d\\ne\"[0]");
        assert_eq!(path.last_key(), None);
        assert_eq!(KeyPath::root().key("x").last_key(), Some("x"));
    }

    #[test]
    fn long_keys_are_shortened() {
        let long = "k".repeat(500_000);
        let shown = KeyPath::root().key("plant").key(&long).to_string();
        assert_eq!(shown, format!("plant.\"{}…\"", "k".repeat(SHORTENED_CHARS)));
        let bare = "b".repeat(MAX_SHOWN_CHARS);
        assert_eq!(KeyPath::root().key(&bare).to_string(), bare);
        assert_eq!(shorten("short"), "short");
    }

    #[test]
    fn a_document_with_syntax_errors_is_still_located() {
        let source = "a = 1\n[t]\nb = 2\nc =\n";
        let loc = Locator::new(source);
        let span = loc.span(&KeyPath::root().key("t").key("b")).unwrap();
        assert_eq!(&source[span], "b");
    }

    #[test]
    fn path_of_a_span() {
        let loc = Locator::new(DOC);
        let at = DOC.find("\"y\"").unwrap();
        assert_eq!(loc.path_at(&(at..at + 3)).to_string(), "f[1].k");
        assert_eq!(KeyPath::root().to_string(), "(top level)");
    }
}
