//! How each road user moves: planned once from the scenario, then a pure function of time.
//!
//! Lane-based users follow a route: Ruckig plans their speed along it ([`longitudinal`]) and
//! their lateral offset during lane changes ([`lateral`]). The planned path is the rear axle's;
//! the heading is that of the rear axle's velocity, which is the kinematic bicycle model's
//! constraint (the rear wheel rolls without slipping sideways), and the reported pose is the
//! body's centre, ahead of the axle along that heading. Timed trajectories give the centre's
//! pose directly.

pub mod lateral;
pub mod longitudinal;
mod reactive;

pub use reactive::{Reactive, ReactiveState};

use crate::outline::Outline;
use crate::road::{RoadMap, Route};
use egolab_geom::{Pose2, Vec2};
use egolab_scenario::FieldProblem;
use egolab_scenario::{Drive, Parked, Trajectory, VehicleKind};
use lateral::{LateralPlan, OffsetChange};
use longitudinal::SpeedPlan;

/// A road user's motion.
#[derive(Clone, Debug)]
pub enum Motion {
    /// Along a route.
    Follow(Follow),
    /// Standing still.
    Parked(Pose2),
    /// Interpolated samples `(t, pose)`.
    Samples(Vec<(f64, Pose2)>),
    /// Reactive traffic: a script it may fall behind (closed loop).
    Reactive(Reactive),
}

/// Motion along a route.
#[derive(Clone, Debug)]
pub struct Follow {
    route: Route,
    speed: SpeedPlan,
    lateral: LateralPlan,
    /// From the rear axle forward to the body's centre, metres.
    axle_to_centre: f64,
}

impl Motion {
    /// The pose of the body's centre at time `t`, or `None` when the user is not in the world
    /// (before a trajectory starts, after it ends, or past the end of its route).
    pub fn pose_at(&self, t: f64) -> Option<Pose2> {
        match self {
            Motion::Follow(follow) => follow.pose_at(t),
            Motion::Parked(pose) => Some(*pose),
            Motion::Samples(samples) => interpolate(samples, t),
            Motion::Reactive(reactive) => reactive.pose_at(t),
        }
    }
}

impl Follow {
    /// Plan `drive` for a body with `outline` on `road`, until `horizon` seconds. `field` names
    /// the drive in errors.
    pub fn new(
        road: &RoadMap,
        drive: &Drive,
        outline: &Outline,
        horizon: f64,
        field: &str,
    ) -> Result<Follow, FieldProblem> {
        let route = road.route(&drive.route, &format!("{field}.route"))?;
        let axle_to_centre = -outline.rear_axle_x;
        if drive.s > route.path().length() {
            return Err(FieldProblem::new(
                format!("{field}.s"),
                format!(
                    "{} m is past the end of the route ({:.2} m)",
                    drive.s,
                    route.path().length()
                ),
            ));
        }
        within_lane(drive.offset, route.width_at(drive.s), field)?;
        let s0 = drive.s - axle_to_centre;
        let speed = SpeedPlan::new(drive, s0, outline.axle_to_front(), horizon, field)?;
        let mut changes = Vec::new();
        let mut offset = drive.offset;
        for (idx, change) in drive.lane_changes.iter().enumerate() {
            let at = format!("{field}.lane_changes[{idx}]");
            let target = road.lane(&change.to).expect("lane ids are checked by the reader");
            let start = route.path().at(speed.at(change.at).s);
            let foot = target.at(target.project(start.position).s).position;
            let to = Vec2::from_angle(start.heading).perp().dot(foot - start.position);
            // Where the change ends must be on the target lane.
            let end_s = speed.at(change.at + change.duration).s;
            let end = route.path().at(end_s).offset(to);
            let width = road.width(&change.to).expect("checked");
            let proj = target.project(end);
            if proj.distance > width / 2.0 || (to - offset).abs() < 1e-9 {
                return Err(FieldProblem::new(
                    format!("{at}.to"),
                    format!(
                        "leaves the road: lane {:?} is not beside the route where this change ends",
                        change.to
                    ),
                ));
            }
            changes.push(OffsetChange { at: change.at, duration: change.duration, to, field: at });
            offset = to;
        }
        let lateral = LateralPlan::new(drive.offset, &changes, &drive.limits)?;
        Ok(Follow { route, speed, lateral, axle_to_centre })
    }

    /// The centre's arc length along the route at `t` (lateral offset aside).
    pub fn centre_s(&self, t: f64) -> f64 {
        self.speed.at(t).s + self.axle_to_centre
    }

    /// The route's length, metres.
    pub fn route_length(&self) -> f64 {
        self.route.path().length()
    }

    /// The route driven.
    pub fn route(&self) -> &Route {
        &self.route
    }

    /// The reference point's state along the route at `t` (its `s` is the rear axle's; add
    /// [`Follow::axle_to_centre`] for the centre's).
    pub fn state(&self, t: f64) -> longitudinal::State {
        self.speed.at(t)
    }

    /// From the rear axle forward to the body's centre, metres.
    pub fn axle_to_centre(&self) -> f64 {
        self.axle_to_centre
    }

    /// The lateral offset from the route's reference line at `t`, metres (left positive).
    pub fn offset(&self, t: f64) -> f64 {
        self.lateral.at(t).0
    }

    /// Closed loop: from `at` on, move to lateral offset `to` (see [`LateralPlan::command`]).
    pub fn nudge(
        &mut self,
        at: f64,
        to: f64,
        limits: &egolab_scenario::Limits,
    ) -> Result<(), FieldProblem> {
        self.lateral.command(at, to, limits)
    }

    /// Closed loop: the speed plan from `at` on is a command to reach `speed` (see
    /// [`SpeedPlan::command`]).
    pub fn command(
        &mut self,
        at: f64,
        speed: f64,
        top: f64,
        limits: &egolab_scenario::Limits,
    ) -> Result<(), FieldProblem> {
        self.speed.command(at, speed, top, limits)
    }

    fn pose_at(&self, t: f64) -> Option<Pose2> {
        let state = self.speed.at(t);
        if state.s + self.axle_to_centre > self.route.path().length() {
            return None;
        }
        let (offset, offset_rate) = self.lateral.at(t);
        let point = self.route.path().at(state.s);
        let axle = point.offset(offset);
        // The rear axle's velocity in the path's frame: (v (1 - kappa d), d').
        let along = state.v * (1.0 - point.curvature * offset);
        let slip = if along.abs() < 1e-9 && offset_rate.abs() < 1e-9 {
            0.0
        } else {
            offset_rate.atan2(along)
        };
        let theta = point.heading + slip;
        Some(Pose2 { position: axle + Vec2::from_angle(theta) * self.axle_to_centre, theta })
    }
}

/// `field.offset` must keep the reference point on a lane `width` wide.
fn within_lane(offset: f64, width: f64, field: &str) -> Result<(), FieldProblem> {
    let half_width = width / 2.0;
    if offset.abs() > half_width {
        return Err(FieldProblem::new(
            format!("{field}.offset"),
            format!(
                "leaves the road: {offset} m from the lane's centre, which is {half_width} m from its edge"
            ),
        ));
    }
    Ok(())
}

/// A parked user's pose, checked to be on its lane.
pub fn parked(road: &RoadMap, parked: &Parked, field: &str) -> Result<Pose2, FieldProblem> {
    let lane = road.lane(&parked.lane).expect("lane ids are checked by the reader");
    if parked.s > lane.length() {
        return Err(FieldProblem::new(
            format!("{field}.s"),
            format!(
                "{} m is past the end of lane {:?} ({:.2} m)",
                parked.s,
                parked.lane,
                lane.length()
            ),
        ));
    }
    within_lane(parked.offset, road.width(&parked.lane).expect("checked"), field)?;
    let point = lane.at(parked.s);
    Ok(Pose2 { position: point.offset(parked.offset), theta: point.heading + parked.heading })
}

/// A trajectory's samples as poses, each checked to be on the road (pedestrians excepted: they
/// walk beside it).
pub fn samples(
    road: &RoadMap,
    trajectory: &Trajectory,
    kind: VehicleKind,
    field: &str,
) -> Result<Vec<(f64, Pose2)>, FieldProblem> {
    let mut out = Vec::with_capacity(trajectory.samples.len());
    for (idx, &[t, x, y, heading]) in trajectory.samples.iter().enumerate() {
        if kind != VehicleKind::Pedestrian && !road.contains(Vec2::new(x, y)) {
            return Err(FieldProblem::new(
                format!("{field}.samples[{idx}]"),
                format!(
                    "leaves the road: ({x}, {y}) is farther than half a lane's width from every lane"
                ),
            ));
        }
        out.push((t, Pose2::new(x, y, heading)));
    }
    Ok(out)
}

/// Linear interpolation of position, heading the short way round; `None` outside the samples.
/// A time within 1e-9 s of the first or last sample is at it: step times are multiples of
/// `dt` in floating point (14 x 0.05 s is 0.7000000000000001 s), and a recording that ends at
/// 0.7 s must still be in the world then.
fn interpolate(samples: &[(f64, Pose2)], t: f64) -> Option<Pose2> {
    const SLACK_S: f64 = 1e-9;
    let (first, last) = (samples.first()?, samples.last()?);
    if t < first.0 - SLACK_S || t > last.0 + SLACK_S {
        return None;
    }
    let t = t.clamp(first.0, last.0);
    let idx = samples.partition_point(|(ts, _)| *ts <= t);
    if idx == samples.len() {
        return Some(last.1);
    }
    let ((t0, p0), (t1, p1)) = (samples[idx - 1], samples[idx]);
    if t == t0 {
        return Some(p0);
    }
    let w = (t - t0) / (t1 - t0);
    let turn = egolab_geom::wrap_angle(p1.theta - p0.theta);
    Some(Pose2 {
        position: p0.position + (p1.position - p0.position) * w,
        theta: p0.theta + turn * w,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// A recording from 0.1 s to 0.7 s is in the world at the step times that reach its ends
    /// in floating point (14 x 0.05 = 0.7000000000000001), halfway between two samples at
    /// the mean pose (heading the short way across +-pi), and gone beyond them.
    #[test]
    fn samples_hold_at_their_ends_and_interpolate_between() {
        let samples = [(0.1, Pose2::new(0.0, 0.0, 3.0)), (0.7, Pose2::new(6.0, 3.0, -3.0))];
        let end = interpolate(&samples, 14.0 * 0.05).expect("in the world at its last sample");
        assert_eq!((end.position.x, end.position.y, end.theta), (6.0, 3.0, -3.0));
        assert!(interpolate(&samples, 2.0 * 0.05).is_some(), "and at its first");
        let mid = interpolate(&samples, 0.4).unwrap();
        assert!((mid.position.x - 3.0).abs() < 1e-12 && (mid.position.y - 1.5).abs() < 1e-12);
        // From 3 rad to -3 rad the short way is +0.283 rad through pi: halfway, 3.1416.
        assert!((mid.theta - (3.0 + (2.0 * PI - 6.0) / 2.0)).abs() < 1e-12, "{}", mid.theta);
        assert!(interpolate(&samples, 0.05).is_none() && interpolate(&samples, 0.75).is_none());
    }
}
