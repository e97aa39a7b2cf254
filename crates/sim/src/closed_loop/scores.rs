//! The scores planner benchmarks judge a closed-loop drive by, defined as nuPlan's closed-loop
//! score is (nuplan-devkit `docs/metrics_description.md` and its metric aggregator
//! `closed_loop_reactive_agents_weighted_average.yaml`): multipliers (no at-fault collision,
//! drivable-area compliance, driving-direction compliance, making progress) times a weighted
//! mean of ego progress against the expert (weight 5), time to collision within bound (5),
//! speed-limit compliance (4) and comfort (2).
//!
//! # Choices (where egolab's world differs from nuPlan's)
//! - The expert is the scripted ego: its drive as written, speed changes and stops kept
//!   ([`ClosedLoop::expert_progress`]); its route is the ego's.
//! - Collisions are classified as nuPlan's: the ego standing (0.05 m/s or less) is not at
//!   fault; the other standing is; the other's centre behind the ego's rear axle (a rear-end)
//!   is not; the ego's front edge on the other is; a lateral one is at fault only while the
//!   ego's body is not within its lane. At-fault collisions with vulnerable road users
//!   (pedestrians, cyclists) and vehicles are allowed none each, so any makes the multiplier
//!   0 (nuPlan's 0.5 is for static objects, which egolab's worlds do not have: parked cars
//!   are vehicles).
//! - Drivable area: the ego's box corners within 0.3 m of a lane at every step.
//! - Driving direction: the ego's progress along its route over every 1 s window; moving
//!   back more than 2 m is 0.5, more than 6 m 0.
//! - Time to collision within bound: the episode's least time to collision with a true
//!   outline in the swept path (constant closing speed, [`super::Outcomes::min_ttc`]) no
//!   less than 0.95 s (nuPlan projects boxes 3 s ahead at their velocities instead).
//! - Speed limit: the ego's drive's top speed; the score is 1 minus the time integral of
//!   overspeed over 2.23 m/s times the run's duration.
//! - Comfort: longitudinal acceleration within -4.05 to 2.40 m/s^2, longitudinal jerk within
//!   4.13 m/s^3, lateral acceleration within 4.89 m/s^2 and yaw rate within 0.95 rad/s at
//!   every step, from the ego's planned speed and its route's curvature. nuPlan's yaw
//!   acceleration and jerk magnitude are left out: they differentiate the curvature, which
//!   steps at each of the route's line-arc joints where a driven trajectory is smooth.

use super::outcomes::Collision;
use super::run::ClosedLoop;
use crate::actor::Actor;
use crate::motion::Follow;
use crate::record::Record;
use crate::road::RoadMap;
use egolab_geom::predicates::segments_intersect;
use egolab_geom::{Pose2, Vec2, point_in_ring};

/// How nuPlan classifies a collision.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum CollisionKind {
    /// The ego stood: not its fault.
    StoppedEgo,
    /// The other stood: the ego's fault.
    StoppedTrack,
    /// The other ran into the ego from behind: not its fault.
    ActiveRear,
    /// The ego's front ran into the other: its fault.
    ActiveFront,
    /// Side by side; the ego's fault only when it was not within its lane.
    ActiveLateral {
        /// Whether the ego's body was outside its lane.
        out_of_lane: bool,
    },
}

impl CollisionKind {
    /// Whether nuPlan counts it against the ego.
    pub fn at_fault(self) -> bool {
        match self {
            CollisionKind::StoppedEgo | CollisionKind::ActiveRear => false,
            CollisionKind::StoppedTrack | CollisionKind::ActiveFront => true,
            CollisionKind::ActiveLateral { out_of_lane } => out_of_lane,
        }
    }
}

/// One episode's scores, each in [0, 1].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Scores {
    /// 1 without an at-fault collision, else 0.
    pub no_at_fault_collisions: f64,
    /// 1 when the ego's box never left the lanes by more than 0.3 m, else 0.
    pub drivable_area: f64,
    /// 1, 0.5 or 0 by how far it moved against its route in a second.
    pub driving_direction: f64,
    /// 1 when its progress ratio exceeds 0.2, else 0.
    pub making_progress: f64,
    /// Its progress over the expert's, at most 1.
    pub progress_ratio: f64,
    /// 1 when its least time to collision is 0.95 s or more (or it never closed on anything).
    pub ttc_within_bound: f64,
    /// 1 minus its overspeeding's share of 2.23 m/s over the run.
    pub speed_limit: f64,
    /// 1 when it kept to the comfort bounds throughout, else 0.
    pub comfortable: f64,
    /// The combined score: the multipliers times the weighted mean.
    pub score: f64,
}

const STOPPED: f64 = 0.05;
const DRIVABLE_SLACK: f64 = 0.3;
const LEAST_TTC: f64 = 0.95;
const OVERSPEED: f64 = 2.23;
const MIN_PROGRESS: f64 = 0.2;
const PROGRESS_FLOOR: f64 = 0.1;
const COMFORT_LON_ACCEL: (f64, f64) = (-4.05, 2.40);
const COMFORT_LON_JERK: f64 = 4.13;
const COMFORT_LAT_ACCEL: f64 = 4.89;
const COMFORT_YAW_RATE: f64 = 0.95;

/// The kind of the ego's collision at `step` with road user `other`, moving at `other_speed`
/// (m/s; `ego` the ego's plan, `actors` the road users, the ego first), as `record` saw it.
pub fn classify(
    actors: &[Actor],
    record: &Record,
    ego: &Follow,
    (step, other_user, other_speed): (usize, usize, f64),
) -> CollisionKind {
    let t = step as f64 * record.dt;
    let (Some(me), Some(other)) = (record.poses[step][0], record.poses[step][other_user]) else {
        return CollisionKind::ActiveLateral { out_of_lane: false };
    };
    if ego.state(t).v <= STOPPED {
        return CollisionKind::StoppedEgo;
    }
    if other_speed <= STOPPED {
        return CollisionKind::StoppedTrack;
    }
    let outline = &actors[0].outline;
    let heading = me.heading();
    let axle = me.position + heading * outline.rear_axle_x;
    if (other.position - axle).dot(heading) < 0.0 {
        return CollisionKind::ActiveRear;
    }
    let (length, width) = outline.tight_size();
    let side = heading.perp() * (width / 2.0);
    let (a, b) = (
        me.position + heading * (length / 2.0) + side,
        me.position + heading * (length / 2.0) - side,
    );
    let theirs: Vec<Vec2> =
        actors[other_user].outline.polygon.vertices().iter().map(|&p| other.to_world(p)).collect();
    let front_hits = point_in_ring(a, &theirs)
        || point_in_ring(b, &theirs)
        || (0..theirs.len())
            .any(|i| segments_intersect(a, b, theirs[i], theirs[(i + 1) % theirs.len()]));
    if front_hits {
        return CollisionKind::ActiveFront;
    }
    let s = ego.state(t).s + ego.axle_to_centre();
    let out_of_lane = ego.offset(t).abs() + width / 2.0 > ego.route().width_at(s) / 2.0 + 1e-9;
    CollisionKind::ActiveLateral { out_of_lane }
}

/// The scores of the ego's drive `ego` among `actors` on `road`, set up by `config`, as
/// `record` saw it, its collisions `collisions` and least time to collision `min_ttc`.
pub fn scores(
    (actors, road, config): (&[Actor], &RoadMap, &ClosedLoop),
    record: &Record,
    ego: &Follow,
    collisions: &[Collision],
    min_ttc: Option<f64>,
) -> Scores {
    let dt = record.dt;
    let end = (record.poses.len() - 1) as f64 * dt;
    let at_fault = collisions.iter().any(|c| c.kind.at_fault());
    let no_at_fault_collisions = if at_fault { 0.0 } else { 1.0 };
    let (length, width) = actors[0].outline.tight_size();
    let outside = |pose: Pose2| {
        let (h, side) = (pose.heading() * (length / 2.0), pose.heading().perp() * (width / 2.0));
        [h + side, h - side, -h - side, -h + side]
            .iter()
            .map(|&c| {
                let p = pose.position + c;
                road.lanes()
                    .map(|(_, path, lane_width)| {
                        (path.project(p).distance - lane_width / 2.0).max(0.0)
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max)
    };
    let drivable = record
        .poses
        .iter()
        .filter_map(|poses| poses[0])
        .all(|pose| outside(pose) <= DRIVABLE_SLACK);
    let window = (1.0 / dt).round().max(1.0) as usize;
    let steps = record.poses.len();
    let back = (0..steps.saturating_sub(window))
        .map(|k| ego.state(k as f64 * dt).s - ego.state((k + window) as f64 * dt).s)
        .fold(0.0, f64::max);
    let driving_direction = if back <= 2.0 {
        1.0
    } else if back <= 6.0 {
        0.5
    } else {
        0.0
    };
    let progress = ego.state(end).s - ego.state(0.0).s;
    let progress_ratio = match config.expert_progress {
        None => 1.0,
        Some(_) if progress < -PROGRESS_FLOOR => 0.0,
        Some(expert) => (progress.max(PROGRESS_FLOOR) / expert.max(PROGRESS_FLOOR)).min(1.0),
    };
    let making_progress = if progress_ratio > MIN_PROGRESS { 1.0 } else { 0.0 };
    let ttc_within_bound = if min_ttc.is_none_or(|t| t >= LEAST_TTC) { 1.0 } else { 0.0 };
    let limit = config.ego_top_speed;
    let overspeed: f64 =
        (0..steps).map(|k| (ego.state(k as f64 * dt).v - limit).max(0.0) * dt).sum();
    let speed_limit = if end > 0.0 { (1.0 - overspeed / (OVERSPEED * end)).max(0.0) } else { 1.0 };
    let path = ego.route().path();
    let comfortable = (0..steps).all(|k| {
        let state = ego.state(k as f64 * dt);
        let curvature = path.at(state.s.clamp(0.0, path.length())).curvature;
        (COMFORT_LON_ACCEL.0..=COMFORT_LON_ACCEL.1).contains(&state.a)
            && state.j.abs() <= COMFORT_LON_JERK
            && (state.v * state.v * curvature).abs() <= COMFORT_LAT_ACCEL
            && (state.v * curvature).abs() <= COMFORT_YAW_RATE
    });
    let comfortable = if comfortable { 1.0 } else { 0.0 };
    let drivable_area = if drivable { 1.0 } else { 0.0 };
    let multipliers = no_at_fault_collisions * drivable_area * driving_direction * making_progress;
    let weighted =
        (5.0 * progress_ratio + 5.0 * ttc_within_bound + 4.0 * speed_limit + 2.0 * comfortable)
            / 16.0;
    Scores {
        no_at_fault_collisions,
        drivable_area,
        driving_direction,
        making_progress,
        progress_ratio,
        ttc_within_bound,
        speed_limit,
        comfortable,
        score: multipliers * weighted,
    }
}
