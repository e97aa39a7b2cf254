//! Who drives: a recorded vehicle replayed (chosen, or the one the paper's protocol asks
//! for), or the planning problem's vehicle under the egolab planner along a route of lanelets.

use crate::lane::Lane;
use crate::values::{entries, ids, last, samples, seconds, table, vehicle};
use crate::{CommonRoad, Obstacle, State};
use egolab_geom::{Vec2, wrap_angle};
use std::f64::consts::FRAC_PI_2;
use toml::{Table, Value};

/// Who the ego is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ego {
    /// The recorded vehicle present for the whole recording (the longest-lived; ties: nearest
    /// to the planning problem's start), replayed.
    Auto,
    /// Each of the recorded vehicles [`Ego::Auto`] chooses among, in turn: one scenario each
    /// (`NAME-egoID`), for a study of every real trajectory the file holds.
    Every,
    /// This recorded obstacle, replayed.
    Obstacle(i64),
    /// The planning problem's vehicle, driven by the egolab planner (closed loop).
    PlanningProblem,
}

/// The vehicles a recording can be replayed along: among the dynamic obstacles with a
/// trajectory, those recorded longest from the earliest first step.
pub(crate) fn replayable(cr: &CommonRoad) -> Vec<&Obstacle> {
    let moving = || cr.dynamic_obstacles.iter().filter(|o| !o.trajectory.is_empty());
    let Some(first) = moving().map(|o| o.initial_state.time_step).min() else {
        return Vec::new();
    };
    let from_first = || moving().filter(move |o| o.initial_state.time_step == first);
    let longest = from_first().map(|o| last(o).time_step).max();
    from_first().filter(|o| Some(last(o).time_step) == longest).collect()
}

/// The default ego: of the [`replayable`] vehicles, the nearest to the planning problem's
/// start (ties: the lower id).
pub(crate) fn auto_ego(cr: &CommonRoad) -> Option<&Obstacle> {
    let origin = cr.planning_problems.first().map_or(Vec2::ZERO, |p| p.initial_state.position);
    replayable(cr).into_iter().min_by(|a, b| {
        let d = |o: &Obstacle| (o.initial_state.position - origin).length();
        d(a).total_cmp(&d(b)).then(a.id.cmp(&b.id))
    })
}

/// How long past the recording a closed-loop run may go on, seconds: the evaluation horizon
/// (10 s by default) and a margin. The straight run-off lane a planned route ends with is long
/// enough for the initial speed over the recording and this.
pub(crate) const RUN_OFF_S: f64 = 15.0;

/// The planning problem's vehicle's drive: from the lanelet nearest its start along the
/// straightest successors, at its initial speed (else the recorded traffic's median speed);
/// and the route's last lanelet.
pub(crate) fn planned_drive<'l>(
    lanes: &'l [Lane],
    start: &State,
    obstacles: &[&Obstacle],
) -> Result<(Table, &'l Lane), String> {
    let (first, (s, distance)) = lanes
        .iter()
        .map(|l| (l, l.project(start.position)))
        .filter(|(l, _)| {
            // Driven the way the vehicle points.
            wrap_angle(l.heading_at_start() - start.orientation).abs() < FRAC_PI_2
        })
        .min_by(|a, b| a.1.1.total_cmp(&b.1.1))
        .ok_or("no lanelet runs the way the vehicle points")?;
    if distance > first.width {
        return Err(format!(
            "its start is {distance:.1} m from the nearest lanelet's centre line, off the road"
        ));
    }
    let mut route = vec![first];
    while let Some(next) = route
        .last()
        .expect("a route has a lane")
        .successors
        .iter()
        .filter_map(|id| lanes.iter().find(|l| l.id == *id))
        .filter(|l| route.iter().all(|r| r.id != l.id))
        .min_by(|a, b| {
            let end = route.last().expect("a route has a lane").heading_at_end();
            let turn = |l: &Lane| wrap_angle(l.heading_at_start() - end).abs();
            turn(a).total_cmp(&turn(b))
        })
    {
        route.push(next);
    }
    let speed = start.velocity.unwrap_or_else(|| {
        let mut speeds: Vec<f64> =
            obstacles.iter().filter_map(|o| o.initial_state.velocity).collect();
        speeds.sort_by(f64::total_cmp);
        speeds.get(speeds.len() / 2).copied().unwrap_or(10.0)
    });
    // Its top speed: the recorded traffic's 85th-percentile speed while moving (above 1 m/s),
    // the usual basis of a speed limit (MUTCD 2009, section 2B.13); at least its own. A
    // planning problem starting at rest would otherwise never move: its drive's speed is its
    // initial one.
    let mut moving: Vec<f64> = obstacles
        .iter()
        .flat_map(|o| std::iter::once(&o.initial_state).chain(&o.trajectory))
        .filter_map(|state| state.velocity)
        .filter(|&v| v > 1.0)
        .collect();
    moving.sort_by(f64::total_cmp);
    let p85 = moving.get((0.85 * moving.len() as f64) as usize).copied().unwrap_or(speed);
    Ok((
        entries([
            ("route", Value::Array(route.iter().map(|l| Lane::name(l.id)).collect())),
            ("s", Value::Float(s)),
            ("speed", Value::Float(speed)),
            ("speed_limit", Value::Float(p85.max(speed))),
        ]),
        route.last().expect("a route has a lane"),
    ))
}

/// The ego of a scenario: where its run starts and ends (time steps), its `[ego]` table, and
/// the recorded obstacle it replays (`None`: the planning problem's vehicle).
pub(crate) struct Driver {
    pub start: i64,
    pub end: i64,
    pub table: Table,
    pub id: Option<i64>,
}

/// The recorded vehicle `ego` names ([`Ego::Obstacle`]), or the one [`auto_ego`] chooses,
/// replayed from its first time step.
pub(crate) fn replayed(cr: &CommonRoad, ego: Ego) -> Result<Driver, String> {
    let chosen = match ego {
        Ego::Obstacle(id) => cr.dynamic_obstacles.iter().find(|o| o.id == id).ok_or_else(|| {
            format!("no dynamic obstacle has id {id} (ids: {})", ids(&cr.dynamic_obstacles))
        })?,
        _ => auto_ego(cr).ok_or("no dynamic obstacle has a trajectory to replay")?,
    };
    if chosen.trajectory.is_empty() {
        return Err(format!("obstacle {} has no trajectory to replay", chosen.id));
    }
    let start = chosen.initial_state.time_step;
    let dt = cr.time_step_size;
    let mut ego = Table::new();
    ego.insert("vehicle".into(), vehicle(chosen));
    ego.insert("trajectory".into(), table([("samples", samples(chosen, start, dt))]));
    Ok(Driver { start, end: last(chosen).time_step, table: ego, id: Some(chosen.id) })
}

/// The planning problem's vehicle, a sedan driven by the egolab planner along
/// [`planned_drive`]'s route to `last_step`, which ends in a straight run-off lane added to
/// `road` (the map ends where the recording's road does; the planner may drive on past it).
pub(crate) fn planned(
    cr: &CommonRoad,
    lanes: &[Lane],
    obstacles: &[&Obstacle],
    road: &mut Vec<Value>,
    last_step: i64,
) -> Result<Driver, String> {
    let pp = cr
        .planning_problems
        .first()
        .ok_or("the file has no planning problem: name an ego obstacle")?;
    let (mut drive, end_lane) = planned_drive(lanes, &pp.initial_state, obstacles)
        .map_err(|m| format!("planning problem {}: {m}", pp.id))?;
    // Long enough for the planner at its top speed throughout.
    let speed = drive.get("speed_limit").and_then(Value::as_float).unwrap_or(0.0);
    let run = seconds(last_step - pp.initial_state.time_step, cr.time_step_size) + RUN_OFF_S;
    let (extension_id, extension) = end_lane.extension(speed * run);
    if let Some(Value::Array(route)) = drive.get_mut("route") {
        route.push(extension_id.clone());
    }
    for lane in road.iter_mut().filter_map(Value::as_table_mut) {
        if lane.get("id") == Some(&Lane::name(end_lane.id))
            && let Some(Value::Array(next)) = lane.get_mut("successors")
        {
            next.push(extension_id.clone());
        }
    }
    road.push(Value::Table(extension));
    let mut ego = Table::new();
    ego.insert("vehicle".into(), table([("type", Value::String("sedan".into()))]));
    ego.insert("drive".into(), Value::Table(drive));
    let states = goal_states(pp, lanes, cr.time_step_size);
    if !states.is_empty() {
        ego.insert("goal".into(), table([("states", Value::Array(states))]));
    }
    Ok(Driver { start: pp.initial_state.time_step, end: last_step, table: ego, id: None })
}

/// The planning problem's goal states as the scenario's `ego.goal.states`: times from its
/// initial state's, lanelets as the lanes they became. A state whose lanelets are none of
/// the road's cannot be reached and is left out.
fn goal_states(pp: &crate::PlanningProblem, lanes: &[Lane], dt: f64) -> Vec<Value> {
    let pair = |[lo, hi]: [f64; 2]| Value::Array(vec![Value::Float(lo), Value::Float(hi)]);
    pp.goals
        .iter()
        .filter_map(|goal| {
            let mut state = Table::new();
            if let Some([a, b]) = goal.time {
                let from = |step: i64| seconds(step - pp.initial_state.time_step, dt);
                state.insert("time".into(), pair([from(a), from(b)]));
            }
            match &goal.area {
                Some(crate::GoalArea::Lanelets(ids)) => {
                    let known: Vec<Value> = ids
                        .iter()
                        .filter(|id| lanes.iter().any(|l| l.id == **id))
                        .map(|&id| Lane::name(id))
                        .collect();
                    if known.is_empty() {
                        return None;
                    }
                    state.insert("lanes".into(), Value::Array(known));
                }
                Some(crate::GoalArea::Rectangles(rectangles)) => {
                    let rectangles = rectangles
                        .iter()
                        .map(|r| {
                            table([
                                ("x", Value::Float(r.centre.x)),
                                ("y", Value::Float(r.centre.y)),
                                ("length", Value::Float(r.length)),
                                ("width", Value::Float(r.width)),
                                ("heading", Value::Float(r.orientation)),
                            ])
                        })
                        .collect();
                    state.insert("rectangles".into(), Value::Array(rectangles));
                }
                None => {}
            }
            if let Some(speed) = goal.velocity {
                state.insert("speed".into(), pair(speed));
            }
            if let Some(heading) = goal.orientation {
                state.insert("heading".into(), pair(heading));
            }
            Some(Value::Table(state))
        })
        .collect()
}
