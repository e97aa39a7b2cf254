//! Exact orientation predicates.
//!
//! Sources: J. R. Shewchuk, "Adaptive Precision Floating-Point Arithmetic and Fast Robust
//! Geometric Predicates" (1997), through the `robust` crate (the one `geo` uses).
//!
//! Touching counts as colliding (metrics.md, "Collision": closed sets), and validity rejects a
//! ring that touches itself, so these decisions must not depend on rounding: every sign test in
//! this crate goes through [`orient`].

use crate::Vec2;
use std::cmp::Ordering;

/// The side of the directed line `a -> b` on which `c` lies, exactly: `Greater` for left
/// (counter-clockwise), `Less` for right, `Equal` for collinear.
pub fn orient(a: Vec2, b: Vec2, c: Vec2) -> Ordering {
    let det = robust::orient2d(
        robust::Coord { x: a.x, y: a.y },
        robust::Coord { x: b.x, y: b.y },
        robust::Coord { x: c.x, y: c.y },
    );
    // `robust` returns a positive value for counter-clockwise triples.
    det.partial_cmp(&0.0).unwrap_or(Ordering::Equal)
}

/// Whether `p`, known to be collinear with `a` and `b`, lies on the closed segment `a b`.
fn on_collinear_segment(a: Vec2, b: Vec2, p: Vec2) -> bool {
    a.x.min(b.x) <= p.x && p.x <= a.x.max(b.x) && a.y.min(b.y) <= p.y && p.y <= a.y.max(b.y)
}

/// Whether `p` lies on the closed segment `a b`, exactly.
pub fn point_on_segment(a: Vec2, b: Vec2, p: Vec2) -> bool {
    orient(a, b, p) == Ordering::Equal && on_collinear_segment(a, b, p)
}

/// Whether the closed segments `a b` and `c d` share at least one point, exactly.
///
/// The textbook test (Cormen et al., "Introduction to Algorithms", §33.1): the segments meet
/// when each one's endpoints lie on different sides of the other's line, or when an endpoint
/// lies on the other segment.
pub fn segments_intersect(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> bool {
    let o1 = orient(a, b, c);
    let o2 = orient(a, b, d);
    let o3 = orient(c, d, a);
    let o4 = orient(c, d, b);
    if o1 != o2 && o3 != o4 {
        return true;
    }
    (o1 == Ordering::Equal && on_collinear_segment(a, b, c))
        || (o2 == Ordering::Equal && on_collinear_segment(a, b, d))
        || (o3 == Ordering::Equal && on_collinear_segment(c, d, a))
        || (o4 == Ordering::Equal && on_collinear_segment(c, d, b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orientation_of_exactly_collinear_points_is_equal() {
        // 0.1 + 0.2 != 0.3 in floating point, but these three points are exactly collinear
        // (they lie on y = x with the same doubles on both axes).
        let a = Vec2::new(0.1, 0.1);
        let b = Vec2::new(0.2, 0.2);
        let c = Vec2::new(0.3, 0.3);
        assert_eq!(orient(a, b, c), Ordering::Equal);
        assert_eq!(orient(Vec2::ZERO, Vec2::new(1.0, 0.0), Vec2::new(0.0, 1.0)), Ordering::Greater);
    }

    #[test]
    fn touching_segments_intersect() {
        let o = Vec2::ZERO;
        let x = Vec2::new(1.0, 0.0);
        // T-junction: the second segment ends on the first.
        assert!(segments_intersect(o, Vec2::new(2.0, 0.0), x, Vec2::new(1.0, 1.0)));
        // Shared endpoint only.
        assert!(segments_intersect(o, x, x, Vec2::new(2.0, 5.0)));
        // Collinear overlap.
        assert!(segments_intersect(o, Vec2::new(2.0, 0.0), x, Vec2::new(3.0, 0.0)));
        // Collinear, disjoint.
        assert!(!segments_intersect(o, x, Vec2::new(1.5, 0.0), Vec2::new(3.0, 0.0)));
        // Proper crossing.
        assert!(segments_intersect(
            Vec2::new(0.0, -1.0),
            Vec2::new(0.0, 1.0),
            Vec2::new(-1.0, 0.0),
            x
        ));
        // Parallel, apart.
        assert!(!segments_intersect(o, x, Vec2::new(0.0, 1.0), Vec2::new(1.0, 1.0)));
    }
}
