//! A track's shape, smoothed in the track's body frame as a support function: the distance
//! of the shape's farthest extent along each of a fixed fan of directions.
//!
//! Support functions add under Minkowski sums, so a weighted mean of two shapes' support
//! functions is the support function of a convex shape between them: smoothing can never
//! produce a shape that is not one, whatever the two shapes' vertex counts (a box's 4, a
//! contour's dozens). The cost is that a shape becomes its convex hull (a StarPoly's
//! concavities are filled), an outward error the planner's band test only errs safe by, and
//! that between the fan's directions a corner is cut no closer than its support lines
//! meet: a box whose axes are the frame's is exact (the fan includes its four normals).

use egolab_geom::{ConvexHull, Pose2, Vec2, wrap_angle};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// Directions of the fan, evenly spaced from the body frame's x axis (a multiple of 4, so
/// that a box aligned with the frame is represented exactly).
pub const DIRECTIONS: usize = 32;

/// Support distances, metres, along the fan's directions in a body frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Support([f64; DIRECTIONS]);

fn direction(k: usize) -> Vec2 {
    Vec2::from_angle(TAU * k as f64 / DIRECTIONS as f64)
}

impl Support {
    /// The support function of `shape` (world frame) in `frame`.
    pub fn of(shape: &[Vec2], frame: Pose2) -> Support {
        let local: Vec<Vec2> = shape.iter().map(|&p| frame.to_local(p)).collect();
        Support(std::array::from_fn(|k| {
            let u = direction(k);
            local.iter().map(|p| p.dot(u)).fold(f64::NEG_INFINITY, f64::max)
        }))
    }

    /// Move `weight` of the way towards `newer` (both in the same body frame).
    pub fn blend(&mut self, newer: &Support, weight: f64) {
        for (h, n) in self.0.iter_mut().zip(&newer.0) {
            *h += weight * (n - *h);
        }
    }

    /// The polygon the support lines bound, placed at `frame`, counter-clockwise: each
    /// vertex where two neighbouring support lines meet, vertices within a millimetre of the
    /// one before dropped.
    pub fn polygon(&self, frame: Pose2) -> Vec<Vec2> {
        let det = (TAU / DIRECTIONS as f64).sin();
        let mut vertices: Vec<Vec2> = Vec::with_capacity(DIRECTIONS);
        for k in 0..DIRECTIONS {
            let next = (k + 1) % DIRECTIONS;
            let (u, w) = (direction(k), direction(next));
            let (h, g) = (self.0[k], self.0[next]);
            // u.x = h and w.x = g, solved by Cramer's rule (det = u x w = sin of the step).
            let local = Vec2::new((h * w.y - g * u.y) / det, (g * u.x - h * w.x) / det);
            let p = frame.to_world(local);
            if vertices.last().is_none_or(|&last| (p - last).length() > 1e-3) {
                vertices.push(p);
            }
        }
        if vertices.len() > 1 && (vertices[0] - vertices[vertices.len() - 1]).length() <= 1e-3 {
            vertices.pop();
        }
        vertices
    }
}

/// The centre of `shape`: its convex hull's area centroid (its vertex mean when it has no
/// area), so that a contour's many vertices along one side do not pull it there.
pub fn centre(shape: &[Vec2]) -> Vec2 {
    let hull = ConvexHull::new(shape);
    let v = hull.vertices();
    let origin = v[0];
    let (mut area, mut sum) = (0.0, Vec2::ZERO);
    for i in 1..v.len().saturating_sub(1) {
        let (a, b) = (v[i] - origin, v[i + 1] - origin);
        let twice = a.cross(b);
        area += twice;
        sum = sum + (a + b) * twice;
    }
    if area > 1e-9 {
        origin + sum * (1.0 / (3.0 * area))
    } else {
        v.iter().fold(Vec2::ZERO, |acc, &p| acc + p) * (1.0 / v.len() as f64)
    }
}

/// The heading of `shape`'s body: the long axis of its convex hull's smallest-area
/// bounding rectangle (one of whose sides lies along a hull edge), of the two directions
/// along it the one nearer `previous` (without one, the one within a quarter turn of the x
/// axis). A vehicle's rectangle is its body's, whether the shape is a box, a contour or a
/// StarPoly; a rotation between frames is the body's own.
pub fn body_heading(shape: &[Vec2], previous: Option<f64>) -> f64 {
    let hull = ConvexHull::new(shape);
    let v = hull.vertices();
    let mut best = (f64::INFINITY, 0.0);
    for i in 0..v.len() {
        let edge = v[(i + 1) % v.len()] - v[i];
        if edge.length() == 0.0 {
            continue;
        }
        let u = edge * (1.0 / edge.length());
        let (mut along, mut across) =
            ((f64::INFINITY, f64::NEG_INFINITY), (f64::INFINITY, f64::NEG_INFINITY));
        for &p in v {
            let (a, c) = (p.dot(u), p.dot(u.perp()));
            along = (along.0.min(a), along.1.max(a));
            across = (across.0.min(c), across.1.max(c));
        }
        let (length, width) = (along.1 - along.0, across.1 - across.0);
        let area = length * width;
        // Strictly smaller by a relative 1e-9, so that rounding never picks between equals.
        if area < best.0 * (1.0 - 1e-9) {
            let axis = if length >= width { u } else { u.perp() };
            best = (area, axis.y.atan2(axis.x));
        }
    }
    let reference = previous.unwrap_or(0.0);
    let near = reference + wrap_angle(best.1 - reference);
    // `near` is within half a turn of the reference; the axis's other direction may be nearer.
    if (near - reference).abs() > FRAC_PI_2 {
        near - PI * (near - reference).signum()
    } else {
        near
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(centre: Vec2, theta: f64, length: f64, width: f64) -> Vec<Vec2> {
        let pose = Pose2 { position: centre, theta };
        [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)]
            .iter()
            .map(|&(a, b)| pose.to_world(Vec2::new(a * length / 2.0, b * width / 2.0)))
            .collect()
    }

    #[test]
    fn a_box_in_its_own_frame_comes_back_as_its_four_corners() {
        let frame = Pose2 { position: Vec2::new(3.0, -2.0), theta: 0.4 };
        let shape = rect(frame.position, 0.4, 4.6, 1.9);
        let back = Support::of(&shape, frame).polygon(frame);
        assert_eq!(back.len(), 4, "{back:?}");
        for corner in &shape {
            assert!(back.iter().any(|p| (*p - *corner).length() < 1e-9), "{corner:?} {back:?}");
        }
    }

    #[test]
    fn halfway_between_two_boxes_is_the_box_of_the_mean_sizes() {
        // Support functions add: halfway between a 4 x 2 and a 6 x 1 box, both centred and
        // aligned, is the 5 x 1.5 box.
        let frame = Pose2::ORIGIN;
        let mut support = Support::of(&rect(Vec2::ZERO, 0.0, 4.0, 2.0), frame);
        support.blend(&Support::of(&rect(Vec2::ZERO, 0.0, 6.0, 1.0), frame), 0.5);
        let expected = rect(Vec2::ZERO, 0.0, 5.0, 1.5);
        let back = support.polygon(frame);
        assert_eq!(back.len(), 4, "{back:?}");
        for corner in &expected {
            assert!(back.iter().any(|p| (*p - *corner).length() < 1e-9), "{corner:?} {back:?}");
        }
    }

    #[test]
    fn a_triangle_is_enclosed_and_its_corners_cut_no_further_than_the_fan_allows() {
        let shape = [Vec2::new(0.0, 0.0), Vec2::new(3.0, 0.0), Vec2::new(0.0, 2.0)];
        let back = Support::of(&shape, Pose2::ORIGIN).polygon(Pose2::ORIGIN);
        // Every support line touches the triangle, so the triangle is inside: each of its
        // vertices is on the inner side of every edge of the result.
        for i in 0..back.len() {
            let (a, b) = (back[i], back[(i + 1) % back.len()]);
            assert!(shape.iter().all(|&p| (b - a).cross(p - a) >= -1e-9), "{back:?}");
        }
        // An edge whose outward normal falls between two of the fan's directions is overshot
        // by at most |edge| tan(step / 2) / 2 (step 11.25 degrees): under 0.18 m for the
        // longest, 3.6 m.
        let far = back
            .iter()
            .map(|&p| {
                (0..3)
                    .map(|i| egolab_geom::distance_to_segment(p, shape[i], shape[(i + 1) % 3]))
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max);
        assert!(far < 0.18, "{far} {back:?}");
    }

    #[test]
    fn the_centre_of_a_box_and_its_heading_along_its_long_side() {
        let shape = rect(Vec2::new(1.0, 2.0), 2.0, 4.6, 1.9);
        assert!((centre(&shape) - Vec2::new(1.0, 2.0)).length() < 1e-12);
        // The long side's two directions are 2.0 and 2.0 - pi; near 1.9 the first.
        assert!((body_heading(&shape, Some(1.9)) - 2.0).abs() < 1e-12);
        assert!((body_heading(&shape, None) - (2.0 - PI)).abs() < 1e-12);
        // Near -1.2 (2.0 - pi = -1.14) the second.
        assert!((body_heading(&shape, Some(-1.2)) - (2.0 - PI)).abs() < 1e-12);
    }
}
