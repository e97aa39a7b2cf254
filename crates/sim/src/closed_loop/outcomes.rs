//! What happened in a closed-loop episode, counted on the true world: collisions from
//! rapier's contacts, hard and phantom braking, time to collision, distance, progress, jerk.

use super::band::{Band, first_in_band, project_boundary};
use super::perceive::world;
use super::run::{ClosedLoop, ClosedLoopRun};
use super::scores::{CollisionKind, Scores, classify, scores};
use super::track::TrackingQuality;
use crate::actor::Actor;
use crate::road::RoadMap;
use egolab_geom::Pose2;
use egolab_geom::{Vec2, distance_to_segment};
use egolab_scenario::Goal;

/// A collision of the ego, from rapier's contact events.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Collision {
    /// When, seconds.
    pub t: f64,
    /// The other party's index among the road users.
    pub other: usize,
    /// Their relative speed, m/s (from the poses one step before).
    pub relative_speed: f64,
    /// How nuPlan would classify it (and whether it is the ego's fault).
    pub kind: CollisionKind,
}

/// A stretch of ego deceleration beyond `planner.hard_braking`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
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
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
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
    /// The tracker's CLEAR MOT counts (`None` without a tracker).
    pub tracking: Option<TrackingQuality>,
    /// The planner-benchmark scores of the drive.
    pub scores: Scores,
    /// Whether the ego reached its goal (`None`: it has none).
    pub goal_reached: Option<bool>,
}

impl Outcomes {
    /// Hard-braking events with no true obstacle.
    pub fn phantom_braking(&self) -> usize {
        self.hard_braking.iter().filter(|h| h.phantom).count()
    }
}

/// Whether the ego at `t` (steps `dt` apart), centre `pose` and speed `v`, is in any of
/// `goal`'s states: every part a state gives holds (a time within half a step of its
/// interval, the centre on one of its lanes or in one of its rectangles, the speed and the
/// heading within theirs).
fn reached(goal: &Goal, road: &RoadMap, t: f64, pose: Pose2, v: f64, dt: f64) -> bool {
    let within = |x: f64, [lo, hi]: [f64; 2], slack: f64| x >= lo - slack && x <= hi + slack;
    goal.states.iter().any(|state| {
        let on_lane = state.lanes.iter().any(|id| {
            road.lane(id)
                .zip(road.width(id))
                .is_some_and(|(path, width)| path.project(pose.position).distance <= width / 2.0)
        });
        let in_rectangle = state.rectangles.iter().any(|r| {
            let local = Pose2::new(r.x, r.y, r.heading).to_local(pose.position);
            local.x.abs() <= r.length / 2.0 && local.y.abs() <= r.width / 2.0
        });
        let anywhere = state.lanes.is_empty() && state.rectangles.is_empty();
        let heading_ok = state.heading.is_none_or(|[lo, hi]| {
            (pose.theta - lo).rem_euclid(std::f64::consts::TAU) <= hi - lo + 1e-9
        });
        state.time.is_none_or(|i| within(t, i, dt / 2.0))
            && (anywhere || on_lane || in_rectangle)
            && state.speed.is_none_or(|i| within(v, i, 0.0))
            && heading_ok
    })
}

/// The distance between two polygons' boundaries (0 when they overlap: a vertex of one
/// inside the other is taken as touching, which rapier's contacts already count).
fn polygon_distance(a: &[Vec2], b: &[Vec2]) -> f64 {
    let one_way = |a: &[Vec2], b: &[Vec2]| {
        a.iter()
            .map(|&p| {
                (0..b.len())
                    .map(|i| distance_to_segment(p, b[i], b[(i + 1) % b.len()]))
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(f64::INFINITY, f64::min)
    };
    one_way(a, b).min(one_way(b, a))
}

/// The outcomes of a closed-loop `run` of road users `actors` (the ego first) on `road`, set
/// up by `config`.
pub fn outcomes(
    actors: &[Actor],
    road: &RoadMap,
    config: &ClosedLoop,
    run: &ClosedLoopRun,
) -> Outcomes {
    let planner = &config.planner;
    let (length, width) = actors[0].outline.tight_size();
    let front = length / 2.0;
    let outlines: Vec<&[Vec2]> = actors.iter().map(|a| a.outline.polygon.vertices()).collect();
    let (record, ego) = (&run.record, &run.ego);
    let dt = record.dt;
    let speed_of = |user: usize, step: usize| -> Vec2 {
        match (step.checked_sub(1).and_then(|p| record.poses[p][user]), record.poses[step][user]) {
            (Some(a), Some(b)) => (b.position - a.position) * (1.0 / dt),
            _ => Vec2::ZERO,
        }
    };
    let collisions: Vec<Collision> = record
        .contacts
        .iter()
        .filter(|(_, c)| c.a == 0)
        .map(|&(step, c)| {
            let other = speed_of(c.b, step as usize);
            Collision {
                t: step as f64 * dt,
                other: c.b,
                relative_speed: (speed_of(0, step as usize) - other).length(),
                kind: classify(actors, record, ego, (step as usize, c.b, other.length())),
            }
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
    let scores = scores((actors, road, config), record, ego, &collisions, min_ttc);
    Outcomes {
        collisions,
        hard_braking,
        min_ttc,
        min_distance,
        progress: ego.state(end).s - start_s,
        max_jerk,
        tracking: run.tracking,
        scores,
        goal_reached: config.goal.as_ref().map(|goal| {
            (0..record.poses.len()).any(|k| {
                let t = k as f64 * dt;
                record.poses[k][0]
                    .is_some_and(|pose| reached(goal, road, t, pose, ego.state(t).v, dt))
            })
        }),
    }
}
