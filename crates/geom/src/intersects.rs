//! Closed-set intersection tests against a box: the collision test of metrics.md.
//!
//! Touching counts (metrics.md "Collision": closed sets), so every decision is an exact
//! orientation test on the given coordinates.

use crate::predicates::{orient, point_on_segment, segments_intersect};
use crate::{Box2, Vec2};
use std::cmp::Ordering;

/// A box as a closed region, its corners computed once for many containment and
/// intersection tests (the ego's collision box meets every object at every time).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolidBox {
    corners: [Vec2; 4],
    zero_area: bool,
    center: Vec2,
    radius: f64,
}

impl SolidBox {
    /// The closed region of `bx`.
    pub fn new(bx: &Box2) -> SolidBox {
        let radius = 0.5 * (bx.length() * bx.length() + bx.width() * bx.width()).sqrt();
        SolidBox { corners: bx.corners(), zero_area: bx.area() == 0.0, center: bx.center(), radius }
    }

    /// The corners, counter-clockwise (as [`Box2::corners`]).
    pub fn corners(&self) -> &[Vec2; 4] {
        &self.corners
    }

    /// The centre and the radius of the circle through the corners.
    pub fn circle(&self) -> (Vec2, f64) {
        (self.center, self.radius)
    }

    /// Whether `p` lies in the closed box. A box of zero area is the segment or point it
    /// collapses to.
    pub fn contains(&self, p: Vec2) -> bool {
        let c = &self.corners;
        if self.zero_area {
            return (0..4).any(|i| point_on_segment(c[i], c[(i + 1) % 4], p));
        }
        (0..4).all(|i| orient(c[i], c[(i + 1) % 4], p) != Ordering::Less)
    }
}

/// Whether any of `points` lies in the closed box (a point set collides when any point lies in
/// the box, metrics.md "Collision").
pub fn points_intersect_box(points: &[Vec2], bx: &SolidBox) -> bool {
    points.iter().any(|&p| bx.contains(p))
}

/// Whether the solid region bounded by `ring` (a closed ring of either winding; it may be the
/// degenerate ring of a zero-area box) meets the closed box. A ring enclosing the box meets it
/// (metrics.md, exact rule 8: a polygon collides as a solid).
pub fn ring_intersects_box(ring: &[Vec2], bx: &SolidBox) -> bool {
    let corners = bx.corners;
    if ring.iter().any(|&p| bx.contains(p)) {
        return true;
    }
    if corners.iter().any(|&c| point_in_ring(c, ring)) {
        return true;
    }
    let n = ring.len();
    (0..n).any(|i| {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        (0..4).any(|k| segments_intersect(a, b, corners[k], corners[(k + 1) % 4]))
    })
}

/// Where on the segment from `a` to `b` the point nearest `p` lies: the fraction of the way
/// from `a`, in [0, 1] (0 for a segment of no length).
pub fn nearest_on_segment(p: Vec2, a: Vec2, b: Vec2) -> f64 {
    let ab = b - a;
    let squared = ab.dot(ab);
    if squared > 0.0 { ((p - a).dot(ab) / squared).clamp(0.0, 1.0) } else { 0.0 }
}

/// The distance from `p` to the segment from `a` to `b`, metres.
pub fn distance_to_segment(p: Vec2, a: Vec2, b: Vec2) -> f64 {
    (p - (a + (b - a) * nearest_on_segment(p, a, b))).length()
}

/// The distance from `p` to the nearest point of the closed polyline `ring` (its edges, not
/// its inside), metres.
pub fn distance_to_ring(p: Vec2, ring: &[Vec2]) -> f64 {
    (0..ring.len())
        .map(|i| distance_to_segment(p, ring[i], ring[(i + 1) % ring.len()]))
        .fold(f64::INFINITY, f64::min)
}

/// Whether `p` lies in the closed region bounded by `ring`, by exact winding number.
pub fn point_in_ring(p: Vec2, ring: &[Vec2]) -> bool {
    let n = ring.len();
    (0..n).any(|i| point_on_segment(ring[i], ring[(i + 1) % n], p))
        || point_in_ring_winding(p, ring) != 0
}

/// The winding number of `ring` about `p` (not on it), exactly: counter-clockwise turns count
/// +1.
pub fn point_in_ring_winding(p: Vec2, ring: &[Vec2]) -> i32 {
    let n = ring.len();
    let mut winding = 0i32;
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        if a.y <= p.y {
            if b.y > p.y && orient(a, b, p) == Ordering::Greater {
                winding += 1;
            }
        } else if b.y <= p.y && orient(a, b, p) == Ordering::Less {
            winding -= 1;
        }
    }
    winding
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bx(x: f64, y: f64, l: f64, w: f64) -> Box2 {
        Box2::new(Vec2::new(x, y), l, w, 0.0).unwrap()
    }

    fn solid(x: f64, y: f64, l: f64, w: f64) -> SolidBox {
        SolidBox::new(&bx(x, y, l, w))
    }

    /// By hand: (1, 1) is 1 m above the middle of (0, 0)-(2, 0); (-1, 0) is 1 m before its
    /// start (clamped to 0); a segment of no length is its point, 5 m from (3, 4).
    #[test]
    fn the_nearest_point_of_a_segment_is_clamped_to_its_ends() {
        let (a, b) = (Vec2::new(0.0, 0.0), Vec2::new(2.0, 0.0));
        assert_eq!(nearest_on_segment(Vec2::new(1.0, 1.0), a, b), 0.5);
        assert_eq!(distance_to_segment(Vec2::new(1.0, 1.0), a, b), 1.0);
        assert_eq!(nearest_on_segment(Vec2::new(-1.0, 0.0), a, b), 0.0);
        assert_eq!(distance_to_segment(Vec2::new(-1.0, 0.0), a, b), 1.0);
        assert_eq!(nearest_on_segment(Vec2::new(5.0, 3.0), a, b), 1.0);
        assert_eq!(distance_to_segment(Vec2::new(3.0, 4.0), a, a), 5.0);
    }

    #[test]
    fn touching_rings_collide_and_separated_ones_do_not() {
        let ego = solid(0.0, 0.0, 2.0, 2.0);
        // A unit square whose left edge is x = 1, the ego box's right edge.
        let touching = bx(1.5, 0.0, 1.0, 1.0).corners();
        assert!(ring_intersects_box(&touching, &ego));
        let apart = bx(1.5 + 1e-9, 0.0, 1.0, 1.0).corners();
        assert!(!ring_intersects_box(&apart, &ego));
    }

    #[test]
    fn an_enclosing_ring_collides() {
        let ego = solid(0.0, 0.0, 2.0, 2.0);
        let big = bx(0.0, 0.0, 10.0, 10.0).corners();
        assert!(ring_intersects_box(&big, &ego));
        // And a ring inside the box.
        assert!(ring_intersects_box(&bx(0.0, 0.0, 0.5, 0.5).corners(), &ego));
    }

    #[test]
    fn point_sets_and_zero_area_boxes() {
        let ego = solid(0.0, 0.0, 2.0, 2.0);
        assert!(points_intersect_box(&[Vec2::new(5.0, 5.0), Vec2::new(1.0, 1.0)], &ego));
        assert!(!points_intersect_box(&[Vec2::new(5.0, 5.0)], &ego));
        // A zero-width box (a segment from x = 1 to x = 3 on y = 0) touches the ego box.
        let flat = bx(2.0, 0.0, 2.0, 0.0);
        let flat_solid = SolidBox::new(&flat);
        assert!(ring_intersects_box(&flat.corners(), &ego));
        // Points on the segment's line but off the segment are not in the flat box.
        assert!(!points_intersect_box(&[Vec2::new(4.0, 0.0)], &flat_solid));
        assert!(points_intersect_box(&[Vec2::new(2.5, 0.0)], &flat_solid));
    }
}
