//! Lane geometry: reference lines as pieces of lines and arcs, evaluated by arc length, and
//! routes made of lanes end to end.

use egolab_geom::{Vec2, wrap_angle};
use egolab_scenario::FieldProblem;
use egolab_scenario::{Lane, Road, Segment};
use std::collections::BTreeMap;

/// How far apart a lane's end and the next lane's start may be, metres: hand-written
/// coordinates round, imported maps carry a few millimetres of noise.
pub const JOIN_TOLERANCE_M: f64 = 0.05;

/// A point on a reference line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathPoint {
    /// Position, metres.
    pub position: Vec2,
    /// Tangent heading, radians.
    pub heading: f64,
    /// Signed curvature, 1/m (positive turning left).
    pub curvature: f64,
}

impl PathPoint {
    /// The point `offset` metres to the left of this one.
    pub fn offset(&self, offset: f64) -> Vec2 {
        self.position + Vec2::from_angle(self.heading).perp() * offset
    }
}

/// Where a point is relative to a path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection {
    /// Arc length of the nearest point of the path, metres.
    pub s: f64,
    /// Signed distance from the path, metres, positive on the left.
    pub offset: f64,
    /// Distance to the nearest point, metres (larger than `|offset|` beyond the ends).
    pub distance: f64,
}

#[derive(Clone, Copy, Debug)]
enum Piece {
    Line {
        start: Vec2,
        heading: f64,
        length: f64,
    },
    /// `turn` is +1 for a left turn, -1 for a right one.
    Arc {
        start: Vec2,
        heading: f64,
        radius: f64,
        turn: f64,
        length: f64,
    },
}

impl Piece {
    fn length(&self) -> f64 {
        match *self {
            Piece::Line { length, .. } | Piece::Arc { length, .. } => length,
        }
    }

    /// The point `u` metres along the piece; outside [0, length] the piece's own curve goes on.
    fn at(&self, u: f64) -> PathPoint {
        match *self {
            Piece::Line { start, heading, .. } => PathPoint {
                position: start + Vec2::from_angle(heading) * u,
                heading,
                curvature: 0.0,
            },
            Piece::Arc { start, heading, radius, turn, .. } => {
                let centre = start + Vec2::from_angle(heading).perp() * (turn * radius);
                let theta = heading + turn * u / radius;
                let radial = Vec2::new(theta.sin(), -theta.cos()) * (turn * radius);
                PathPoint { position: centre + radial, heading: theta, curvature: turn / radius }
            }
        }
    }

    /// The nearest point of the piece to `p`: (u, signed offset, distance).
    fn project(&self, p: Vec2) -> (f64, f64, f64) {
        match *self {
            Piece::Line { start, heading, length } => {
                let dir = Vec2::from_angle(heading);
                let u = (p - start).dot(dir).clamp(0.0, length);
                let foot = start + dir * u;
                let offset = dir.cross(p - foot);
                (u, offset, (p - foot).length())
            }
            Piece::Arc { start, heading, radius, turn, length } => {
                let centre = start + Vec2::from_angle(heading).perp() * (turn * radius);
                let rel = p - centre;
                // The angle swept from the start, in the direction of travel, in [-pi, pi).
                let start_angle = (start - centre).y.atan2((start - centre).x);
                let angle = rel.y.atan2(rel.x);
                let swept = wrap_angle(turn * (angle - start_angle));
                let u = (swept * radius).clamp(0.0, length);
                let foot = self.at(u).position;
                let dist_centre = rel.length();
                // Left of a left turn is towards the centre.
                let offset = if u == swept * radius {
                    turn * (radius - dist_centre)
                } else {
                    Vec2::from_angle(self.at(u).heading).cross(p - foot)
                };
                (u, offset, (p - foot).length())
            }
        }
    }

    fn end(&self) -> PathPoint {
        self.at(self.length())
    }
}

/// A reference line: pieces end to end, parametrised by arc length from 0 to `length`.
#[derive(Clone, Debug)]
pub struct Path {
    /// Each piece with the arc length at which it starts.
    pieces: Vec<(f64, Piece)>,
    length: f64,
}

impl Path {
    fn new(pieces: Vec<Piece>) -> Path {
        let mut s = 0.0;
        let pieces = pieces
            .into_iter()
            .map(|piece| {
                let start = s;
                s += piece.length();
                (start, piece)
            })
            .collect();
        Path { pieces, length: s }
    }

    /// Total arc length, metres.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// The point at arc length `s`; before 0 and after `length` the first and last pieces go
    /// on (straight on for a line), so a vehicle's axle may stand a little beyond the ends.
    pub fn at(&self, s: f64) -> PathPoint {
        let idx = self.pieces.partition_point(|(start, _)| *start <= s).saturating_sub(1);
        let (start, piece) = &self.pieces[idx];
        piece.at(s - start)
    }

    /// The nearest point of the path to `p`.
    pub fn project(&self, p: Vec2) -> Projection {
        let mut best = Projection { s: 0.0, offset: 0.0, distance: f64::INFINITY };
        for (start, piece) in &self.pieces {
            let (u, offset, distance) = piece.project(p);
            if distance < best.distance {
                best = Projection { s: start + u, offset, distance };
            }
        }
        best
    }

    fn start(&self) -> PathPoint {
        self.at(0.0)
    }

    fn end(&self) -> PathPoint {
        self.pieces.last().map_or_else(|| self.at(0.0), |(_, piece)| piece.end())
    }
}

/// The road: every lane's reference line and width, by id.
#[derive(Clone, Debug)]
pub struct RoadMap {
    lanes: BTreeMap<String, (Path, f64)>,
}

impl RoadMap {
    /// Build every lane of `road` (already checked by the scenario reader).
    pub fn new(road: &Road) -> RoadMap {
        let lanes = road
            .lanes
            .iter()
            .map(|lane| (lane.id.clone(), (lane_path(lane), lane.width)))
            .collect();
        RoadMap { lanes }
    }

    /// A lane's reference line.
    pub fn lane(&self, id: &str) -> Option<&Path> {
        self.lanes.get(id).map(|(path, _)| path)
    }

    /// Every lane: id, reference line and width, in id order.
    pub fn lanes(&self) -> impl Iterator<Item = (&str, &Path, f64)> {
        self.lanes.iter().map(|(id, (path, width))| (id.as_str(), path, *width))
    }

    /// A lane's width, metres.
    pub fn width(&self, id: &str) -> Option<f64> {
        self.lanes.get(id).map(|(_, width)| *width)
    }

    /// Whether `p` is on some lane: within half the lane's width of its reference line.
    pub fn contains(&self, p: Vec2) -> bool {
        self.lanes.values().any(|(path, width)| path.project(p).distance <= width / 2.0 + 1e-9)
    }

    /// The route through `lanes` (ids of this map, linked), as one path. `field` names the
    /// route in errors.
    pub fn route(&self, lanes: &[String], field: &str) -> Result<Route, FieldProblem> {
        let mut pieces = Vec::new();
        let mut widths = Vec::new();
        let mut previous: Option<(&str, PathPoint)> = None;
        for (idx, id) in lanes.iter().enumerate() {
            let (path, width) = self.lanes.get(id).ok_or_else(|| {
                FieldProblem::new(format!("{field}[{idx}]"), format!("no lane {id:?}"))
            })?;
            if let Some((from, end)) = previous {
                let gap = (path.start().position - end.position).length();
                if gap > JOIN_TOLERANCE_M {
                    return Err(FieldProblem::new(
                        format!("{field}[{idx}]"),
                        format!(
                            "lane {id:?} starts {gap:.2} m from where {from:?} ends; linked lanes must meet"
                        ),
                    ));
                }
            }
            let start = pieces.iter().map(|p: &Piece| p.length()).sum::<f64>();
            widths.push((start, *width));
            pieces.extend(path.pieces.iter().map(|(_, piece)| *piece));
            previous = Some((id, path.end()));
        }
        Ok(Route { path: Path::new(pieces), widths })
    }
}

/// A route: lanes end to end, with each lane's width from where it starts.
#[derive(Clone, Debug)]
pub struct Route {
    path: Path,
    widths: Vec<(f64, f64)>,
}

impl Route {
    /// The route's reference line.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The lane width at arc length `s`, metres.
    pub fn width_at(&self, s: f64) -> f64 {
        let idx = self.widths.partition_point(|(start, _)| *start <= s).saturating_sub(1);
        self.widths[idx].1
    }
}

fn lane_path(lane: &Lane) -> Path {
    let mut pieces: Vec<Piece> = Vec::new();
    let start = PathPoint {
        position: Vec2::new(lane.start.x, lane.start.y),
        heading: lane.start.heading,
        curvature: 0.0,
    };
    for segment in &lane.segments {
        match segment {
            Segment::Line(length) => {
                let end = pieces.last().map_or(start, Piece::end);
                pieces.push(Piece::Line {
                    start: end.position,
                    heading: end.heading,
                    length: *length,
                });
            }
            Segment::Arc(arc) => {
                let end = pieces.last().map_or(start, Piece::end);
                pieces.push(Piece::Arc {
                    start: end.position,
                    heading: end.heading,
                    radius: arc.radius,
                    turn: arc.angle.signum(),
                    length: arc.radius * arc.angle.abs(),
                });
            }
            Segment::Polyline(points) => {
                for [x, y] in points {
                    let from = pieces.last().map_or(start, Piece::end).position;
                    let step = Vec2::new(*x, *y) - from;
                    // Repeated points add nothing (a zero-length line has no heading).
                    if step.length() > 0.0 {
                        pieces.push(Piece::Line {
                            start: from,
                            heading: step.y.atan2(step.x),
                            length: step.length(),
                        });
                    }
                }
            }
        }
    }
    Path::new(pieces)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn arc(turn: f64) -> Piece {
        Piece::Arc { start: Vec2::ZERO, heading: 0.0, radius: 10.0, turn, length: 10.0 * PI / 2.0 }
    }

    #[test]
    fn a_quarter_left_arc_ends_at_radius_radius_heading_north() {
        // Start at the origin heading +x, centre (0, 10): a quarter turn ends at (10, 10).
        let end = arc(1.0).end();
        assert!((end.position - Vec2::new(10.0, 10.0)).length() < 1e-12, "{end:?}");
        assert!((end.heading - PI / 2.0).abs() < 1e-12);
        assert_eq!(end.curvature, 0.1);
    }

    #[test]
    fn a_quarter_right_arc_ends_heading_south() {
        let end = arc(-1.0).end();
        assert!((end.position - Vec2::new(10.0, -10.0)).length() < 1e-12, "{end:?}");
        assert!((end.heading + PI / 2.0).abs() < 1e-12);
    }

    #[test]
    fn projection_onto_an_arc_gives_arc_length_and_left_offset() {
        // A point at 45 degrees on radius 9 (1 m inside the left turn): s = 10 * pi / 4, offset +1.
        let centre = Vec2::new(0.0, 10.0);
        let p = centre + Vec2::new((-PI / 4.0).cos(), (-PI / 4.0).sin()) * 9.0;
        let (u, offset, dist) = arc(1.0).project(p);
        assert!((u - 10.0 * PI / 4.0).abs() < 1e-12, "{u}");
        assert!((offset - 1.0).abs() < 1e-12 && (dist - 1.0).abs() < 1e-12, "{offset} {dist}");
    }

    #[test]
    fn a_path_is_continuous_across_pieces() {
        let path = Path::new(vec![
            Piece::Line { start: Vec2::ZERO, heading: 0.0, length: 5.0 },
            Piece::Arc {
                start: Vec2::new(5.0, 0.0),
                heading: 0.0,
                radius: 10.0,
                turn: 1.0,
                length: 5.0,
            },
        ]);
        assert_eq!(path.at(5.0).position, Vec2::new(5.0, 0.0));
        assert!((path.at(10.0).position - path.pieces[1].1.end().position).length() < 1e-12);
        // Before the start the first line goes on straight.
        assert_eq!(path.at(-2.0).position, Vec2::new(-2.0, 0.0));
    }
}
