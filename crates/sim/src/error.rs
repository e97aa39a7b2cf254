//! What the simulator can find wrong with a scenario that its reader could not.

use thiserror::Error;

/// A problem with a scenario field, found while building the world: the field's path (as the
/// scenario reader writes paths) and what is wrong. The caller locates it in the file with
/// `egolab_scenario::Source::problem_at`.
#[derive(Clone, Debug, PartialEq, Eq, Error)]
#[error("{field}: {message}")]
pub struct Invalid {
    /// `objects[2].behaviour.follow.stops[0].s`.
    pub field: String,
    /// A lowercase phrase.
    pub message: String,
}

impl Invalid {
    pub(crate) fn new(field: impl Into<String>, message: impl Into<String>) -> Invalid {
        Invalid { field: field.into(), message: message.into() }
    }
}
