//! The top level of a frames file, read streaming: the file's own object is walked here, and
//! each element of `frames` is cut out as raw bytes, to be parsed on its own (in parallel).

use crate::error::FramesError;
use crate::json::{self, SyntaxError};
use std::io::Read;

/// How much is read from the input at a time, at most; the buffer starts at `FIRST_CHUNK`
/// and doubles, so that a small input costs a small buffer.
const CHUNK: usize = 4 << 20;
const FIRST_CHUNK: usize = 64 << 10;

/// One top-level value's bytes with the position of its first byte.
pub(crate) struct Located {
    pub(crate) bytes: Vec<u8>,
    pub(crate) line: usize,
    pub(crate) column: usize,
}

impl Located {
    /// The file position of byte `offset` of this value.
    pub(crate) fn position(&self, offset: usize) -> (usize, usize) {
        let before = &self.bytes[..offset.min(self.bytes.len())];
        match before.iter().rposition(|&b| b == b'\n') {
            None => (self.line, self.column + before.len()),
            Some(nl) => {
                (self.line + before.iter().filter(|&&b| b == b'\n').count(), before.len() - nl)
            }
        }
    }

    /// A syntax error inside this value, at its file position.
    pub(crate) fn syntax(&self, err: SyntaxError) -> FramesError {
        let (line, column) = self.position(err.offset);
        FramesError::Syntax { line, column, message: err.message }
    }
}

/// What the top level holds, in file order.
pub(crate) enum Item {
    /// A key with its value; `frames` comes as an entry only when its value is not an array.
    Entry { key: String, value: Located },
    /// The key `frames` with an array value: its elements follow as [`Item::Frame`]s.
    FramesArray,
    /// One element of the `frames` array.
    Frame(Located),
}

pub(crate) struct Splitter<R> {
    input: R,
    buf: Vec<u8>,
    /// `buf[start..end]` is read but not consumed.
    start: usize,
    end: usize,
    eof: bool,
    line: usize,
    column: usize,
}

impl<R: Read> Splitter<R> {
    pub(crate) fn new(input: R) -> Splitter<R> {
        Splitter { input, buf: Vec::new(), start: 0, end: 0, eof: false, line: 1, column: 1 }
    }

    fn error(&self, message: &str) -> FramesError {
        FramesError::Syntax { line: self.line, column: self.column, message: message.to_owned() }
    }

    /// Reads more input; false at the end.
    fn fill(&mut self) -> Result<bool, FramesError> {
        if self.eof {
            return Ok(false);
        }
        if self.start > 0 {
            self.buf.copy_within(self.start..self.end, 0);
            self.end -= self.start;
            self.start = 0;
        }
        let room = self.buf.len().clamp(FIRST_CHUNK, CHUNK);
        if self.buf.len() < self.end + room {
            self.buf.resize(self.end + room, 0);
        }
        let n = loop {
            match self.input.read(&mut self.buf[self.end..]) {
                Ok(n) => break n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(FramesError::Io(e)),
            }
        };
        self.end += n;
        self.eof = n == 0;
        Ok(n > 0)
    }

    fn peek(&mut self) -> Result<Option<u8>, FramesError> {
        if self.start == self.end && !self.fill()? {
            return Ok(None);
        }
        Ok(Some(self.buf[self.start]))
    }

    fn consume(&mut self, n: usize) {
        let bytes = &self.buf[self.start..self.start + n];
        match bytes.iter().rposition(|&b| b == b'\n') {
            None => self.column += n,
            Some(last) => {
                self.line += bytes.iter().filter(|&&b| b == b'\n').count();
                self.column = n - last;
            }
        }
        self.start += n;
    }

    fn skip_ws(&mut self) -> Result<(), FramesError> {
        while let Some(b' ' | b'\t' | b'\n' | b'\r') = self.peek()? {
            self.consume(1);
        }
        Ok(())
    }

    fn expect(&mut self, byte: u8, what: &str) -> Result<(), FramesError> {
        self.skip_ws()?;
        if self.peek()? == Some(byte) {
            self.consume(1);
            Ok(())
        } else {
            Err(self.error(what))
        }
    }

    /// Cuts out the next complete JSON value; its syntax is checked only as far as needed to
    /// find its end (brackets, strings), the rest when it is parsed.
    fn value(&mut self) -> Result<Located, FramesError> {
        self.skip_ws()?;
        let (line, column) = (self.line, self.column);
        let mut scan = Scan::default();
        let mut i = 0;
        let length = loop {
            if self.start + i == self.end && !self.fill()? {
                if scan.depth == 0 && !scan.in_string && i > 0 {
                    break i;
                }
                return Err(FramesError::Syntax {
                    line,
                    column,
                    message: "unexpected end of input inside this value".into(),
                });
            }
            match scan.feed(&self.buf[self.start + i..self.end]) {
                Some(n) => break i + n,
                None => i = self.end - self.start,
            }
        };
        let bytes = self.buf[self.start..self.start + length].to_vec();
        self.consume(length);
        Ok(Located { bytes, line, column })
    }

    /// Walks the file's object, handing each item to `on_item` in order.
    pub(crate) fn run(
        &mut self,
        mut on_item: impl FnMut(Item) -> Result<(), FramesError>,
    ) -> Result<(), FramesError> {
        self.expect(b'{', "expected the file's object, '{'")?;
        self.skip_ws()?;
        if self.peek()? == Some(b'}') {
            self.consume(1);
        } else {
            loop {
                self.skip_ws()?;
                if self.peek()? != Some(b'"') {
                    return Err(self.error("expected a string key"));
                }
                let raw = self.value()?;
                let key = json::parse_string(&raw.bytes).map_err(|e| raw.syntax(e))?;
                self.expect(b':', "expected ':' after the key")?;
                self.skip_ws()?;
                if key == "frames" && self.peek()? == Some(b'[') {
                    self.frames(&mut on_item)?;
                } else {
                    let value = self.value()?;
                    on_item(Item::Entry { key, value })?;
                }
                self.skip_ws()?;
                match self.peek()? {
                    Some(b',') => self.consume(1),
                    Some(b'}') => {
                        self.consume(1);
                        break;
                    }
                    _ => return Err(self.error("expected ',' or '}'")),
                }
            }
        }
        self.skip_ws()?;
        if self.peek()?.is_some() {
            return Err(self.error("trailing characters after the file's object"));
        }
        Ok(())
    }

    fn frames(
        &mut self,
        on_item: &mut impl FnMut(Item) -> Result<(), FramesError>,
    ) -> Result<(), FramesError> {
        on_item(Item::FramesArray)?;
        self.consume(1);
        self.skip_ws()?;
        if self.peek()? == Some(b']') {
            self.consume(1);
            return Ok(());
        }
        loop {
            let frame = self.value()?;
            on_item(Item::Frame(frame))?;
            self.skip_ws()?;
            match self.peek()? {
                Some(b',') => self.consume(1),
                Some(b']') => {
                    self.consume(1);
                    return Ok(());
                }
                _ => return Err(self.error("expected ',' or ']' between frames")),
            }
        }
    }
}

/// A byte table: which bytes stop the skipping loop.
const fn table(bytes: &[u8]) -> [bool; 256] {
    let mut table = [false; 256];
    let mut i = 0;
    while i < bytes.len() {
        table[bytes[i] as usize] = true;
        i += 1;
    }
    table
}

/// What ends a run of uninteresting bytes inside a string.
const IN_STRING: [bool; 256] = table(b"\"\\");
/// ... inside an array or object (separators and white space do not matter there).
const NESTED: [bool; 256] = table(b"\"[]{}");
/// ... at the top of the value (a scalar ends at a separator or white space).
const TOP: [bool; 256] = table(b"\"[]{},\t\n\r ");

/// The first index from `i` on whose byte is `"` or a bracket (or the end), eight bytes at a
/// time: inside a frame these are the only bytes that matter, and they are sparse.
fn skip_to_quote_or_bracket(bytes: &[u8], mut i: usize) -> usize {
    const ONES: u64 = 0x0101_0101_0101_0101;
    const HIGH: u64 = 0x8080_8080_8080_8080;
    // Bytes of `word` equal to zero, flagged in their high bit; exact for the lowest one.
    let zero = |word: u64| word.wrapping_sub(ONES) & !word & HIGH;
    while let Some(chunk) = bytes.get(i..i + 8) {
        let word = u64::from_le_bytes(chunk.try_into().expect("eight bytes"));
        // '[' 0x5B and '{' 0x7B, ']' 0x5D and '}' 0x7D differ only in bit 0x20.
        let folded = word | (ONES * 0x20);
        let found = zero(word ^ (ONES * b'"' as u64))
            | zero(folded ^ (ONES * 0x7B))
            | zero(folded ^ (ONES * 0x7D));
        if found != 0 {
            return i + (found.trailing_zeros() / 8) as usize;
        }
        i += 8;
    }
    i
}

/// The state of the search for a value's end, carried across buffer refills.
#[derive(Default)]
struct Scan {
    depth: usize,
    in_string: bool,
    /// The last byte fed was a backslash inside a string: the next byte is escaped.
    escaped: bool,
}

impl Scan {
    /// Feeds more bytes; the length of the value within them once its end is found.
    fn feed(&mut self, bytes: &[u8]) -> Option<usize> {
        let mut i = 0;
        if self.escaped && !bytes.is_empty() {
            self.escaped = false;
            i = 1;
        }
        while i < bytes.len() {
            let stops = if self.in_string {
                &IN_STRING
            } else if self.depth > 0 {
                &NESTED
            } else {
                &TOP
            };
            if !self.in_string && self.depth > 0 {
                i = skip_to_quote_or_bracket(bytes, i);
            }
            while i < bytes.len() && !stops[bytes[i] as usize] {
                i += 1;
            }
            let &b = bytes.get(i)?;
            i += 1;
            if self.in_string {
                if b == b'\\' {
                    // Skip the escaped byte, in the next buffer if this one ends here.
                    i += 1;
                    if i > bytes.len() {
                        self.escaped = true;
                        return None;
                    }
                } else {
                    self.in_string = false;
                    if self.depth == 0 {
                        return Some(i);
                    }
                }
                continue;
            }
            match b {
                b'"' => self.in_string = true,
                b'[' | b'{' => self.depth += 1,
                b']' | b'}' if self.depth > 0 => {
                    self.depth -= 1;
                    if self.depth == 0 {
                        return Some(i);
                    }
                }
                _ if self.depth == 0 => return Some(i - 1),
                _ => {}
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Feeds `text` in pieces of `step` bytes, as buffer refills would.
    fn length(text: &[u8], step: usize) -> Option<usize> {
        let mut scan = Scan::default();
        let mut start = 0;
        while start < text.len() {
            let end = (start + step).min(text.len());
            if let Some(n) = scan.feed(&text[start..end]) {
                return Some(start + n);
            }
            start = end;
        }
        None
    }

    #[test]
    fn finds_the_end_of_a_value_across_refills() {
        let text = br#"{"a": "x\"]}\\", "b": [1, {"c": "]"}]}, 2"#;
        let end = text.iter().rposition(|&b| b == b'}').unwrap() + 1;
        for step in 1..text.len() {
            assert_eq!(length(text, step), Some(end), "step {step}");
        }
        assert_eq!(length(b"12.5, 3", 2), Some(4));
        assert_eq!(length(b"\"a\\\"b\" ,", 1), Some(6));
    }

    #[test]
    fn reads_a_file_split_over_tiny_reads() {
        // A reader that returns one byte at a time exercises every refill path.
        struct Trickle<'a>(&'a [u8]);
        impl Read for Trickle<'_> {
            fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
                let Some((&b, rest)) = self.0.split_first() else { return Ok(0) };
                buf[0] = b;
                self.0 = rest;
                Ok(1)
            }
        }
        let text = br#" {"format": "egolab.frames/1", "frames": [{"id": "a\"b"}, {"id": "c"} ] } "#;
        let mut seen = Vec::new();
        Splitter::new(Trickle(text))
            .run(|item| {
                if let Item::Frame(f) = item {
                    seen.push(String::from_utf8(f.bytes).unwrap());
                }
                Ok(())
            })
            .unwrap();
        assert_eq!(seen, vec![r#"{"id": "a\"b"}"#.to_string(), r#"{"id": "c"}"#.to_string()]);
    }
}
