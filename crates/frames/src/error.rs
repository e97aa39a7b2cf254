//! What can be wrong with a frames file, located as eval-format.md asks: the frame, the object
//! and the field.

use std::fmt;
use thiserror::Error;

/// One problem in a frames file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Problem {
    /// `frame "scene-7/frame-0"`, or `frame 3` when the frame has no usable id; `None` for the
    /// file's top level.
    pub frame: Option<String>,
    /// `ground truth "car-3"` or `detection 2`, when the problem is inside one.
    pub object: Option<String>,
    /// The field's path inside the object (`box.length`, `poses[2].t`); empty for the object
    /// as a whole.
    pub field: String,
    /// What is wrong, as a lowercase phrase.
    pub message: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut parts: Vec<String> = Vec::new();
        parts.extend(self.frame.clone());
        parts.extend(self.object.clone());
        if !self.field.is_empty() {
            parts.push(format!("field {}", self.field));
        }
        if parts.is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "{}: {}", parts.join(", "), self.message)
        }
    }
}

/// Why a frames file could not be read.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum FramesError {
    /// The file could not be read.
    #[error("cannot read the file")]
    Io(#[source] std::io::Error),
    /// The file is not JSON (NaN and Infinity are not JSON), or its structure breaks off.
    #[error("line {line}, column {column}: {message}")]
    Syntax {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The parser's message.
        message: String,
    },
    /// The file is JSON but breaks the format's rules; every problem is listed (up to a limit).
    #[error("{total} problem{} in the file", if *total == 1 { "" } else { "s" })]
    Invalid {
        /// The problems, in file order.
        problems: Vec<Problem>,
        /// How many there were in all (more than `problems.len()` when the list was cut).
        total: usize,
    },
}
