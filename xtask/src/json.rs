//! A small JSON reader and pretty printer for the snapshot check and `cargo metadata`.
//!
//! Numbers and strings keep their source text, so a comparison can be exact on the text the
//! runner wrote and a re-printed file (the snapshot without its `timing` object) keeps every
//! number as written. The printer follows `serde_json::to_string_pretty` (two-space indent), so a
//! blessed `summary.json` reads like the runner's. xtask stays free of a JSON dependency.

use anyhow::{Context, bail};

/// A JSON value. `Number` and `String` hold their source text (a string without its quotes,
/// escapes kept); objects keep the order of their keys.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Json {
    Null,
    Bool(bool),
    Number(String),
    String(String),
    Array(Vec<Json>),
    Object(Vec<(String, Json)>),
}

impl Json {
    /// The member `key` of an object.
    pub(crate) fn get(&self, key: &str) -> Option<&Json> {
        match self {
            Json::Object(members) => members.iter().find(|(k, _)| k == key).map(|(_, v)| v),
            _ => None,
        }
    }

    /// The elements of an array (empty for any other value).
    pub(crate) fn items(&self) -> &[Json] {
        match self {
            Json::Array(items) => items,
            _ => &[],
        }
    }

    /// The source text of a string (escapes kept) or a number.
    pub(crate) fn text(&self) -> Option<&str> {
        match self {
            Json::String(text) | Json::Number(text) => Some(text),
            _ => None,
        }
    }

    /// The value printed as `serde_json::to_string_pretty` prints it, with a final newline.
    pub(crate) fn pretty(&self) -> String {
        let mut out = String::new();
        self.write(&mut out, 0);
        out.push('\n');
        out
    }

    fn write(&self, out: &mut String, depth: usize) {
        let indent = |out: &mut String, depth: usize| out.extend(std::iter::repeat_n("  ", depth));
        match self {
            Json::Null => out.push_str("null"),
            Json::Bool(b) => out.push_str(if *b { "true" } else { "false" }),
            Json::Number(text) => out.push_str(text),
            Json::String(text) => {
                out.push('"');
                out.push_str(text);
                out.push('"');
            }
            Json::Array(items) if items.is_empty() => out.push_str("[]"),
            Json::Object(members) if members.is_empty() => out.push_str("{}"),
            Json::Array(items) => {
                out.push_str("[\n");
                for (i, item) in items.iter().enumerate() {
                    indent(out, depth + 1);
                    item.write(out, depth + 1);
                    out.push_str(if i + 1 < items.len() { ",\n" } else { "\n" });
                }
                indent(out, depth);
                out.push(']');
            }
            Json::Object(members) => {
                out.push_str("{\n");
                for (i, (key, value)) in members.iter().enumerate() {
                    indent(out, depth + 1);
                    out.push('"');
                    out.push_str(key);
                    out.push_str("\": ");
                    value.write(out, depth + 1);
                    out.push_str(if i + 1 < members.len() { ",\n" } else { "\n" });
                }
                indent(out, depth);
                out.push('}');
            }
        }
    }
}

/// Parses one JSON document (RFC 8259); anything after it but whitespace is an error.
pub(crate) fn parse(text: &str) -> anyhow::Result<Json> {
    let mut parser = Parser {
        bytes: text.as_bytes(),
        text,
        pos: 0,
    };
    let value = parser.value(0)?;
    parser.skip_ws();
    if parser.pos != parser.bytes.len() {
        bail!("trailing characters at byte {}", parser.pos);
    }
    Ok(value)
}

struct Parser<'a> {
    bytes: &'a [u8],
    text: &'a str,
    pos: usize,
}

/// Deeper nesting than this is refused rather than risking the stack.
const MAX_DEPTH: usize = 512;

impl Parser<'_> {
    fn skip_ws(&mut self) {
        while let Some(b' ' | b'\t' | b'\n' | b'\r') = self.bytes.get(self.pos) {
            self.pos += 1;
        }
    }

    fn peek(&mut self) -> Option<u8> {
        self.skip_ws();
        self.bytes.get(self.pos).copied()
    }

    fn expect(&mut self, byte: u8) -> anyhow::Result<()> {
        if self.peek() == Some(byte) {
            self.pos += 1;
            Ok(())
        } else {
            bail!("expected `{}` at byte {}", byte as char, self.pos)
        }
    }

    fn value(&mut self, depth: usize) -> anyhow::Result<Json> {
        if depth > MAX_DEPTH {
            bail!("nesting deeper than {MAX_DEPTH} at byte {}", self.pos);
        }
        match self.peek().context("unexpected end of JSON")? {
            b'{' => {
                self.pos += 1;
                let mut members = Vec::new();
                if self.peek() == Some(b'}') {
                    self.pos += 1;
                    return Ok(Json::Object(members));
                }
                loop {
                    if self.peek() != Some(b'"') {
                        bail!("expected a key at byte {}", self.pos);
                    }
                    let key = self.string()?;
                    self.expect(b':')?;
                    members.push((key, self.value(depth + 1)?));
                    match self.peek() {
                        Some(b',') => self.pos += 1,
                        Some(b'}') => {
                            self.pos += 1;
                            return Ok(Json::Object(members));
                        }
                        _ => bail!("expected `,` or `}}` at byte {}", self.pos),
                    }
                }
            }
            b'[' => {
                self.pos += 1;
                let mut items = Vec::new();
                if self.peek() == Some(b']') {
                    self.pos += 1;
                    return Ok(Json::Array(items));
                }
                loop {
                    items.push(self.value(depth + 1)?);
                    match self.peek() {
                        Some(b',') => self.pos += 1,
                        Some(b']') => {
                            self.pos += 1;
                            return Ok(Json::Array(items));
                        }
                        _ => bail!("expected `,` or `]` at byte {}", self.pos),
                    }
                }
            }
            b'"' => Ok(Json::String(self.string()?)),
            b't' => self.literal("true", Json::Bool(true)),
            b'f' => self.literal("false", Json::Bool(false)),
            b'n' => self.literal("null", Json::Null),
            b'-' | b'0'..=b'9' => Ok(Json::Number(self.number()?)),
            other => bail!("unexpected `{}` at byte {}", other as char, self.pos),
        }
    }

    fn literal(&mut self, word: &str, value: Json) -> anyhow::Result<Json> {
        if self.bytes[self.pos..].starts_with(word.as_bytes()) {
            self.pos += word.len();
            Ok(value)
        } else {
            bail!("unexpected token at byte {}", self.pos)
        }
    }

    /// A string's source text between its quotes (escapes kept, validated).
    fn string(&mut self) -> anyhow::Result<String> {
        let start = self.pos + 1;
        let mut pos = start;
        loop {
            match self.bytes.get(pos) {
                None => bail!("unterminated string starting at byte {}", start - 1),
                Some(b'"') => break,
                Some(b'\\') => {
                    match self.bytes.get(pos + 1) {
                        Some(b'"' | b'\\' | b'/' | b'b' | b'f' | b'n' | b'r' | b't') => pos += 2,
                        Some(b'u') => {
                            let hex = self.bytes.get(pos + 2..pos + 6);
                            if !hex.is_some_and(|h| h.iter().all(u8::is_ascii_hexdigit)) {
                                bail!("bad \\u escape at byte {pos}");
                            }
                            pos += 6;
                        }
                        _ => bail!("bad escape at byte {pos}"),
                    }
                    continue;
                }
                Some(b) if *b < 0x20 => bail!("control character in a string at byte {pos}"),
                Some(_) => pos += 1,
            }
        }
        self.pos = pos + 1;
        Ok(self.text[start..pos].to_owned())
    }

    fn number(&mut self) -> anyhow::Result<String> {
        let start = self.pos;
        let digits = |p: &mut usize, bytes: &[u8]| {
            let from = *p;
            while bytes.get(*p).is_some_and(u8::is_ascii_digit) {
                *p += 1;
            }
            *p > from
        };
        let mut pos = start;
        if self.bytes.get(pos) == Some(&b'-') {
            pos += 1;
        }
        if self.bytes.get(pos) == Some(&b'0') {
            pos += 1;
        } else if !digits(&mut pos, self.bytes) {
            bail!("bad number at byte {start}");
        }
        if self.bytes.get(pos) == Some(&b'.') {
            pos += 1;
            if !digits(&mut pos, self.bytes) {
                bail!("bad fraction at byte {start}");
            }
        }
        if let Some(b'e' | b'E') = self.bytes.get(pos) {
            pos += 1;
            if let Some(b'+' | b'-') = self.bytes.get(pos) {
                pos += 1;
            }
            if !digits(&mut pos, self.bytes) {
                bail!("bad exponent at byte {start}");
            }
        }
        self.pos = pos;
        Ok(self.text[start..pos].to_owned())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_reprints_pretty_json() {
        let text = "{\n  \"a\": [\n    1.5e-3,\n    -0,\n    \"x\\\"y\\u00e9\"\n  ],\n  \"b\": {},\n  \"c\": [],\n  \"d\": {\n    \"e\": null,\n    \"f\": true\n  }\n}\n";
        let value = parse(text).unwrap();
        assert_eq!(value.pretty(), text);
        assert_eq!(value.get("a").unwrap().items()[0].text(), Some("1.5e-3"));
        assert_eq!(
            value.get("a").unwrap().items()[2].text(),
            Some("x\\\"y\\u00e9")
        );
        assert_eq!(value.get("d").unwrap().get("f"), Some(&Json::Bool(true)));
    }

    #[test]
    fn refuses_malformed_json() {
        for bad in [
            "",
            "{",
            "[1,]",
            "{\"a\" 1}",
            "01",
            "1.",
            "-",
            "\"\\x\"",
            "[1] 2",
            "tru",
            "{\"a\":1,}",
        ] {
            assert!(parse(bad).is_err(), "accepted {bad:?}");
        }
    }
}
