//! A scenario file's text, and the way from a field path or a byte span to a line and column.

use crate::error::{FieldProblem, Location, Problem, ScenarioError};
use std::path::Path;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// At most this many problems of one file are listed; the rest are counted (as the frames
/// reader does).
pub const MAX_PROBLEMS: usize = 200;

/// A scenario file as read: its name and text. Parsing borrows from the text, so the spanned
/// document is made on demand ([`Source::document`]); a scenario file is small.
#[derive(Clone, Debug)]
pub struct Source {
    name: String,
    text: String,
}

impl Source {
    /// A source named `name` (shown in messages) with contents `text`.
    pub fn new(name: impl Into<String>, text: impl Into<String>) -> Source {
        Source { name: name.into(), text: text.into() }
    }

    /// The name shown in messages.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The file's text.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The parsed document, every key and value with its byte span.
    pub(crate) fn document(&self) -> Result<Spanned<DeTable<'_>>, ScenarioError> {
        DeTable::parse(&self.text).map_err(|err| {
            let start = err.span().map_or(0, |span| span.start);
            ScenarioError::Syntax(Problem {
                location: Some(self.location(start)),
                field: String::new(),
                message: format!("invalid TOML: {}", err.message().trim_end()),
            })
        })
    }

    /// The line and column of byte `offset`.
    pub fn location(&self, offset: usize) -> Location {
        let offset = offset.min(self.text.len());
        let before = &self.text[..floor_char_boundary(&self.text, offset)];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        Location { file: self.name.clone(), line, column: before[line_start..].chars().count() + 1 }
    }

    /// A problem at `field` (a path such as `objects[2].speed`), located at the deepest part of
    /// the path present in the file: a field left to its default is reported where its table is.
    pub fn problem_at(&self, field: &str, message: impl Into<String>) -> Problem {
        self.problems_at(vec![FieldProblem::new(field, message)]).remove(0)
    }

    /// Problems at fields, located as [`Source::problem_at`] does, in one
    /// parse of the file and one pass over its text, so that the cost is linear in the file
    /// and in the number of problems. The first [`MAX_PROBLEMS`] are kept; a last, unlocated
    /// problem counts the rest.
    pub fn problems_at(&self, problems: Vec<FieldProblem>) -> Vec<Problem> {
        let total = problems.len();
        let doc = self.document().ok();
        let kept: Vec<FieldProblem> = problems.into_iter().take(MAX_PROBLEMS).collect();
        let offsets: Vec<usize> =
            kept.iter().map(|p| doc.as_ref().map_or(0, |d| span_of_path(d, &p.field))).collect();
        let mut out: Vec<Problem> = kept
            .into_iter()
            .zip(self.locations(&offsets))
            .map(|(FieldProblem { field, message }, location)| Problem {
                location: Some(location),
                field,
                message,
            })
            .collect();
        if total > MAX_PROBLEMS {
            out.push(Problem {
                location: None,
                field: String::new(),
                message: format!("... and {} more problems", total - MAX_PROBLEMS),
            });
        }
        out
    }

    /// Where `field` is written in this file, if every step of its path is (a problem of a
    /// document merged from several files belongs to the one that wrote the field).
    pub fn find(&self, field: &str) -> Option<Location> {
        let doc = self.document().ok()?;
        let walk = walk_path(&doc, field);
        walk.complete.then(|| self.location(walk.offset))
    }

    /// The lines and columns of `offsets`, in one pass over the text.
    fn locations(&self, offsets: &[usize]) -> Vec<Location> {
        let mut order: Vec<usize> = (0..offsets.len()).collect();
        order.sort_by_key(|&i| offsets[i]);
        let mut out = vec![None; offsets.len()];
        let (mut line, mut column) = (1, 1);
        let mut chars = self.text.char_indices().peekable();
        for i in order {
            let target = offsets[i].min(self.text.len());
            while let Some(&(at, c)) = chars.peek() {
                if at >= target {
                    break;
                }
                chars.next();
                if c == '\n' {
                    (line, column) = (line + 1, 1);
                } else {
                    column += 1;
                }
            }
            out[i] = Some(Location { file: self.name.clone(), line, column });
        }
        out.into_iter().map(|l| l.expect("every offset located")).collect()
    }
    /// The index of the element of the top-level array `key` that byte `offset` falls in: the
    /// last to start at or before it (an array of tables' element spans only its header).
    pub(crate) fn element_at(&self, key: &str, offset: usize) -> Option<usize> {
        let doc = self.document().ok()?;
        let (_, value) = doc.get_ref().iter().find(|(k, _)| k.get_ref() == key)?;
        value.get_ref().as_array()?.iter().rposition(|item| item.span().start <= offset)
    }
}

/// Why a text file (a scenario, preset, settings, CommonRoad or baseline file) could not be read.
#[derive(Debug, thiserror::Error)]
pub enum TextError {
    /// The file could not be read.
    #[error("cannot read {file}")]
    Io {
        /// The file as the user named it.
        file: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A byte that is not UTF-8, where it is.
    #[error(
        "{location}: not UTF-8 text: byte 0x{byte:02x} at offset {offset} (the file must be UTF-8)"
    )]
    NotUtf8 {
        /// Its line and column (in characters, from the valid text before it).
        location: Location,
        /// Its byte offset.
        offset: usize,
        /// The byte.
        byte: u8,
    },
}

/// The text of the file at `path`, or where its first byte that is not UTF-8 is.
pub fn read_text(path: &Path) -> Result<String, TextError> {
    let file = path.display().to_string();
    let bytes =
        std::fs::read(path).map_err(|source| TextError::Io { file: file.clone(), source })?;
    String::from_utf8(bytes).map_err(|err| {
        let offset = err.utf8_error().valid_up_to();
        let bytes = err.into_bytes();
        let valid = std::str::from_utf8(&bytes[..offset]).unwrap_or_default();
        let location = Source::new(file, valid.to_owned()).location(offset);
        TextError::NotUtf8 { location, offset, byte: bytes[offset] }
    })
}

/// The start of the span of the deepest node along `path` (`a.b[2].c`).
fn span_of_path(doc: &Spanned<DeTable<'_>>, path: &str) -> usize {
    walk_path(doc, path).offset
}

/// How far a path reaches into a document.
struct Walk {
    /// The start of the deepest node found.
    offset: usize,
    /// Whether every step was found.
    complete: bool,
}

fn walk_path(doc: &Spanned<DeTable<'_>>, path: &str) -> Walk {
    let mut offset = doc.span().start;
    let mut table = Some(doc.get_ref());
    let mut value: Option<&Spanned<DeValue<'_>>> = None;
    for step in path_steps(path) {
        let next = match step {
            Step::Key(key) => {
                let table = table.or_else(|| value.and_then(|v| v.get_ref().as_table()));
                table.and_then(|t| t.iter().find(|(k, _)| k.get_ref() == key)).map(|(k, v)| {
                    // A key that names a table is best shown at the key; a value at the value.
                    if v.get_ref().is_table() { (k.span().start, v) } else { (v.span().start, v) }
                })
            }
            Step::Index(idx) => value
                .and_then(|v| v.get_ref().as_array())
                .and_then(|items| items.get(idx))
                .map(|v| (v.span().start, v)),
        };
        match next {
            Some((start, v)) => {
                offset = start;
                value = Some(v);
                table = None;
            }
            None => return Walk { offset, complete: false },
        }
    }
    Walk { offset, complete: true }
}

enum Step<'a> {
    Key(&'a str),
    Index(usize),
}

/// `objects[2].speed` as `Key("objects"), Index(2), Key("speed")`.
fn path_steps(path: &str) -> impl Iterator<Item = Step<'_>> {
    path.split('.').filter(|part| !part.is_empty()).flat_map(|part| {
        let (key, rest) = part.split_once('[').unwrap_or((part, ""));
        let indices = rest
            .split('[')
            .filter_map(|idx| idx.trim_end_matches(']').parse().ok())
            .map(Step::Index);
        (!key.is_empty()).then_some(Step::Key(key)).into_iter().chain(indices)
    })
}

fn floor_char_boundary(text: &str, mut offset: usize) -> usize {
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    offset
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str =
        "name = \"x\"\n\n[[objects]]\nid = \"a\"\n\n[[objects]]\nid = \"b\"\nspeed = 3.0\n";

    #[test]
    fn location_counts_lines_and_characters_from_one() {
        let source = Source::new("f.toml", "a = 1\nbé = 2\n");
        let offset = "a = 1\nbé = ".len();
        let location = source.location(offset);
        assert_eq!((location.line, location.column), (2, 6));
    }

    #[test]
    fn problem_at_points_at_the_value_of_an_indexed_field() {
        let source = Source::new("f.toml", TEXT);
        let problem = source.problem_at("objects[1].speed", "bad");
        let location = problem.location.unwrap();
        // Line 8 is `speed = 3.0`; the value starts at column 9.
        assert_eq!((location.line, location.column), (8, 9));
    }

    #[test]
    fn problem_at_a_missing_field_points_at_its_table() {
        let source = Source::new("f.toml", TEXT);
        let location = source.problem_at("objects[0].speed", "bad").location.unwrap();
        // The array of tables' first element begins after `[[objects]]` on line 3.
        assert!(location.line == 3 || location.line == 4, "{location:?}");
    }
}
