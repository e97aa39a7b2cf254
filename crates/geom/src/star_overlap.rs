//! The intersection area of two polygons that are both star-shaped about one point, in
//! O(n + m), by sweeping the angle around that point.
//!
//! Around a common centre c, each polygon is a radial function r(phi) that is linear along
//! each edge; the intersection is the star region under min(r_P, r_Q). Between consecutive
//! vertex directions of either polygon both boundaries are single edges, so the area of each
//! wedge is one or two triangles from c. Clipping a 256-vertex star against each triangle of
//! another costs n * m; this costs n + m.

use crate::Vec2;
use crate::predicates::orient;
use std::cmp::Ordering;

/// Whether `ring` (counter-clockwise) is strictly star-shaped about `c`: every edge turns
/// counter-clockwise as seen from `c`. For a simple ring this makes `c` an interior point
/// from which every ray meets the boundary once.
pub(crate) fn is_star_about(ring: &[Vec2], c: Vec2) -> bool {
    let n = ring.len();
    (0..n)
        .all(|i| orient(c, ring[i], ring[if i + 1 == n { 0 } else { i + 1 }]) == Ordering::Greater)
}

/// Whether the sweep can order `ring`'s vertices about `c` in floating point: their computed
/// angles rise strictly around the ring but for one wrap. A ring star-shaped about `c`
/// exactly ([`is_star_about`]) can still have two vertices whose directions from `c` round to
/// one (a vertex 1e-47 m from another, 1e-11 m from `c`: found by fuzzing); the sweep would
/// misorder them, so the caller clips instead.
pub(crate) fn angles_rise_about(ring: &[Vec2], c: Vec2) -> bool {
    let angle = |v: Vec2| crate::hull::diamond_angle(v - c);
    let n = ring.len();
    let descents = (0..n)
        .filter(|&i| {
            let (a, b) = (angle(ring[i]), angle(ring[if i + 1 == n { 0 } else { i + 1 }]));
            a >= b
        })
        .count();
    descents == 1
}

/// One polygon seen from the centre: its vertices from the one of smallest angle on.
struct Fan<'a> {
    ring: &'a [Vec2],
    first: usize,
}

impl Fan<'_> {
    /// Sorted vertex `k`, for `k` up to twice the length (integer division is the slowest
    /// step of the sweep otherwise).
    fn vertex(&self, k: usize) -> Vec2 {
        let n = self.ring.len();
        let mut i = self.first + k;
        while i >= n {
            i -= n;
        }
        self.ring[i]
    }

    /// The sorted index after `k`.
    fn next(&self, k: usize) -> usize {
        if k + 1 == self.ring.len() { 0 } else { k + 1 }
    }

    /// The edge starting at sorted vertex `k`.
    fn edge(&self, k: usize) -> (Vec2, Vec2) {
        (self.vertex(k), self.vertex(k + 1))
    }
}

/// Where the ray from `c` through `towards` meets the line of the edge `(a, b)`.
fn ray_meets(c: Vec2, towards: Vec2, (a, b): (Vec2, Vec2)) -> Vec2 {
    let d = towards - c;
    let e = b - a;
    let t = (a - c).cross(e) / d.cross(e);
    c + d * t
}

/// Where the lines of two edges meet (they cross inside a wedge, so they are not parallel).
fn lines_meet((a, b): (Vec2, Vec2), (p, q): (Vec2, Vec2)) -> Vec2 {
    let e = b - a;
    let f = q - p;
    let t = (p - a).cross(f) / e.cross(f);
    a + e * t
}

/// The area of `p ∩ q`, both counter-clockwise simple rings strictly star-shaped about `c`
/// (checked by the caller with [`is_star_about`]).
pub(crate) fn star_intersection_area(p: &[Vec2], q: &[Vec2], c: Vec2) -> f64 {
    // Any angle-like key that increases with the angle orders the directions; the diamond
    // angle needs a division, not an atan2.
    let angle = |v: Vec2| crate::hull::diamond_angle(v - c);
    let first = |ring: &[Vec2]| {
        (0..ring.len()).min_by(|&i, &j| angle(ring[i]).total_cmp(&angle(ring[j]))).unwrap_or(0)
    };
    let fans = [Fan { ring: p, first: first(p) }, Fan { ring: q, first: first(q) }];
    // Every vertex direction of both, in angle order: (angle, owner, sorted index). Each
    // fan is already in angle order from its first vertex, so a merge suffices.
    let angles: [Vec<f64>; 2] = [0, 1]
        .map(|owner| (0..fans[owner].ring.len()).map(|k| angle(fans[owner].vertex(k))).collect());
    let mut events: Vec<(f64, usize, usize)> = Vec::with_capacity(p.len() + q.len());
    let (mut i, mut j) = (0, 0);
    while i < angles[0].len() || j < angles[1].len() {
        let take_p = j == angles[1].len() || (i < angles[0].len() && angles[0][i] <= angles[1][j]);
        if take_p {
            events.push((angles[0][i], 0, i));
            i += 1;
        } else {
            events.push((angles[1][j], 1, j));
            j += 1;
        }
    }
    // Before the first vertex of a polygon is passed, its wrapping edge (last to first)
    // spans the wedge.
    let mut current = [p.len() - 1, q.len() - 1];
    let mut twice_area = 0.0f64;
    for (i, &(_, owner, k)) in events.iter().enumerate() {
        current[owner] = k;
        let (_, next_owner, next_k) = events[if i + 1 == events.len() { 0 } else { i + 1 }];
        let start_dir = fans[owner].vertex(k);
        let end_dir = fans[next_owner].vertex(next_k);
        // Each polygon's boundary at the wedge's two sides; a polygon's own vertex is exact.
        let at = |side_owner: usize, side_k: usize, dir: Vec2, who: usize| {
            if side_owner == who
                && (side_k == current[who] || side_k == fans[who].next(current[who]))
            {
                fans[who].vertex(side_k)
            } else {
                ray_meets(c, dir, fans[who].edge(current[who]))
            }
        };
        let a = [at(owner, k, start_dir, 0), at(owner, k, start_dir, 1)];
        let b = [at(next_owner, next_k, end_dir, 0), at(next_owner, next_k, end_dir, 1)];
        let r2 = |v: Vec2| (v - c).dot(v - c);
        let inner_a = usize::from(r2(a[1]) < r2(a[0]));
        let inner_b = usize::from(r2(b[1]) < r2(b[0]));
        let triangle = |owner: usize| (a[owner] - c).cross(b[owner] - c);
        twice_area += if inner_a == inner_b {
            triangle(inner_a)
        } else {
            // The boundaries cross inside the wedge. Lines that are parallel to rounding (the
            // same edge in both) have no usable crossing; then either triangle is the area.
            let x = lines_meet(fans[0].edge(current[0]), fans[1].edge(current[1]));
            if x.is_finite() {
                (a[inner_a] - c).cross(x - c) + (x - c).cross(b[inner_b] - c)
            } else {
                triangle(0).min(triangle(1))
            }
        };
    }
    (twice_area / 2.0).max(0.0)
}
