//! Oriented boxes: the annotation of every object and the usual detector output.

use crate::{GeomError, Pose2, Vec2};

/// A rectangle with a centre, a length along its heading and a width across it.
///
/// Sizes are finite and non-negative; a box of zero length or width is allowed (metrics.md,
/// exact rule 12: it has area 0 and its support distances come from its corners).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Box2 {
    center: Vec2,
    length: f64,
    width: f64,
    theta: f64,
}

impl Box2 {
    /// A box, checked: finite numbers within [`crate::in_range`], non-negative sizes.
    pub fn new(center: Vec2, length: f64, width: f64, theta: f64) -> Result<Box2, GeomError> {
        if !center.is_finite() || !theta.is_finite() || !length.is_finite() || !width.is_finite() {
            return Err(GeomError::NonFiniteBox);
        }
        if let Some(&value) =
            [center.x, center.y, length, width, theta].iter().find(|x| !crate::in_range(**x))
        {
            return Err(GeomError::BoxOutOfRange { value });
        }
        if length < 0.0 {
            return Err(GeomError::NegativeSize { field: "length", value: length });
        }
        if width < 0.0 {
            return Err(GeomError::NegativeSize { field: "width", value: width });
        }
        Ok(Box2 { center, length, width, theta })
    }

    /// Centre in metres.
    pub fn center(&self) -> Vec2 {
        self.center
    }

    /// Extent along the heading, metres.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Extent across the heading, metres.
    pub fn width(&self) -> f64 {
        self.width
    }

    /// Heading in radians, counter-clockwise from +x.
    pub fn theta(&self) -> f64 {
        self.theta
    }

    /// The centre and heading as a pose.
    pub fn pose(&self) -> Pose2 {
        Pose2 { position: self.center, theta: self.theta }
    }

    /// Area, `length * width`.
    pub fn area(&self) -> f64 {
        self.length * self.width
    }

    /// The same box with length and width each multiplied by `1 + scale` about its centre: the
    /// ego's collision shape (metrics.md "Collision", exact rule 12).
    pub fn scaled(&self, scale: f64) -> Box2 {
        // (length * k) / 2 rounds exactly as 0.5 * length * k: halving is exact.
        let k = 1.0 + scale;
        Box2 { length: (self.length * k).max(0.0), width: (self.width * k).max(0.0), ..*self }
    }

    /// The four corners, counter-clockwise: `c + sx*(length/2)*u + sy*(width/2)*v` for
    /// (sx, sy) = (1, 1), (-1, 1), (-1, -1), (1, -1) (metrics.md, exact rule 12).
    pub fn corners(&self) -> [Vec2; 4] {
        let (sin, cos) = self.theta.sin_cos();
        let u = Vec2::new(cos, sin);
        let v = Vec2::new(-sin, cos);
        let hl = self.length / 2.0;
        let hw = self.width / 2.0;
        let c = self.center;
        let corner = |sx: f64, sy: f64| {
            Vec2::new(
                c.x + (sx * hl) * u.x + (sy * hw) * v.x,
                c.y + (sx * hl) * u.y + (sy * hw) * v.y,
            )
        };
        [corner(1.0, 1.0), corner(-1.0, 1.0), corner(-1.0, -1.0), corner(1.0, -1.0)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corners_follow_rule_12() {
        // Heading +y: u = (0, 1), v = (-1, 0); length 4 along y, width 2 along x.
        let b = Box2::new(Vec2::new(1.0, 1.0), 4.0, 2.0, std::f64::consts::FRAC_PI_2).unwrap();
        let c = b.corners();
        let expected = [(0.0, 3.0), (0.0, -1.0), (2.0, -1.0), (2.0, 3.0)];
        for (got, want) in c.iter().zip(expected) {
            assert!((got.x - want.0).abs() < 1e-15 && (got.y - want.1).abs() < 1e-15, "{got:?}");
        }
    }

    #[test]
    fn scaled_ego_box_has_half_length_times_one_point_eight() {
        let b = Box2::new(Vec2::ZERO, 4.0, 2.0, 0.0).unwrap().scaled(0.8);
        // 0.5 * 4 * 1.8 = 3.6, 0.5 * 2 * 1.8 = 1.8.
        assert_eq!(b.corners()[0], Vec2::new(0.5 * 4.0 * 1.8, 0.5 * 2.0 * 1.8));
    }

    #[test]
    fn negative_and_non_finite_sizes_are_rejected() {
        assert!(matches!(
            Box2::new(Vec2::ZERO, -1.0, 1.0, 0.0),
            Err(GeomError::NegativeSize { field: "length", .. })
        ));
        assert!(Box2::new(Vec2::ZERO, 1.0, f64::NAN, 0.0).is_err());
        assert!(Box2::new(Vec2::ZERO, 0.0, 0.0, 0.0).is_ok());
    }
}
