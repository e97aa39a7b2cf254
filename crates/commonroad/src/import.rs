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

use crate::{CommonRoad, CommonRoadError, Lanelet, Obstacle, State};
use egolab_geom::{Vec2, wrap_angle};
use egolab_scenario::{Problem, Source};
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

/// A companion settings file, read: the scenario fields it sets and its choice of ego.
#[derive(Clone, Debug, Default)]
pub struct Settings {
    table: Table,
    ego: Option<Ego>,
}

/// Scenario fields a settings file may set (`road` and `objects` come from the CommonRoad
/// file).
const SETTABLE: [&str; 12] = [
    "name",
    "description",
    "seed",
    "episodes",
    "mode",
    "closed_loop_safe",
    "timing",
    "perception",
    "lidar",
    "ground_truth",
    "ego",
    "expect",
];

impl Settings {
    /// Parse `text` (the file `file`) as settings; problems are located as the scenario
    /// reader locates its own (`Source`).
    pub fn parse(file: &str, text: &str) -> Result<Settings, CommonRoadError> {
        let source = Source::new(file, text);
        let invalid = |problem: Problem| {
            let (line, column) = problem.location.map_or((1, 1), |l| (l.line, l.column));
            CommonRoadError::Settings {
                file: file.to_owned(),
                line: line as u32,
                column: column as u32,
                field: problem.field,
                message: problem.message,
            }
        };
        let at = |field: &str, message: String| invalid(source.problem_at(field, message));
        let mut table: Table = toml::from_str(text).map_err(|err| {
            let location = err.span().map(|span| source.location(span.start));
            invalid(Problem {
                location,
                field: "settings".into(),
                message: err.message().trim_end().to_owned(),
            })
        })?;
        let mut ego = None;
        if let Some(value) = table.remove("commonroad") {
            let Value::Table(mut cr) = value else {
                return Err(at("commonroad", "must be a table: [commonroad]".into()));
            };
            if let Some(choice) = cr.remove("ego") {
                ego = Some(match choice {
                    Value::String(s) if s == "auto" => Ego::Auto,
                    Value::String(s) if s == "every" => Ego::Every,
                    Value::String(s) if s == "planning-problem" => Ego::PlanningProblem,
                    Value::Integer(id) => Ego::Obstacle(id),
                    other => {
                        return Err(at(
                            "commonroad.ego",
                            format!(
                                "expected \"auto\", \"every\", \"planning-problem\" or an \
                                 obstacle id, found {other}"
                            ),
                        ));
                    }
                });
            }
            if let Some(key) = cr.keys().next() {
                let field = format!("commonroad.{key}");
                return Err(at(&field, "unknown field: [commonroad] has `ego` only".into()));
            }
        }
        for key in table.keys() {
            if !SETTABLE.contains(&key.as_str()) {
                let why = if key == "road" || key == "objects" {
                    format!("`{key}` comes from the CommonRoad file")
                } else {
                    format!("unknown field: a settings file sets {}", SETTABLE.join(", "))
                };
                return Err(at(key, why));
            }
        }
        Ok(Settings { table, ego })
    }

    /// The ego the settings choose, if they do.
    pub fn ego(&self) -> Option<Ego> {
        self.ego
    }
}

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
    match ego.or(settings.ego).unwrap_or(default) {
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
    let (start, end, ego_table, ego_id) = match ego {
        Ego::PlanningProblem => {
            let pp = cr.planning_problems.first().ok_or_else(|| {
                problem("the file has no planning problem: name an ego obstacle".into())
            })?;
            doc.insert("mode".into(), Value::String("closed-loop".into()));
            let (mut drive, end_lane) = planned_drive(&lanes, &pp.initial_state, &obstacles)
                .map_err(|m| problem(format!("planning problem {}: {m}", pp.id)))?;
            // The map ends where the recording's road does; the planner may drive on past it.
            let speed = drive.get("speed").and_then(Value::as_float).unwrap_or(0.0);
            let run = seconds(last_step - pp.initial_state.time_step, dt) + RUN_OFF_S;
            let extension = end_lane.extension(speed * run);
            if let Some(Value::Array(route)) = drive.get_mut("route") {
                route.push(extension.get("id").cloned().expect("a lane has an id"));
            }
            for lane in road.iter_mut().filter_map(Value::as_table_mut) {
                if lane.get("id") == Some(&Lane::name(end_lane.id))
                    && let Some(Value::Array(next)) = lane.get_mut("successors")
                {
                    next.push(extension.get("id").cloned().expect("a lane has an id"));
                }
            }
            road.push(Value::Table(extension));
            let mut ego = Table::new();
            ego.insert("vehicle".into(), table([("type", Value::String("sedan".into()))]));
            ego.insert("drive".into(), Value::Table(drive));
            (pp.initial_state.time_step, last_step, ego, None)
        }
        Ego::Auto | Ego::Every | Ego::Obstacle(_) => {
            let chosen = match ego {
                Ego::Obstacle(id) => {
                    cr.dynamic_obstacles.iter().find(|o| o.id == id).ok_or_else(|| {
                        problem(format!(
                            "no dynamic obstacle has id {id} (ids: {})",
                            ids(&cr.dynamic_obstacles)
                        ))
                    })?
                }
                _ => auto_ego(cr).ok_or_else(|| {
                    problem("no dynamic obstacle has a trajectory to replay".into())
                })?,
            };
            if chosen.trajectory.is_empty() {
                return Err(problem(format!("obstacle {} has no trajectory to replay", chosen.id)));
            }
            let start = chosen.initial_state.time_step;
            let mut ego = Table::new();
            ego.insert("vehicle".into(), vehicle(chosen));
            ego.insert("trajectory".into(), table([("samples", samples(chosen, start, dt))]));
            (start, last(chosen).time_step, ego, Some(chosen.id))
        }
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
    let objects: Vec<Value> = obstacles
        .iter()
        .filter(|o| Some(o.id) != ego_id && last(o).time_step >= start)
        .map(|o| {
            let mut object = Table::new();
            object.insert("id".into(), Value::String(o.id.to_string()));
            object.insert("vehicle".into(), vehicle(o));
            let samples = if o.trajectory.is_empty() {
                // A static obstacle stands from the start to the end.
                let at = |t: f64| pose_row(t, &o.initial_state);
                Value::Array(vec![at(0.0), at(seconds(end - start, dt).max(dt))])
            } else {
                samples(o, start, dt)
            };
            object
                .insert("behaviour".into(), table([("trajectory", table([("samples", samples)]))]));
            Value::Table(object)
        })
        .collect();
    doc.insert("objects".into(), Value::Array(objects));
    merge(&mut doc, settings.table.clone());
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

/// Settings over defaults: tables merge key by key, anything else replaces.
fn merge(into: &mut Table, over: Table) {
    for (key, value) in over {
        match (into.get_mut(&key), value) {
            (Some(Value::Table(a)), Value::Table(b)) => merge(a, b),
            (_, value) => {
                into.insert(key, value);
            }
        }
    }
}

fn entries<const N: usize>(entries: [(&str, Value); N]) -> Table {
    entries.into_iter().map(|(k, v)| (k.to_owned(), v)).collect()
}

fn table<const N: usize>(pairs: [(&str, Value); N]) -> Value {
    Value::Table(entries(pairs))
}

fn ids(obstacles: &[Obstacle]) -> String {
    let ids: Vec<String> = obstacles.iter().map(|o| o.id.to_string()).collect();
    ids.join(", ")
}

fn last(o: &Obstacle) -> &State {
    o.trajectory.last().unwrap_or(&o.initial_state)
}

/// `steps` time steps in seconds, rounded to the microsecond so that the document reads
/// `3.1`, not `3.1000000000000005`.
fn seconds(steps: i64, dt: f64) -> f64 {
    (steps as f64 * dt * 1e6).round() / 1e6
}

fn pose_row(t: f64, s: &State) -> Value {
    Value::Array(
        [t, s.position.x, s.position.y, s.orientation].into_iter().map(Value::Float).collect(),
    )
}

/// `[t, x, y, heading]` of every state at or after time step `start`.
fn samples(o: &Obstacle, start: i64, dt: f64) -> Value {
    Value::Array(
        std::iter::once(&o.initial_state)
            .chain(&o.trajectory)
            .filter(|s| s.time_step >= start)
            .map(|s| pose_row(seconds(s.time_step - start, dt), s))
            .collect(),
    )
}

/// The library body fitted to the recorded rectangle (module docs: the type by kind or size).
fn vehicle(o: &Obstacle) -> Value {
    let kind = match o.kind.as_str() {
        "truck" => "truck",
        "bus" => "bus",
        "bicycle" | "motorcycle" => "cyclist",
        "pedestrian" => "pedestrian",
        _ if o.length > 7.0 => "truck",
        _ if o.length > 5.3 => "van",
        _ if o.width > 1.9 => "suv",
        _ => "sedan",
    };
    table([
        ("type", Value::String(kind.into())),
        ("length", Value::Float(o.length)),
        ("width", Value::Float(o.width)),
    ])
}

/// The vehicles a recording can be replayed along: among the dynamic obstacles with a
/// trajectory, those recorded longest from the earliest first step.
fn replayable(cr: &CommonRoad) -> Vec<&Obstacle> {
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
fn auto_ego(cr: &CommonRoad) -> Option<&Obstacle> {
    let origin = cr.planning_problems.first().map_or(Vec2::ZERO, |p| p.initial_state.position);
    replayable(cr).into_iter().min_by(|a, b| {
        let d = |o: &Obstacle| (o.initial_state.position - origin).length();
        d(a).total_cmp(&d(b)).then(a.id.cmp(&b.id))
    })
}

/// A lanelet as a lane: its centre line and mean width.
struct Lane {
    id: i64,
    centre: Vec<Vec2>,
    width: f64,
    successors: Vec<i64>,
    predecessors: Vec<i64>,
}

impl Lane {
    /// `None` when the centre line has fewer than two distinct points.
    fn of(l: &Lanelet) -> Option<Lane> {
        let n = l.left_bound.len().max(l.right_bound.len());
        if l.left_bound.is_empty() || l.right_bound.is_empty() {
            return None;
        }
        let (left, right) = if l.left_bound.len() == l.right_bound.len() {
            (l.left_bound.clone(), l.right_bound.clone())
        } else {
            (resample(&l.left_bound, n), resample(&l.right_bound, n))
        };
        let mut centre: Vec<Vec2> = Vec::with_capacity(n);
        for (a, b) in left.iter().zip(&right) {
            let mid = (*a + *b) * 0.5;
            if centre.last().is_none_or(|p| (*p - mid).length() > 1e-6) {
                centre.push(mid);
            }
        }
        let width =
            left.iter().zip(&right).map(|(a, b)| (*a - *b).length()).sum::<f64>() / n as f64;
        (centre.len() >= 2 && width > 0.0).then(|| Lane {
            id: l.id,
            centre,
            width,
            successors: l.successors.clone(),
            predecessors: l.predecessors.clone(),
        })
    }

    fn name(id: i64) -> Value {
        Value::String(format!("lanelet-{id}"))
    }

    fn toml(&self) -> Value {
        let (a, b) = (self.centre[0], self.centre[1]);
        let points: Vec<Value> = self.centre[1..]
            .iter()
            .map(|p| Value::Array(vec![Value::Float(p.x), Value::Float(p.y)]))
            .collect();
        table([
            ("id", Lane::name(self.id)),
            (
                "start",
                table([
                    ("x", Value::Float(a.x)),
                    ("y", Value::Float(a.y)),
                    ("heading", Value::Float((b.y - a.y).atan2(b.x - a.x))),
                ]),
            ),
            ("width", Value::Float(self.width)),
            ("segments", Value::Array(vec![table([("polyline", Value::Array(points))])])),
            ("successors", Value::Array(self.successors.iter().map(|&i| Lane::name(i)).collect())),
            (
                "predecessors",
                Value::Array(self.predecessors.iter().map(|&i| Lane::name(i)).collect()),
            ),
        ])
    }

    /// A straight lane `length` metres long on from this one's end, as wide (the run-off
    /// of a planned route: `lanelet-ID-beyond`).
    fn extension(&self, length: f64) -> Table {
        let end = *self.centre.last().expect("a lane has points");
        entries([
            ("id", Value::String(format!("lanelet-{}-beyond", self.id))),
            (
                "start",
                table([
                    ("x", Value::Float(end.x)),
                    ("y", Value::Float(end.y)),
                    ("heading", Value::Float(self.heading_at_end())),
                ]),
            ),
            ("width", Value::Float(self.width)),
            ("segments", Value::Array(vec![table([("line", Value::Float(length.max(1.0)))])])),
            ("predecessors", Value::Array(vec![Lane::name(self.id)])),
        ])
    }

    /// Arc length along the centre line to the point nearest `p`, and the distance to it.
    fn project(&self, p: Vec2) -> (f64, f64) {
        let mut best = (0.0, f64::INFINITY);
        let mut s = 0.0;
        for w in self.centre.windows(2) {
            let (a, b) = (w[0], w[1]);
            let len = (b - a).length();
            let u = egolab_geom::nearest_on_segment(p, a, b);
            let d = (a + (b - a) * u - p).length();
            if d < best.1 {
                best = (s + u * len, d);
            }
            s += len;
        }
        best
    }

    fn heading_at_end(&self) -> f64 {
        let n = self.centre.len();
        let d = self.centre[n - 1] - self.centre[n - 2];
        d.y.atan2(d.x)
    }

    fn heading_at_start(&self) -> f64 {
        let d = self.centre[1] - self.centre[0];
        d.y.atan2(d.x)
    }
}

/// `n` points along `line` at equal arc-length fractions.
fn resample(line: &[Vec2], n: usize) -> Vec<Vec2> {
    let lengths: Vec<f64> = std::iter::once(0.0)
        .chain(line.windows(2).scan(0.0, |s, w| {
            *s += (w[1] - w[0]).length();
            Some(*s)
        }))
        .collect();
    let total = *lengths.last().expect("a bound has a point");
    (0..n)
        .map(|i| {
            let at = total * i as f64 / (n - 1).max(1) as f64;
            let k = lengths.partition_point(|&s| s < at).clamp(1, line.len().max(2) - 1);
            if line.len() == 1 {
                return line[0];
            }
            let (s0, s1) = (lengths[k - 1], lengths[k]);
            let w = if s1 > s0 { (at - s0) / (s1 - s0) } else { 0.0 };
            line[k - 1] + (line[k] - line[k - 1]) * w
        })
        .collect()
}

/// How long past the recording a closed-loop run may go on, seconds: the evaluation horizon
/// (10 s by default) and a margin. The straight run-off lane a planned route ends with is long
/// enough for the initial speed over the recording and this.
const RUN_OFF_S: f64 = 15.0;

/// The planning problem's vehicle's drive: from the lanelet nearest its start along the
/// straightest successors, at its initial speed (else the recorded traffic's median speed);
/// and the route's last lanelet.
fn planned_drive<'l>(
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
    Ok((
        entries([
            ("route", Value::Array(route.iter().map(|l| Lane::name(l.id)).collect())),
            ("s", Value::Float(s)),
            ("speed", Value::Float(speed)),
        ]),
        route.last().expect("a route has a lane"),
    ))
}
