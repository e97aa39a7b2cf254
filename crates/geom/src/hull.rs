//! Convex hulls and their extreme-vertex queries.
//!
//! Sources: A. M. Andrew, "Another efficient algorithm for convex hulls in two dimensions"
//! (1979), the monotone chain; extreme vertices by binary search over edge directions
//! (de Berg et al., "Computational Geometry", ch. 13 exercises).
//!
//! Support distances depend only on the minimum and maximum of a linear function over a
//! shape's vertices, which the convex hull attains; on a hull of many vertices those extremes
//! are found in O(1) on average (a table of edge directions) instead of visiting every vertex.
//! Directions are compared by their "diamond angle", a monotone stand-in for the angle that
//! needs one division instead of an `atan2`.

use crate::predicates::orient;
use crate::{Box2, Polygon, Vec2};
use std::cmp::Ordering;

/// Below this many hull vertices a linear scan is faster than the binary search.
const LINEAR_SCAN_MAX: usize = 12;

/// The convex hull of a finite point list, counter-clockwise, without collinear vertices.
///
/// It may be degenerate: one vertex (all points equal) or two (all collinear).
#[derive(Clone, Debug, PartialEq)]
pub struct ConvexHull {
    vertices: Vec<Vec2>,
    /// Diamond angle of edge i (from vertex i to i+1), made increasing from `edge_angle[0]`
    /// (one turn is 4), so that it can be searched; empty when the linear scan is used.
    edge_angle: Vec<f64>,
    /// For each of `edge_angle.len()` equal slices of the full turn from `edge_angle[0]`, the
    /// number of edges whose angle lies before the slice: the search starts there and
    /// usually steps once or not at all.
    slice_start: Vec<u32>,
    /// A box's hull answers from its centre and half extents instead of its corners.
    box_form: Option<BoxForm>,
}

/// A box as centre, unit axes and half extents: its range along a unit direction d is
/// `c.d +- (hl |u.d| + hw |v.d|)`, equal to the corners' range up to rounding (1e-16 of the
/// box's size) at a third of the cost.
#[derive(Clone, Copy, Debug, PartialEq)]
struct BoxForm {
    center: Vec2,
    u: Vec2,
    v: Vec2,
    half_length: f64,
    half_width: f64,
}

impl BoxForm {
    /// The ranges along `d` and `d.perp()`, sharing the work: since `v = u.perp()`,
    /// `|u . d.perp()| = |v . d|` and `|v . d.perp()| = |u . d|`.
    #[inline(always)]
    fn ranges(&self, origin: Vec2, d: Vec2) -> ((f64, f64), (f64, f64)) {
        let c = self.center - origin;
        let (ud, vd) = (self.u.dot(d).abs(), self.v.dot(d).abs());
        let (mid, mid_perp) = (c.dot(d), c.dot(d.perp()));
        let reach = self.half_length * ud + self.half_width * vd;
        let reach_perp = self.half_length * vd + self.half_width * ud;
        ((mid - reach, mid + reach), (mid_perp - reach_perp, mid_perp + reach_perp))
    }
}

impl ConvexHull {
    /// The hull of `points` (at least one), by Andrew's monotone chain, O(n log n).
    pub fn new(points: &[Vec2]) -> ConvexHull {
        ConvexHull::from_vertices(monotone_chain(points))
    }

    /// The hull of a simple polygon, in O(n) (Melkman's algorithm needs no sort, which matters
    /// for the many 256-vertex star polygons of a frames file).
    pub fn of_polygon(polygon: &Polygon) -> ConvexHull {
        ConvexHull::from_vertices(melkman(polygon.vertices()))
    }

    /// The hull of a box: its corners (fewer when it has no area).
    pub fn of_box(bx: &Box2) -> ConvexHull {
        let mut hull = if bx.area() > 0.0 {
            ConvexHull::from_vertices(bx.corners().to_vec())
        } else {
            ConvexHull::new(&bx.corners())
        };
        let u = Vec2::from_angle(bx.theta());
        hull.box_form = Some(BoxForm {
            center: bx.center(),
            u,
            v: u.perp(),
            half_length: bx.length() / 2.0,
            half_width: bx.width() / 2.0,
        });
        hull
    }

    fn from_vertices(vertices: Vec<Vec2>) -> ConvexHull {
        let n = vertices.len();
        let mut edge_angle = Vec::new();
        if n > LINEAR_SCAN_MAX {
            edge_angle.reserve(n);
            let mut previous = f64::NEG_INFINITY;
            for i in 0..n {
                let mut angle = diamond_angle(vertices[(i + 1) % n] - vertices[i]);
                // Each turn of a convex hull is less than half a turn (2), so only a drop of
                // more than that is the wrap. A smaller drop is rounding between nearly
                // parallel edges (exactly a left turn, but the division does not know): clamp
                // it, or the search would see the rest of the hull a full turn away.
                while angle < previous - HALF_TURN {
                    angle += TURN;
                }
                angle = angle.max(previous);
                edge_angle.push(angle);
                previous = angle;
            }
        }
        let slices = edge_angle.len();
        let slice_start = (0..slices)
            .map(|j| {
                let start = edge_angle[0] + TURN * j as f64 / slices as f64;
                edge_angle.partition_point(|&a| a < start) as u32
            })
            .collect();
        ConvexHull { vertices, edge_angle, slice_start, box_form: None }
    }

    /// The hull's vertices, counter-clockwise.
    pub fn vertices(&self) -> &[Vec2] {
        &self.vertices
    }

    /// `(min, max)` over the hull's vertices of `(p - origin) . dir`, for a unit `dir`.
    #[inline]
    pub fn range_along(&self, origin: Vec2, dir: Vec2) -> (f64, f64) {
        if self.edge_angle.is_empty() {
            return self.vertices.iter().fold(
                (f64::INFINITY, f64::NEG_INFINITY),
                |(lo, hi), &p| {
                    let v = (p - origin).dot(dir);
                    (lo.min(v), hi.max(v))
                },
            );
        }
        let value = |i: usize| (self.vertices[i] - origin).dot(dir);
        // The vertex extreme along d is where the edges turn past d.perp(), a quarter turn
        // (1 in diamond angle) on; the opposite extreme three quarters on.
        let a = diamond_angle(dir);
        (value(self.extreme_index(a + 3.0)), value(self.extreme_index(a + 1.0)))
    }

    /// The ranges along `dir` and along `dir.perp()`, a quarter turn counter-clockwise: both
    /// support distances of a shape. A box answers in closed form, equal to its corners'
    /// values up to rounding; [`ConvexHull::vertex_ranges_along`] gives the corners' own.
    #[inline(always)]
    pub fn ranges_along(&self, origin: Vec2, dir: Vec2) -> ((f64, f64), (f64, f64)) {
        match &self.box_form {
            Some(b) => b.ranges(origin, dir),
            None => self.vertex_ranges_along(origin, dir),
        }
    }

    /// As [`ConvexHull::ranges_along`], but every value is `(p - origin) . dir` of a vertex,
    /// evaluated as written: bit for bit what the definition computes on the same vertices.
    #[inline(never)]
    pub fn vertex_ranges_along(&self, origin: Vec2, dir: Vec2) -> ((f64, f64), (f64, f64)) {
        let perp = dir.perp();
        if !self.edge_angle.is_empty() {
            return self.searched_ranges(origin, dir);
        }
        let mut r = ((f64::INFINITY, f64::NEG_INFINITY), (f64::INFINITY, f64::NEG_INFINITY));
        for &p in &self.vertices {
            let d = p - origin;
            let (a, b) = (d.dot(dir), d.dot(perp));
            r = ((r.0.0.min(a), r.0.1.max(a)), (r.1.0.min(b), r.1.1.max(b)));
        }
        r
    }

    /// [`ConvexHull::vertex_ranges_along`] on a large hull, by four searches. Kept out of line
    /// so that the small-hull and box paths stay small enough to inline.
    #[inline(never)]
    fn searched_ranges(&self, origin: Vec2, dir: Vec2) -> ((f64, f64), (f64, f64)) {
        let perp = dir.perp();
        // One diamond angle serves all four searches: the keys are a quarter turn apart (the
        // turn of `perp` is exact in diamond angle up to one rounding).
        let a = diamond_angle(dir);
        let value = |i: usize, d: Vec2| (self.vertices[i] - origin).dot(d);
        let along =
            (value(self.extreme_index(a + 3.0), dir), value(self.extreme_index(a + 1.0), dir));
        let across = (value(self.extreme_index(a), perp), value(self.extreme_index(a + 2.0), perp));
        (along, across)
    }

    /// The vertex between the last edge whose direction comes before the diamond angle `key`
    /// and the first one after it (the vertex extreme along the direction a quarter turn
    /// before `key`).
    ///
    /// Rounding in the edge angles can only put the answer one vertex off when the edge
    /// between the two is parallel to `key` to rounding, and then both project to the same
    /// value to rounding (about 1e-16 of the shape's size): no guard is needed.
    #[inline]
    fn extreme_index(&self, key: f64) -> usize {
        let n = self.edge_angle.len();
        let first = self.edge_angle[0];
        // `key` is in [0, 7) and the first edge's angle in [0, 4) (it is the unwrapped start).
        let mut offset = key - first;
        while offset >= TURN {
            offset -= TURN;
        }
        if offset < 0.0 {
            offset += TURN;
        }
        let key = first + offset;
        let slice = ((offset * (n as f64 / TURN)) as usize).min(n - 1);
        let mut idx = self.slice_start[slice] as usize;
        while idx < n && self.edge_angle[idx] < key {
            idx += 1;
        }
        if idx == n { 0 } else { idx }
    }
}

/// A full turn and half a turn in diamond angle.
const TURN: f64 = 4.0;
const HALF_TURN: f64 = 2.0;

/// The diamond angle of a non-zero vector: 0 along +x, 1 along +y, 2 along -x, 3 along -y,
/// linear in between along the diamond |x| + |y| = 1, so strictly increasing with the angle.
#[inline]
pub(crate) fn diamond_angle(d: Vec2) -> f64 {
    if d.y >= 0.0 {
        if d.x >= 0.0 { d.y / (d.x + d.y) } else { 1.0 - d.x / (d.y - d.x) }
    } else if d.x < 0.0 {
        2.0 - d.y / (-d.x - d.y)
    } else {
        3.0 + d.x / (d.x - d.y)
    }
}

/// Melkman's hull of a simple polygon (A. A. Melkman, "On-line construction of the convex
/// hull of a simple polyline", 1987), counter-clockwise, with exact orientation; drops
/// collinear points.
fn melkman(ring: &[Vec2]) -> Vec<Vec2> {
    let n = ring.len();
    // Start at a vertex whose turn is not straight (a simple polygon has one).
    let Some(k) =
        (0..n).find(|&k| orient(ring[k], ring[(k + 1) % n], ring[(k + 2) % n]) != Ordering::Equal)
    else {
        return monotone_chain(ring);
    };
    let at = |i: usize| ring[(k + i) % n];
    let left = |a: Vec2, b: Vec2, c: Vec2| orient(a, b, c) == Ordering::Greater;
    let (a, b, c) = (at(0), at(1), at(2));
    let mut deque: std::collections::VecDeque<Vec2> =
        if left(a, b, c) { [c, a, b, c].into() } else { [c, b, a, c].into() };
    for i in 3..n {
        let p = at(i);
        let top = deque.len() - 1;
        if left(deque[top - 1], deque[top], p) && left(deque[0], deque[1], p) {
            continue;
        }
        while deque.len() >= 2 && !left(deque[deque.len() - 2], deque[deque.len() - 1], p) {
            deque.pop_back();
        }
        deque.push_back(p);
        while deque.len() >= 2 && !left(p, deque[0], deque[1]) {
            deque.pop_front();
        }
        deque.push_front(p);
    }
    deque.pop_back();
    deque.into()
}

/// Andrew's monotone chain with exact orientation; drops collinear points.
fn monotone_chain(points: &[Vec2]) -> Vec<Vec2> {
    let mut sorted: Vec<Vec2> = points.to_vec();
    sorted.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    sorted.dedup();
    if sorted.len() <= 2 {
        return sorted;
    }
    let mut hull = half_hull(sorted.iter().copied());
    hull.extend(half_hull(sorted.iter().rev().copied()));
    if hull.len() < 3 {
        // All points collinear: both chains collapse to the two extremes.
        return vec![sorted[0], sorted[sorted.len() - 1]];
    }
    hull
}

/// One chain of the monotone chain, without its last point (the next chain's first).
fn half_hull(points: impl Iterator<Item = Vec2>) -> Vec<Vec2> {
    let mut chain: Vec<Vec2> = Vec::new();
    for p in points {
        while chain.len() >= 2
            && orient(chain[chain.len() - 2], chain[chain.len() - 1], p) != Ordering::Greater
        {
            chain.pop();
        }
        chain.push(p);
    }
    chain.pop();
    chain
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A car outline from a generated frames file (see the test that uses it).
    const RAW: [[f64; 2]; 32] = [
        [3.5142853552338624, 1.0375284290102351],
        [3.617873343634932, 1.503616118009383],
        [3.4281038921155806, 1.955038774137292],
        [2.642566609796349, 2.1296244343254567],
        [2.2174368960857382, 2.2241095127607404],
        [1.933374303039561, 2.2872424237733266],
        [1.7159622068126832, 2.3355622619363188],
        [1.5316491313907878, 2.3765258427594196],
        [1.3613660534342895, 2.4143712566602535],
        [1.1910829754777912, 2.452216670561088],
        [1.0067699000558956, 2.4931802513841888],
        [0.7893578038290184, 2.541500089547181],
        [0.5052952107828409, 2.604633000559767],
        [0.08016549707223009, 2.699118078995051],
        [-0.7053717852470012, 2.873703739183215],
        [-1.0684887477632405, 2.5451600880065235],
        [-1.17207673616431, 2.079072399007375],
        [-1.2756647245653796, 1.6129847100082266],
        [-1.0858952730460292, 1.161562053880318],
        [-0.30035799072679725, 0.9869763936921536],
        [0.12477172298381412, 0.8924913152568698],
        [0.40883431602999154, 0.8293584042442835],
        [0.6262464122568685, 0.7810385660812913],
        [0.8105594876787642, 0.7400749852581907],
        [0.9808425656352628, 0.7022295713573564],
        [1.1511256435917614, 0.664384157456522],
        [1.335438719013657, 0.6234205766334214],
        [1.5528508152405338, 0.5751007384704293],
        [1.8369134082867111, 0.5119678274578434],
        [2.2620431219973223, 0.4174827490225592],
        [3.04758040431655, 0.24289708883439576],
        [3.410697366832793, 0.5714407400110862],
    ];

    fn circle(n: usize, r: f64) -> Vec<Vec2> {
        (0..n).map(|i| Vec2::from_angle(i as f64 * std::f64::consts::TAU / n as f64) * r).collect()
    }

    #[test]
    fn hull_of_square_with_inner_and_edge_points() {
        let pts = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(2.0, 2.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 2.0),
        ];
        let h = ConvexHull::new(&pts);
        assert_eq!(h.vertices().len(), 4);
    }

    #[test]
    fn melkman_agrees_with_the_monotone_chain_on_non_convex_polygons() {
        // Star polygons with radii from a fixed irregular sequence: far from convex.
        for seed in 0..50u32 {
            let n = 5 + (seed as usize * 7) % 120;
            let pts: Vec<Vec2> = (0..n)
                .map(|i| {
                    let r = 1.0
                        + 0.6
                            * (((i as u32).wrapping_mul(2654435761u32) ^ seed.wrapping_mul(40503))
                                % 1000) as f64
                            / 1000.0;
                    Vec2::from_angle(i as f64 * std::f64::consts::TAU / n as f64 + seed as f64) * r
                })
                .collect();
            let poly = Polygon::new(&pts).unwrap();
            let mut fast = melkman(poly.vertices());
            let mut slow = monotone_chain(poly.vertices());
            let key = |v: &mut Vec<Vec2>| {
                let first = (0..v.len())
                    .min_by(|&a, &b| v[a].x.total_cmp(&v[b].x).then(v[a].y.total_cmp(&v[b].y)))
                    .unwrap();
                v.rotate_left(first);
            };
            key(&mut fast);
            key(&mut slow);
            assert_eq!(fast, slow, "seed {seed}");
        }
    }

    #[test]
    fn nearly_parallel_edges_do_not_break_the_search() {
        // Regression: a 32-vertex car outline whose long sides are nearly straight. atan2 of
        // two nearly parallel edges could come out decreasing; the angle list then jumped a
        // full turn and the minimum lat came out 2.38 m instead of 0.243 m.
        let raw: [[f64; 2]; 32] = RAW;
        let pts: Vec<Vec2> = raw.iter().map(|p| Vec2::new(p[0], p[1])).collect();
        let poly = Polygon::new(&pts).unwrap();
        let mut hull = melkman(poly.vertices());
        for shift in 0..hull.len() {
            hull.rotate_left(1);
            let h = ConvexHull::from_vertices(hull.clone());
            assert!(h.vertices().len() > LINEAR_SCAN_MAX, "the search path is the one under test");
            for k in 0..400 {
                let angle = -7.0 + k as f64 * 0.0351;
                let dir = Vec2::from_angle(angle);
                let scan = pts.iter().map(|&p| p.dot(dir));
                let lo = scan.clone().fold(f64::INFINITY, f64::min);
                let hi = scan.fold(f64::NEG_INFINITY, f64::max);
                assert_eq!(
                    h.range_along(Vec2::ZERO, dir),
                    (lo, hi),
                    "shift {shift}, angle {angle}"
                );
            }
        }
    }

    #[test]
    fn box_form_agrees_with_the_corners() {
        for (i, theta) in [0.0, 0.3, -2.0, 3.1, std::f64::consts::FRAC_PI_2].into_iter().enumerate()
        {
            let b = Box2::new(Vec2::new(3.0, -1.0 + i as f64), 4.6, 1.9, theta).unwrap();
            let hull = ConvexHull::of_box(&b);
            for k in 0..100 {
                let angle = k as f64 * 0.0731;
                let dir = Vec2::from_angle(angle);
                let scan = b
                    .corners()
                    .iter()
                    .map(|&p| (p - Vec2::new(1.0, 2.0)).dot(dir))
                    .collect::<Vec<_>>();
                let (lo, hi) = hull.range_along(Vec2::new(1.0, 2.0), dir);
                assert!((lo - scan.iter().copied().fold(f64::INFINITY, f64::min)).abs() < 1e-14);
                assert!(
                    (hi - scan.iter().copied().fold(f64::NEG_INFINITY, f64::max)).abs() < 1e-14
                );
            }
        }
    }

    #[test]
    fn degenerate_hulls() {
        assert_eq!(ConvexHull::new(&[Vec2::new(1.0, 1.0); 3]).vertices().len(), 1);
        let line = [Vec2::new(0.0, 0.0), Vec2::new(1.0, 1.0), Vec2::new(3.0, 3.0)];
        assert_eq!(ConvexHull::new(&line).vertices(), &[Vec2::new(0.0, 0.0), Vec2::new(3.0, 3.0)]);
    }

    #[test]
    fn binary_search_agrees_with_a_scan_on_a_256_gon() {
        let pts = circle(256, 2.0);
        let h = ConvexHull::new(&pts);
        assert!(h.vertices().len() > LINEAR_SCAN_MAX);
        let origin = Vec2::new(0.3, -7.0);
        for k in 0..1000 {
            let angle = -10.0 + k as f64 * 0.0201;
            let dir = Vec2::from_angle(angle);
            let scan = pts.iter().map(|&p| (p - origin).dot(dir));
            let lo = scan.clone().fold(f64::INFINITY, f64::min);
            let hi = scan.fold(f64::NEG_INFINITY, f64::max);
            let (glo, ghi) = h.range_along(origin, dir);
            // The search visits exactly the scan's extreme vertex, so the values are equal.
            assert_eq!((glo, ghi), (lo, hi), "angle {angle}");
        }
    }
}
