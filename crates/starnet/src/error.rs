//! What can go wrong building, running, loading or saving a network.

/// A StarPoly network's errors.
#[derive(Debug, thiserror::Error)]
pub enum StarNetError {
    /// The tensor library failed (a shape mismatch is a bug; IO and format problems are not).
    #[error("{0}")]
    Candle(#[from] candle_core::Error),
    /// A weights file that is not one of ours.
    #[error("not a StarPoly network's weights: {0}")]
    Format(String),
    /// Sizes that make no network.
    #[error("invalid network sizes: {0}")]
    Config(&'static str),
    /// Training without data.
    #[error("no training samples: the scenarios gave no detected object")]
    NoSamples,
}
