//! Support distance error and its value at a future time.
//!
//! Source: metrics.md "Support distance error (SDE)", "SDE@t"; paper Sec. 3, Eq. 2-3.

use crate::support_distance::{Axis, support_distance};
use egolab_geom::{Pose2, RigidMotion, Vec2};

/// The signed lateral and longitudinal support distance errors of a prediction.
///
/// `SDE_alpha = SD_alpha(B_gt) - SD_alpha(B_pred)`: positive when the prediction protrudes
/// towards the line, negative when part of the object is not covered.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sde {
    /// Signed `SDE_lat`, metres.
    pub lat: f64,
    /// Signed `SDE_lon`, metres.
    pub lon: f64,
}

impl Sde {
    /// `SDE = max(|SDE_lat|, |SDE_lon|)`, metres.
    pub fn value(&self) -> f64 {
        self.lat.abs().max(self.lon.abs())
    }
}

/// SDE of the prediction `pred` against the ground-truth boundary `gt` (vertices or points),
/// seen from the ego pose `ego` (metrics.md "Support distance error"; paper Sec. 3).
///
/// # Units
/// Metres; all inputs in the world frame.
///
/// # Example
/// ```
/// use egolab_geom::{Pose2, Vec2};
/// use egolab_metrics::sde;
/// // Truth: lat 2..4, lon 9..11. Prediction 0.5 m wider towards the ego: lat 1.5..4.
/// let gt = [(9.0, 2.0), (11.0, 2.0), (11.0, 4.0), (9.0, 4.0)].map(|(x, y)| Vec2::new(x, y));
/// let pred = [(9.0, 1.5), (11.0, 1.5), (11.0, 4.0), (9.0, 4.0)].map(|(x, y)| Vec2::new(x, y));
/// let e = sde(&gt, &pred, Pose2::ORIGIN);
/// assert_eq!((e.lat, e.lon, e.value()), (0.5, 0.0, 0.5));
/// ```
pub fn sde(gt: &[Vec2], pred: &[Vec2], ego: Pose2) -> Sde {
    Sde {
        lat: support_distance(gt, ego, Axis::Lat) - support_distance(pred, ego, Axis::Lat),
        lon: support_distance(gt, ego, Axis::Lon) - support_distance(pred, ego, Axis::Lon),
    }
}

/// SDE@t: both shapes moved by the object's rigid motion from its pose at 0 to its pose at t,
/// against the ego pose at t (metrics.md "SDE@t"; paper Sec. 3, Eq. 3). `SDE@0` is [`sde`].
///
/// # Units
/// Metres and radians; all inputs in the world frame.
pub fn sde_at(gt: &[Vec2], pred: &[Vec2], object_0: Pose2, object_t: Pose2, ego_t: Pose2) -> Sde {
    let motion = RigidMotion::between(object_0, object_t);
    let moved = |shape: &[Vec2]| shape.iter().map(|&p| motion.apply(p)).collect::<Vec<_>>();
    sde(&moved(gt), &moved(pred), ego_t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<Vec2> {
        vec![Vec2::new(x0, y0), Vec2::new(x1, y0), Vec2::new(x1, y1), Vec2::new(x0, y1)]
    }

    #[test]
    fn sde_of_the_truth_itself_is_zero() {
        let gt = rect(9.0, 2.0, 11.0, 4.0);
        assert_eq!(sde(&gt, &gt, Pose2::ORIGIN).value(), 0.0);
    }

    #[test]
    fn signs_of_sde_lat_and_lon() {
        let gt = rect(9.0, 2.0, 11.0, 4.0); // SD_lat 2, SD_lon 9
        // Protruding towards both lines by 0.3 (lat) and 0.2 (lon): both positive.
        let e = sde(&gt, &rect(8.8, 1.7, 11.0, 4.0), Pose2::ORIGIN);
        assert!((e.lat - 0.3).abs() < 1e-15 && (e.lon - 0.2).abs() < 1e-15, "{e:?}");
        // Too small on the near sides by 0.25 and 0.5: both negative, SDE = 0.5.
        let e = sde(&gt, &rect(9.5, 2.25, 11.0, 4.0), Pose2::ORIGIN);
        assert_eq!((e.lat, e.lon, e.value()), (-0.25, -0.5, 0.5));
    }

    #[test]
    fn sde_at_t_of_a_turning_object() {
        // The object at (10, 3) heading 0 turns left by 90 degrees and ends at (10, 8).
        // Truth 2 x 1: x 9..11, y 2.5..3.5. Prediction 0.4 m too long at the front: x to 11.4.
        // At t the truth spans x 9.5..10.5, y 7..9 (front at y = 9); the prediction y 7..9.4.
        // Ego at (0, 8) heading +x: the lateral line y = 8 crosses both, SD_lon = 9.5 for
        // both, so SDE@t = 0: the front error now points sideways.
        // Ego at (10, 12) heading -y: lon = 12 - y, the front faces it: SD_lon(gt) = 3,
        // SD_lon(pred) = 2.6, SDE_lon@t = 0.4, and lat = x - 10 crosses both.
        let gt = rect(9.0, 2.5, 11.0, 3.5);
        let pred = rect(9.0, 2.5, 11.4, 3.5);
        let p0 = Pose2::new(10.0, 3.0, 0.0);
        let pt = Pose2::new(10.0, 8.0, FRAC_PI_2);
        let e = sde_at(&gt, &pred, p0, pt, Pose2::new(0.0, 8.0, 0.0));
        assert!(e.value().abs() < 1e-12, "{e:?}");
        let e = sde_at(&gt, &pred, p0, pt, Pose2::new(10.0, 12.0, -FRAC_PI_2));
        assert!((e.lon - 0.4).abs() < 1e-12 && e.lat.abs() < 1e-12, "{e:?}");
    }
}
