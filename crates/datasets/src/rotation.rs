//! Unit quaternions `(w, x, y, z)`, as nuScenes and Argoverse 2 store rotations: the 3-D
//! rotation of a box or an ego pose, and its yaw.

/// A rotation, normalised on construction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quat {
    w: f64,
    x: f64,
    y: f64,
    z: f64,
}

impl Quat {
    /// `(w, x, y, z)` divided by its norm (as scipy and pyquaternion do before use); `None` for
    /// a zero or non-finite quaternion.
    pub fn new(w: f64, x: f64, y: f64, z: f64) -> Option<Quat> {
        let n = (w * w + x * x + y * y + z * z).sqrt();
        (n.is_finite() && n > 0.0).then(|| Quat { w: w / n, x: x / n, y: y / n, z: z / n })
    }

    /// The inverse rotation.
    pub fn inverse(self) -> Quat {
        Quat { w: self.w, x: -self.x, y: -self.y, z: -self.z }
    }

    /// `self` after `other`: the rotation `self * other` (first `other`, then `self`).
    pub fn then_after(self, other: Quat) -> Quat {
        let (a, b) = (self, other);
        Quat {
            w: a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
            x: a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
            y: a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
            z: a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w,
        }
    }

    /// The rotation matrix, row-major.
    pub fn matrix(self) -> [[f64; 3]; 3] {
        let Quat { w, x, y, z } = self;
        [
            [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
            [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
            [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
        ]
    }

    /// `v` rotated.
    pub fn rotate(self, v: [f64; 3]) -> [f64; 3] {
        let m = self.matrix();
        [0, 1, 2].map(|r| m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2])
    }

    /// The heading of the rotated +x axis seen from above, `atan2(R[1][0], R[0][0])`: the
    /// nuScenes devkit's `quaternion_yaw` and the z angle of Argoverse 2's `mat_to_xyz`.
    /// An axis within 1e-7 of vertical has no heading seen from above: 0, as scipy's Euler
    /// angles (and so av2's) set the third angle in gimbal lock (within 1e-7 rad of it).
    pub fn yaw(self) -> f64 {
        let m = self.matrix();
        if m[1][0].hypot(m[0][0]) < 1e-7 {
            return 0.0;
        }
        m[1][0].atan2(m[0][0])
    }
}

/// A rigid 3-D pose: where a frame's origin is and how it is turned, in its parent frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose3 {
    /// Translation.
    pub t: [f64; 3],
    /// Rotation.
    pub q: Quat,
}

impl Pose3 {
    /// The parent-frame point `p` in this pose's frame: `R^T (p - t)`.
    pub fn to_local(&self, p: [f64; 3]) -> [f64; 3] {
        self.q.inverse().rotate([p[0] - self.t[0], p[1] - self.t[1], p[2] - self.t[2]])
    }

    /// The bird's-eye pose (x, y, yaw).
    pub fn pose2(&self) -> egolab_geom::Pose2 {
        egolab_geom::Pose2::new(self.t[0], self.t[1], self.q.yaw())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A quarter turn about z, (w, z) = (cos 45°, sin 45°): +x goes to +y, yaw pi/2. The
    /// point (1, 0, 0) seen from a frame at (1, 1, 0) so turned: p - t = (0, -1, 0), and
    /// R^T (0, -1, 0) = (-1, 0, 0) (the frame's +x is the world's +y).
    #[test]
    fn quarter_turn() {
        let r = std::f64::consts::FRAC_1_SQRT_2;
        let q = Quat::new(r, 0.0, 0.0, r).unwrap();
        assert!((q.yaw() - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        let pose = Pose3 { t: [1.0, 1.0, 0.0], q };
        let local = pose.to_local([1.0, 0.0, 0.0]);
        assert!((local[0] + 1.0).abs() < 1e-15 && local[1].abs() < 1e-15);
        // Composition: two quarter turns are a half turn.
        assert!((q.then_after(q).yaw().abs() - std::f64::consts::PI).abs() < 1e-15);
        assert!(Quat::new(0.0, 0.0, 0.0, 0.0).is_none());
    }

    /// A quarter turn about y, (w, y) = (cos 45°, sin 45°), sends +x to -z: straight down,
    /// no heading from above, 0 (scipy's gimbal-lock convention); a hair off it (1e-3 rad
    /// less pitch, then turned 30° about z) the heading is the turn's.
    #[test]
    fn vertical_axis_has_heading_zero() {
        let r = std::f64::consts::FRAC_1_SQRT_2;
        assert_eq!(Quat::new(r, 0.0, r, 0.0).unwrap().yaw(), 0.0);
        let half = (std::f64::consts::FRAC_PI_2 - 1e-3) / 2.0;
        let pitch = Quat::new(half.cos(), 0.0, half.sin(), 0.0).unwrap();
        let a = 30f64.to_radians() / 2.0;
        let turn = Quat::new(a.cos(), 0.0, 0.0, a.sin()).unwrap();
        assert!((turn.then_after(pitch).yaw() - 30f64.to_radians()).abs() < 1e-12);
    }
}
