//! Regions with area, and the exact area of their intersection.
//!
//! Sources: I. E. Sutherland and G. W. Hodgman, "Reentrant polygon clipping" (1974);
//! ear clipping after H. ElGindy, H. Everett and G. T. Toussaint, "Slicing an ear using
//! prune-and-search" (1993).
//!
//! Sutherland-Hodgman clipping of any simple polygon, convex or not, against a convex one
//! yields a ring whose shoelace area is exactly the area of the intersection (the ring may
//! contain zero-width bridges, which add nothing). So the intersection of two simple polygons
//! is the sum, over the triangles of one of them, of the other clipped by that triangle. This
//! is exact up to rounding (about 1e-15 relative), also on the degenerate input that breaks
//! general polygon boolean operations: identical shapes, shared edges, touching corners.

use crate::polygon::signed_area;
use crate::predicates::orient;
use crate::star_overlap::{angles_rise_about, is_star_about, star_intersection_area};
use crate::{Box2, Polygon, Vec2};
use std::cell::RefCell;
use std::cmp::Ordering;

/// A shape with an area: what IoU compares (metrics.md "IoU", exact rules 2 and 16).
#[derive(Clone, Copy, Debug)]
pub enum Region<'a> {
    /// An oriented box, possibly of zero area.
    Box(&'a Box2),
    /// A validated simple polygon.
    Polygon(&'a Polygon),
}

impl Region<'_> {
    /// Area in square metres.
    pub fn area(&self) -> f64 {
        match self {
            Region::Box(b) => b.area(),
            Region::Polygon(p) => p.area(),
        }
    }
}

/// The area of `a ∩ b`, in square metres.
pub fn intersection_area(a: Region<'_>, b: Region<'_>) -> f64 {
    match (a, b) {
        (Region::Box(x), Region::Box(y)) => box_box(x, y),
        (Region::Box(x), Region::Polygon(p)) | (Region::Polygon(p), Region::Box(x)) => {
            if x.area() == 0.0 { 0.0 } else { clip_area(p.vertices(), &x.corners()) }
        }
        (Region::Polygon(p), Region::Polygon(q)) => polygon_polygon(p, q),
    }
}

/// Intersection over union, `area(a ∩ b) / (area(a) + area(b) - area(a ∩ b))`; `None` when
/// the union has area 0 (metrics.md, exact rule 2).
pub fn iou(a: Region<'_>, b: Region<'_>) -> Option<f64> {
    let inter = intersection_area(a, b);
    let union = a.area() + b.area() - inter;
    if union > 0.0 { Some((inter / union).clamp(0.0, 1.0)) } else { None }
}

fn box_box(x: &Box2, y: &Box2) -> f64 {
    if x.area() == 0.0 || y.area() == 0.0 {
        return 0.0;
    }
    // Cheap rejection: the circumscribed circles are apart.
    let rx = 0.5 * (x.length() * x.length() + x.width() * x.width()).sqrt();
    let ry = 0.5 * (y.length() * y.length() + y.width() * y.width()).sqrt();
    if (x.center() - y.center()).length() > (rx + ry) * (1.0 + 1e-12) {
        return 0.0;
    }
    clip_area(&x.corners(), &y.corners())
}

fn polygon_polygon(p: &Polygon, q: &Polygon) -> f64 {
    if !bounds_overlap(p.min(), p.max(), q.min(), q.max()) {
        return 0.0;
    }
    // A small convex one (a box given as a polygon): clipping is cheapest and exact also on
    // shared edges.
    if q.is_convex() && q.vertices().len() <= SMALL {
        return clip_area(p.vertices(), q.vertices());
    }
    if p.is_convex() && p.vertices().len() <= SMALL {
        return clip_area(q.vertices(), p.vertices());
    }
    // Star polygons about a common point (StarPoly shapes and outlines near one centre).
    for c in [q.centroid(), p.centroid()] {
        if is_star_about(p.vertices(), c)
            && is_star_about(q.vertices(), c)
            && angles_rise_about(p.vertices(), c)
            && angles_rise_about(q.vertices(), c)
        {
            return star_intersection_area(p.vertices(), q.vertices(), c);
        }
    }
    if q.is_convex() {
        return clip_area(p.vertices(), q.vertices());
    }
    if p.is_convex() {
        return clip_area(q.vertices(), p.vertices());
    }
    // Triangulate the smaller one and clip the larger by each of its triangles.
    let (cut, clipped) = if p.vertices().len() <= q.vertices().len() { (p, q) } else { (q, p) };
    let (lo, hi) = (clipped.min(), clipped.max());
    triangulate(cut)
        .iter()
        .filter(|t| {
            let tlo = Vec2::new(t[0].x.min(t[1].x).min(t[2].x), t[0].y.min(t[1].y).min(t[2].y));
            let thi = Vec2::new(t[0].x.max(t[1].x).max(t[2].x), t[0].y.max(t[1].y).max(t[2].y));
            bounds_overlap(tlo, thi, lo, hi)
        })
        .map(|t| clip_area(clipped.vertices(), t))
        .sum()
}

/// Up to this many vertices, a convex polygon is clipped against directly.
const SMALL: usize = 8;

fn bounds_overlap(alo: Vec2, ahi: Vec2, blo: Vec2, bhi: Vec2) -> bool {
    alo.x <= bhi.x && blo.x <= ahi.x && alo.y <= bhi.y && blo.y <= ahi.y
}

thread_local! {
    /// Scratch rings for clipping, reused so that a box-box IoU allocates nothing.
    static SCRATCH: RefCell<(Vec<Vec2>, Vec<Vec2>)> = const { RefCell::new((Vec::new(), Vec::new())) };
}

/// Area of `subject` (any simple ring) clipped by the convex counter-clockwise ring `clip`.
fn clip_area(subject: &[Vec2], clip: &[Vec2]) -> f64 {
    SCRATCH.with(|scratch| {
        let (input, output) = &mut *scratch.borrow_mut();
        output.clear();
        output.extend_from_slice(subject);
        let n = clip.len();
        for i in 0..n {
            let a = clip[i];
            let b = clip[(i + 1) % n];
            if a == b {
                continue;
            }
            std::mem::swap(input, output);
            output.clear();
            let edge = b - a;
            let side = |p: Vec2| edge.cross(p - a);
            let Some(&last) = input.last() else { break };
            let mut prev = last;
            let mut prev_side = side(prev);
            for &cur in input.iter() {
                let cur_side = side(cur);
                if cur_side >= 0.0 {
                    if prev_side < 0.0 {
                        output.push(crossing(prev, cur, prev_side, cur_side));
                    }
                    output.push(cur);
                } else if prev_side >= 0.0 {
                    output.push(crossing(prev, cur, prev_side, cur_side));
                }
                prev = cur;
                prev_side = cur_side;
            }
            if output.len() < 3 {
                return 0.0;
            }
        }
        signed_area(output).max(0.0)
    })
}

/// Where the segment `p q` meets the clip line, from the two signed distances (of opposite
/// signs, so the denominator is never zero).
fn crossing(p: Vec2, q: Vec2, sp: f64, sq: f64) -> Vec2 {
    let t = sp / (sp - sq);
    p + (q - p) * t
}

/// A triangulation of a simple polygon: a fan from the area centroid when the polygon is
/// star-shaped about it (every fan triangle counter-clockwise), else ear clipping.
pub fn triangulate(polygon: &Polygon) -> Vec<[Vec2; 3]> {
    let v = polygon.vertices();
    let n = v.len();
    let c = polygon.centroid();
    if (0..n).all(|i| orient(c, v[i], v[(i + 1) % n]) == Ordering::Greater) {
        return (0..n).map(|i| [c, v[i], v[(i + 1) % n]]).collect();
    }
    ear_clip(v)
}

/// Ear clipping of a simple counter-clockwise ring, O(n^2).
fn ear_clip(ring: &[Vec2]) -> Vec<[Vec2; 3]> {
    let mut idx: Vec<usize> = (0..ring.len()).collect();
    let mut triangles = Vec::with_capacity(ring.len().saturating_sub(2));
    while idx.len() > 3 {
        let m = idx.len();
        let is_ear = |k: usize| {
            let (a, b, c) = (ring[idx[(k + m - 1) % m]], ring[idx[k]], ring[idx[(k + 1) % m]]);
            match orient(a, b, c) {
                Ordering::Less => false,
                // A straight vertex (simple rings have no spikes) is a zero-area ear.
                Ordering::Equal => true,
                Ordering::Greater => idx.iter().all(|&j| {
                    let p = ring[j];
                    p == a
                        || p == b
                        || p == c
                        || orient(a, b, p) == Ordering::Less
                        || orient(b, c, p) == Ordering::Less
                        || orient(c, a, p) == Ordering::Less
                }),
            }
        };
        // Rounding in a valid ring cannot leave it without an ear, but never loop forever:
        // fall back to the most convex vertex.
        let k = (0..m).find(|&k| is_ear(k)).unwrap_or(0);
        let (a, b, c) = (ring[idx[(k + m - 1) % m]], ring[idx[k]], ring[idx[(k + 1) % m]]);
        if orient(a, b, c) == Ordering::Greater {
            triangles.push([a, b, c]);
        }
        idx.remove(k);
    }
    triangles.push([ring[idx[0]], ring[idx[1]], ring[idx[2]]]);
    triangles
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poly(points: &[(f64, f64)]) -> Polygon {
        Polygon::new(&points.iter().map(|&(x, y)| Vec2::new(x, y)).collect::<Vec<_>>()).unwrap()
    }

    fn bx(x: f64, y: f64, l: f64, w: f64, theta: f64) -> Box2 {
        Box2::new(Vec2::new(x, y), l, w, theta).unwrap()
    }

    #[test]
    fn identical_boxes_have_iou_one() {
        let b = bx(3.0, -2.0, 4.6, 1.9, 0.3);
        let v = iou(Region::Box(&b), Region::Box(&b)).unwrap();
        assert!((v - 1.0).abs() < 1e-12, "{v}");
    }

    #[test]
    fn boxes_sharing_an_edge_overlap_in_zero_area() {
        // Two 3 x 2.1 boxes side by side along x, touching at x = 0: intersection 0, union 12.6.
        let a = bx(-1.5, 0.0, 3.0, 2.1, 0.0);
        let b = bx(1.5, 0.0, 3.0, 2.1, 0.0);
        assert_eq!(intersection_area(Region::Box(&a), Region::Box(&b)), 0.0);
        assert_eq!(iou(Region::Box(&a), Region::Box(&b)), Some(0.0));
    }

    #[test]
    fn half_overlapping_boxes() {
        // 2x2 squares offset by 1 along x: intersection 1 x 2 = 2, union 6, IoU 1/3.
        let a = bx(0.0, 0.0, 2.0, 2.0, 0.0);
        let b = bx(1.0, 0.0, 2.0, 2.0, 0.0);
        assert!((iou(Region::Box(&a), Region::Box(&b)).unwrap() - 1.0 / 3.0).abs() < 1e-15);
    }

    #[test]
    fn rotated_square_in_square() {
        // A square of side 2 and the same square turned 45 degrees: the intersection is a
        // regular octagon of inradius 1, area 8 (sqrt 2 - 1).
        let a = bx(0.0, 0.0, 2.0, 2.0, 0.0);
        let b = bx(0.0, 0.0, 2.0, 2.0, std::f64::consts::FRAC_PI_4);
        let want = 8.0 * (2f64.sqrt() - 1.0);
        assert!((intersection_area(Region::Box(&a), Region::Box(&b)) - want).abs() < 1e-14);
    }

    #[test]
    fn non_convex_against_non_convex() {
        // L of area 3 (2x2 minus the upper-right unit square) against itself and against its
        // mirror image about x = y... which is itself; then against the L turned half a turn
        // about (1, 1): their intersection is the 2x2 square minus both missing corners = 2.
        let l = poly(&[(0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (1.0, 1.0), (1.0, 2.0), (0.0, 2.0)]);
        let turned =
            poly(&[(2.0, 2.0), (0.0, 2.0), (0.0, 1.0), (1.0, 1.0), (1.0, 0.0), (2.0, 0.0)]);
        assert!((intersection_area(Region::Polygon(&l), Region::Polygon(&l)) - 3.0).abs() < 1e-12);
        assert!(
            (intersection_area(Region::Polygon(&l), Region::Polygon(&turned)) - 2.0).abs() < 1e-12
        );
    }

    #[test]
    fn star_sweep_agrees_with_clipping() {
        // Two noisy 256-vertex stars around nearby centres: the angular sweep and the
        // triangle-by-triangle clipping are two exact methods; they agree to rounding.
        let star = |cx: f64, cy: f64, phase: f64| {
            let pts: Vec<Vec2> = (0..256)
                .map(|i| {
                    let a = i as f64 * std::f64::consts::TAU / 256.0;
                    let r = 2.0 + 0.2 * (7.0 * a + phase).sin() + 0.02 * (31.0 * a).cos();
                    Vec2::new(cx + r * a.cos(), cy + r * a.sin())
                })
                .collect();
            Polygon::new(&pts).unwrap()
        };
        for (dx, dy, phase) in [(0.0, 0.0, 0.0), (0.3, -0.2, 1.0), (0.5, 0.2, 2.0), (0.0, 0.0, 0.5)]
        {
            let (p, q) = (star(0.0, 0.0, 0.0), star(dx, dy, phase));
            let c = q.centroid();
            assert!(is_star_about(p.vertices(), c) && is_star_about(q.vertices(), c));
            let sweep = star_intersection_area(p.vertices(), q.vertices(), c);
            let clipped: f64 = triangulate(&q).iter().map(|t| clip_area(p.vertices(), t)).sum();
            assert!((sweep - clipped).abs() < 1e-12 * p.area(), "{sweep} vs {clipped}");
        }
        let p = star(0.0, 0.0, 0.0);
        let whole = star_intersection_area(p.vertices(), p.vertices(), p.centroid());
        assert!((whole - p.area()).abs() < 1e-13 * p.area());
    }

    #[test]
    fn zero_area_boxes() {
        let flat = bx(0.0, 0.0, 2.0, 0.0, 0.0);
        let b = bx(0.0, 0.0, 2.0, 2.0, 0.0);
        assert_eq!(iou(Region::Box(&flat), Region::Box(&b)), Some(0.0));
        assert_eq!(iou(Region::Box(&flat), Region::Box(&flat)), None);
    }

    #[test]
    fn ear_clipping_covers_a_comb() {
        // A comb with three teeth (not star-shaped about its centroid): 3 x 1 base plus three
        // 0.5 x 2 teeth = 3 + 3 = 6.
        let comb = poly(&[
            (0.0, 0.0),
            (3.0, 0.0),
            (3.0, 3.0),
            (2.5, 3.0),
            (2.5, 1.0),
            (1.75, 1.0),
            (1.75, 3.0),
            (1.25, 3.0),
            (1.25, 1.0),
            (0.5, 1.0),
            (0.5, 3.0),
            (0.0, 3.0),
        ]);
        let tris = triangulate(&comb);
        let total: f64 = tris.iter().map(|t| signed_area(t)).sum();
        assert!((total - comb.area()).abs() < 1e-12);
        assert_eq!(comb.area(), 6.0);
        assert_eq!(intersection_area(Region::Polygon(&comb), Region::Polygon(&comb)), 6.0);
    }

    /// Found by fuzzing (fuzz/fuzz_targets/geometry.rs): a ring star-shaped about its
    /// centroid exactly, two of whose vertices (1.5e-47 m apart, 9e-12 m from the centroid)
    /// lie in one direction in floating point. The angular sweep misordered them and gave
    /// an intersection with itself of 0; the ring is clipped instead.
    #[test]
    fn a_star_ring_whose_directions_round_together_still_overlaps_itself_whole() {
        let ring = [
            Vec2::new(4.667261458395856e-62, 4.667261458395856e-62),
            Vec2::new(-2.7049442424493675e-11, 4.667461024425733e-62),
            Vec2::new(4.6672614583958596e-62, -2.704944242449323e-11),
            Vec2::new(1.518989816234456e-47, 4.667261458428268e-62),
        ];
        let p = Polygon::new(&ring).unwrap();
        // The triangle of legs 2.7049442424e-11: area half their product.
        assert!(
            (p.area() / (0.5 * 2.7049442424493675e-11 * 2.704944242449323e-11) - 1.0).abs() < 1e-9
        );
        let both = intersection_area(Region::Polygon(&p), Region::Polygon(&p));
        assert!((both / p.area() - 1.0).abs() < 1e-9, "{both} of {}", p.area());
    }
}
