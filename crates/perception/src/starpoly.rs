//! StarPoly shapes by noise injection (paper Sec. 4.3): the true outline's radius along each
//! of the paper's square directions, with a small, smooth error where the sensor sees the
//! outline and a larger one where it does not, placed at the detector's box pose.

use egolab_geom::{DEFAULT_DIRECTIONS, Pose2, StarPolygon, Vec2, square_directions};
use egolab_scenario::{StarNoise, draw};
use rand_chacha::ChaCha8Rng;

/// The StarPoly scale of a box: half its longest side, metres per unit of radius, so the
/// square [-1, 1]^2 of the directions spans the box's longest side (the paper scales the
/// longest side to 1; this keeps the radii near 1).
pub fn star_scale(length: f64, width: f64) -> f64 {
    length.max(width) / 2.0
}

/// The radius of `outline` (a ring around the origin) along each unit direction, in units of
/// `scale`: the farthest crossing of the ray from the origin, so a star polygon with these
/// radii contains every vertex it passes.
pub fn outline_radii(outline: &[Vec2], directions: &[Vec2], scale: f64) -> Vec<f64> {
    directions
        .iter()
        .map(|d| {
            let mut far: f64 = 0.0;
            for i in 0..outline.len() {
                let (a, b) = (outline[i], outline[(i + 1) % outline.len()]);
                let edge = b - a;
                let denom = d.cross(edge);
                if denom == 0.0 {
                    continue;
                }
                let t = a.cross(edge) / denom;
                let u = a.cross(*d) / denom;
                if (0.0..=1.0).contains(&u) && t > far {
                    far = t;
                }
            }
            far / scale
        })
        .collect()
}

/// A zero-mean, unit-variance random field over `n` directions round a circle, correlated over
/// about `correlation` directions: white normals smoothed by a circular Gaussian kernel.
fn smooth_field(n: usize, correlation: f64, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let white: Vec<f64> = (0..n).map(|_| draw::standard_normal(rng)).collect();
    let half = (3.0 * correlation).ceil() as i64;
    let kernel: Vec<f64> =
        (-half..=half).map(|k| (-0.5 * (k as f64 / correlation).powi(2)).exp()).collect();
    let norm = kernel.iter().map(|w| w * w).sum::<f64>().sqrt();
    (0..n as i64)
        .map(|i| {
            kernel
                .iter()
                .zip(-half..=half)
                .map(|(w, k)| w * white[(i + k).rem_euclid(n as i64) as usize])
                .sum::<f64>()
                / norm
        })
        .collect()
}

/// The detector's StarPoly for an object with `outline` (its own frame) at `true_pose`, its box
/// of `length` x `width`, reported at `box_pose`, seen from `sensor`. Directions whose outline
/// point faces the sensor take `visible_sd`, the others `occluded_sd`, both times
/// `error_scale` (the preset's growth with range and sparsity); radii never fall below 2% of
/// the scale, so the polygon stays simple.
#[allow(clippy::too_many_arguments)]
pub fn noisy_star(
    outline: &[Vec2],
    true_pose: Pose2,
    (length, width): (f64, f64),
    box_pose: Pose2,
    sensor: Vec2,
    noise: &StarNoise,
    error_scale: f64,
    rng: &mut ChaCha8Rng,
) -> StarPolygon {
    let scale = star_scale(length, width);
    let directions = square_directions(DEFAULT_DIRECTIONS);
    let radii = outline_radii(outline, &directions, scale);
    let field = smooth_field(directions.len(), noise.correlation, rng);
    let to_sensor = true_pose.to_local(sensor);
    let radii = radii
        .iter()
        .zip(&directions)
        .zip(&field)
        .map(|((r, d), e)| {
            // The point on the outline along d faces the sensor when the sensor is on its side.
            let point = *d * (r * scale);
            let visible = d.dot(to_sensor - point) > 0.0;
            let sd = error_scale * if visible { noise.visible_sd } else { noise.occluded_sd };
            (r + (noise.bias + e * sd) / scale).max(0.02)
        })
        .collect();
    StarPolygon::new(box_pose, scale, radii).expect("positive radii and scale")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_radii_of_a_square_outline_trace_the_square() {
        // The square [-2, 2]^2 with scale 2: radius |q| along the direction to q on the unit
        // square's boundary, 1 straight ahead and sqrt 2 at the corners.
        let square = [
            Vec2::new(-2.0, -2.0),
            Vec2::new(2.0, -2.0),
            Vec2::new(2.0, 2.0),
            Vec2::new(-2.0, 2.0),
        ];
        let dirs = square_directions(8);
        let radii = outline_radii(&square, &dirs, 2.0);
        let want = [1.0, 2f64.sqrt(), 1.0, 2f64.sqrt(), 1.0, 2f64.sqrt(), 1.0, 2f64.sqrt()];
        for (got, want) in radii.iter().zip(want) {
            assert!((got - want).abs() < 1e-12, "{radii:?}");
        }
    }

    #[test]
    fn the_smooth_field_has_unit_variance_and_is_correlated() {
        let mut rng = draw::stream(5, 0, "field");
        let (mut sum_sq, mut lag1, mut count) = (0.0, 0.0, 0.0);
        for _ in 0..40 {
            let f = smooth_field(256, 8.0, &mut rng);
            for i in 0..256 {
                sum_sq += f[i] * f[i];
                lag1 += f[i] * f[(i + 1) % 256];
                count += 1.0;
            }
        }
        let variance = sum_sq / count;
        assert!((variance - 1.0).abs() < 0.15, "{variance}");
        // A Gaussian kernel of width 8 gives neighbours a correlation of exp(-1 / 32) = 0.97.
        assert!(lag1 / sum_sq > 0.9, "{}", lag1 / sum_sq);
    }

    #[test]
    fn without_noise_the_star_is_the_outline_at_the_box_pose() {
        let square = [
            Vec2::new(-2.0, -1.0),
            Vec2::new(2.0, -1.0),
            Vec2::new(2.0, 1.0),
            Vec2::new(-2.0, 1.0),
        ];
        let pose = Pose2::new(10.0, 5.0, 0.5);
        let noise = StarNoise { visible_sd: 0.0, occluded_sd: 0.0, correlation: 4.0, bias: 0.0 };
        let star = noisy_star(
            &square,
            pose,
            (4.0, 2.0),
            pose,
            Vec2::ZERO,
            &noise,
            1.0,
            &mut draw::stream(1, 0, "s"),
        );
        let polygon = star.to_polygon().unwrap();
        // The 4 x 2 rectangle, traced by 256 vertices on its boundary: area 8.
        assert!((polygon.area() - 8.0).abs() < 1e-9, "{}", polygon.area());
    }
}
