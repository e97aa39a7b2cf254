//! Poses and the rigid motions between them.

use crate::Vec2;

/// A position and heading in the world frame.
///
/// `theta` is in radians, counter-clockwise from +x (metrics.md "Frames and poses"; the paper
/// says clockwise around the up axis, we use the mathematical convention).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose2 {
    /// Position in metres.
    pub position: Vec2,
    /// Heading in radians, counter-clockwise from +x.
    pub theta: f64,
}

impl Pose2 {
    /// The origin, heading +x.
    pub const ORIGIN: Pose2 = Pose2 { position: Vec2::ZERO, theta: 0.0 };

    /// A pose from its coordinates.
    pub const fn new(x: f64, y: f64, theta: f64) -> Pose2 {
        Pose2 { position: Vec2::new(x, y), theta }
    }

    /// The heading unit vector `u = (cos theta, sin theta)`.
    #[inline]
    pub fn heading(self) -> Vec2 {
        Vec2::from_angle(self.theta)
    }

    /// The world position of `local`, a point in this pose's frame (x forward, y left).
    #[inline]
    pub fn to_world(self, local: Vec2) -> Vec2 {
        let u = self.heading();
        self.position + u * local.x + u.perp() * local.y
    }

    /// The point `world` in this pose's frame (the inverse of [`Pose2::to_world`]).
    #[inline]
    pub fn to_local(self, world: Vec2) -> Vec2 {
        let (u, d) = (self.heading(), world - self.position);
        Vec2::new(d.dot(u), d.dot(u.perp()))
    }
}

/// The rigid motion that carries an object from pose `P_0 = (c_0, theta_0)` to
/// `P_t = (c_t, theta_t)`: `R_t(p) = Rot(theta_t - theta_0) (p - c_0) + c_t`
/// (metrics.md "SDE@t").
///
/// # Choices
/// The identity is its own variant, so that the motion at t = 0 moves nothing at all, not
/// even by a rounding error (metrics.md, exact rule 3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RigidMotion {
    /// Leaves every point where it is, bit for bit.
    Identity,
    /// Rotation by `rotation = theta_t - theta_0` about `from`, then translation to `to`.
    Move {
        /// `c_0`.
        from: Vec2,
        /// `c_t`.
        to: Vec2,
        /// `theta_t - theta_0` in radians.
        rotation: f64,
        /// `cos(rotation)`.
        cos: f64,
        /// `sin(rotation)`.
        sin: f64,
    },
}

impl RigidMotion {
    /// The motion from `from` to `to`.
    pub fn between(from: Pose2, to: Pose2) -> RigidMotion {
        let rotation = to.theta - from.theta;
        let (sin, cos) = rotation.sin_cos();
        RigidMotion::Move { from: from.position, to: to.position, rotation, cos, sin }
    }

    /// `R_t(p)`, evaluated literally as `Rot(dtheta) (p - c_0) + c_t`.
    #[inline]
    pub fn apply(&self, p: Vec2) -> Vec2 {
        match *self {
            RigidMotion::Identity => p,
            RigidMotion::Move { from, to, cos, sin, .. } => {
                let q = p - from;
                Vec2::new(cos * q.x - sin * q.y + to.x, sin * q.x + cos * q.y + to.y)
            }
        }
    }

    /// The rotation angle in radians (0 for the identity).
    #[inline]
    pub fn rotation(&self) -> f64 {
        match *self {
            RigidMotion::Identity => 0.0,
            RigidMotion::Move { rotation, .. } => rotation,
        }
    }

    /// `Rot(dtheta)^T w`: a world direction expressed in the object's frame at t = 0.
    #[inline]
    pub fn unrotate(&self, w: Vec2) -> Vec2 {
        match *self {
            RigidMotion::Identity => w,
            RigidMotion::Move { cos, sin, .. } => {
                Vec2::new(cos * w.x + sin * w.y, -sin * w.x + cos * w.y)
            }
        }
    }

    /// `R_t^{-1}(p)`: where a world point at time t was in the object's frame at t = 0.
    #[inline]
    pub fn invert_point(&self, p: Vec2) -> Vec2 {
        match *self {
            RigidMotion::Identity => p,
            RigidMotion::Move { from, to, .. } => self.unrotate(p - to) + from,
        }
    }
}

/// `angle` wrapped to [-pi, pi): the signed turn between two headings is
/// `wrap_angle(to - from)`, the short way round.
pub fn wrap_angle(angle: f64) -> f64 {
    use std::f64::consts::PI;
    (angle + PI).rem_euclid(2.0 * PI) - PI
}

#[cfg(test)]
mod tests {
    use super::*;

    /// From 3 rad to -3 rad is a turn of 2 pi - 6 = +0.283 rad through pi, not -6 rad; pi
    /// itself wraps to -pi (the range is half open).
    #[test]
    fn wrap_angle_takes_the_short_way() {
        use std::f64::consts::PI;
        assert!((wrap_angle(-3.0 - 3.0) - (2.0 * PI - 6.0)).abs() < 1e-12);
        assert!((wrap_angle(PI) + PI).abs() < 1e-12);
        assert_eq!(wrap_angle(0.5), 0.5);
    }

    #[test]
    fn identity_moves_nothing() {
        let p = Vec2::new(0.1, -3.7);
        assert_eq!(RigidMotion::Identity.apply(p), p);
    }

    #[test]
    fn quarter_turn_about_the_start_pose() {
        // From (1, 0) heading 0 to (5, 5) heading pi/2: the point (2, 0), one metre ahead of
        // the object, ends one metre ahead of it in its new heading: (5, 6).
        let m = RigidMotion::between(
            Pose2::new(1.0, 0.0, 0.0),
            Pose2::new(5.0, 5.0, std::f64::consts::FRAC_PI_2),
        );
        let q = m.apply(Vec2::new(2.0, 0.0));
        assert!((q.x - 5.0).abs() < 1e-15 && (q.y - 6.0).abs() < 1e-15, "{q:?}");
        let back = m.invert_point(q);
        assert!((back.x - 2.0).abs() < 1e-15 && back.y.abs() < 1e-15, "{back:?}");
    }
}
