//! Noisy boxes: centre errors along and across the line of sight, heading and size errors
//! with the oversizing bias real detectors show, misses that grow with range and occlusion, and
//! scores that fall with the error.

use egolab_geom::{Box2, Vec2};
use egolab_scenario::{DetectorParams, draw};
use rand_chacha::ChaCha8Rng;

/// A detected box and its score.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scored {
    /// The box.
    pub bbox: Box2,
    /// Confidence in [0.01, 1].
    pub score: f64,
}

/// How much larger every error is for an object at `range` metres with `points` returns:
/// `(1 + range_growth * range) * max(1, sqrt(points_full / points))`.
pub fn error_scale(params: &DetectorParams, range: f64, points: usize) -> f64 {
    let sparsity = (params.points_full / points.max(1) as f64).sqrt().max(1.0);
    (1.0 + params.range_growth * range) * sparsity
}

/// The detector's box for the annotated box `gt`, seen from `sensor` with `points` returns;
/// `None` when it is missed. Always draws the same seven numbers from `rng`, detected or not,
/// so one object's fate does not shift another's draws.
pub fn noisy_box(
    gt: &Box2,
    sensor: Vec2,
    points: usize,
    params: &DetectorParams,
    rng: &mut ChaCha8Rng,
) -> Option<Scored> {
    let draws: [f64; 7] =
        std::array::from_fn(|k| if k == 0 { draw::unit(rng) } else { draw::standard_normal(rng) });
    let to_object = gt.center() - sensor;
    let range = to_object.length();
    let seen = (points as f64 / params.points_full).min(1.0);
    let miss = params.miss.base + params.miss.per_m * range + params.miss.occluded * (1.0 - seen);
    if draws[0] < miss.clamp(0.0, 1.0) {
        return None;
    }
    let scale = error_scale(params, range, points);
    let noise = &params.bbox;
    let along = if range > 0.0 { to_object * (1.0 / range) } else { Vec2::from_angle(gt.theta()) };
    let offset = along * (draws[1] * noise.range_sd * scale)
        + along.perp() * (draws[2] * noise.bearing_sd * scale);
    let heading_error = draws[3] * noise.heading_sd * scale;
    let length = (gt.length() + noise.length_bias + draws[4] * noise.length_sd * scale).max(0.1);
    let width = (gt.width() + noise.width_bias + draws[5] * noise.width_sd * scale).max(0.1);
    let bbox = Box2::new(gt.center() + offset, length, width, gt.theta() + heading_error)
        .expect("finite, positive sizes");
    let error = offset.length() + heading_error.abs();
    let score =
        params.score.base - params.score.error_weight * error + params.score.noise_sd * draws[6];
    Some(Scored { bbox, score: score.clamp(0.01, 1.0) })
}

#[cfg(test)]
mod tests {
    use super::*;
    use egolab_scenario::draw::stream;

    fn params() -> DetectorParams {
        let mut p = DetectorParams { points_full: 1.0, ..DetectorParams::default() };
        p.score.noise_sd = 0.0;
        p
    }

    #[test]
    fn without_noise_the_box_is_the_annotation_with_the_base_score() {
        let gt = Box2::new(Vec2::new(10.0, 2.0), 4.5, 1.9, 0.3).unwrap();
        let got = noisy_box(&gt, Vec2::ZERO, 50, &params(), &mut stream(1, 0, "k")).unwrap();
        assert_eq!(got.bbox, gt);
        assert_eq!(got.score, 0.95);
    }

    #[test]
    fn the_bias_makes_boxes_larger_on_average() {
        let mut p = params();
        (p.bbox.length_bias, p.bbox.length_sd) = (0.2, 0.1);
        let gt = Box2::new(Vec2::new(10.0, 0.0), 4.5, 1.9, 0.0).unwrap();
        let mut rng = stream(2, 0, "k");
        let mean = (0..2000)
            .map(|_| noisy_box(&gt, Vec2::ZERO, 50, &p, &mut rng).unwrap().bbox.length())
            .sum::<f64>()
            / 2000.0;
        // 4.5 + 0.2, within 4 standard errors (0.1 / sqrt(2000)).
        assert!((mean - 4.7).abs() < 4.0 * 0.1 / 2000f64.sqrt(), "{mean}");
    }

    #[test]
    fn range_error_lies_along_the_line_of_sight() {
        let mut p = params();
        p.bbox.range_sd = 0.5;
        // The object is straight up the y axis from the sensor: only y moves.
        let gt = Box2::new(Vec2::new(0.0, 20.0), 4.5, 1.9, 0.0).unwrap();
        let got = noisy_box(&gt, Vec2::ZERO, 50, &p, &mut stream(3, 0, "k")).unwrap();
        assert!(got.bbox.center().x.abs() < 1e-12 && got.bbox.center().y != 20.0, "{got:?}");
    }

    #[test]
    fn everything_is_missed_with_miss_probability_one() {
        let mut p = params();
        p.miss.base = 1.0;
        let gt = Box2::new(Vec2::new(5.0, 0.0), 4.5, 1.9, 0.0).unwrap();
        assert!(noisy_box(&gt, Vec2::ZERO, 50, &p, &mut stream(4, 0, "k")).is_none());
    }
}
