//! Each confirmed track extrapolated over the planner's horizon.

use super::Track;
use crate::road::RoadMap;
use egolab_geom::{Vec2, wrap_angle};
use egolab_scenario::{Prediction, PredictionModel};
use std::f64::consts::FRAC_PI_4;

/// A track is predicted to move only when its speed is distinguishable from standing: its
/// squared speed over its velocity's variance (the filter's own, per axis, averaged) beyond
/// this, the 95% point of the chi-square distribution of 2 degrees of freedom. With the
/// default filter a track's velocity settles to a standard deviation of 0.51 m/s, so speeds
/// under 1.26 m/s are taken as standing: a visible contour's centre that drifts as the
/// visible part changes does not become a car driving into the ego's path.
const MOVING: f64 = 5.991;

/// `track`'s shape at each `prediction.step` up to `prediction.horizon` seconds ahead, with
/// the time ahead of each (none for a standing track, its shape where it is being its
/// prediction). With the `lane` model a track within
/// a lane of `road` that it moves along (its velocity within 45 degrees of the lane's
/// direction; the nearest such lane, ties by id) keeps its speed along that lane and its
/// offset from the lane's centre, and turns with it; any other moves at its velocity.
pub fn predict(track: &Track, road: &RoadMap, prediction: &Prediction) -> Vec<(f64, Vec<Vec2>)> {
    let velocity = track.velocity();
    let speed = velocity.length();
    if speed * speed <= MOVING * track.velocity_variance() || prediction.horizon <= 0.0 {
        return Vec::new();
    }
    let centre = track.position();
    let shape = track.shape();
    let heading = velocity.y.atan2(velocity.x);
    let lane = match prediction.model {
        PredictionModel::ConstantVelocity => None,
        PredictionModel::Lane => road
            .lanes()
            .filter_map(|(_, path, width)| {
                let at = path.project(centre);
                let along = wrap_angle(heading - path.at(at.s).heading).abs() <= FRAC_PI_4;
                (at.distance <= width / 2.0 && along).then_some((path, at))
            })
            .min_by(|a, b| a.1.distance.total_cmp(&b.1.distance)),
    };
    let steps = (prediction.horizon / prediction.step + 1e-9).floor() as usize;
    (1..=steps)
        .map(|k| {
            let ahead = k as f64 * prediction.step;
            let (to, turn) = match lane {
                Some((path, at)) => {
                    let (from, there) = (path.at(at.s), path.at(at.s + speed * ahead));
                    (there.offset(at.offset), there.heading - from.heading)
                }
                None => (centre + velocity * ahead, 0.0),
            };
            let (sin, cos) = turn.sin_cos();
            let moved = shape
                .iter()
                .map(|&p| {
                    let d = p - centre;
                    to + Vec2::new(cos * d.x - sin * d.y, sin * d.x + cos * d.y)
                })
                .collect();
            (ahead, moved)
        })
        .collect()
}
