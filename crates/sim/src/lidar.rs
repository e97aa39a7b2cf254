//! A 2-D scanning lidar: rays cast through rapier's query pipeline from the sensor on the ego,
//! so occlusion is real and every hit knows the road user it landed on.

use crate::outline::Outline;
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
    /// The last step scanned: the last perception frame's. Scans are what frames see (and
    /// what ground truth aggregates); the rest of the run only provides future poses.
    pub until_step: u64,
    /// Standard deviation of the range noise, metres.
    pub range_noise: f64,
    /// Added to `range_noise` per metre of range: weaker echoes time less precisely.
    pub range_noise_per_m: f64,
    /// Probability a ray returns nothing.
    pub dropout: f64,
    /// Added to `dropout` per metre of range (the sum capped at 0.95).
    pub dropout_per_m: f64,
    /// The sensor's position in the ego's frame.
    pub mount: Vec2,
    /// Mean number of clutter returns per scan around each user that was hit, at 10 m or
    /// nearer, times (10 / range)^3 beyond (Poisson; ground returns per square metre fall
    /// as 1 / r^3 for a spinning lidar, the rings spreading as r^2 and thinning as r):
    /// ground points that ground removal left, uniformly within `CLUTTER_BAND_M` outside the
    /// user's outline; the paper names clutter as a reason CVC fails (Sec. 4.2).
    pub clutter: f64,
    /// The sensor's height and lowest beam, when the scenario gives them; `None`: a planar
    /// sensor that sees every body at its full outline.
    pub vertical: Option<Vertical>,
    /// Where a return at normal incidence off a white body fades out, metres (`None`: never).
    /// A return's strength goes as reflectivity * cos(incidence) / r^2 (a Lambertian
    /// surface), so one is kept when `reflectivity * cos(incidence) >= (r / fade_range)^2`:
    /// far away, sides seen at a grazing angle and dark bodies give nothing, while faces
    /// turned to the sensor still do. The paper names this sparsity at long range as a reason
    /// CVC fails (Sec. 4.2).
    pub fade_range: Option<f64>,
}

/// What a roof-mounted sensor's lowest beam reaches: at horizontal distance `r` it passes
/// `height - r * tan(lowest)` above the ground, so a body near by shows only what stands
/// above that (its [`Profile`](crate::outline::Profile)): narrower, without its mirrors, or
/// nothing when the beam passes over the roof.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vertical {
    /// Metres above the ground.
    pub height: f64,
    /// Tangent of the lowest beam's angle below the horizontal.
    pub lowest_tan: f64,
}

impl Vertical {
    /// Where the return at `point`, `distance` from the sensor on `outline` (at `pose`),
    /// lands once the body's height profile is taken into account; `None` when the beam
    /// passes over it or the point is on a mirror the beam passes over. The greenhouse is
    /// the outline scaled about the body's centre to be `inset` smaller on every side, so a
    /// return moves inwards along its own side (sides in y, front and rear in x).
    fn seen(&self, outline: &Outline, pose: Pose2, distance: f64, point: Vec2) -> Option<Vec2> {
        let lowest = self.height - distance * self.lowest_tan;
        if lowest <= outline.profile.shoulder {
            return Some(point);
        }
        let inset = outline.profile.inset_above(lowest)?;
        let (hl, hw) = (outline.length / 2.0, outline.width / 2.0);
        let local = pose.to_local(point);
        if local.y.abs() > hw {
            // A mirror: it tops the full-width body, below the beam.
            return None;
        }
        let scale = |half: f64| ((half - inset) / half).max(0.0);
        Some(pose.to_world(Vec2::new(local.x * scale(hl), local.y * scale(hw))))
    }
}

/// How far outside an outline clutter returns fall, metres.
pub const CLUTTER_BAND_M: f64 = 0.4;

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
    /// Returns on nothing in particular: ground left after ground removal around the users
    /// that were hit (see [`LidarModel::clutter`]).
    pub clutter: Vec<Vec2>,
}

impl LidarModel {
    /// Scan `world` from the ego (user 0, at `poses[0]`); `outlines[i]` is user `i`'s outline.
    ///
    /// Rays that cannot hit anything are not cast: each user's outline covers an interval of
    /// bearings from the sensor, and only rays inside some interval go to rapier, each no
    /// longer than the farthest outline covering it (the query pipeline's cost grows with the
    /// ray's length). Rays hit each user's lidar surface, its outline as a polyline, where
    /// parry's ray cast is exact (see [`World`]). Noise and dropout are drawn from `rng` for
    /// each return, in ray order.
    pub fn scan(
        &self,
        world: &World,
        step: u64,
        poses: &[Option<Pose2>],
        outlines: &[&Outline],
        rng: &mut ChaCha8Rng,
    ) -> Scan {
        let ego = poses[0].expect("the ego is in the world");
        let origin = ego.to_world(self.mount);
        let rings: Vec<Option<Vec<Vec2>>> = poses
            .iter()
            .zip(outlines)
            .enumerate()
            .map(|(user, (pose, outline))| {
                let pose = pose.filter(|_| user != 0)?;
                // One sine and cosine per user, not per vertex.
                let (u, p) = (pose.heading(), pose.position);
                Some(
                    outline
                        .polygon
                        .vertices()
                        .iter()
                        .map(|v| p + u * v.x + u.perp() * v.y)
                        .collect(),
                )
            })
            .collect();
        let reach = self.coverage(origin, ego.theta, &rings);
        let step_angle = std::f64::consts::TAU / self.rays as f64;
        let noisy = self.range_noise > 0.0
            || self.range_noise_per_m > 0.0
            || self.dropout > 0.0
            || self.dropout_per_m > 0.0;
        let mut hits = Vec::new();
        for (ray, &max_range) in reach.iter().enumerate() {
            if max_range <= 0.0 {
                continue;
            }
            let direction = Vec2::from_angle(ego.theta + step_angle * ray as f64);
            let Some((user, distance, incidence)) = world.cast_ray(origin, direction, max_range, 0)
            else {
                continue;
            };
            let strength = outlines[user].reflectivity * incidence;
            if self.fade_range.is_some_and(|fade| strength < (distance / fade).powi(2)) {
                continue;
            }
            let (noise, dropped) = if noisy {
                let dropout = (self.dropout + self.dropout_per_m * distance).min(0.95);
                let sd = self.range_noise + self.range_noise_per_m * distance;
                (sd * draw::standard_normal(rng), draw::unit(rng) < dropout)
            } else {
                (0.0, false)
            };
            if dropped {
                continue;
            }
            let point = origin + direction * (distance + noise).max(0.0);
            let point = match &self.vertical {
                None => Some(point),
                Some(vertical) => {
                    let pose = poses[user].expect("hit users are in the world");
                    vertical.seen(outlines[user], pose, distance, point)
                }
            };
            if let Some(point) = point {
                hits.push(Hit { user, point });
            }
        }
        let clutter = self.clutter_around(origin, &hits, &rings, rng);
        Scan { step, origin, hits, clutter }
    }

    /// Clutter returns around every user with hits, in user order, drawn from `rng`.
    fn clutter_around(
        &self,
        origin: Vec2,
        hits: &[Hit],
        rings: &[Option<Vec<Vec2>>],
        rng: &mut ChaCha8Rng,
    ) -> Vec<Vec2> {
        let mut points = Vec::new();
        if self.clutter <= 0.0 {
            return points;
        }
        let mut hit_users: Vec<usize> = hits.iter().map(|h| h.user).collect();
        hit_users.sort_unstable();
        hit_users.dedup();
        for user in hit_users {
            let Some(ring) = &rings[user] else { continue };
            let (mut lo, mut hi) = (ring[0], ring[0]);
            for v in ring {
                lo = Vec2::new(lo.x.min(v.x), lo.y.min(v.y));
                hi = Vec2::new(hi.x.max(v.x), hi.y.max(v.y));
            }
            let band = Vec2::new(CLUTTER_BAND_M, CLUTTER_BAND_M);
            let (lo, hi) = (lo - band, hi + band);
            let range = rings[user].as_ref().map_or(0.0, |ring| (ring[0] - origin).length());
            let wanted = draw::poisson(self.clutter * (10.0 / range.max(10.0)).powi(3), rng);
            let target = points.len() + wanted;
            let mut tries = 0;
            while points.len() < target && tries < 50 * wanted {
                tries += 1;
                let p = Vec2::new(
                    lo.x + (hi.x - lo.x) * draw::unit(rng),
                    lo.y + (hi.y - lo.y) * draw::unit(rng),
                );
                let outside = !egolab_geom::point_in_ring(p, ring);
                let near = egolab_geom::distance_to_ring(p, ring) <= CLUTTER_BAND_M;
                if outside && near {
                    points.push(p);
                }
            }
        }
        points
    }

    /// For each ray, how far it needs to reach (capped at the range), or 0 when it can hit
    /// nothing: the nearest "farthest vertex" of the outlines it certainly crosses, else the
    /// largest of those it may graze.
    fn coverage(&self, origin: Vec2, heading: f64, rings: &[Option<Vec<Vec2>>]) -> Vec<f64> {
        let n = self.rays as i64;
        let step_angle = std::f64::consts::TAU / self.rays as f64;
        let mut reach = vec![Reach { blocked_at: f64::INFINITY, may_hit_within: 0.0 }; self.rays];
        for ring in rings.iter().flatten() {
            let (mut nearest, mut farthest) = (f64::INFINITY, 0.0_f64);
            for v in ring {
                let d = (*v - origin).length();
                nearest = nearest.min(d);
                farthest = farthest.max(d);
            }
            if nearest > self.range {
                continue;
            }
            // Bearings relative to the first vertex's, unwrapped: an outline that does not
            // contain the sensor spans less than half a turn from any of its points.
            // The extremes are found by a pseudo-angle (monotone in the angle, no atan2), and
            // only they are turned into angles.
            let base = ring[0] - origin;
            let base_angle = base.y.atan2(base.x);
            let relative = |v: &Vec2| {
                let w = *v - origin;
                (base.dot(w), base.cross(w))
            };
            let (mut lo, mut hi) = ((0.0, ring[0]), (0.0, ring[0]));
            for v in ring {
                let (x, y) = relative(v);
                let pseudo = pseudo_angle(x, y);
                if pseudo < lo.0 {
                    lo = (pseudo, *v);
                }
                if pseudo > hi.0 {
                    hi = (pseudo, *v);
                }
            }
            let angle = |v: &Vec2| {
                let (x, y) = relative(v);
                y.atan2(x)
            };
            let (lo, hi) = (angle(&lo.1), angle(&hi.1));
            // Ray k points at heading + k * step; one ray of slack on each side for rounding.
            let (from, to) = (
                (base_angle + lo - heading) / step_angle,
                (base_angle + hi - heading) / step_angle,
            );
            let first = from.floor() as i64 - 1;
            let last = (to.ceil() as i64 + 1).min(first + n - 1);
            let far = (farthest + 1e-6).min(self.range);
            // A ray strictly inside the bearings of a closed outline crosses it (the bearings
            // of a connected set form an interval, its ends at vertices), so its first return
            // is no farther than that outline's farthest vertex. Rays at the edges, within
            // rounding, only know they may hit it.
            let margin = 1e-9 / step_angle;
            for k in first..=last {
                let slot = &mut reach[k.rem_euclid(n) as usize];
                if from + margin < k as f64 && (k as f64) < to - margin {
                    slot.blocked_at = slot.blocked_at.min(far);
                } else {
                    slot.may_hit_within = slot.may_hit_within.max(far);
                }
            }
        }
        reach
            .into_iter()
            .map(
                |slot| {
                    if slot.blocked_at.is_finite() { slot.blocked_at } else { slot.may_hit_within }
                },
            )
            .collect()
    }
}

/// What a ray knows of the outlines in its bearing.
#[derive(Clone, Copy)]
struct Reach {
    /// The smallest farthest-vertex distance of an outline the ray certainly crosses.
    blocked_at: f64,
    /// The largest farthest-vertex distance of an outline the ray may graze.
    may_hit_within: f64,
}

/// A number that grows with the angle of (x, y) over (-pi, pi], without trigonometry: the
/// "diamond angle", in (-2, 2].
fn pseudo_angle(x: f64, y: f64) -> f64 {
    let r = y / (x.abs() + y.abs()).max(f64::MIN_POSITIVE);
    if x >= 0.0 {
        r
    } else if y >= 0.0 {
        2.0 - r
    } else {
        -2.0 - r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pseudo_angle_grows_with_the_angle() {
        let angles: Vec<f64> = (0..720)
            .map(|k| -std::f64::consts::PI + (k as f64 + 0.5) * std::f64::consts::TAU / 720.0)
            .collect();
        let pseudo: Vec<f64> = angles.iter().map(|a| pseudo_angle(a.cos(), a.sin())).collect();
        assert!(pseudo.windows(2).all(|w| w[0] < w[1]), "not increasing");
        assert_eq!(pseudo_angle(1.0, 0.0), 0.0);
    }
}
