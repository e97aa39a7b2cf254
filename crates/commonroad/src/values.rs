//! The TOML values a scenario is written with: tables, pose rows, recorded samples, bodies.

use crate::{Obstacle, State};
use toml::{Table, Value};

pub(crate) fn entries<const N: usize>(entries: [(&str, Value); N]) -> Table {
    entries.into_iter().map(|(k, v)| (k.to_owned(), v)).collect()
}

pub(crate) fn table<const N: usize>(pairs: [(&str, Value); N]) -> Value {
    Value::Table(entries(pairs))
}

pub(crate) fn ids(obstacles: &[Obstacle]) -> String {
    let ids: Vec<String> = obstacles.iter().map(|o| o.id.to_string()).collect();
    ids.join(", ")
}

pub(crate) fn last(o: &Obstacle) -> &State {
    o.trajectory.last().unwrap_or(&o.initial_state)
}

/// `steps` time steps in seconds, rounded to the microsecond so that the document reads
/// `3.1`, not `3.1000000000000005`.
pub(crate) fn seconds(steps: i64, dt: f64) -> f64 {
    (steps as f64 * dt * 1e6).round() / 1e6
}

pub(crate) fn pose_row(t: f64, s: &State) -> Value {
    Value::Array(
        [t, s.position.x, s.position.y, s.orientation].into_iter().map(Value::Float).collect(),
    )
}

/// `[t, x, y, heading]` of every state at or after time step `start`.
pub(crate) fn samples(o: &Obstacle, start: i64, dt: f64) -> Value {
    Value::Array(
        std::iter::once(&o.initial_state)
            .chain(&o.trajectory)
            .filter(|s| s.time_step >= start)
            .map(|s| pose_row(seconds(s.time_step - start, dt), s))
            .collect(),
    )
}

/// The library body fitted to the recorded rectangle (module docs: the type by kind or size).
pub(crate) fn vehicle(o: &Obstacle) -> Value {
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
