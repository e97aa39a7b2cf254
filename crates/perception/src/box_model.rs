//! Noisy boxes with the structure of a lidar detector's errors: centre errors along and
//! across the line of sight (the cross-range part angular), a heavy-tailed heading error with
//! flips and quarter turns, sizes too large by habit and too small where the object is
//! truncated, a part of every error that persists per object ([`crate::track`]), misses that
//! grow with range, occlusion and sparsity, false positives beside real objects (split long
//! vehicles, ghosts), and scores that fall with the error. Each component's physical reason
//! and source is on its parameter (`egolab_scenario::BoxNoise` and its siblings).

use crate::track::COMPONENTS;
use crate::view::ObjectView;
use egolab_geom::{Box2, Vec2};
use egolab_scenario::{DetectorParams, draw};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{FRAC_PI_2, PI};

/// A detected box and its score.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scored {
    /// The box.
    pub bbox: Box2,
    /// Confidence in [0.01, 1].
    pub score: f64,
}

/// A detection of a real object, with what the other representations share with its box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Detected {
    /// The box and its score.
    pub scored: Scored,
    /// The shares of the object's length and width that truncation kept (1 and 1 when it
    /// did not act): a CVC and a StarPoly of the same detection shrink with them.
    pub kept: (f64, f64),
}

/// How much larger the range-independent errors are for an object at `range` metres with
/// `points` returns: `(1 + range_growth * range) * max(1, sqrt(points_full / points)) *
/// scale`.
pub fn error_scale(params: &DetectorParams, range: f64, points: usize) -> f64 {
    (1.0 + params.range_growth * range) * sparsity(params, points)
}

/// `max(1, sqrt(points_full / points)) * scale`: errors grow as the points thin out, and
/// with the preset's scale.
fn sparsity(params: &DetectorParams, points: usize) -> f64 {
    (params.points_full / points.max(1) as f64).sqrt().max(1.0) * params.scale
}

/// The random numbers one object's detection uses in one frame.
#[derive(Clone, Copy, Debug)]
pub struct Draws {
    /// From the frame's stream, always seven in object order: the miss (uniform), centre along
    /// and across, heading, length, width, score (standard normals).
    pub frame: [f64; 7],
    /// The persistent part of centre along, across, heading, length and width (standard
    /// normals, from the object's track).
    pub persistent: [f64; COMPONENTS],
    /// From the object's own stream for this frame (uniforms in [0, 1) but for `tail`).
    pub object: ObjectDraws,
}

/// The draws of the structural errors, from a stream of the object's own, so that turning one
/// of them on never shifts another object's draws or the frame's.
#[derive(Clone, Copy, Debug)]
pub struct ObjectDraws {
    /// Whether the heading comes from the tail, and the tail's standard normal.
    pub tail: (f64, f64),
    /// Whether the heading flips.
    pub flip: f64,
    /// Whether, and which way, a near-square object's heading turns a quarter.
    pub quarter: f64,
    /// How much of the length and of the width truncation takes.
    pub truncation: (f64, f64),
    /// Whether a long vehicle is split, and the split box's score.
    pub split: (f64, f64),
    /// Whether a ghost appears, on which side, and its score.
    pub ghost: (f64, f64, f64),
    /// The fresh standard normals that start or advance the object's persistent errors.
    pub track: [f64; COMPONENTS],
}

impl ObjectDraws {
    /// Draws them in a fixed order, all of them whatever the preset uses.
    pub fn new(rng: &mut ChaCha8Rng) -> ObjectDraws {
        let mut u = || draw::unit(rng);
        let tail_u = u();
        let (flip, quarter, trunc_l, trunc_w) = (u(), u(), u(), u());
        let split = (u(), u());
        let ghost = (u(), u(), u());
        let tail_z = draw::standard_normal(rng);
        let track = std::array::from_fn(|_| draw::standard_normal(rng));
        ObjectDraws {
            track,
            tail: (tail_u, tail_z),
            flip,
            quarter,
            truncation: (trunc_l, trunc_w),
            split,
            ghost,
        }
    }
}

impl Draws {
    /// The frame stream's seven draws, taken whether or not the object is detected.
    pub fn frame_draws(rng: &mut ChaCha8Rng) -> [f64; 7] {
        std::array::from_fn(|k| if k == 0 { draw::unit(rng) } else { draw::standard_normal(rng) })
    }

    /// Component `k` (0: along, 1: across, 2: heading, 3: length, 4: width) as one standard
    /// normal: `sqrt(share)` of it persistent, the rest fresh this frame.
    fn normal(&self, k: usize, share: f64) -> f64 {
        let fresh = self.frame[k + 1];
        if share == 0.0 {
            return fresh;
        }
        share.sqrt() * self.persistent[k] + (1.0 - share).sqrt() * fresh
    }
}

/// The probability that `object` (at `range` from the sensor, with `points` returns) is
/// missed: `(base + per_m * range + occluded * (1 - seen) + 1 / (1 + (points /
/// points_half)^2)) * scale`, clamped to [0, 1], where `seen = min(1, points / points_full)`.
pub fn miss_probability(params: &DetectorParams, range: f64, points: usize) -> f64 {
    let miss = &params.miss;
    let seen = (points as f64 / params.points_full).min(1.0);
    let sparse = if miss.points_half > 0.0 {
        1.0 / (1.0 + (points as f64 / miss.points_half).powi(2))
    } else {
        0.0
    };
    let miss = miss.base + miss.per_m * range + miss.occluded * (1.0 - seen) + sparse;
    (miss * params.scale).clamp(0.0, 1.0)
}

/// The detector's box for `object` seen from `sensor`; `None` when it is missed.
pub fn noisy_box(
    object: &ObjectView<'_>,
    sensor: Vec2,
    params: &DetectorParams,
    draws: &Draws,
) -> Option<Detected> {
    let gt = &object.gt_box;
    let points = object.points.len();
    let to_object = gt.center() - sensor;
    let range = to_object.length();
    if draws.frame[0] < miss_probability(params, range, points) {
        return None;
    }
    let noise = &params.bbox;
    let share = params.track.share;
    let scale = error_scale(params, range, points);
    let (truncated, kept) = truncate(gt, sensor, params, points, draws.object.truncation);
    let along = if range > 0.0 { to_object * (1.0 / range) } else { Vec2::from_angle(gt.theta()) };
    let across_sd =
        (noise.across_sd * scale).hypot(noise.angular_sd * range * sparsity(params, points));
    let offset = along * (draws.normal(0, share) * noise.range_sd * scale)
        + along.perp() * (draws.normal(1, share) * across_sd);
    let (tail_u, tail_z) = draws.object.tail;
    let continuous = if tail_u < noise.heading_tail {
        tail_z * noise.heading_tail_sd * scale
    } else {
        draws.normal(2, share) * noise.heading_sd * scale
    };
    let length =
        (truncated.length() + noise.length_bias + draws.normal(3, share) * noise.length_sd * scale)
            .max(0.1);
    let width =
        (truncated.width() + noise.width_bias + draws.normal(4, share) * noise.width_sd * scale)
            .max(0.1);
    let heading = gt.theta() + continuous + discrete_turn(gt, noise, &draws.object);
    let bbox = Box2::new(truncated.center() + offset, length, width, heading)
        .expect("finite, positive sizes");
    // A flip or a quarter turn is invisible to the network's own confidence: only the
    // continuous errors lower the score.
    let error = offset.length() + continuous.abs();
    let score = params.score.base - params.score.error_weight * error
        + params.score.noise_sd * draws.frame[6];
    Some(Detected { scored: Scored { bbox, score: score.clamp(0.01, 1.0) }, kept })
}

/// The heading's discrete confusions: pi with probability `flip`; for a near-square object
/// (length at most `square_aspect` times width) a quarter turn either way with probability
/// `quarter_turn`.
fn discrete_turn(gt: &Box2, noise: &egolab_scenario::BoxNoise, draws: &ObjectDraws) -> f64 {
    let flip = if draws.flip < noise.flip { PI } else { 0.0 };
    let square = gt.length() <= noise.square_aspect * gt.width();
    let quarter = if square && draws.quarter < noise.quarter_turn {
        if draws.quarter < noise.quarter_turn / 2.0 { FRAC_PI_2 } else { -FRAC_PI_2 }
    } else {
        0.0
    };
    flip + quarter
}

/// `gt` with up to `truncation * (1 - seen)` of its length and of its width (uniform shares
/// `u`) cut off the sides away from `sensor`, and the shares kept.
fn truncate(
    gt: &Box2,
    sensor: Vec2,
    params: &DetectorParams,
    points: usize,
    (u_length, u_width): (f64, f64),
) -> (Box2, (f64, f64)) {
    let truncation = params.bbox.truncation;
    if truncation == 0.0 {
        return (*gt, (1.0, 1.0));
    }
    let seen = (points as f64 / params.points_full).min(1.0);
    let cut = |u: f64| truncation * (1.0 - seen) * u;
    let kept = (1.0 - cut(u_length), 1.0 - cut(u_width));
    let axis = Vec2::from_angle(gt.theta());
    let from_sensor = gt.center() - sensor;
    // The far end along each axis is the one the sensor does not see: the centre moves
    // towards the sensor by half of what is cut.
    let towards = |dir: Vec2| if from_sensor.dot(dir) > 0.0 { dir * -1.0 } else { dir };
    let center = gt.center()
        + towards(axis) * (0.5 * gt.length() * (1.0 - kept.0))
        + towards(axis.perp()) * (0.5 * gt.width() * (1.0 - kept.1));
    let bbox = Box2::new(center, gt.length() * kept.0, gt.width() * kept.1, gt.theta())
        .expect("positive shares of positive sizes");
    (bbox, kept)
}

/// False positives caused by a detected real object: a second box over the rear 40% of a
/// vehicle at least `split_length` long (probability `split`), and a ghost of the detection's
/// size one width and 0.5 m to either side (probability `ghost`). Both score as clutter does.
pub fn beside(
    object: &ObjectView<'_>,
    detected: &Box2,
    params: &DetectorParams,
    draws: &ObjectDraws,
) -> Vec<Scored> {
    let fp = &params.false_positives;
    let (split, ghost_rate) = (fp.split * params.scale, fp.ghost * params.scale);
    let score = |u: f64| 0.05 + u * (params.score.false_positive_max - 0.05);
    let axis = Vec2::from_angle(detected.theta());
    let mut out = Vec::new();
    if object.gt_box.length() >= fp.split_length && draws.split.0 < split {
        let rear = detected.center() - axis * (0.3 * detected.length());
        let bbox = Box2::new(rear, 0.4 * detected.length(), detected.width(), detected.theta())
            .expect("a part of a valid box");
        out.push(Scored { bbox, score: score(draws.split.1) });
    }
    let (ghost, side, ghost_score) = draws.ghost;
    if ghost < ghost_rate {
        let side = if side < 0.5 { 1.0 } else { -1.0 };
        let at = detected.center() + axis.perp() * (side * (detected.width() + 0.5));
        let bbox = Box2::new(at, detected.length(), detected.width(), detected.theta())
            .expect("a moved valid box");
        out.push(Scored { bbox, score: score(ghost_score) });
    }
    out
}

#[cfg(test)]
mod tests;
