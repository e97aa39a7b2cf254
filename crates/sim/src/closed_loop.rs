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

use crate::episode::Record;
use crate::motion::Follow;
use crate::road::{Path, Projection};
use egolab_geom::{Pose2, Vec2};
use egolab_scenario::{Idm, Limits, Planner};

/// One shape the ego's planner is shown, world frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Perceived {
    /// The road user it was detected from (`None`: a false positive), for the velocity
    /// estimate: the association a tracker would make.
    pub user: Option<usize>,
    /// Its vertices, world frame (a box's corners, a contour, a StarPoly).
    pub shape: Vec<Vec2>,
}

/// How the simulator asks for perception in closed loop (the perception models live above
/// the simulator; `egolab-study` implements this).
pub trait Perceive {
    /// The shapes perceived at `step`, from the record so far (poses up to `step`, scans up
    /// to the latest at or before it).
    fn perceive(&mut self, step: u64, record: &Record) -> Vec<Perceived>;
}

/// Perfect perception: every road user's true outline.
pub struct TrueOutlines<'a> {
    /// The users' outlines (local frame), ego first.
    pub outlines: Vec<&'a [Vec2]>,
}

impl Perceive for TrueOutlines<'_> {
    fn perceive(&mut self, step: u64, record: &Record) -> Vec<Perceived> {
        let poses = &record.poses[step as usize];
        (1..poses.len())
            .filter_map(|user| {
                let pose = poses[user]?;
                Some(Perceived { user: Some(user), shape: world(self.outlines[user], pose) })
            })
            .collect()
    }
}

/// `local` vertices placed at `pose`.
pub fn world(local: &[Vec2], pose: Pose2) -> Vec<Vec2> {
    local.iter().map(|&p| pose.to_world(p)).collect()
}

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

/// A band along a path: `half_width` either side of the offset `centre`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Band {
    /// Offset of its middle from the path, metres (left positive).
    pub centre: f64,
    /// Metres.
    pub half_width: f64,
}

/// `shape`'s boundary as points at most 0.25 m apart, projected on `path`: a shape that
/// spans a band without a vertex in it is still seen in it.
pub fn project_boundary(path: &Path, shape: &[Vec2]) -> Vec<Projection> {
    let mut out = Vec::new();
    for (idx, &a) in shape.iter().enumerate() {
        let b = shape[(idx + 1) % shape.len()];
        let pieces = ((b - a).length() / 0.25).ceil().max(1.0) as usize;
        out.extend((0..pieces).map(|k| path.project(a + (b - a) * (k as f64 / pieces as f64))));
    }
    out
}

/// The nearest part of a shape (its `boundary` projected on the path) in `band`, between
/// `from` and `from + lookahead` along the path: its arc length.
pub fn first_in_band(
    boundary: &[Projection],
    from: f64,
    lookahead: f64,
    band: Band,
) -> Option<f64> {
    boundary
        .iter()
        .filter(|p| {
            (p.offset - band.centre).abs() <= band.half_width
                && p.s >= from
                && p.s <= from + lookahead
        })
        .map(|p| p.s)
        .min_by(f64::total_cmp)
}

/// The offset within `room` (either side of the path) nearest the path that keeps a band of
/// `half_width` clear of every shape (each its boundary projected on the path) beside the
/// path between `from` and `to` along it; `None` when no offset does (a shape across the
/// lane: brake instead).
fn clear_offset(
    boundaries: &[Vec<Projection>],
    (from, to): (f64, f64),
    room: f64,
    half_width: f64,
) -> Option<f64> {
    // 5 cm beyond the band, so that the band itself is then free of the shape.
    let clear = half_width + 0.05;
    let (mut lo, mut hi) = (-room, room);
    for boundary in boundaries {
        let near: Vec<f64> =
            boundary.iter().filter(|p| p.s >= from && p.s <= to).map(|p| p.offset).collect();
        let Some(min) = near.iter().copied().min_by(f64::total_cmp) else { continue };
        let max = near.iter().copied().max_by(f64::total_cmp).expect("not empty");
        if max < -room - half_width || min > room + half_width {
            continue;
        }
        if min + max < 0.0 {
            lo = lo.max(max + clear);
        } else {
            hi = hi.min(min - clear);
        }
    }
    (lo <= hi).then(|| 0.0_f64.clamp(lo, hi))
}

fn centroid(shape: &[Vec2]) -> Vec2 {
    shape.iter().fold(Vec2::ZERO, |acc, &p| acc + p) * (1.0 / shape.len() as f64)
}

/// The intelligent driver model's acceleration at speed `v` (desired `v0`), with a leader
/// `gap` metres ahead moving at `leader_v` (`None`: a free road).
pub fn idm_accel(idm: &Idm, v: f64, v0: f64, leader: Option<(f64, f64)>) -> f64 {
    let free = 1.0 - (v / v0.max(1e-9)).powi(4);
    let interaction = leader.map_or(0.0, |(gap, leader_v)| {
        let dv = v - leader_v;
        let wanted = idm.min_gap
            + (v * idm.time_gap + v * dv / (2.0 * (idm.max_accel * idm.comfort_decel).sqrt()))
                .max(0.0);
        (wanted / gap.max(0.1)).powi(2)
    });
    idm.max_accel * (free - interaction)
}

/// The ego's planner between frames: what it saw last, to estimate speeds.
pub struct EgoPlanner<'a> {
    planner: &'a Planner,
    limits: Limits,
    top: f64,
    half_width: f64,
    front: f64,
    period: f64,
    last: Vec<(usize, f64, f64)>,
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
            last: Vec::new(),
            offset: 0.0,
        }
    }

    /// Decide at time `t` on `perceived`, and command `ego` `latency` later.
    pub fn decide(&mut self, t: f64, ego: &mut Follow, perceived: &[Perceived]) -> Intent {
        let state = ego.state(t);
        let front_s = state.s + ego.axle_to_centre() + self.front;
        // Each shape's boundary projected on the route once, for the nudge and the band.
        let projected: Vec<Vec<Projection>> =
            perceived.iter().map(|p| project_boundary(ego.route().path(), &p.shape)).collect();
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
        let mut leader: Option<(f64, f64)> = None;
        let mut seen = Vec::new();
        for (p, boundary) in perceived.iter().zip(&projected) {
            let s_centre = path.project(centroid(&p.shape)).s;
            let speed = p.user.and_then(|user| {
                self.last
                    .iter()
                    .find(|(u, _, _)| *u == user)
                    .map(|&(_, s, at)| (s_centre - s) / (t - at))
            });
            if let Some(user) = p.user {
                seen.push((user, s_centre, t));
            }
            let Some(s) = first_in_band(boundary, front_s, self.planner.lookahead, band) else {
                continue;
            };
            let gap = s - front_s;
            if leader.is_none_or(|(g, _)| gap < g) {
                leader = Some((gap, speed.unwrap_or(0.0).max(0.0)));
            }
        }
        self.last = seen;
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
            (state.v + a * self.period, limits)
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

/// A road user following the ego (`follows_ego`).
#[derive(Clone, Copy, Debug)]
pub struct Follower {
    /// Its index among the road users.
    pub user: usize,
    /// How it follows.
    pub follows: egolab_scenario::FollowsEgo,
    /// Its desired speed, m/s.
    pub top: f64,
    /// Its drive's limits.
    pub limits: Limits,
    /// From its centre to its front, metres.
    pub front: f64,
}

/// Where a follower saw the ego: its centre's arc length along the route, its speed, and
/// how far its rear is behind its centre.
#[derive(Clone, Copy, Debug)]
pub struct EgoSeen {
    /// Metres.
    pub centre_s: f64,
    /// m/s.
    pub v: f64,
    /// Metres.
    pub rear: f64,
}

impl Follower {
    /// Replan `motion` (this follower's) at `t` on the ego as it was seen.
    pub fn replan(&self, motion: &mut Follow, t: f64, ego: EgoSeen) {
        let state = motion.state(t);
        let front_s = state.s + motion.axle_to_centre() + self.front;
        let gap = ego.centre_s - ego.rear - front_s;
        let leader = (gap > -5.0).then_some((gap, ego.v));
        let a = idm_accel(&self.follows.idm, state.v, self.top, leader);
        let mut limits = self.limits;
        limits.deceleration = self.follows.max_decel.min(limits.deceleration.max(-a));
        motion
            .command(t, state.v + a * self.follows.reaction, self.top, &limits)
            .expect("velocity control always has a solution");
    }
}

/// A collision of the ego, from rapier's contact events.
#[derive(Clone, Debug, PartialEq)]
pub struct Collision {
    /// When, seconds.
    pub t: f64,
    /// The other party's index among the road users.
    pub other: usize,
    /// Their relative speed, m/s (from the poses one step before).
    pub relative_speed: f64,
}

/// A stretch of ego deceleration beyond `planner.hard_braking`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HardBraking {
    /// When it began, seconds.
    pub t: f64,
    /// The strongest deceleration, m/s^2.
    pub peak: f64,
    /// No true outline was in the ego's swept path (its own width, no margin) within the
    /// planner's lookahead when it began: braking for nothing.
    pub phantom: bool,
}

/// What happened in one closed-loop episode.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcomes {
    /// The ego's collisions.
    pub collisions: Vec<Collision>,
    /// Its hard-braking events.
    pub hard_braking: Vec<HardBraking>,
    /// The least time to collision with a true outline in the swept path ahead, seconds
    /// (`None`: never closing on one).
    pub min_ttc: Option<f64>,
    /// The least distance between the ego's outline and any other true outline, metres.
    pub min_distance: Option<f64>,
    /// Metres driven along the route.
    pub progress: f64,
    /// The largest |jerk| of the ego's speed plan, m/s^3.
    pub max_jerk: f64,
}

impl Outcomes {
    /// Hard-braking events with no true obstacle.
    pub fn phantom_braking(&self) -> usize {
        self.hard_braking.iter().filter(|h| h.phantom).count()
    }
}

fn segment_distance(p: Vec2, a: Vec2, b: Vec2) -> f64 {
    let ab = b - a;
    let t = if ab.dot(ab) > 0.0 { ((p - a).dot(ab) / ab.dot(ab)).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + ab * t)).length()
}

/// The distance between two polygons' boundaries (0 when they overlap: a vertex of one
/// inside the other is taken as touching, which rapier's contacts already count).
fn polygon_distance(a: &[Vec2], b: &[Vec2]) -> f64 {
    let one_way = |a: &[Vec2], b: &[Vec2]| {
        a.iter()
            .map(|&p| {
                (0..b.len())
                    .map(|i| segment_distance(p, b[i], b[(i + 1) % b.len()]))
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(f64::INFINITY, f64::min)
    };
    one_way(a, b).min(one_way(b, a))
}

/// The outcomes of a closed-loop run: `record` of users with `outlines` (ego first), the
/// ego's final plan `ego`, its `width` and `front` (centre to front), and the `planner`.
pub fn outcomes(
    record: &Record,
    outlines: &[&[Vec2]],
    ego: &Follow,
    width: f64,
    front: f64,
    planner: &Planner,
) -> Outcomes {
    let dt = record.dt;
    let speed_of = |user: usize, step: usize| -> Vec2 {
        match (step.checked_sub(1).and_then(|p| record.poses[p][user]), record.poses[step][user]) {
            (Some(a), Some(b)) => (b.position - a.position) * (1.0 / dt),
            _ => Vec2::ZERO,
        }
    };
    let collisions = record
        .contacts
        .iter()
        .filter(|(_, c)| c.a == 0)
        .map(|&(step, c)| Collision {
            t: step as f64 * dt,
            other: c.b,
            relative_speed: (speed_of(0, step as usize) - speed_of(c.b, step as usize)).length(),
        })
        .collect();
    let path = ego.route().path();
    // The true swept path is the ego's own width: the planner's margin is its caution, not an
    // obstacle's fault.
    let half_width = width / 2.0;
    let mut hard_braking: Vec<HardBraking> = Vec::new();
    let mut braking = false;
    let (mut min_ttc, mut min_distance) = (None::<f64>, None::<f64>);
    let mut max_jerk: f64 = 0.0;
    let start_s = ego.state(0.0).s;
    for (step, poses) in record.poses.iter().enumerate() {
        let t = step as f64 * dt;
        let state = ego.state(t);
        max_jerk = max_jerk.max(state.j.abs());
        let Some(ego_pose) = poses[0] else { continue };
        let front_s = state.s + ego.axle_to_centre() + front;
        let band = Band { centre: ego.offset(t), half_width };
        let ego_shape = world(outlines[0], ego_pose);
        let mut nearest_in_path: Option<(f64, usize)> = None;
        for (user, pose) in poses.iter().enumerate().skip(1) {
            let Some(pose) = *pose else { continue };
            if (pose.position - ego_pose.position).length() > planner.lookahead + 10.0 {
                continue;
            }
            let shape = world(outlines[user], pose);
            let d = polygon_distance(&ego_shape, &shape);
            min_distance = Some(min_distance.map_or(d, |m| m.min(d)));
            let boundary = project_boundary(path, &shape);
            if let Some(s) = first_in_band(&boundary, front_s, planner.lookahead, band) {
                let gap = s - front_s;
                if nearest_in_path.is_none_or(|(g, _)| gap < g) {
                    nearest_in_path = Some((gap, user));
                }
            }
        }
        if let Some((gap, user)) = nearest_in_path {
            let along = Vec2::from_angle(path.at(path.project(ego_pose.position).s).heading);
            let closing = state.v - speed_of(user, step).dot(along);
            if closing > 1e-6 {
                let ttc = gap.max(0.0) / closing;
                min_ttc = Some(min_ttc.map_or(ttc, |m| m.min(ttc)));
            }
        }
        let decel = -state.a;
        if decel > planner.hard_braking {
            if braking {
                let last = hard_braking.last_mut().expect("an event is open");
                last.peak = last.peak.max(decel);
            } else {
                let phantom = nearest_in_path.is_none();
                hard_braking.push(HardBraking { t, peak: decel, phantom });
            }
            braking = true;
        } else {
            braking = false;
        }
    }
    let end = (record.poses.len() - 1) as f64 * dt;
    Outcomes {
        collisions,
        hard_braking,
        min_ttc,
        min_distance,
        progress: ego.state(end).s - start_s,
        max_jerk,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::road::RoadMap;

    #[test]
    fn idm_accelerates_on_a_free_road_and_brakes_behind_a_close_leader() {
        let idm = Idm { time_gap: 1.5, min_gap: 2.0, max_accel: 1.5, comfort_decel: 2.0 };
        // Standing, free road: a_max. At the desired speed: 0.
        assert_eq!(idm_accel(&idm, 0.0, 20.0, None), 1.5);
        assert!(idm_accel(&idm, 20.0, 20.0, None).abs() < 1e-12);
        // v = 10, v0 = 20, a leader 30 m ahead at 10 m/s: s* = 2 + 10 * 1.5 = 17, so
        // a = 1.5 (1 - 0.5^4 - (17 / 30)^2) = 1.5 * 0.6163889 = 0.9245833.
        let a = idm_accel(&idm, 10.0, 20.0, Some((30.0, 10.0)));
        assert!((a - 0.924_583_333_333).abs() < 1e-9, "{a}");
        // Closing at 10 m/s on a standing car 10 m ahead: s* = 2 + 15 + 100 / (2 sqrt 3)
        // = 45.8675, a = 1.5 (1 - 0.0625 - 21.0383) = -30.15: brake (hard).
        let a = idm_accel(&idm, 10.0, 20.0, Some((10.0, 0.0)));
        assert!((a - -30.1512).abs() < 1e-3, "{a}");
    }

    const BAND: Band = Band { centre: 0.0, half_width: 1.0 };

    /// One straight lane `a` along +x from the origin, 100 m long, 3.5 m wide.
    fn straight_lane() -> RoadMap {
        let text = "[road]\nlanes = [{ id = \"a\", start = { x = 0, y = 0 }, width = 3.5, segments = [{ line = 100 }] }]\n[ego]\nvehicle = { type = \"sedan\" }\ndrive = { route = [\"a\"], speed = 1 }\n";
        let source = egolab_scenario::Source::new("t.toml", text);
        let file = egolab_scenario::ScenarioFile::from_source(source).unwrap();
        RoadMap::new(&file.resolve(egolab_scenario::Draw::Lower).unwrap().road)
    }

    #[test]
    fn a_shape_is_in_the_band_where_any_part_of_it_is() {
        let map = straight_lane();
        let path = map.lane("a").unwrap();
        let square = |x: f64, y: f64| {
            vec![
                Vec2::new(x, y),
                Vec2::new(x + 2.0, y),
                Vec2::new(x + 2.0, y + 2.0),
                Vec2::new(x, y + 2.0),
            ]
        };
        // A 2 m square from x = 20 whose near edge is 0.5 m left of the line: in a 1 m band.
        assert_eq!(
            first_in_band(&project_boundary(path, &square(20.0, 0.5)), 0.0, 60.0, BAND),
            Some(20.0)
        );
        // Its near edge 1.5 m left: out.
        assert_eq!(
            first_in_band(&project_boundary(path, &square(20.0, 1.5)), 0.0, 60.0, BAND),
            None
        );
        // Behind the front, or beyond the lookahead: out.
        assert_eq!(
            first_in_band(&project_boundary(path, &square(20.0, 0.5)), 25.0, 60.0, BAND),
            None
        );
        assert_eq!(
            first_in_band(&project_boundary(path, &square(20.0, 0.5)), 0.0, 10.0, BAND),
            None
        );
        // A long thin shape across the band, no vertex in it: found on its edge at x = 30.
        let across = vec![
            Vec2::new(30.0, -5.0),
            Vec2::new(30.2, -5.0),
            Vec2::new(30.2, 5.0),
            Vec2::new(30.0, 5.0),
        ];
        assert_eq!(first_in_band(&project_boundary(path, &across), 0.0, 60.0, BAND), Some(30.0));
    }

    #[test]
    fn the_planner_nudges_to_the_offset_nearest_the_centre_that_clears_every_shape() {
        let map = straight_lane();
        let path = map.lane("a").unwrap();
        let rect = |y0: f64, y1: f64| {
            vec![Vec2::new(20.0, y0), Vec2::new(25.0, y0), Vec2::new(25.0, y1), Vec2::new(20.0, y1)]
        };
        // A shape on the right reaching to y = -0.6, a band of half-width 1: the ego must be at
        // least at -0.6 + 1 + 0.05 = 0.45, within a room of 0.8.
        let right = rect(-3.0, -0.6);
        let offset =
            clear_offset(&[project_boundary(path, &right)], (0.0, 60.0), 0.8, 1.0).unwrap();
        assert!((offset - 0.45).abs() < 1e-9, "{offset}");
        // With a shape on the left from y = 1.3 too: at most 1.3 - 1.05 = 0.25: no offset fits.
        let left = rect(1.3, 3.0);
        assert_eq!(
            clear_offset(
                &[project_boundary(path, &right), project_boundary(path, &left)],
                (0.0, 60.0),
                0.8,
                1.0
            ),
            None
        );
        // A shape far to the side, or out of reach along the path, leaves the centre.
        let far = rect(-5.0, -3.0);
        assert_eq!(clear_offset(&[project_boundary(path, &far)], (0.0, 60.0), 0.8, 1.0), Some(0.0));
        assert_eq!(
            clear_offset(&[project_boundary(path, &right)], (30.0, 60.0), 0.8, 1.0),
            Some(0.0)
        );
        // No room to nudge: none.
        assert_eq!(clear_offset(&[project_boundary(path, &right)], (0.0, 60.0), 0.0, 1.0), None);
    }
}
