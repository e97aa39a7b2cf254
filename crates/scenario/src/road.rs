//! The road: lanes along reference lines made of straight segments, arcs and polylines.

use schemars::JsonSchema;
use serde::Deserialize;

/// The road network: a set of lanes linked into a graph.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Road {
    /// The lanes, each with a unique `id`.
    pub lanes: Vec<Lane>,
}

/// One lane: a reference line (its centre line, in driving direction) and a width.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Lane {
    /// A name unique among the lanes, used by routes and links.
    pub id: String,
    /// Where the reference line begins and its heading there.
    pub start: StartPose,
    /// Lane width, metres (default 3.5, a typical motorway lane).
    #[serde(default = "default_lane_width")]
    pub width: f64,
    /// The reference line, piece after piece, each starting where the last ended.
    pub segments: Vec<Segment>,
    /// Lanes a vehicle may continue into at this lane's end.
    #[serde(default)]
    pub successors: Vec<String>,
    /// Lanes that lead into this lane's start.
    #[serde(default)]
    pub predecessors: Vec<String>,
}

/// A position and heading in the world frame.
#[derive(Clone, Copy, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StartPose {
    /// Metres.
    pub x: f64,
    /// Metres.
    pub y: f64,
    /// Radians, counter-clockwise from +x (default 0).
    #[serde(default)]
    pub heading: f64,
}

/// One piece of a reference line.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Segment {
    /// A straight piece of the given length, metres: `{ line = 50.0 }`.
    Line(f64),
    /// A circular arc: `{ arc = { radius = 30.0, angle = 1.5708 } }`.
    Arc(ArcSegment),
    /// A polyline through these points (the current end is its implicit first vertex):
    /// `{ polyline = [[10.0, 0.5], [20.0, 2.0]] }`. Headings jump at its vertices, and so do
    /// those of vehicles following it: use arcs for smooth curves.
    Polyline(Vec<[f64; 2]>),
}

/// A circular arc.
#[derive(Clone, Copy, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ArcSegment {
    /// Radius of the reference line, metres.
    pub radius: f64,
    /// Turned angle, radians: positive turns left (counter-clockwise), negative right.
    pub angle: f64,
}

fn default_lane_width() -> f64 {
    3.5
}
