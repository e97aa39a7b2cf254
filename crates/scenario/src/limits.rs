//! What a scenario may ask for (docs/limits.md): the work of an episode, estimated when the
//! file is read, and the ranges of sizes, coordinates and times the geometry computes with.
//!
//! Work limits keep a file from asking for more memory or time than a machine has before
//! anything is allocated (a `dt` of 1e-9 s is two billion steps of poses); they are a
//! property of the machine, not of the file, so the command line can lift them
//! (`egolab --unlimited`, [`lift_work_limits`]). Ranges cannot be lifted: outside them the
//! simulator's geometry loses its exactness (outlines of 1e16 m are not simple in floating
//! point, nor of 1e-300 m).

use crate::actor::{Behaviour, Vehicle};
use crate::error::FieldProblem;
use crate::road::Segment;
use crate::scenario::Scenario;
use std::sync::atomic::{AtomicBool, Ordering};

/// Steps of the world per episode, `(duration + eval_horizon) / dt`: 1e6 is 14 hours at the
/// default 0.05 s step.
pub const MAX_STEPS: f64 = 1e6;
/// Road users besides the ego.
pub const MAX_OBJECTS: usize = 500;
/// Poses recorded per episode, steps x road users (32 bytes each: 320 MB at the limit).
pub const MAX_BODY_STEPS: f64 = 1e7;
/// Rays per lidar scan, `2 pi / resolution` (the default: 1,800).
pub const MAX_RAYS_PER_SCAN: f64 = 1e5;
/// Rays cast per episode, scans x rays per scan: each hit is a point kept with the episode
/// (16 bytes: 320 MB at the limit) and costs about 70 ns (1.4 s). The default lidar casts
/// 360,000 in a 20 s episode.
pub const MAX_RAYS_PER_EPISODE: f64 = 2e7;
/// Episodes a file may ask for (the command line's `--episodes` has the same bound).
pub const MAX_EPISODES: u64 = 1_000_000;
/// Trajectory samples over all road users of a scenario.
pub const MAX_SAMPLES: usize = 1_000_000;
/// Vertices of polyline segments over the whole road.
pub const MAX_POLYLINE_POINTS: usize = 1_000_000;

/// Lengths and widths of vehicles, metres: from a toy car to the longest road train.
pub const SIZE_RANGE: (f64, f64) = (0.01, 100.0);
/// Coordinates, lengths and radii of the road and of recorded samples, metres in magnitude
/// (and the samples' times and headings, seconds and radians).
pub const MAX_COORDINATE: f64 = 1e7;

static LIFTED: AtomicBool = AtomicBool::new(false);

/// Lifts the work limits for the rest of the process (the ranges stay): for those who mean a
/// scenario larger than the limits and have the machine for it.
pub fn lift_work_limits() {
    LIFTED.store(true, Ordering::Relaxed);
}

fn lifted() -> bool {
    LIFTED.load(Ordering::Relaxed)
}

/// Every limit `scenario` breaks.
pub(crate) fn check(scenario: &Scenario) -> Vec<FieldProblem> {
    let mut problems = ranges(scenario);
    if !lifted() {
        work(scenario, &mut problems);
    }
    problems
}

const OVERRIDE: &str = "(a work limit: `egolab --unlimited` lifts it; docs/limits.md)";

fn work(scenario: &Scenario, problems: &mut Vec<FieldProblem>) {
    let mut over = |field: &str, what: String| {
        problems.push(FieldProblem::new(field, format!("{what} {OVERRIDE}")))
    };
    let timing = scenario.timing;
    if scenario.episodes > MAX_EPISODES {
        over(
            "episodes",
            format!("{} episodes, above the limit of {MAX_EPISODES}", scenario.episodes),
        );
    }
    let steps = (timing.duration + timing.eval_horizon) / timing.dt;
    if steps > MAX_STEPS {
        over(
            "timing.dt",
            format!(
                "{} s of world (duration plus eval_horizon) in steps of {} s are {steps:.3e} steps, \
                 above the limit of {MAX_STEPS:.0e}",
                num(timing.duration + timing.eval_horizon),
                num(timing.dt)
            ),
        );
        return;
    }
    let users = scenario.objects.len() + 1;
    if scenario.objects.len() > MAX_OBJECTS {
        over(
            "objects",
            format!("{} objects, above the limit of {MAX_OBJECTS}", scenario.objects.len()),
        );
    }
    let body_steps = (steps + 1.0) * users as f64;
    if body_steps > MAX_BODY_STEPS {
        over(
            "timing.duration",
            format!(
                "{steps:.0} steps of {users} road users record {body_steps:.3e} poses, above the \
                 limit of {MAX_BODY_STEPS:.0e}"
            ),
        );
    }
    let lidar = scenario.lidar;
    if lidar.resolution > 0.0 {
        let rays = std::f64::consts::TAU / lidar.resolution;
        if rays > MAX_RAYS_PER_SCAN {
            over(
                "lidar.resolution",
                format!(
                    "{} rad between rays is {rays:.3e} rays a scan, above the limit of \
                     {MAX_RAYS_PER_SCAN:.0e}",
                    num(lidar.resolution)
                ),
            );
        } else if lidar.rate > 0.0 {
            let scans = ((timing.duration + timing.eval_horizon) * lidar.rate).floor() + 1.0;
            if scans * rays > MAX_RAYS_PER_EPISODE {
                over(
                    "lidar.rate",
                    format!(
                        "{scans:.0} scans of {rays:.0} rays are {:.3e} rays an episode, above the \
                         limit of {MAX_RAYS_PER_EPISODE:.0e}",
                        scans * rays
                    ),
                );
            }
        }
    }
    let samples: usize =
        scenario.ego.trajectory().into_iter().map(|t| t.samples.len()).sum::<usize>()
            + scenario
                .objects
                .iter()
                .map(|o| match &o.behaviour {
                    Behaviour::Trajectory(t) => t.samples.len(),
                    _ => 0,
                })
                .sum::<usize>();
    if samples > MAX_SAMPLES {
        over("objects", format!("{samples} trajectory samples, above the limit of {MAX_SAMPLES}"));
    }
    let points: usize = scenario
        .road
        .lanes
        .iter()
        .flat_map(|lane| &lane.segments)
        .map(|s| match s {
            Segment::Polyline(points) => points.len(),
            _ => 1,
        })
        .sum();
    if points > MAX_POLYLINE_POINTS {
        over(
            "road.lanes",
            format!("{points} segment points, above the limit of {MAX_POLYLINE_POINTS}"),
        );
    }
}

/// The ranges the geometry handles: sizes and coordinates.
fn ranges(scenario: &Scenario) -> Vec<FieldProblem> {
    let mut problems = Vec::new();
    if scenario.episodes == 0 {
        problems.push(FieldProblem::new("episodes", "must be at least 1, found 0"));
    }
    let mut coordinate = |field: String, value: f64| {
        if value.abs() > MAX_COORDINATE {
            problems.push(FieldProblem::new(
                field,
                format!(
                    "{} is beyond {MAX_COORDINATE:.0e} m, the range the geometry computes with",
                    num(value)
                ),
            ));
        }
    };
    for (idx, lane) in scenario.road.lanes.iter().enumerate() {
        let at = format!("road.lanes[{idx}]");
        coordinate(format!("{at}.start.x"), lane.start.x);
        coordinate(format!("{at}.start.y"), lane.start.y);
        coordinate(format!("{at}.start.heading"), lane.start.heading);
        coordinate(format!("{at}.width"), lane.width);
        for (seg, segment) in lane.segments.iter().enumerate() {
            let at = format!("{at}.segments[{seg}]");
            match segment {
                Segment::Line(length) => coordinate(format!("{at}.line"), *length),
                Segment::Arc(arc) => coordinate(format!("{at}.arc.radius"), arc.radius),
                Segment::Polyline(points) => {
                    for (i, [x, y]) in points.iter().enumerate() {
                        coordinate(format!("{at}.polyline[{i}][0]"), *x);
                        coordinate(format!("{at}.polyline[{i}][1]"), *y);
                    }
                }
            }
        }
    }
    let samples =
        scenario.ego.trajectory().into_iter().map(|t| ("ego.trajectory.samples".to_owned(), t));
    let objects = scenario.objects.iter().enumerate().filter_map(|(idx, o)| match &o.behaviour {
        Behaviour::Trajectory(t) => {
            Some((format!("objects[{idx}].behaviour.trajectory.samples"), t))
        }
        _ => None,
    });
    for (at, trajectory) in samples.chain(objects) {
        // Times and headings too: a sample at 1e300 s or of 1e300 rad is no recording.
        for (i, row) in trajectory.samples.iter().enumerate() {
            for (column, value) in row.iter().enumerate() {
                coordinate(format!("{at}[{i}][{column}]"), *value);
            }
        }
    }
    let vehicles = std::iter::once(("ego.vehicle".to_owned(), &scenario.ego.vehicle)).chain(
        scenario
            .objects
            .iter()
            .enumerate()
            .map(|(idx, o)| (format!("objects[{idx}].vehicle"), &o.vehicle)),
    );
    for (at, vehicle) in vehicles {
        size(&mut problems, &at, vehicle);
    }
    problems
}

fn size(problems: &mut Vec<FieldProblem>, at: &str, vehicle: &Vehicle) {
    let (low, high) = SIZE_RANGE;
    for (field, value) in [("length", vehicle.length), ("width", vehicle.width)] {
        if let Some(value) = value
            && value > 0.0
            && !(low..=high).contains(&value)
        {
            problems.push(FieldProblem::new(
                format!("{at}.{field}"),
                format!("must be from {low} to {high} m, found {}", num(value)),
            ));
        }
    }
}

/// `x` as a person writes it: plainly in everyday magnitudes, in exponent form outside them.
fn num(x: f64) -> String {
    if x == 0.0 || (1e-4..1e7).contains(&x.abs()) { x.to_string() } else { format!("{x:e}") }
}
