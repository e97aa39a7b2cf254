//! Convex hulls and their extreme-vertex queries.
//!
//! Sources: A. M. Andrew, "Another efficient algorithm for convex hulls in two dimensions"
//! (1979), the monotone chain; extreme vertices by binary search over edge directions
//! (de Berg et al., "Computational Geometry", ch. 13 exercises).
//!
//! Support distances depend only on the minimum and maximum of a linear function over a
//! shape's vertices, which the convex hull attains; on a hull of many vertices those extremes
//! are found in O(log n) instead of visiting every vertex.

use crate::Vec2;
use crate::predicates::orient;
use std::cmp::Ordering;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// Below this many hull vertices a linear scan is faster than the binary search.
const LINEAR_SCAN_MAX: usize = 12;

/// The convex hull of a finite point list, counter-clockwise, without collinear vertices.
///
/// It may be degenerate: one vertex (all points equal) or two (all collinear).
#[derive(Clone, Debug, PartialEq)]
pub struct ConvexHull {
    vertices: Vec<Vec2>,
    /// Direction angle of edge i (from vertex i to i+1), made increasing from `edge_angle[0]`,
    /// so that it can be searched; empty when the linear scan is used.
    edge_angle: Vec<f64>,
}

impl ConvexHull {
    /// The hull of `points` (at least one).
    pub fn new(points: &[Vec2]) -> ConvexHull {
        let vertices = monotone_chain(points);
        let n = vertices.len();
        let mut edge_angle = Vec::new();
        if n > LINEAR_SCAN_MAX {
            edge_angle.reserve(n);
            let mut previous = f64::NEG_INFINITY;
            for i in 0..n {
                let e = vertices[(i + 1) % n] - vertices[i];
                let mut angle = e.y.atan2(e.x);
                while angle < previous {
                    angle += TAU;
                }
                edge_angle.push(angle);
                previous = angle;
            }
        }
        ConvexHull { vertices, edge_angle }
    }

    /// The hull's vertices, counter-clockwise.
    pub fn vertices(&self) -> &[Vec2] {
        &self.vertices
    }

    /// `(min, max)` over the hull's vertices of `(p - origin) . dir`, where `dir` is the unit
    /// vector at angle `dir_angle`. Both are passed because the caller has the angle for free
    /// and the search needs it.
    pub fn range_along(&self, origin: Vec2, dir: Vec2, dir_angle: f64) -> (f64, f64) {
        let value = |p: Vec2| (p - origin).dot(dir);
        if self.edge_angle.is_empty() {
            let mut lo = f64::INFINITY;
            let mut hi = f64::NEG_INFINITY;
            for &p in &self.vertices {
                let v = value(p);
                lo = lo.min(v);
                hi = hi.max(v);
            }
            return (lo, hi);
        }
        let hi = self.best_near(self.extreme_index(dir_angle), &value, f64::max);
        let lo = self.best_near(self.extreme_index(dir_angle + PI), &value, f64::min);
        (lo, hi)
    }

    /// The vertex whose normal cone holds the direction at `angle`: the one between the last
    /// edge whose direction is before `angle + pi/2` and the first one after it.
    fn extreme_index(&self, angle: f64) -> usize {
        let first = self.edge_angle[0];
        let key = (angle + FRAC_PI_2 - first).rem_euclid(TAU) + first;
        self.edge_angle.partition_point(|&a| a < key) % self.vertices.len()
    }

    /// The best of vertex `i` and its two neighbours: guards the search against an edge whose
    /// computed angle is a rounding error away from the query.
    fn best_near(&self, i: usize, value: &impl Fn(Vec2) -> f64, pick: fn(f64, f64) -> f64) -> f64 {
        let n = self.vertices.len();
        let at = |k: usize| value(self.vertices[k % n]);
        pick(pick(at(i + n - 1), at(i)), at(i + 1))
    }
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

    fn circle(n: usize, r: f64) -> Vec<Vec2> {
        (0..n).map(|i| Vec2::from_angle(i as f64 * TAU / n as f64) * r).collect()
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
            let (glo, ghi) = h.range_along(origin, dir, angle);
            // The search visits exactly the scan's extreme vertex, so the values are equal.
            assert_eq!((glo, ghi), (lo, hi), "angle {angle}");
        }
    }
}
