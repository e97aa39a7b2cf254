//! A small JSON parser into a tree that keeps what `serde_json::Value` throws away: duplicate
//! keys and key order.
//!
//! eval-format.md makes duplicate keys an error that names the field, so the tree keeps every
//! entry and the validator reports them. Numbers are parsed by `str::parse::<f64>`, which is
//! correctly rounded: the shortest decimal naming a double gives that double (metrics.md,
//! exact rule 11). It is our own parser rather than serde_json's because serde_json's exact
//! float mode (`float_roundtrip`) parsed our float-heavy files at about 50 MB/s, a tenth of
//! what this achieves, and because frames are parsed from byte slices in parallel.
//!
//! Grammar: RFC 8259. NaN and Infinity are not JSON and are rejected with their position.

use std::borrow::Cow;

/// A parsed JSON value.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Json {
    Null,
    Bool(bool),
    Number(f64),
    String(String),
    /// An array of exactly two numbers, `[x, y]`: kept inline, since a file holds millions.
    Point(f64, f64),
    Array(Vec<Json>),
    /// Entries in document order, duplicates included.
    Object(Vec<(Cow<'static, str>, Json)>),
}

impl Json {
    /// The JSON type's name, for messages.
    pub(crate) fn type_name(&self) -> &'static str {
        match self {
            Json::Null => "null",
            Json::Bool(_) => "a boolean",
            Json::Number(_) => "a number",
            Json::String(_) => "a string",
            Json::Array(_) | Json::Point(..) => "an array",
            Json::Object(_) => "an object",
        }
    }

    pub(crate) fn as_point(&self) -> Option<(f64, f64)> {
        match self {
            Json::Point(x, y) => Some((*x, *y)),
            _ => None,
        }
    }

    /// The value of `key` in an object (the first, when duplicated).
    pub(crate) fn get(&self, key: &str) -> Option<&Json> {
        match self {
            Json::Object(entries) => entries.iter().find(|(k, _)| k == key).map(|(_, v)| v),
            _ => None,
        }
    }

    pub(crate) fn as_f64(&self) -> Option<f64> {
        match self {
            Json::Number(x) => Some(*x),
            _ => None,
        }
    }

    pub(crate) fn as_str(&self) -> Option<&str> {
        match self {
            Json::String(s) => Some(s),
            _ => None,
        }
    }

    pub(crate) fn as_array(&self) -> Option<&[Json]> {
        match self {
            Json::Array(items) => Some(items),
            _ => None,
        }
    }
}

/// A syntax error at a byte offset of the parsed slice.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct SyntaxError {
    pub(crate) offset: usize,
    pub(crate) message: String,
}

/// Nesting deeper than this is rejected rather than risking the stack.
const MAX_DEPTH: usize = 128;

/// Parses one complete JSON value (with surrounding white space) from `bytes`.
pub(crate) fn parse(bytes: &[u8]) -> Result<Json, SyntaxError> {
    // One UTF-8 check for the whole value; then every slice taken at an ASCII delimiter is a
    // valid `str` for free.
    let text = std::str::from_utf8(bytes)
        .map_err(|e| SyntaxError { offset: e.valid_up_to(), message: "invalid UTF-8".into() })?;
    let mut p = Parser { text, bytes, pos: 0 };
    p.skip_ws();
    let value = p.value(0)?;
    p.skip_ws();
    if p.pos < bytes.len() {
        return Err(p.error("trailing characters after the value"));
    }
    Ok(value)
}

/// Parses a JSON string literal (with its quotes), as the splitter finds keys.
pub(crate) fn parse_string(bytes: &[u8]) -> Result<String, SyntaxError> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| SyntaxError { offset: e.valid_up_to(), message: "invalid UTF-8".into() })?;
    let mut p = Parser { text, bytes, pos: 0 };
    p.string().map(|k| k.into_owned())
}

/// Keys of the format, kept without an allocation each.
const KNOWN_KEYS: &[&str] = &[
    "t",
    "x",
    "y",
    "theta",
    "id",
    "box",
    "boundary",
    "polygon",
    "points",
    "poses",
    "class",
    "score",
    "object_id",
    "length",
    "width",
    "ego",
    "ground_truth",
    "detections",
    "format",
    "frames",
];

/// Reads the JSON number starting at byte `start` of `text`: its value (correctly rounded) and
/// the offset just after it.
pub(crate) fn scan_number(text: &str, start: usize) -> Result<(f64, usize), SyntaxError> {
    let bytes = text.as_bytes();
    let error = |offset: usize, message: &str| SyntaxError { offset, message: message.to_owned() };
    let digits = |mut pos: usize| {
        while let Some(b'0'..=b'9') = bytes.get(pos) {
            pos += 1;
        }
        pos
    };
    let mut pos = start;
    if bytes.get(pos) == Some(&b'-') {
        pos += 1;
    }
    match bytes.get(pos) {
        Some(b'0') => pos += 1,
        Some(b'1'..=b'9') => pos = digits(pos),
        Some(b'I') => return Err(error(pos, "NaN and Infinity are not JSON numbers")),
        _ => return Err(error(pos, "expected a digit")),
    }
    if bytes.get(pos) == Some(&b'.') {
        let end = digits(pos + 1);
        if end == pos + 1 {
            return Err(error(end, "expected a digit after the decimal point"));
        }
        pos = end;
    }
    if let Some(b'e' | b'E') = bytes.get(pos) {
        pos += 1;
        if let Some(b'+' | b'-') = bytes.get(pos) {
            pos += 1;
        }
        let end = digits(pos);
        if end == pos {
            return Err(error(end, "expected a digit in the exponent"));
        }
        pos = end;
    }
    let number = &text[start..pos];
    let value: f64 = number.parse().map_err(|_| error(start, "invalid number"))?;
    if !value.is_finite() {
        return Err(error(start, &format!("number {number} is out of range")));
    }
    Ok((value, pos))
}

struct Parser<'a> {
    text: &'a str,
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Parser<'a> {
    fn error(&self, message: &str) -> SyntaxError {
        SyntaxError { offset: self.pos, message: message.to_owned() }
    }

    fn peek(&self) -> Option<u8> {
        self.bytes.get(self.pos).copied()
    }

    fn skip_ws(&mut self) {
        while let Some(b' ' | b'\t' | b'\n' | b'\r') = self.peek() {
            self.pos += 1;
        }
    }

    fn value(&mut self, depth: usize) -> Result<Json, SyntaxError> {
        if depth > MAX_DEPTH {
            return Err(self.error("nesting too deep"));
        }
        match self.peek() {
            None => Err(self.error("unexpected end of input, expected a value")),
            Some(b'{') => self.object(depth),
            Some(b'[') => self.array(depth),
            Some(b'"') => self.string().map(|s| Json::String(s.into_owned())),
            Some(b't') => self.literal("true", Json::Bool(true)),
            Some(b'f') => self.literal("false", Json::Bool(false)),
            Some(b'n') => self.literal("null", Json::Null),
            Some(b'-' | b'0'..=b'9') => self.number(),
            Some(b'N' | b'I') => Err(self.error("NaN and Infinity are not JSON numbers")),
            Some(_) => Err(self.error("expected a value")),
        }
    }

    fn literal(&mut self, word: &str, value: Json) -> Result<Json, SyntaxError> {
        if self.bytes[self.pos..].starts_with(word.as_bytes()) {
            self.pos += word.len();
            Ok(value)
        } else {
            Err(self.error("expected a value"))
        }
    }

    fn object(&mut self, depth: usize) -> Result<Json, SyntaxError> {
        self.pos += 1;
        let mut entries = Vec::new();
        self.skip_ws();
        if self.peek() == Some(b'}') {
            self.pos += 1;
            return Ok(Json::Object(entries));
        }
        loop {
            self.skip_ws();
            if self.peek() != Some(b'"') {
                return Err(self.error("expected a string key"));
            }
            let key = match self.string()? {
                Cow::Borrowed(k) => KNOWN_KEYS
                    .iter()
                    .find(|&&known| known == k)
                    .map_or_else(|| Cow::Owned(k.to_owned()), |&known| Cow::Borrowed(known)),
                Cow::Owned(k) => Cow::Owned(k),
            };
            self.skip_ws();
            if self.peek() != Some(b':') {
                return Err(self.error("expected ':' after the key"));
            }
            self.pos += 1;
            self.skip_ws();
            let value = self.value(depth + 1)?;
            entries.push((key, value));
            self.skip_ws();
            match self.peek() {
                Some(b',') => self.pos += 1,
                Some(b'}') => {
                    self.pos += 1;
                    return Ok(Json::Object(entries));
                }
                _ => return Err(self.error("expected ',' or '}'")),
            }
        }
    }

    fn array(&mut self, depth: usize) -> Result<Json, SyntaxError> {
        self.pos += 1;
        let mut items = Vec::new();
        self.skip_ws();
        if self.peek() == Some(b']') {
            self.pos += 1;
            return Ok(Json::Array(items));
        }
        // The common `[x, y]` without an allocation; anything else falls through with the
        // items read so far.
        let first = self.value(depth + 1)?;
        self.skip_ws();
        if let (Json::Number(x), Some(b',')) = (&first, self.peek()) {
            let x = *x;
            self.pos += 1;
            self.skip_ws();
            let second = self.value(depth + 1)?;
            self.skip_ws();
            if let (Json::Number(y), Some(b']')) = (&second, self.peek()) {
                self.pos += 1;
                return Ok(Json::Point(x, *y));
            }
            items.push(Json::Number(x));
            items.push(second);
        } else {
            items.push(first);
        }
        loop {
            match self.peek() {
                Some(b',') => self.pos += 1,
                Some(b']') => {
                    self.pos += 1;
                    return Ok(Json::Array(items));
                }
                _ => return Err(self.error("expected ',' or ']'")),
            }
            self.skip_ws();
            items.push(self.value(depth + 1)?);
            self.skip_ws();
        }
    }

    fn number(&mut self) -> Result<Json, SyntaxError> {
        let (value, end) = scan_number(self.text, self.pos)?;
        self.pos = end;
        Ok(Json::Number(value))
    }

    /// A string literal: borrowed from the input when it has no escape.
    fn string(&mut self) -> Result<Cow<'a, str>, SyntaxError> {
        self.pos += 1;
        let mut out: Option<String> = None;
        loop {
            let start = self.pos;
            while let Some(b) = self.peek() {
                if b == b'"' || b == b'\\' || b < 0x20 {
                    break;
                }
                self.pos += 1;
            }
            let run = &self.text[start..self.pos];
            match self.peek() {
                None => return Err(self.error("unterminated string")),
                Some(b'"') => {
                    self.pos += 1;
                    return Ok(match out {
                        None => Cow::Borrowed(run),
                        Some(mut owned) => {
                            owned.push_str(run);
                            Cow::Owned(owned)
                        }
                    });
                }
                Some(b'\\') => {
                    self.pos += 1;
                    let c = self.escape()?;
                    let owned = out.get_or_insert_with(String::new);
                    owned.push_str(run);
                    owned.push(c);
                }
                Some(_) => return Err(self.error("control character in string")),
            }
        }
    }

    fn hex4(&mut self) -> Result<u32, SyntaxError> {
        let digits = self
            .bytes
            .get(self.pos..self.pos + 4)
            .ok_or_else(|| self.error("truncated \\u escape"))?;
        let text = std::str::from_utf8(digits).map_err(|_| self.error("invalid \\u escape"))?;
        let v = u32::from_str_radix(text, 16).map_err(|_| self.error("invalid \\u escape"))?;
        self.pos += 4;
        Ok(v)
    }

    fn escape(&mut self) -> Result<char, SyntaxError> {
        let b = self.peek().ok_or_else(|| self.error("unterminated string"))?;
        self.pos += 1;
        Ok(match b {
            b'"' => '"',
            b'\\' => '\\',
            b'/' => '/',
            b'b' => '\u{8}',
            b'f' => '\u{c}',
            b'n' => '\n',
            b'r' => '\r',
            b't' => '\t',
            b'u' => {
                let hi = self.hex4()?;
                let code = if (0xD800..0xDC00).contains(&hi) {
                    if !self.bytes[self.pos..].starts_with(b"\\u") {
                        return Err(self.error("unpaired surrogate in \\u escape"));
                    }
                    self.pos += 2;
                    let lo = self.hex4()?;
                    if !(0xDC00..0xE000).contains(&lo) {
                        return Err(self.error("unpaired surrogate in \\u escape"));
                    }
                    0x10000 + ((hi - 0xD800) << 10) + (lo - 0xDC00)
                } else {
                    hi
                };
                char::from_u32(code).ok_or_else(|| self.error("invalid \\u escape"))?
            }
            _ => return Err(self.error("invalid escape")),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_values_and_keeps_duplicate_keys() {
        let v =
            parse(br#" {"a": [1, -2.5e3, true, null], "a": "x\u00e9\ud83d\ude00\n"} "#).unwrap();
        let Json::Object(entries) = v else { panic!("not an object") };
        assert_eq!(entries.len(), 2);
        assert_eq!(
            entries[0].1,
            Json::Array(vec![
                Json::Number(1.0),
                Json::Number(-2500.0),
                Json::Bool(true),
                Json::Null
            ])
        );
        assert_eq!(
            parse(b"[[1, 2], [3], [4, 5, 6], [7, \"x\"]]").unwrap(),
            Json::Array(vec![
                Json::Point(1.0, 2.0),
                Json::Array(vec![Json::Number(3.0)]),
                Json::Array(vec![Json::Number(4.0), Json::Number(5.0), Json::Number(6.0)]),
                Json::Array(vec![Json::Number(7.0), Json::String("x".into())]),
            ])
        );
        assert_eq!(entries[1].1, Json::String("x\u{e9}\u{1f600}\n".into()));
    }

    #[test]
    fn numbers_are_correctly_rounded() {
        // The shortest decimal of each double parses back to it (exact rule 11).
        for x in [
            0.1,
            1.0 / 3.0,
            5e-324,
            1.7976931348623157e308,
            f64::from_bits(12.05f64.to_bits() + 1),
            2.2250738585072014e-308,
        ] {
            let text = format!("{x:?}");
            assert_eq!(parse(text.as_bytes()).unwrap(), Json::Number(x), "{text}");
        }
    }

    #[test]
    fn rejects_what_is_not_json() {
        for (text, offset) in [
            ("[1, NaN]", 4),
            ("[Infinity]", 1),
            ("[-Infinity]", 2),
            ("[01]", 2),
            ("[1.]", 3),
            ("{\"a\" 1}", 5),
            ("[1,]", 3),
            ("1e999", 0),
            ("\"a", 2),
            ("[1] x", 4),
        ] {
            let err = parse(text.as_bytes()).unwrap_err();
            assert_eq!(err.offset, offset, "{text}: {err:?}");
        }
    }
}
