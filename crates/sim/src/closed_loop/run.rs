//! What a closed-loop episode needs beyond the planned motions, and what its run leaves.

use super::follower::Follower;
use super::planner::Intent;
use super::track::TrackingQuality;
use crate::motion::Follow;
use crate::record::Record;
use egolab_scenario::{Goal, Limits, Planner, Tracker, Traffic};

/// What a closed-loop episode needs beyond the planned motions.
#[derive(Clone, Debug)]
pub struct ClosedLoop {
    /// The ego's planner.
    pub planner: Planner,
    /// The ego's tracker, between perception and the planner.
    pub tracker: Tracker,
    /// How the other road users drive.
    pub traffic: Traffic,
    /// Steps between perception frames; the planner perceives to the run's last step (it
    /// drives on past the frames that are scored).
    pub perception_every: u64,
    /// The ego's top speed, m/s.
    pub ego_top_speed: f64,
    /// The ego's drive's limits.
    pub ego_limits: Limits,
    /// Followers of the ego.
    pub followers: Vec<Follower>,
    /// Where the ego is to get (a CommonRoad planning problem's goal).
    pub goal: Option<Goal>,
    /// How far the scripted ego (its drive as written) gets along its route by the run's
    /// end, metres: the expert of the progress score (`None`: that drive cannot be planned).
    pub expert_progress: Option<f64>,
}

/// A closed-loop run: the record, the planner's decisions, and the motions as they came out.
#[derive(Clone, Debug)]
pub struct ClosedLoopRun {
    /// As [`crate::Episode::run`]'s.
    pub record: Record,
    /// One per perception frame.
    pub intents: Vec<Intent>,
    /// The ego's speed plan as the planner built it.
    pub ego: Follow,
    /// The tracker's CLEAR MOT counts over the perception frames (`None` without a tracker).
    pub tracking: Option<TrackingQuality>,
}
