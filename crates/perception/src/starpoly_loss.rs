//! The StarPoly losses, exactly as shared/spec/metrics.md (section "StarPoly") writes them:
//! coverage of the aggregated points, accuracy on the visible boundary, tightness.
//!
//! Source: Deng et al. (NeurIPS 2021), Sec. 4.3 and supplement A.

use egolab_geom::{StarPolygon, Vec2, square_wedge};

pub use egolab_starnet::LossWeights;

/// Where `x` (world frame) falls for `star`: the wedge `(r, l)` of consecutive directions that
/// contains it, and `x` in the star's units (box frame divided by the scale).
pub fn wedge(star: &StarPolygon, x: Vec2) -> (usize, usize, Vec2) {
    let local = star.center().to_local(x) * (1.0 / star.scale_m());
    let (r, l) = square_wedge(local, star.radii().len());
    (r, l, local)
}

/// `b(x) = (x × v_r)/(v_l × v_r) + (v_l × x)/(v_l × v_r)` for the wedge containing `x`: at
/// most 1 exactly when `x` lies in the triangle (h, v_l, v_r), 1 on its outer edge.
pub fn b(star: &StarPolygon, x: Vec2) -> f64 {
    let (r, l, local) = wedge(star, x);
    let v_r = star.directions()[r] * star.radii()[r];
    let v_l = star.directions()[l] * star.radii()[l];
    let det = v_l.cross(v_r);
    if det == 0.0 {
        return if local == Vec2::ZERO { 0.0 } else { f64::INFINITY };
    }
    local.cross(v_r) / det + v_l.cross(local) / det
}

/// `L_c`: mean over the aggregated object points of `max(b(x) - 1, 0)` (0 for no points).
pub fn coverage(star: &StarPolygon, points: &[Vec2]) -> f64 {
    mean(points.iter().map(|x| (b(star, *x) - 1.0).max(0.0)), points.len())
}

/// `L_a`: mean over the visible boundary points of `|b(x) - 1|` (0 for no points).
pub fn accuracy(star: &StarPolygon, boundary: &[Vec2]) -> f64 {
    mean(boundary.iter().map(|x| (b(star, *x) - 1.0).abs()), boundary.len())
}

/// `L_t`: mean over the directions of `|c_i|`, each radius in units of the box's longest side
/// (`longest_side_m` metres), as metrics.md has it (the paper scales the longest side to 1).
///
/// # Choices
/// A [`StarPolygon`] keeps its radii in units of its own `scale_m` (egolab's stars use half the
/// longest side, so their radii are near 1); tightness is the one loss that depends on the
/// unit (`b` is a ratio), so it converts: `mean |c_i| * scale_m / longest_side_m`.
pub fn tightness(star: &StarPolygon, longest_side_m: f64) -> f64 {
    mean(star.radii().iter().map(|c| c.abs()), star.radii().len()) * star.scale_m() / longest_side_m
}

/// `L = L_c + w_acc * L_a + w_tight * L_t` for a star of a box whose longest side is
/// `longest_side_m`.
pub fn loss(
    star: &StarPolygon,
    longest_side_m: f64,
    (points, boundary): (&[Vec2], &[Vec2]),
    weights: LossWeights,
) -> f64 {
    coverage(star, points)
        + weights.accuracy * accuracy(star, boundary)
        + weights.tightness * tightness(star, longest_side_m)
}

fn mean(values: impl Iterator<Item = f64>, n: usize) -> f64 {
    if n == 0 { 0.0 } else { values.sum::<f64>() / n as f64 }
}

#[cfg(test)]
mod tests {
    use super::*;
    use egolab_geom::{DEFAULT_DIRECTIONS, Pose2, square_directions};

    /// The star whose vertices lie on the square [-1, 1]^2 (radius |q| along the direction
    /// to q), centred at the origin, scale 1.
    fn square_star() -> StarPolygon {
        let radii = square_directions(DEFAULT_DIRECTIONS)
            .iter()
            .map(|d| 1.0 / d.x.abs().max(d.y.abs()))
            .collect();
        StarPolygon::new(Pose2::ORIGIN, 1.0, radii).unwrap()
    }

    #[test]
    fn b_is_the_fraction_of_the_way_to_the_boundary() {
        let star = square_star();
        // (0.5, 0) is half way to the right edge; (2, 0) twice as far; (1, 0.5) on the edge.
        assert!((b(&star, Vec2::new(0.5, 0.0)) - 0.5).abs() < 1e-12);
        assert!((b(&star, Vec2::new(2.0, 0.0)) - 2.0).abs() < 1e-12);
        assert!((b(&star, Vec2::new(1.0, 0.5)) - 1.0).abs() < 1e-12);
        assert!((b(&star, Vec2::new(-0.3, -0.3)) - 0.3).abs() < 1e-12);
    }

    #[test]
    fn coverage_counts_only_points_outside() {
        // b = 0.5 and 2: mean of max(b - 1, 0) = (0 + 1) / 2.
        let star = square_star();
        let got = coverage(&star, &[Vec2::new(0.5, 0.0), Vec2::new(2.0, 0.0)]);
        assert!((got - 0.5).abs() < 1e-12, "{got}");
    }

    #[test]
    fn accuracy_is_the_mean_distance_of_b_from_one() {
        // b = 1 (on the edge), 0.5 and 2: mean of |b - 1| = (0 + 0.5 + 1) / 3 = 0.5.
        let star = square_star();
        let got = accuracy(&star, &[Vec2::new(1.0, 0.5), Vec2::new(0.5, 0.0), Vec2::new(0.0, 2.0)]);
        assert!((got - 0.5).abs() < 1e-12, "{got}");
    }

    #[test]
    fn tightness_of_the_square_star_is_the_mean_distance_to_the_square() {
        // The mean of |q| over points evenly spaced along the square's perimeter tends to
        // (1/8) * 8 * integral_0^1 sqrt(1 + s^2) ds = (sqrt 2 + asinh 1) / 2 = 1.1477936. The
        // 256 samples fall on each half-edge at s = k / 32, which (pairing the two half-edges
        // at a corner) is the trapezoidal rule with h = 1/32: by Euler-Maclaurin it exceeds the
        // integral by h^2 / 12 * (f'(1) - f'(0)) = (1/32)^2 / 12 / sqrt 2 = 5.755e-5, up to
        // O(h^4).
        let integral = (2f64.sqrt() + 1f64.asinh()) / 2.0;
        let want = integral + (1.0 / 32.0f64).powi(2) / 12.0 / 2f64.sqrt();
        // In units of a longest side of 1 m (the star's own unit, scale 1).
        let got = tightness(&square_star(), 1.0);
        assert!((got - want).abs() < 1e-7, "{got} vs {want}");
        // The square's box [-1, 1]^2 has a longest side of 2: in its units, half of that.
        assert!((tightness(&square_star(), 2.0) - got / 2.0).abs() < 1e-15);
        // The total with the default weights and no points is 0.1 of the tightness.
        let total = loss(&square_star(), 1.0, (&[], &[]), LossWeights::default());
        assert!((total - 0.1 * got).abs() < 1e-15);
    }

    #[test]
    fn b_follows_the_star_pose_and_scale() {
        // The same square star placed at (10, 5), turned a quarter, scale 2: the world point
        // 1 m to its left (its local (0.5, 0) ahead after turning) is half way out.
        let radii = square_star().radii().to_vec();
        let star = StarPolygon::new(Pose2::new(10.0, 5.0, std::f64::consts::FRAC_PI_2), 2.0, radii)
            .unwrap();
        assert!((b(&star, Vec2::new(10.0, 6.0)) - 0.5).abs() < 1e-12);
    }
}
