//! The top level of a frames file, read streaming: the file's own object is walked here, and
//! each element of `frames` is cut out as raw bytes, to be parsed on its own (in parallel).

use crate::error::FramesError;
use crate::json::{self, SyntaxError};
use std::io::Read;

/// How much is read from the input at a time.
const CHUNK: usize = 4 << 20;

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
        if self.buf.len() < self.end + CHUNK {
            self.buf.resize(self.end + CHUNK, 0);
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

/// Bytes that matter when looking for the end of a value: everything else is skipped by one
/// table lookup.
const INTERESTING: [bool; 256] = {
    let mut table = [false; 256];
    let bytes = b"\"\\[]{},\t\n\r ";
    let mut i = 0;
    while i < bytes.len() {
        table[bytes[i] as usize] = true;
        i += 1;
    }
    table
};

/// The state of the search for a value's end, carried across buffer refills.
#[derive(Default)]
struct Scan {
    depth: usize,
    in_string: bool,
    escaped: bool,
}

impl Scan {
    /// Feeds more bytes; the length of the value within them once its end is found.
    fn feed(&mut self, bytes: &[u8]) -> Option<usize> {
        for (i, &b) in bytes.iter().enumerate() {
            if !INTERESTING[b as usize] {
                self.escaped = false;
                continue;
            }
            if self.in_string {
                if self.escaped {
                    self.escaped = false;
                } else if b == b'\\' {
                    self.escaped = true;
                } else if b == b'"' {
                    self.in_string = false;
                    if self.depth == 0 {
                        return Some(i + 1);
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
                        return Some(i + 1);
                    }
                }
                _ if self.depth == 0 => return Some(i),
                _ => {}
            }
        }
        None
    }
}
