//! A road user of an episode: its body and its planned motion.

use crate::motion::Motion;
use crate::outline::Outline;

/// A road user: its body and its planned motion.
#[derive(Clone, Debug)]
pub struct Actor {
    /// `ego`, or the object's id.
    pub id: String,
    /// Its body.
    pub outline: Outline,
    /// How it moves.
    pub motion: Motion,
}
