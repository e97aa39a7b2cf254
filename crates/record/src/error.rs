//! What can go wrong while writing a recording.

use thiserror::Error;

/// Why a recording could not be written.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum RecordError {
    /// The MCAP writer failed.
    #[error("writing MCAP")]
    Mcap(#[from] mcap::McapError),
    /// A message could not be serialised.
    #[error("serialising a message")]
    Json(#[from] serde_json::Error),
}
