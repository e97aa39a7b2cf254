//! The constant-velocity Kalman filter of one track, one axis at a time: with an isotropic
//! white-noise acceleration and an isotropic position measurement the two axes never
//! correlate, so two 2-state filters are the 4-state filter exactly.

/// One axis: position, velocity and their covariance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Axis {
    /// Position, metres.
    pub position: f64,
    /// Velocity, m/s.
    pub velocity: f64,
    /// Covariance `[[pp, pv], [pv, vv]]`.
    pp: f64,
    pv: f64,
    vv: f64,
}

impl Axis {
    /// A first measurement `z` of standard deviation `position_sd`, at rest as far as is
    /// known: velocity 0 with standard deviation `velocity_sd`.
    pub fn new(z: f64, position_sd: f64, velocity_sd: f64) -> Axis {
        Axis {
            position: z,
            velocity: 0.0,
            pp: position_sd * position_sd,
            pv: 0.0,
            vv: velocity_sd * velocity_sd,
        }
    }

    /// `dt` seconds on, the velocity held; the acceleration's variance `q` (m^2/s^4) over
    /// the interval enters as the discrete white-noise acceleration model's
    /// `q [[dt^4/4, dt^3/2], [dt^3/2, dt^2]]` (Bar-Shalom, Li and Kirubarajan 2001, 6.3.3).
    pub fn predict(&mut self, dt: f64, q: f64) {
        self.position += self.velocity * dt;
        let (pp, pv, vv) = (self.pp, self.pv, self.vv);
        self.pp = pp + 2.0 * dt * pv + dt * dt * vv + q * dt.powi(4) / 4.0;
        self.pv = pv + dt * vv + q * dt.powi(3) / 2.0;
        self.vv = vv + q * dt * dt;
    }

    /// The velocity's variance, m^2/s^2.
    pub fn velocity_variance(&self) -> f64 {
        self.vv
    }

    /// The innovation's variance for a measurement of variance `r`.
    pub fn innovation_variance(&self, r: f64) -> f64 {
        self.pp + r
    }

    /// Measured at `z` with variance `r`.
    pub fn update(&mut self, z: f64, r: f64) {
        let s = self.innovation_variance(r);
        let (kp, kv) = (self.pp / s, self.pv / s);
        let innovation = z - self.position;
        self.position += kp * innovation;
        self.velocity += kv * innovation;
        let (pp, pv, vv) = (self.pp, self.pv, self.vv);
        self.pp = pp - kp * pp;
        self.pv = pv - kp * pv;
        self.vv = vv - kv * pv;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_second_measurement_gives_the_gain_worked_out_by_hand() {
        // r = 0.5^2 = 0.25, velocity sd 10 (100), q = 2^2 = 4, dt = 0.1. Predicted:
        // pp = 0.25 + 0.01 * 100 + 4 * 1e-4 / 4 = 1.2501, pv = 0.1 * 100 + 4 * 1e-3 / 2 = 10.002,
        // vv = 100.04. Measured 1 m on (10 m/s): S = 1.5001, the velocity gain
        // 10.002 / 1.5001 = 6.66756, so v = 6.66756 m/s, the position 1.2501 / 1.5001 = 0.83334.
        let mut axis = Axis::new(0.0, 0.5, 10.0);
        axis.predict(0.1, 4.0);
        assert!((axis.pp - 1.2501).abs() < 1e-12 && (axis.pv - 10.002).abs() < 1e-12);
        axis.update(1.0, 0.25);
        assert!((axis.velocity - 10.002 / 1.5001).abs() < 1e-12, "{axis:?}");
        assert!((axis.position - 1.2501 / 1.5001).abs() < 1e-12, "{axis:?}");
        // The covariance stays symmetric positive definite: pp vv > pv^2.
        assert!(axis.pp > 0.0 && axis.pp * axis.vv > axis.pv * axis.pv, "{axis:?}");
    }
}
