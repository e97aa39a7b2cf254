//! The ego's planner: each perception frame, a nudge within the lane, the nearest obstacle in
//! the swept path (now, or where the ego would meet its prediction) and its speed, then the
//! IDM's (or an emergency's) speed command.

use super::band::{Band, clear_offset, first_in_band, project_boundary};
use super::idm::idm_accel;
use super::obstacles::Obstacle;
use crate::motion::Follow;
use crate::road::Projection;
use egolab_geom::Vec2;
use egolab_scenario::{Limits, Planner};

/// What the planner decided at one frame (for recordings and reports).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Intent {
    /// When it saw, seconds.
    pub t: f64,
    /// The speed it commanded, m/s.
    pub target_speed: f64,
    /// The gap to the nearest perceived shape in its path, metres (`None`: a free path).
    pub gap: Option<f64>,
    /// Whether it braked for an emergency.
    pub emergency: bool,
}

/// The ego's planner between frames.
pub struct EgoPlanner<'a> {
    planner: &'a Planner,
    limits: Limits,
    top: f64,
    half_width: f64,
    front: f64,
    period: f64,
    /// The lateral offset last commanded.
    offset: f64,
}

impl<'a> EgoPlanner<'a> {
    /// A planner for an ego `width` wide whose front is `front` metres ahead of its centre,
    /// cruising at `top` within `limits`, seeing a frame every `period` seconds.
    pub fn new(
        planner: &'a Planner,
        limits: Limits,
        top: f64,
        width: f64,
        front: f64,
        period: f64,
    ) -> Self {
        EgoPlanner {
            planner,
            limits,
            top,
            half_width: width / 2.0 + planner.path_margin,
            front,
            period,
            offset: 0.0,
        }
    }

    /// Decide at time `t` on `obstacles`, and command `ego` `latency` later.
    ///
    /// An obstacle leads when its shape is in the swept path ahead now, or when one of its
    /// predicted shapes is, no farther ahead than the ego at its present speed would then be
    /// plus the IDM's desired gap (`min_gap + v time_gap`): where the ego would meet it. Only
    /// obstacles whose centre is not behind the ego's count for the prediction (a faster one
    /// coming from behind is predicted past the ego's front). Its speed is its velocity along
    /// the route, floored at 0.
    pub fn decide(&mut self, t: f64, ego: &mut Follow, obstacles: &[Obstacle]) -> Intent {
        let state = ego.state(t);
        let centre_s = state.s + ego.axle_to_centre();
        let front_s = centre_s + self.front;
        // Each shape's boundary projected on the route once, for the nudge and the band.
        let projected: Vec<Vec<Projection>> =
            obstacles.iter().map(|o| project_boundary(ego.route().path(), &o.shape)).collect();
        // Nudge within the lane around shapes beside the path; where none fits, stay and brake.
        let offset = {
            let body = self.half_width - self.planner.path_margin;
            let lane_room = (ego.route().width_at(front_s) / 2.0 - body).max(0.0);
            let room = self.planner.max_nudge.map_or(lane_room, |n| n.min(lane_room));
            let reach = (front_s - 2.0 * self.front, front_s + self.planner.lookahead);
            clear_offset(&projected, reach, room, self.half_width).unwrap_or(0.0)
        };
        if (offset - self.offset).abs() > 0.05 {
            let at = t + self.planner.latency;
            ego.nudge(at, offset, &self.limits).expect("a rest-to-rest nudge always exists");
            self.offset = offset;
        }
        let path = ego.route().path();
        let band = Band { centre: self.offset, half_width: self.half_width };
        let meet = self.planner.idm.min_gap + state.v * self.planner.idm.time_gap;
        let mut leader: Option<(f64, f64)> = None;
        for (o, boundary) in obstacles.iter().zip(&projected) {
            let at = path.project(centroid(&o.shape));
            let speed = o.velocity.dot(Vec2::from_angle(path.at(at.s).heading)).max(0.0);
            let now = first_in_band(boundary, front_s, self.planner.lookahead, band);
            let gap = now.map(|s| s - front_s).or_else(|| {
                (at.s >= centre_s)
                    .then(|| {
                        o.predicted.iter().find_map(|(ahead, shape)| {
                            let boundary = project_boundary(path, shape);
                            first_in_band(&boundary, front_s, self.planner.lookahead, band)
                                .map(|s| s - front_s)
                                .filter(|&gap| gap <= state.v * ahead + meet)
                        })
                    })
                    .flatten()
            });
            let Some(gap) = gap else { continue };
            if leader.is_none_or(|(g, _)| gap < g) {
                leader = Some((gap, speed));
            }
        }
        let closing = leader.map(|(gap, v)| (gap, state.v - v));
        let emergency = closing.is_some_and(|(gap, closing)| {
            closing > 0.0 && gap / closing < self.planner.emergency_ttc
        });
        let (target, limits) = if emergency {
            let mut limits = self.limits;
            limits.deceleration = self.planner.emergency_decel;
            limits.jerk = self.planner.emergency_jerk;
            (0.0, limits)
        } else {
            let a = idm_accel(&self.planner.idm, state.v, self.top, leader);
            let mut limits = self.limits;
            // IDM may ask for more than comfortable braking; up to the emergency's.
            limits.deceleration = limits.deceleration.max((-a).min(self.planner.emergency_decel));
            let curve = curve_speed(
                path,
                state.s,
                state.v,
                (self.limits.lateral_acceleration, self.planner.idm.comfort_decel),
                self.planner.latency + self.period,
            );
            ((state.v + a * self.period).min(curve), limits)
        };
        let at = t + self.planner.latency;
        ego.command(at, target, self.top, &limits).expect("velocity control always has a solution");
        Intent {
            t,
            target_speed: target.clamp(0.0, self.top),
            gap: leader.map(|(g, _)| g),
            emergency,
        }
    }
}

/// The fastest the ego at `s` (its rear axle's, along `path`) driving `v` may go now so that,
/// braking at `decel` after `lag` seconds, it takes every curve ahead within reach at no more
/// lateral acceleration than `lateral`: `sqrt(lateral / |k| + 2 decel d)` at the least, over
/// the path's points a metre apart, `d` the distance to each after the lag. The route
/// cannot be left in closed loop, so its turns are the ego's, and the IDM alone would drive
/// them at the top speed.
fn curve_speed(
    path: &crate::road::Path,
    s: f64,
    v: f64,
    (lateral, decel): (f64, f64),
    lag: f64,
) -> f64 {
    let reach = v * v / (2.0 * decel) + v * lag + 5.0;
    (0..=reach.ceil() as usize)
        .map(|k| {
            let ahead = k as f64;
            let curvature = path.at((s + ahead).min(path.length())).curvature.abs();
            let d = (ahead - v * lag).max(0.0);
            if curvature > 0.0 {
                (lateral / curvature + 2.0 * decel * d).sqrt()
            } else {
                f64::INFINITY
            }
        })
        .fold(f64::INFINITY, f64::min)
}

fn centroid(shape: &[Vec2]) -> Vec2 {
    shape.iter().fold(Vec2::ZERO, |acc, &p| acc + p) * (1.0 / shape.len() as f64)
}
