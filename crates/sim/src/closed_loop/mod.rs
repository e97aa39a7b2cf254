//! Closed loop: the ego's planner drives on what it perceives, road users marked
//! `follows_ego` react to the ego, and the outcomes of an episode are counted.
//!
//! # Choices
//! - The planner is longitudinal: it keeps its route's lane and sets its speed. Each
//!   perception frame it finds the nearest perceived shape in its swept path (the band of the
//!   ego's width plus `path_margin` each side along its route, up to `lookahead` ahead of its
//!   front), estimates that shape's speed along the route from the same object's centroid one
//!   frame earlier (0 for a shape seen for the first time or not associated, a false
//!   positive: perceived velocities carry the perception error), and commands the
//!   intelligent driver model's acceleration over one perception period; below
//!   `emergency_ttc` it brakes at `emergency_decel`. Every command becomes a Ruckig velocity
//!   piece, `latency` seconds after the frame it answers.
//! - A follower of the ego sees the ego's true position and speed `reaction` seconds late
//!   and replans that often, braking up to its `max_decel`.
//! - Outcomes (see [`Outcomes`]) are counted on the true world: rapier's contacts, the ego's
//!   planned acceleration and jerk, true outlines.

mod band;
mod follower;
mod idm;
mod outcomes;
mod perceive;
mod planner;

pub use band::{Band, first_in_band, project_boundary};
pub use follower::{EgoSeen, Follower};
pub use idm::idm_accel;
pub use outcomes::{Collision, HardBraking, Outcomes, outcomes};
pub use perceive::{Perceive, Perceived, TrueOutlines, world};
pub use planner::{EgoPlanner, Intent};
