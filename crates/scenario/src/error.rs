//! What can be wrong with a scenario file, located by line, column and field path.

use std::fmt;
use thiserror::Error;

/// Where in a scenario file a problem is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// The file as the user named it.
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column, in characters.
    pub column: usize,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file, self.line, self.column)
    }
}

/// A problem at a field path, not yet located in a file: what the checks (and the simulator's
/// planning) collect, and what [`Source::problems_at`](crate::Source::problems_at) locates.
#[derive(Clone, Debug, PartialEq, Eq, Error)]
#[error("{field}: {message}")]
pub struct FieldProblem {
    /// `objects[2].behaviour.follow.stops[0].s`.
    pub field: String,
    /// A lowercase phrase.
    pub message: String,
}

impl FieldProblem {
    /// The problem `message` at `field`.
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> FieldProblem {
        FieldProblem { field: field.into(), message: message.into() }
    }
}

/// Every problem at a field path found by one check (the simulator's planning reports them
/// all, not only the first).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FieldProblems(pub Vec<FieldProblem>);

/// The problems, `; `-separated.
impl fmt::Display for FieldProblems {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let problems: Vec<String> = self.0.iter().map(FieldProblem::to_string).collect();
        f.write_str(&problems.join("; "))
    }
}

impl std::error::Error for FieldProblems {}

impl IntoIterator for FieldProblems {
    type Item = FieldProblem;
    type IntoIter = std::vec::IntoIter<FieldProblem>;

    fn into_iter(self) -> Self::IntoIter {
        self.0.into_iter()
    }
}

/// One problem with a scenario file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Problem {
    /// Where it is; `None` only when the file has no text to point into.
    pub location: Option<Location>,
    /// The field's path (`objects[2].behaviour.follow.speed`); empty for the file as a whole
    /// or a syntax error.
    pub field: String,
    /// What is wrong, as a lowercase phrase.
    pub message: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(location) = &self.location {
            write!(f, "{location}: ")?;
        }
        if !self.field.is_empty() {
            write!(f, "{}: ", self.field)?;
        }
        f.write_str(&self.message)
    }
}

/// Why a scenario could not be loaded or resolved.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario {file}")]
    Io {
        /// The file as the user named it.
        file: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not valid TOML.
    #[error("{0}")]
    Syntax(Problem),
    /// The file is TOML but not a valid scenario.
    #[error("{}", .0.first().map(ToString::to_string).unwrap_or_default())]
    Invalid(Vec<Problem>),
}

impl From<crate::TextError> for ScenarioError {
    fn from(err: crate::TextError) -> ScenarioError {
        match err {
            crate::TextError::Io { file, source } => ScenarioError::Io { file, source },
            crate::TextError::NotUtf8 { location, offset, byte } => {
                ScenarioError::Syntax(Problem {
                    location: Some(location),
                    field: String::new(),
                    message: format!(
                        "not UTF-8 text: byte 0x{byte:02x} at offset {offset} (the file must be UTF-8)"
                    ),
                })
            }
        }
    }
}

impl ScenarioError {
    /// The same error with each problem passed through `f` (to locate it elsewhere).
    pub fn map_problems(self, mut f: impl FnMut(Problem) -> Problem) -> ScenarioError {
        match self {
            ScenarioError::Syntax(problem) => ScenarioError::Syntax(f(problem)),
            ScenarioError::Invalid(problems) => {
                ScenarioError::Invalid(problems.into_iter().map(f).collect())
            }
            io => io,
        }
    }

    /// Every problem found (one for a syntax error, none for an IO error).
    pub fn problems(&self) -> &[Problem] {
        match self {
            ScenarioError::Io { .. } => &[],
            ScenarioError::Syntax(problem) => std::slice::from_ref(problem),
            ScenarioError::Invalid(problems) => problems,
        }
    }
}
