//! A 2-D scanning lidar: rays cast through rapier's query pipeline from the sensor on the ego,
//! so occlusion is real and every hit knows the road user it landed on.

use crate::world::World;
use egolab_geom::{Pose2, Vec2};
use egolab_scenario::draw;
use rand_chacha::ChaCha8Rng;

/// The sensor as the simulator uses it.
#[derive(Clone, Copy, Debug)]
pub struct LidarModel {
    /// Metres.
    pub range: f64,
    /// Rays per turn, evenly spaced from the ego's heading, counter-clockwise.
    pub rays: usize,
    /// A scan every this many steps, from step 0.
    pub every_steps: u64,
    /// Standard deviation of the range noise, metres.
    pub range_noise: f64,
    /// Probability a ray returns nothing.
    pub dropout: f64,
    /// The sensor's position in the ego's frame.
    pub mount: Vec2,
}

/// One return.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// The road user hit (0 is the ego, which never hits itself).
    pub user: usize,
    /// Where, in the world frame (noise included).
    pub point: Vec2,
}

/// One full turn of the sensor.
#[derive(Clone, Debug, PartialEq)]
pub struct Scan {
    /// The step at which it was taken.
    pub step: u64,
    /// The sensor's position, world frame.
    pub origin: Vec2,
    /// The returns, in ray order.
    pub hits: Vec<Hit>,
}

impl LidarModel {
    /// Scan `world` from the ego at `ego` (user 0). Noise and dropout draw from `rng` in ray
    /// order, two normal uniforms and one dropout uniform per ray, whether it hits or not, so
    /// a ray's draws do not depend on what the others hit.
    pub fn scan(&self, world: &World, step: u64, ego: Pose2, rng: &mut ChaCha8Rng) -> Scan {
        let origin = ego.to_world(self.mount);
        let noisy = self.range_noise > 0.0 || self.dropout > 0.0;
        let mut hits = Vec::new();
        for ray in 0..self.rays {
            let angle = ego.theta + std::f64::consts::TAU * ray as f64 / self.rays as f64;
            let direction = Vec2::from_angle(angle);
            let (noise, dropped) = if noisy {
                (self.range_noise * draw::standard_normal(rng), draw::unit(rng) < self.dropout)
            } else {
                (0.0, false)
            };
            if let Some((user, distance)) = world.cast_ray(origin, direction, self.range, 0)
                && !dropped
            {
                hits.push(Hit { user, point: origin + direction * (distance + noise).max(0.0) });
            }
        }
        Scan { step, origin, hits }
    }
}
