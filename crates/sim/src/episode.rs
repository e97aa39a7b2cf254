//! One episode: the scenario's road users built and planned, then the world stepped from
//! t = 0 with a fixed step, every pose and contact recorded.

use crate::error::Invalid;
use crate::lidar::{LidarModel, Scan, Vertical};
use crate::motion::{self, Follow, Motion};
use crate::outline::Outline;
use crate::road::RoadMap;
use crate::world::{Contact, World};
use egolab_geom::{Pose2, Vec2};
use egolab_scenario::{Behaviour, Scenario, Vehicle, draw, whole_multiple};

/// A road user: its body and its planned motion.
#[derive(Clone, Debug)]
pub struct Actor {
    /// `ego`, or the object's id.
    pub id: String,
    /// Its body.
    pub outline: Outline,
    /// How it moves.
    pub motion: Motion,
}

/// An episode ready to run: users planned, times fixed.
#[derive(Clone, Debug)]
pub struct Episode {
    /// The ego first, then the objects in file order.
    pub actors: Vec<Actor>,
    /// The step, seconds.
    pub dt: f64,
    /// How many steps after t = 0 are taken (the world is recorded at steps 0 to `steps`).
    pub steps: u64,
    /// The road.
    pub road: RoadMap,
    /// The sensor; `None` steps the world without scanning.
    pub lidar: Option<LidarModel>,
    /// The seed and episode index the sensor's noise is drawn from.
    pub noise_stream: (u64, u64),
}

/// Everything that happened in an episode.
#[derive(Clone, Debug)]
pub struct Record {
    /// The step, seconds; step `k` is at time `k * dt`.
    pub dt: f64,
    /// `poses[k][i]`: user `i`'s pose at step `k` (`None`: not in the world).
    pub poses: Vec<Vec<Option<Pose2>>>,
    /// Contacts that began, with the step at which rapier reported them.
    pub contacts: Vec<(u64, Contact)>,
    /// Every lidar scan, in time order.
    pub scans: Vec<Scan>,
}

impl Record {
    /// The latest scan taken at or before `step` (what a frame at `step` sees).
    pub fn latest_scan(&self, step: usize) -> Option<&Scan> {
        let after = self.scans.partition_point(|scan| scan.step as usize <= step);
        after.checked_sub(1).map(|idx| &self.scans[idx])
    }
}

impl Episode {
    /// Plan episode `episode` of `scenario` (resolved for that episode), seeded with `seed`.
    /// The world runs to `timing.duration + timing.eval_horizon`, so that every perception
    /// frame has its future poses.
    pub fn new(scenario: &Scenario, seed: u64, episode: u64) -> Result<Episode, Vec<Invalid>> {
        let timing = scenario.timing;
        let end = timing.duration + timing.eval_horizon;
        let steps = whole_multiple(end, timing.dt).ok_or_else(|| {
            vec![Invalid::new(
                "timing.duration",
                format!(
                    "{end} s (duration plus eval_horizon) is not a whole number of {} s steps",
                    timing.dt
                ),
            )]
        })?;
        let horizon = steps as f64 * timing.dt;
        let road = RoadMap::new(&scenario.road);
        let outline = |vehicle: &Vehicle, field: &str| {
            Outline::new(vehicle, &mut draw::stream(seed, episode, field))
        };
        let mut problems = Vec::new();
        let mut actors = Vec::new();

        let ego_outline = outline(&scenario.ego.vehicle, "ego.vehicle");
        match Follow::new(&road, &scenario.ego.drive, &ego_outline, horizon, "ego.drive") {
            Ok(follow) => {
                let reached = follow.centre_s(horizon);
                if reached > follow.route_length() {
                    let t = first_time_past(&follow, follow.route_length(), horizon);
                    problems.push(Invalid::new(
                        "ego.drive.route",
                        format!(
                            "the ego leaves the road: it reaches the end of its route ({:.1} m) at t = {t:.2} s, \
                             before the run ends at {horizon} s (extend the route or slow the ego)",
                            follow.route_length()
                        ),
                    ));
                }
                actors.push(Actor {
                    id: "ego".to_owned(),
                    outline: ego_outline,
                    motion: Motion::Follow(follow),
                });
            }
            Err(problem) => problems.push(problem),
        }
        for (idx, object) in scenario.objects.iter().enumerate() {
            let at = format!("objects[{idx}]");
            let body = outline(&object.vehicle, &format!("{at}.vehicle"));
            let field = format!("{at}.behaviour.{}", object.behaviour.name());
            let motion = match &object.behaviour {
                Behaviour::Parked(parked) => {
                    motion::parked(&road, parked, &field).map(Motion::Parked)
                }
                Behaviour::Trajectory(trajectory) => {
                    motion::samples(&road, trajectory, object.vehicle.kind, &field)
                        .map(Motion::Samples)
                }
                other => {
                    let drive = other.drive().expect("the other kinds drive");
                    Follow::new(&road, drive, &body, horizon, &field).map(Motion::Follow)
                }
            };
            match motion {
                Ok(motion) => actors.push(Actor { id: object.id.clone(), outline: body, motion }),
                Err(problem) => problems.push(problem),
            }
        }
        let lidar = &scenario.lidar;
        let lidar = LidarModel {
            range: lidar.range,
            rays: (std::f64::consts::TAU / lidar.resolution).round() as usize,
            every_steps: whole_multiple(1.0 / lidar.rate, timing.dt)
                .expect("checked by the reader"),
            until_step: (timing.duration / timing.dt + 1e-9).floor() as u64,
            range_noise: lidar.range_noise,
            range_noise_per_m: lidar.range_noise_per_m,
            dropout: lidar.dropout,
            mount: Vec2::new(lidar.mount.x, lidar.mount.y),
            clutter: lidar.clutter,
            dropout_per_m: lidar.dropout_per_m,
            vertical: lidar
                .mount
                .height
                .map(|height| Vertical { height, lowest_tan: lidar.lowest_beam.tan() }),
            fade_range: lidar.fade_range,
        };
        if problems.is_empty() {
            Ok(Episode {
                actors,
                dt: timing.dt,
                steps,
                road,
                lidar: Some(lidar),
                noise_stream: (seed, episode),
            })
        } else {
            Err(problems)
        }
    }

    /// Step the world from t = 0 to the end, recording poses and contacts.
    pub fn run(&self) -> Record {
        let outlines: Vec<&Outline> = self.actors.iter().map(|a| &a.outline).collect();
        let mut world = World::new(&outlines);
        let mut poses = Vec::with_capacity(self.steps as usize + 1);
        let mut contacts = Vec::new();
        let mut scans = Vec::new();
        let mut rng = draw::stream(self.noise_stream.0, self.noise_stream.1, "lidar");
        for step in 0..=self.steps {
            // Each step's time from its index, so no rounding accumulates.
            let t = step as f64 * self.dt;
            let now: Vec<Option<Pose2>> = self.actors.iter().map(|a| a.motion.pose_at(t)).collect();
            contacts.extend(world.step(&now).into_iter().map(|contact| (step, contact)));
            if let Some(lidar) = &self.lidar
                && step % lidar.every_steps == 0
                && step <= lidar.until_step
            {
                scans.push(lidar.scan(&world, step, &now, &outlines, &mut rng));
            }
            poses.push(now);
        }
        Record { dt: self.dt, poses, contacts, scans }
    }
}

/// When a route follower's centre first passes `s` (bisection: the centre never moves back).
fn first_time_past(follow: &Follow, s: f64, horizon: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, horizon);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if follow.centre_s(mid) > s { hi = mid } else { lo = mid }
    }
    hi
}
