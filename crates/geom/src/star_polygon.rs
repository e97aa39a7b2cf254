//! StarPoly's shape: a star-shaped polygon given by one radius per fixed direction.
//!
//! Source: Deng et al., "Revisiting 3D Object Detection From an Egocentric Perspective"
//! (NeurIPS 2021), Sec. 4.3 and supplement A; metrics.md, section "StarPoly".

use crate::{GeomError, Polygon, Pose2, Vec2};

/// The paper's default number of directions.
pub const DEFAULT_DIRECTIONS: usize = 256;

/// A star polygon: vertex `i` is `c_i * d_i` in the frame of `center` (the box centre and
/// heading), scaled by `scale_m` metres per unit.
///
/// # Choices
/// The paper scales the box's longest side to 1; `scale_m` carries that factor explicitly so
/// that the radii stay the paper's unitless numbers and the world shape is still exact.
#[derive(Clone, Debug, PartialEq)]
pub struct StarPolygon {
    center: Pose2,
    scale_m: f64,
    directions: Vec<Vec2>,
    radii: Vec<f64>,
}

/// `n` unit directions towards points spaced evenly by arc length along the boundary of the
/// square [-1, 1]^2, starting at (1, 0) (straight ahead) and going counter-clockwise.
pub fn square_directions(n: usize) -> Vec<Vec2> {
    (0..n)
        .map(|i| {
            // Arc length from (1, 0), perimeter 8; the first side is half of the right edge.
            let s = 8.0 * i as f64 / n as f64;
            let q = if s < 1.0 {
                Vec2::new(1.0, s)
            } else if s < 3.0 {
                Vec2::new(2.0 - s, 1.0)
            } else if s < 5.0 {
                Vec2::new(-1.0, 4.0 - s)
            } else if s < 7.0 {
                Vec2::new(s - 6.0, -1.0)
            } else {
                Vec2::new(1.0, s - 8.0)
            };
            q * (1.0 / q.length())
        })
        .collect()
}

/// The wedge of `n` square directions that holds `local` (a point in the star's frame and
/// units): `(r, l)`, the directions on its right and left, consecutive counter-clockwise.
///
/// A point's wedge depends only on its direction, never on the radii, which is what lets
/// the StarPoly losses be written as `b = p / c_l + q / c_r` with `p`, `q` fixed per point
/// (see [`wedge_coefficients`]).
pub fn square_wedge(local: Vec2, n: usize) -> (usize, usize) {
    // Arc length, from (1, 0) counter-clockwise, of the point where the ray to `local` meets
    // the square [-1, 1]^2; the directions sit at arc lengths 8 i / n. The side is chosen by
    // which coordinate is the larger, never by comparing a quotient with 1: `y * (1 / y)` can
    // round below 1, which once sent half of the points on the top and bottom sides to the
    // wedge at a corner.
    let (ax, ay) = (local.x.abs(), local.y.abs());
    let s = if ax == 0.0 && ay == 0.0 {
        0.0
    } else if ax >= ay {
        let t = local.y / ax;
        match (local.x > 0.0, t >= 0.0) {
            (true, true) => t,
            (true, false) => 8.0 + t,
            (false, _) => 4.0 - t,
        }
    } else {
        let t = local.x / ay;
        if local.y > 0.0 { 2.0 - t } else { 6.0 + t }
    };
    let r = ((s * n as f64 / 8.0).floor() as usize) % n;
    (r, (r + 1) % n)
}

/// For `local` in the wedge `(r, l)` of `directions`: `(p, q)` with `local = p d_l + q d_r`,
/// so that metrics.md's `b(x)` for radii `c` is `p / c_l + q / c_r`.
pub fn wedge_coefficients(local: Vec2, directions: &[Vec2], (r, l): (usize, usize)) -> (f64, f64) {
    let (d_l, d_r) = (directions[l], directions[r]);
    let det = d_l.cross(d_r);
    (local.cross(d_r) / det, d_l.cross(local) / det)
}

impl StarPolygon {
    /// A star polygon with the square directions for `radii.len()` (at least 3) radii.
    pub fn new(center: Pose2, scale_m: f64, radii: Vec<f64>) -> Result<StarPolygon, GeomError> {
        let valid_radii = radii.len() >= 3 && radii.iter().all(|r| r.is_finite() && *r >= 0.0);
        if !(valid_radii && scale_m.is_finite() && scale_m > 0.0) {
            return Err(GeomError::InvalidStarPolygon);
        }
        Ok(StarPolygon { center, scale_m, directions: square_directions(radii.len()), radii })
    }

    /// The centre `h` (box centre and heading).
    pub fn center(&self) -> Pose2 {
        self.center
    }

    /// The unit directions `d_i`, in the box frame.
    pub fn directions(&self) -> &[Vec2] {
        &self.directions
    }

    /// The radii `c_i`.
    pub fn radii(&self) -> &[f64] {
        &self.radii
    }

    /// Metres per unit of radius.
    pub fn scale_m(&self) -> f64 {
        self.scale_m
    }

    /// The vertices in the world frame.
    pub fn world_vertices(&self) -> Vec<Vec2> {
        let u = self.center.heading();
        let v = u.perp();
        self.directions
            .iter()
            .zip(&self.radii)
            .map(|(d, &r)| {
                let local = *d * (r * self.scale_m);
                self.center.position + u * local.x + v * local.y
            })
            .collect()
    }

    /// The outline as a validated polygon (fails when radii of zero make it degenerate).
    pub fn to_polygon(&self) -> Result<Polygon, GeomError> {
        Polygon::new(&self.world_vertices())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_point_lies_in_its_wedge() {
        // A point is in wedge (r, l) exactly when both its coefficients on d_l and d_r are
        // non-negative. 4,000 points all round at many radii, among them points whose larger
        // coordinate is y, where `y * (1 / y)` rounds below 1 about half the time.
        let dirs = square_directions(256);
        for k in 0..4000 {
            let angle = k as f64 * 0.001_570_796_3 + 0.000_123;
            let x = Vec2::from_angle(angle) * (0.37 + (k % 17) as f64 * 0.113);
            let (r, l) = square_wedge(x, 256);
            assert_eq!(l, (r + 1) % 256);
            let (p, q) = wedge_coefficients(x, &dirs, (r, l));
            assert!(p >= -1e-12 && q >= -1e-12, "{x:?} in wedge {r}: p {p}, q {q}");
        }
        // Straight up and straight down: the directions n/4 and 3n/4 start their wedges.
        assert_eq!(square_wedge(Vec2::new(0.0, 0.7), 256), (64, 65));
        assert_eq!(square_wedge(Vec2::new(0.0, -0.7), 256), (192, 193));
        assert_eq!(square_wedge(Vec2::new(-0.7, 0.0), 256), (128, 129));
        assert_eq!(square_wedge(Vec2::ZERO, 256), (0, 1));
    }

    #[test]
    fn square_directions_start_ahead_and_go_counter_clockwise() {
        let d = square_directions(8);
        // Eight points on the perimeter 8: (1,0), (1,1), (0,1), (-1,1), (-1,0), ...
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let want =
            [(1.0, 0.0), (s, s), (0.0, 1.0), (-s, s), (-1.0, 0.0), (-s, -s), (0.0, -1.0), (s, -s)];
        for (got, want) in d.iter().zip(want) {
            assert!((got.x - want.0).abs() < 1e-15 && (got.y - want.1).abs() < 1e-15, "{got:?}");
        }
    }

    #[test]
    fn the_256_directions_point_at_evenly_spaced_points_of_the_square() {
        // Each direction meets the square's boundary at q = d / max(|d.x|, |d.y|); walking the
        // perimeter from (1, 0) counter-clockwise, consecutive q are 8 / 256 apart along it
        // (on one side, or split across a corner).
        let q: Vec<Vec2> =
            square_directions(256).iter().map(|d| *d * (1.0 / d.x.abs().max(d.y.abs()))).collect();
        let arc = |p: Vec2| {
            if p.x >= 1.0 - 1e-12 && p.y >= 0.0 {
                p.y
            } else if p.y >= 1.0 - 1e-12 {
                2.0 - p.x
            } else if p.x <= -1.0 + 1e-12 {
                4.0 - p.y
            } else if p.y <= -1.0 + 1e-12 {
                6.0 + p.x
            } else {
                8.0 + p.y
            }
        };
        for (i, p) in q.iter().enumerate() {
            assert!((arc(*p) - 8.0 * i as f64 / 256.0).abs() < 1e-12, "direction {i}: {p:?}");
        }
    }

    #[test]
    fn unit_radii_on_256_directions_make_a_valid_star() {
        let star = StarPolygon::new(Pose2::new(3.0, 1.0, 0.4), 2.0, vec![1.0; DEFAULT_DIRECTIONS])
            .unwrap();
        let poly = star.to_polygon().unwrap();
        assert_eq!(poly.vertices().len(), 256);
        // Radius 1 in the unit-direction sense traces a circle of radius 2 m: area just below
        // pi * 4 (an inscribed 256-gon loses about 0.03%).
        assert!((poly.area() - std::f64::consts::PI * 4.0).abs() < 4e-3, "{}", poly.area());
    }
}
