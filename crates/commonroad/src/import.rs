//! A CommonRoad file as an egolab scenario: the TOML document `egolab import` writes and
//! everything that takes a scenario reads.
//!
//! # Choices
//! - Lanelets become polyline lanes: the centre line is the midpoint of the left and right
//!   bounds (both resampled at the same arc-length fractions when their vertex counts differ),
//!   the width the mean distance between them; predecessor and successor links carry over
//!   (`lanelet-ID`). Adjacency is not needed: egolab's lane changes name their target lane.
//! - Obstacles become `trajectory` objects named by their CommonRoad id, their recorded
//!   centre poses as samples (interpolated linearly by the simulator, headings from the
//!   data), with a body from the vehicle library fitted to the recorded length and width:
//!   `truck`, `bus`, `bicycle` and `motorcycle` (cyclist), `pedestrian` by type; a `car` (or
//!   another type) by size: longer than 7 m a truck, than 5.3 m a van, wider than 1.9 m an
//!   SUV, else a sedan. A static obstacle stands at its pose from start to end.
//! - The ego is, by default, the recorded vehicle the paper's protocol asks for: one that is
//!   in the recording from its first time step to its last (the longest-lived, ties to the
//!   one nearest the planning problem's start), replayed open loop. `Ego::Obstacle` replays a
//!   named one; `Ego::PlanningProblem` starts a sedan at the planning problem's initial state
//!   and lets the egolab planner drive it (closed loop) along its lanelet and the straightest
//!   successors. `Ego::Every` makes one scenario per vehicle `Ego::Auto` chooses among.
//! - Time 0 is the ego's first time step; samples before it are dropped. The run lasts as
//!   long as the replayed ego is recorded (in closed loop: as long as any obstacle is), so
//!   late frames have short futures and the metrics' curves stop at the file's horizon.
//! - Settings (`--with settings.toml`) are merged over these defaults, table by table: any
//!   scenario field but `road` and `objects` (which come from the file), and
//!   `[commonroad] ego = "auto" | "every" | "planning-problem" | ID`. Defaults: 10 episodes (2 a
//!   vehicle with `Ego::Every`), seed 0, the
//!   `pvrcnn-like` box detector, the default lidar and timing.

use crate::ego::{Driver, Ego, planned, replayable, replayed};
use crate::lane::Lane;
use crate::settings::Settings;
use crate::values::{last, pose_row, samples, seconds, table, vehicle};
use crate::{CommonRoad, CommonRoadError, Obstacle};
use toml::{Table, Value};

/// The egolab scenarios (TOML documents) of `cr`, read from `file`, with `settings` over the
/// defaults and `ego` (else the settings', else `default`): one, or with [`Ego::Every`] one
/// per vehicle it replays in turn, in id order.
pub fn scenarios_toml(
    cr: &CommonRoad,
    file: &str,
    settings: &Settings,
    ego: Option<Ego>,
    default: Ego,
) -> Result<Vec<String>, CommonRoadError> {
    match ego.or(settings.ego()).unwrap_or(default) {
        Ego::Every => {
            let mut ids: Vec<i64> = replayable(cr).iter().map(|o| o.id).collect();
            if ids.is_empty() {
                return Err(CommonRoadError::Import {
                    file: file.to_owned(),
                    message: "no dynamic obstacle has a trajectory to replay".into(),
                });
            }
            ids.sort_unstable();
            ids.into_iter()
                .map(|id| scenario(cr, file, settings, Ego::Obstacle(id), true))
                .collect()
        }
        one => Ok(vec![scenario(cr, file, settings, one, false)?]),
    }
}

/// The scenario of `cr` with the ego `ego` (not [`Ego::Every`]); `suffixed`: its name ends in
/// `-egoID`, to tell apart the scenarios of one file.
fn scenario(
    cr: &CommonRoad,
    file: &str,
    settings: &Settings,
    ego: Ego,
    suffixed: bool,
) -> Result<String, CommonRoadError> {
    let problem = |message: String| CommonRoadError::Import { file: file.to_owned(), message };
    let dt = cr.time_step_size;
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(problem(format!("timeStepSize must be positive, found {dt}")));
    }
    let lanes: Vec<Lane> = cr.lanelets.iter().filter_map(Lane::of).collect();
    if lanes.is_empty() {
        return Err(problem("no lanelet has two distinct centre points: there is no road".into()));
    }
    let obstacles: Vec<&Obstacle> =
        cr.dynamic_obstacles.iter().chain(&cr.static_obstacles).collect();
    let last_step = obstacles.iter().map(|o| last(o).time_step).max().unwrap_or(0);

    let mut doc = Table::new();
    let name = cr.benchmark_id.clone();
    doc.insert("name".into(), Value::String(name));
    doc.insert(
        "description".into(),
        Value::String(format!(
            "CommonRoad {} ({} lanelets, {} obstacles), imported by egolab",
            cr.benchmark_id,
            cr.lanelets.len(),
            obstacles.len()
        )),
    );
    doc.insert("seed".into(), Value::Integer(0));
    // One of many replays of a file (`Ego::Every`): the traffic varies, not just the noise.
    doc.insert("episodes".into(), Value::Integer(if suffixed { 2 } else { 10 }));
    let mut road: Vec<Value> = lanes.iter().map(Lane::toml).collect();
    let Driver { start, end, table: ego_table, id: ego_id } = match ego {
        Ego::PlanningProblem => {
            doc.insert("mode".into(), Value::String("closed-loop".into()));
            planned(cr, &lanes, &obstacles, &mut road, last_step).map_err(problem)?
        }
        Ego::Auto | Ego::Every | Ego::Obstacle(_) => replayed(cr, ego).map_err(problem)?,
    };
    doc.insert("timing".into(), table([("duration", Value::Float(seconds(end - start, dt)))]));
    doc.insert(
        "perception".into(),
        table([(
            "model",
            table([(
                "detector",
                table([
                    ("preset", Value::String("pvrcnn-like".into())),
                    ("shape", Value::String("box".into())),
                ]),
            )]),
        )]),
    );
    doc.insert("road".into(), table([("lanes", Value::Array(road))]));
    doc.insert("ego".into(), Value::Table(ego_table));
    let objects = objects(&obstacles, ego_id, start, end, dt);
    doc.insert("objects".into(), Value::Array(objects));
    settings.apply(&mut doc);
    if let (true, Some(id), Some(Value::String(name))) = (suffixed, ego_id, doc.get_mut("name")) {
        name.push_str(&format!("-ego{id}"));
    }
    let body = toml::to_string(&doc)
        .map_err(|err| problem(format!("cannot write the scenario: {err}")))?;
    // One sample a line, for a reader (numbers only: `], [` is nothing else there).
    let body: String = body
        .lines()
        .map(|line| match line.strip_prefix("samples = [") {
            Some(rows) => format!("samples = [\n    {}\n", rows.replace("], [", "],\n    [")),
            None => format!("{line}\n"),
        })
        .collect();
    let who = match ego_id {
        None => "the planning problem's vehicle, driven by the egolab planner".to_owned(),
        Some(id) => format!("obstacle {id}, replayed"),
    };
    Ok(format!(
        "# {file} as an egolab scenario (docs/scenario-format.md, \"CommonRoad\"); the ego: {who}.\n\
         # Preset names are read from detectors/ beside this file.\n\n{body}"
    ))
}

/// The recorded obstacles but the ego, those still in the recording at `start`, as
/// `trajectory` objects from `start` (a static one standing from the start to `end`).
fn objects(obstacles: &[&Obstacle], ego: Option<i64>, start: i64, end: i64, dt: f64) -> Vec<Value> {
    obstacles
        .iter()
        .filter(|o| Some(o.id) != ego && last(o).time_step >= start)
        .map(|o| {
            let mut object = Table::new();
            object.insert("id".into(), Value::String(o.id.to_string()));
            object.insert("vehicle".into(), vehicle(o));
            let samples = if o.trajectory.is_empty() {
                let at = |t: f64| pose_row(t, &o.initial_state);
                Value::Array(vec![at(0.0), at(seconds(end - start, dt).max(dt))])
            } else {
                samples(o, start, dt)
            };
            object
                .insert("behaviour".into(), table([("trajectory", table([("samples", samples)]))]));
            Value::Table(object)
        })
        .collect()
}
