//! Closed loop: the ego's planner drives on what it perceives, road users marked
//! `follows_ego` react to the ego, and the outcomes of an episode are counted.
//!
//! # Choices
//! - Perception goes through the ego's tracker (`ego.tracker`, [`track`]): the planner sees
//!   its confirmed tracks, each with a smoothed shape, an estimated velocity and a predicted
//!   shape every prediction step. Perfect perception goes through the same tracker. With
//!   `kind = "none"` the planner sees the shapes as perceived, each one's velocity from the
//!   same road user's centroid one frame earlier (0 for one seen first or a false positive),
//!   the planner before there was a tracker.
//! - The planner is longitudinal: it keeps its route's lane and sets its speed. Each
//!   perception frame it finds the nearest obstacle in its swept path (the band of the
//!   ego's width plus `path_margin` each side along its route, up to `lookahead` ahead of its
//!   front), now or where a prediction meets the ego, takes its speed along the route, and
//!   commands the intelligent driver model's acceleration over one perception period; below
//!   `emergency_ttc` it brakes at `emergency_decel`. Every command becomes a Ruckig velocity
//!   piece, `latency` seconds after the frame it answers.
//! - A follower of the ego sees the ego's true position and speed `reaction` seconds late
//!   and replans that often, braking up to its `max_decel`.
//! - Outcomes (see [`Outcomes`]) are counted on the true world: rapier's contacts, the ego's
//!   planned acceleration and jerk, true outlines.

mod band;
mod follower;
mod idm;
mod obstacles;
mod outcomes;
mod perceive;
mod planner;
mod run;
mod scores;
pub mod track;
mod traffic;

pub use band::{Band, first_in_band, project_boundary};
pub use follower::{EgoSeen, Follower};
pub use idm::idm_accel;
pub use obstacles::{Obstacle, Tracking};
pub use outcomes::{Collision, HardBraking, Outcomes, outcomes};
pub use perceive::{Perceive, Perceived, TrueOutlines, world};
pub use planner::{EgoPlanner, Intent};
pub use run::{ClosedLoop, ClosedLoopRun};
pub use scores::{CollisionKind, Scores};
pub use traffic::{Body, replan as replan_reactive};
