//! Reading problems, each located: the file, the record or row, the field.

use std::path::PathBuf;

/// Why a data set's files could not be read.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    /// The file could not be opened or read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
    /// The file was read but breaks its format or egolab's rules.
    #[error("{}: {at}: {problem}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Where in it: the record or row, and the field, as the format names them.
        at: String,
        /// What is wrong, and what was expected.
        problem: String,
    },
    /// The arguments do not describe a readable input (a missing folder, an empty list).
    #[error("{0}")]
    Usage(String),
}

impl DatasetError {
    /// An [`DatasetError::Invalid`] problem.
    pub fn invalid(
        path: impl Into<PathBuf>,
        at: impl Into<String>,
        problem: impl Into<String>,
    ) -> Self {
        DatasetError::Invalid { path: path.into(), at: at.into(), problem: problem.into() }
    }

    /// An [`DatasetError::Io`] problem.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        DatasetError::Io { path: path.into(), source }
    }
}
