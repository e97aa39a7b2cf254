//! `starpoly-fit`: a star polygon fitted to one frame's visible points by minimising the
//! StarPoly losses, a learning-free baseline. At inference the aggregated points are unknown,
//! so coverage and accuracy both use this frame's points on the object.

use crate::starpoly::star_scale;
use crate::starpoly_loss::{LossWeights, wedge};
use egolab_geom::{
    Box2, DEFAULT_DIRECTIONS, StarPolygon, Vec2, square_directions, wedge_coefficients,
};

/// Radii never go below this (in units of the scale), so the polygon stays simple.
const MIN_RADIUS: f64 = 0.05;

/// The fit: starting from the box's own radii, projected subgradient descent on
/// `L_c + w_acc L_a + w_tight L_t` over the radii, `ITERATIONS` steps with a decaying step.
pub fn fit(bbox: &Box2, points: &[Vec2], weights: LossWeights) -> StarPolygon {
    const ITERATIONS: usize = 150;
    let scale = star_scale(bbox.length(), bbox.width());
    let unit = scale / bbox.length().max(bbox.width());
    let directions = square_directions(DEFAULT_DIRECTIONS);
    let (hx, hy) = (bbox.length() / 2.0 / scale, bbox.width() / 2.0 / scale);
    let mut radii: Vec<f64> =
        directions.iter().map(|d| (hx / d.x.abs()).min(hy / d.y.abs())).collect();
    let start = StarPolygon::new(bbox.pose(), scale, radii.clone()).expect("positive radii");
    // Each point's wedge and its coefficients: b = p / c_l + q / c_r.
    let terms: Vec<(usize, usize, f64, f64)> = points
        .iter()
        .map(|x| {
            let (r, l, local) = wedge(&start, *x);
            let (p, q) = wedge_coefficients(local, &directions, (r, l));
            (r, l, p, q)
        })
        .collect();
    let n = radii.len();
    let m = points.len().max(1) as f64;
    let mut grad = vec![0.0; n];
    for iteration in 0..ITERATIONS {
        // d L_t / d c_i in the star's units: L_t takes radii in longest sides (`unit`).
        grad.iter_mut().for_each(|g| *g = weights.tightness * unit / n as f64);
        for &(r, l, p, q) in &terms {
            let b = p / radii[l] + q / radii[r];
            // d b / d c_l = -p / c_l^2, d b / d c_r = -q / c_r^2.
            let outside = if b > 1.0 { 1.0 } else { 0.0 };
            let weight = (outside + weights.accuracy * (b - 1.0).signum()) / m;
            grad[l] -= weight * p / (radii[l] * radii[l]);
            grad[r] -= weight * q / (radii[r] * radii[r]);
        }
        let step = 0.5 / (1.0 + iteration as f64 / 10.0);
        let largest = grad.iter().fold(0.0_f64, |a, g| a.max(g.abs())).max(1e-12);
        for (c, g) in radii.iter_mut().zip(&grad) {
            // Normalised steps: the largest move is `step` of a radius.
            *c = (*c - step * 0.1 * g / largest).max(MIN_RADIUS);
        }
    }
    StarPolygon::new(bbox.pose(), scale, radii).expect("radii stay positive")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::starpoly_loss::{coverage, loss};
    use egolab_geom::Vec2;

    #[test]
    fn fitting_points_on_one_side_covers_them_and_lowers_the_loss() {
        // An L of returns on the near corner of a 4 x 2 box; the fit covers them at least as
        // well as the box does and has a lower total loss.
        let bbox = Box2::new(Vec2::ZERO, 4.0, 2.0, 0.0).unwrap();
        let mut points = Vec::new();
        for k in 0..20 {
            points.push(Vec2::new(-1.9 + 0.2 * k as f64, -0.95));
            points.push(Vec2::new(1.95, -0.95 + 0.1 * k as f64));
        }
        let weights = LossWeights::default();
        let start = {
            let scale = star_scale(4.0, 2.0);
            let radii = square_directions(DEFAULT_DIRECTIONS)
                .iter()
                .map(|d| (1.0 / d.x.abs()).min(0.5 / d.y.abs()))
                .collect();
            StarPolygon::new(bbox.pose(), scale, radii).unwrap()
        };
        let fitted = fit(&bbox, &points, weights);
        assert!(coverage(&fitted, &points) < 0.01, "{}", coverage(&fitted, &points));
        let total = |star: &StarPolygon| loss(star, 4.0, (&points, &points), weights);
        assert!(total(&fitted) < total(&start));
        assert!(fitted.to_polygon().is_ok());
    }
}
