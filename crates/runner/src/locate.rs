//! Source positions for scenario errors: turns a key path (`records.test.seeds`, `faults[2].kind`)
//! or a byte span into the line and column a user can jump to.

use std::ops::Range;

use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// One step of a key path: a table key or an array index.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Seg {
    /// A key of a table.
    Key(String),
    /// An element of an array (0-based).
    Index(usize),
}

/// A dotted key path such as `faults[1].size_pct`.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct KeyPath(pub Vec<Seg>);

impl KeyPath {
    /// The root (the whole file).
    #[must_use]
    pub fn root() -> Self {
        Self(Vec::new())
    }

    /// This path extended by a key.
    #[must_use]
    pub fn key(&self, key: &str) -> Self {
        let mut segs = self.0.clone();
        segs.push(Seg::Key(key.to_owned()));
        Self(segs)
    }

    /// This path extended by an array index.
    #[must_use]
    pub fn index(&self, idx: usize) -> Self {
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
            match seg {
                Seg::Key(key) if seg_idx == 0 => write!(f, "{key}")?,
                Seg::Key(key) => write!(f, ".{key}")?,
                Seg::Index(idx) => write!(f, "[{idx}]")?,
            }
        }
        Ok(())
    }
}

/// 1-based line and column of a byte offset (columns count characters).
#[must_use]
pub fn line_col(source: &str, offset: usize) -> (usize, usize) {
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
pub struct Locator<'s> {
    root: Option<Spanned<DeTable<'s>>>,
}

impl<'s> Locator<'s> {
    /// Parses `source`; a document that does not parse locates nothing (its parse error carries its
    /// own span).
    #[must_use]
    pub fn new(source: &'s str) -> Self {
        Self {
            root: DeTable::parse(source).ok(),
        }
    }

    /// Byte span of the deepest part of `path` present in the document: the value of the key if
    /// it exists, else its nearest existing parent; `None` for the root or an unparsable document.
    #[must_use]
    pub fn span(&self, path: &KeyPath) -> Option<Range<usize>> {
        let root = self.root.as_ref()?;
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

    /// The key path of the deepest key whose key or value contains the byte span `span` (used to
    /// name the key of a deserialisation error that only carries a span). Table values only span
    /// their header, so the search visits every entry rather than descending by containment.
    #[must_use]
    pub fn path_at(&self, span: &Range<usize>) -> KeyPath {
        let Some(root) = self.root.as_ref() else {
            return KeyPath::root();
        };
        let mut best = (0, KeyPath::root());
        search_table(root.get_ref(), &KeyPath::root(), span, &mut best);
        best.1
    }
}

const MAX_DEPTH: usize = 64;

/// Depth-first search for the deepest entry containing `span`; `best` holds (depth, path).
fn search_table(
    table: &DeTable<'_>,
    path: &KeyPath,
    span: &Range<usize>,
    best: &mut (usize, KeyPath),
) {
    for (key, value) in table {
        let here = path.key(key.get_ref());
        search_value(value, &here, span, best, contains(&key.span(), span));
    }
}

fn search_value(
    value: &Spanned<DeValue<'_>>,
    path: &KeyPath,
    span: &Range<usize>,
    best: &mut (usize, KeyPath),
    key_hit: bool,
) {
    // Scenario files are shallow; a hostile, deeply nested document is not searched past this.
    if path.0.len() > MAX_DEPTH {
        return;
    }
    if (key_hit || contains(&value.span(), span)) && path.0.len() >= best.0 {
        *best = (path.0.len(), path.clone());
    }
    match value.get_ref() {
        DeValue::Table(table) => search_table(table, path, span, best),
        DeValue::Array(items) => {
            for (idx, item) in items.iter().enumerate() {
                search_value(item, &path.index(idx), span, best, false);
            }
        }
        _ => {}
    }
}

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
    fn path_of_a_span() {
        let loc = Locator::new(DOC);
        let at = DOC.find("\"y\"").unwrap();
        assert_eq!(loc.path_at(&(at..at + 3)).to_string(), "f[1].k");
        assert_eq!(KeyPath::root().to_string(), "(top level)");
    }
}
