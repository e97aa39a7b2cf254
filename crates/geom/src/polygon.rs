//! Validated simple polygons.

use crate::predicates::{orient, segments_intersect};
use crate::{GeomError, Vec2};
use std::cmp::Ordering;

/// A simple polygon: at least 3 distinct vertices, not all collinear, a ring that neither
/// crosses nor touches itself (OGC validity of one ring; metrics.md, exact rule 13).
///
/// Built only through [`Polygon::new`], so every `Polygon` in the program is valid and the
/// metrics on it cannot fail.
///
/// # Choices
/// Vertices are stored counter-clockwise (a clockwise input is reversed) with consecutive
/// repeats dropped; consecutive collinear vertices are kept. Area and centroid are computed
/// once here, since every metric needs them.
#[derive(Clone, Debug, PartialEq)]
pub struct Polygon {
    vertices: Vec<Vec2>,
    area: f64,
    centroid: Vec2,
    convex: bool,
    min: Vec2,
    max: Vec2,
}

impl Polygon {
    /// Validates `vertices` (either winding, implicitly closed; an explicit closing vertex is
    /// dropped like any consecutive repeat).
    pub fn new(vertices: &[Vec2]) -> Result<Polygon, GeomError> {
        if let Some(index) = vertices.iter().position(|p| !p.is_finite()) {
            return Err(GeomError::NonFiniteVertex { index });
        }
        crate::point_set::check_range(vertices)?;
        // Keep each vertex's input index so that errors point at the user's own list.
        let mut ring: Vec<(usize, Vec2)> = Vec::with_capacity(vertices.len());
        for (index, &p) in vertices.iter().enumerate() {
            if ring.last().is_none_or(|&(_, q)| q != p) {
                ring.push((index, p));
            }
        }
        while ring.len() > 1 && ring[0].1 == ring[ring.len() - 1].1 {
            ring.pop();
        }
        if ring.len() < 3 {
            return Err(GeomError::TooFewVertices { distinct: ring.len() });
        }
        let a = ring[0].1;
        let far = ring[1].1; // Consecutive repeats are gone, so it differs from `a`.
        if ring.iter().all(|&(_, p)| orient(a, far, p) == Ordering::Equal) {
            return Err(GeomError::Collinear);
        }
        if !is_star_shaped_about_mean(&ring) {
            check_simple(&ring)?;
        }
        let mut points: Vec<Vec2> = ring.into_iter().map(|(_, p)| p).collect();
        let mut area = signed_area(&points);
        if area < 0.0 {
            points.reverse();
            area = -area;
        }
        Ok(Polygon::from_valid_ccw(points, area))
    }

    /// Builds from a ring already known to be simple and counter-clockwise with positive area.
    fn from_valid_ccw(vertices: Vec<Vec2>, area: f64) -> Polygon {
        let n = vertices.len();
        let convex = (0..n).all(|i| {
            orient(vertices[i], vertices[(i + 1) % n], vertices[(i + 2) % n]) != Ordering::Less
        });
        let mut min = vertices[0];
        let mut max = vertices[0];
        for p in &vertices {
            min = Vec2::new(min.x.min(p.x), min.y.min(p.y));
            max = Vec2::new(max.x.max(p.x), max.y.max(p.y));
        }
        let centroid = area_centroid(&vertices, area);
        Polygon { vertices, area, centroid, convex, min, max }
    }

    /// The vertices, counter-clockwise, without a closing repeat.
    pub fn vertices(&self) -> &[Vec2] {
        &self.vertices
    }

    /// Enclosed area in square metres (positive).
    pub fn area(&self) -> f64 {
        self.area
    }

    /// The area centroid (the detection centre of a polygon-only detection, metrics.md rule 4).
    pub fn centroid(&self) -> Vec2 {
        self.centroid
    }

    /// Whether every turn is to the left or straight.
    pub fn is_convex(&self) -> bool {
        self.convex
    }

    /// Lower-left corner of the axis-aligned bounding box.
    pub fn min(&self) -> Vec2 {
        self.min
    }

    /// Upper-right corner of the axis-aligned bounding box.
    pub fn max(&self) -> Vec2 {
        self.max
    }
}

/// Shoelace area, signed (positive counter-clockwise), with the first vertex as
/// origin so that far-from-origin polygons keep their precision (as GEOS does).
pub(crate) fn signed_area(ring: &[Vec2]) -> f64 {
    let o = ring[0];
    let mut twice = 0.0;
    for i in 1..ring.len().saturating_sub(1) {
        twice += (ring[i] - o).cross(ring[i + 1] - o);
    }
    twice / 2.0
}

fn area_centroid(ring: &[Vec2], area: f64) -> Vec2 {
    let o = ring[0];
    let (mut cx, mut cy) = (0.0, 0.0);
    for i in 1..ring.len() - 1 {
        let a = ring[i] - o;
        let b = ring[i + 1] - o;
        let w = a.cross(b);
        cx += (a.x + b.x) * w;
        cy += (a.y + b.y) * w;
    }
    Vec2::new(o.x + cx / (6.0 * area), o.y + cy / (6.0 * area))
}

/// A fast proof of simplicity for the common case of star polygons and convex shapes: every
/// triangle (m, p_i, p_i+1) from the vertex mean m turns the same way, strictly, and the ring
/// winds exactly once around m. Then each ray from m meets the ring once, so it cannot cross
/// or touch itself. A `false` proves nothing; the full check follows.
fn is_star_shaped_about_mean(ring: &[(usize, Vec2)]) -> bool {
    let n = ring.len();
    let sum = ring.iter().fold(Vec2::ZERO, |s, &(_, p)| s + p);
    let m = sum * (1.0 / n as f64);
    let turn = orient(m, ring[0].1, ring[1 % n].1);
    if turn == Ordering::Equal {
        return false;
    }
    let same_turn = (0..n).all(|i| orient(m, ring[i].1, ring[(i + 1) % n].1) == turn);
    // With every turn the same way, the winding number about m is the number of times the
    // ring crosses the ray from m towards +x.
    same_turn
        && crate::point_in_ring_winding(m, &ring.iter().map(|&(_, p)| p).collect::<Vec<_>>()).abs()
            == 1
}

/// Rejects rings that cross or touch themselves.
///
/// Adjacent edges may only share their common vertex (else a zero-width spike); other edges
/// may share nothing. Edges are swept in order of their left end, so that a typical polygon
/// costs about n log n rather than n^2 segment tests.
fn check_simple(ring: &[(usize, Vec2)]) -> Result<(), GeomError> {
    let n = ring.len();
    for i in 0..n {
        let (a, b, c) = (ring[i].1, ring[(i + 1) % n].1, ring[(i + 2) % n].1);
        if orient(a, b, c) == Ordering::Equal && (b - a).dot(c - b) < 0.0 {
            return Err(GeomError::SelfIntersection {
                edge_a: ring[i].0,
                edge_b: ring[(i + 1) % n].0,
                how: "overlap (a zero-width spike)",
            });
        }
    }
    if n == 3 {
        return Ok(());
    }
    let seg = |i: usize| (ring[i].1, ring[(i + 1) % n].1);
    let mut order: Vec<usize> = (0..n).collect();
    let x_lo = |i: usize| seg(i).0.x.min(seg(i).1.x);
    let x_hi = |i: usize| seg(i).0.x.max(seg(i).1.x);
    order.sort_by(|&i, &j| x_lo(i).total_cmp(&x_lo(j)));
    let mut active: Vec<usize> = Vec::new();
    for &i in &order {
        let lo = x_lo(i);
        active.retain(|&j| x_hi(j) >= lo);
        let (a, b) = seg(i);
        let (y_lo, y_hi) = (a.y.min(b.y), a.y.max(b.y));
        for &j in &active {
            let adjacent = (i + 1) % n == j || (j + 1) % n == i;
            if adjacent {
                continue;
            }
            let (c, d) = seg(j);
            if c.y.max(d.y) < y_lo || y_hi < c.y.min(d.y) {
                continue;
            }
            if segments_intersect(a, b, c, d) {
                let (first, second) = if i < j { (i, j) } else { (j, i) };
                return Err(GeomError::SelfIntersection {
                    edge_a: ring[first].0,
                    edge_b: ring[second].0,
                    how: "cross or touch",
                });
            }
        }
        active.push(i);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poly(points: &[(f64, f64)]) -> Result<Polygon, GeomError> {
        Polygon::new(&points.iter().map(|&(x, y)| Vec2::new(x, y)).collect::<Vec<_>>())
    }

    #[test]
    fn unit_square_area_and_centroid_either_winding() {
        let ccw = poly(&[(0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (0.0, 1.0)]).unwrap();
        let cw = poly(&[(0.0, 1.0), (2.0, 1.0), (2.0, 0.0), (0.0, 0.0)]).unwrap();
        assert_eq!(ccw.area(), 2.0);
        assert_eq!(cw.area(), 2.0);
        assert_eq!(ccw.centroid(), Vec2::new(1.0, 0.5));
        assert!(ccw.is_convex() && cw.is_convex());
    }

    #[test]
    fn l_shape_is_not_convex_and_has_its_area() {
        // 2x2 square minus the 1x1 upper-right quarter: area 3, centroid by moments:
        // x = (0.5*2 [left column 1x2, cx 0.5] + 1.5*1 [lower-right 1x1]) / 3 = 2.5 / 3.
        let l = poly(&[(0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (1.0, 1.0), (1.0, 2.0), (0.0, 2.0)])
            .unwrap();
        assert_eq!(l.area(), 3.0);
        assert!(!l.is_convex());
        assert!((l.centroid().x - 2.5 / 3.0).abs() < 1e-15);
    }

    #[test]
    fn explicit_closing_vertex_and_repeats_are_dropped() {
        let p = poly(&[(0.0, 0.0), (1.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 0.0)]).unwrap();
        assert_eq!(p.vertices().len(), 3);
    }

    #[test]
    fn invalid_rings_are_rejected() {
        assert_eq!(
            poly(&[(0.0, 0.0), (1.0, 0.0), (0.0, 0.0)]),
            Err(GeomError::TooFewVertices { distinct: 2 })
        );
        assert_eq!(
            poly(&[(0.0, 0.0), (1.0, 1.0), (2.0, 2.0), (3.0, 3.0)]),
            Err(GeomError::Collinear)
        );
        // Bow tie: edges 0 and 2 cross.
        assert!(matches!(
            poly(&[(0.0, 0.0), (1.0, 1.0), (1.0, 0.0), (0.0, 1.0)]),
            Err(GeomError::SelfIntersection { edge_a: 0, edge_b: 2, .. })
        ));
        // A vertex touching a non-adjacent edge.
        assert!(poly(&[(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (2.0, 0.0), (0.0, 4.0)]).is_err());
        // A zero-width spike: (2, 0) -> (3, 0) -> (2.5, 0) goes back along itself.
        assert!(poly(&[(0.0, 0.0), (3.0, 0.0), (2.5, 0.0), (2.0, 2.0)]).is_err());
        assert!(matches!(
            poly(&[(0.0, 0.0), (f64::NAN, 0.0), (1.0, 1.0)]),
            Err(GeomError::NonFiniteVertex { index: 1 })
        ));
    }

    #[test]
    fn consecutive_collinear_vertices_are_allowed() {
        let p = poly(&[(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (2.0, 1.0), (0.0, 1.0)]).unwrap();
        assert_eq!(p.area(), 2.0);
        assert!(p.is_convex());
    }
}
