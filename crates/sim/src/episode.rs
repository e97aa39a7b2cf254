//! One episode: the scenario's road users built and planned, then the world stepped from
//! t = 0 with a fixed step, every pose and contact recorded.

use crate::actor::Actor;
use crate::closed_loop::track::{self, TrackingQuality};
use crate::closed_loop::{self as cl, ClosedLoop, ClosedLoopRun, EgoPlanner, Perceive};
use crate::lidar::{LidarModel, Vertical};
use crate::motion::{self, Follow, Motion, Reactive};
use crate::outline::Outline;
use crate::record::Record;
use crate::road::RoadMap;
use crate::world::World;
use egolab_geom::{Pose2, Vec2};
use egolab_scenario::{
    Behaviour, EgoMotion, Mode, Scenario, TrackerKind, TrafficKind, Vehicle, draw, whole_multiple,
};
use egolab_scenario::{FieldProblem, FieldProblems};
use std::collections::BTreeMap;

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
    /// In closed loop, how the ego and the ego's followers drive.
    pub closed_loop: Option<ClosedLoop>,
}

impl Episode {
    /// Plan episode `episode` of `scenario` (resolved for that episode), seeded with `seed`.
    /// The world runs to `timing.duration + timing.eval_horizon`, so that every perception
    /// frame has its future poses.
    pub fn new(scenario: &Scenario, seed: u64, episode: u64) -> Result<Episode, FieldProblems> {
        let timing = scenario.timing;
        let end = timing.duration + timing.eval_horizon;
        let steps = whole_multiple(end, timing.dt).ok_or_else(|| {
            FieldProblems(vec![FieldProblem::new(
                "timing.duration",
                format!(
                    "{end} s (duration plus eval_horizon) is not a whole number of {} s steps",
                    timing.dt
                ),
            )])
        })?;
        let horizon = steps as f64 * timing.dt;
        let road = RoadMap::new(&scenario.road);
        let outline = |vehicle: &Vehicle, field: &str| {
            Outline::new(vehicle, &mut draw::stream(seed, episode, field)).map_err(|err| {
                FieldProblem::new(
                    field,
                    format!("the outline of these sizes cannot be drawn: {err}"),
                )
            })
        };
        let mut problems = Vec::new();
        let mut actors = Vec::new();
        let ego_outline =
            outline(&scenario.ego.vehicle, "ego.vehicle").map_err(|p| FieldProblems(vec![p]))?;
        let closed = scenario.mode == Mode::ClosedLoop;
        match ego_motion(scenario, &road, &ego_outline, horizon) {
            Ok(motion) => actors.push(Actor { id: "ego".to_owned(), outline: ego_outline, motion }),
            Err(problem) => problems.push(problem),
        }
        for (idx, object) in scenario.objects.iter().enumerate() {
            let at = format!("objects[{idx}]");
            let motion = outline(&object.vehicle, &format!("{at}.vehicle")).and_then(|body| {
                let field = format!("{at}.behaviour.{}", object.behaviour.name());
                let motion = match &object.behaviour {
                    Behaviour::Parked(parked) => {
                        motion::parked(&road, parked, &field).map(Motion::Parked)
                    }
                    Behaviour::Trajectory(trajectory) => {
                        motion::samples(&road, trajectory, object.vehicle.kind, &field)
                            .map(Motion::Samples)
                    }
                    other => match other.drive() {
                        Some(drive) => {
                            Follow::new(&road, drive, &body, horizon, &field).map(Motion::Follow)
                        }
                        None => Err(FieldProblem::new(field, "this behaviour has no motion")),
                    },
                };
                motion.map(|motion| Actor { id: object.id.clone(), outline: body, motion })
            });
            match motion {
                Ok(actor) => actors.push(actor),
                Err(problem) => problems.push(problem),
            }
        }
        let closed_loop = if closed {
            match closed_loop(scenario, &actors, &road, horizon) {
                Ok(config) => Some(config),
                Err(problem) => {
                    problems.push(problem);
                    None
                }
            }
        } else {
            None
        };
        if problems.is_empty() {
            Ok(Episode {
                actors,
                dt: timing.dt,
                steps,
                road,
                lidar: Some(lidar(scenario, steps)),
                noise_stream: (seed, episode),
                closed_loop,
            })
        } else {
            Err(FieldProblems(problems))
        }
    }

    /// Step the world from t = 0 to the end in closed loop: at each perception frame the ego's
    /// planner sees what `perceive` reports and commands its speed; the ego's followers
    /// replan on it. `None` for an open-loop episode.
    pub fn run_closed_loop(&self, perceive: &mut dyn Perceive) -> Option<ClosedLoopRun> {
        let config = self.closed_loop.as_ref()?;
        let mut actors = self.actors.clone();
        let (ego_length, ego_width) = self.actors[0].outline.tight_size();
        let period = config.perception_every as f64 * self.dt;
        let mut planner = EgoPlanner::new(
            &config.planner,
            config.ego_limits,
            config.ego_top_speed,
            ego_width,
            ego_length / 2.0,
            period,
        );
        let mut intents = Vec::new();
        let mut tracking = cl::Tracking::new(&config.tracker);
        // Tracks are predicted within the lookahead plus what 20 m/s (urban top speeds)
        // covers in the prediction's horizon: beyond, none can meet the ego's path in time.
        let prediction_reach = config.planner.lookahead + 20.0 * config.tracker.prediction.horizon;
        let (mut quality, mut last_match) = (TrackingQuality::default(), BTreeMap::new());
        let centres: Vec<Vec2> = self.actors.iter().map(|a| a.outline.polygon.centroid()).collect();
        // Reactive traffic: every moving road user but the ego and its followers.
        let reactive: Vec<usize> = match config.traffic.kind {
            TrafficKind::Scripted => Vec::new(),
            TrafficKind::Reactive => (1..actors.len())
                .filter(|&user| {
                    !config.followers.iter().any(|f| f.user == user)
                        && !matches!(actors[user].motion, Motion::Parked(_))
                })
                .collect(),
        };
        for &user in &reactive {
            let script = Reactive::new(&actors[user].motion, self.dt, self.steps);
            actors[user].motion = Motion::Reactive(script);
        }
        let bodies: Vec<cl::Body> = self
            .actors
            .iter()
            .map(|a| {
                let (length, width) = a.outline.tight_size();
                cl::Body { half_length: length / 2.0, half_width: width / 2.0 }
            })
            .collect();
        let driver = config.traffic.driver;
        let driver_steps = (driver.reaction / self.dt).round().max(1.0) as u64;
        let record = self.simulate(&mut actors, |step, record, actors| {
            let t = step as f64 * self.dt;
            if step % driver_steps == 0 {
                let then = step.saturating_sub(driver_steps) as usize;
                for &user in &reactive {
                    if let Motion::Reactive(motion) = &mut actors[user].motion {
                        cl::replan_reactive(motion, user, (t, then), record, &bodies, &driver);
                    }
                }
            }
            for follower in &config.followers {
                let reaction_steps = (follower.follows.reaction / self.dt).round().max(1.0) as u64;
                if step % reaction_steps != 0 {
                    continue;
                }
                let then = step.saturating_sub(reaction_steps) as f64 * self.dt;
                let Motion::Follow(ego) = &actors[0].motion else {
                    unreachable!("the ego follows")
                };
                let state = ego.state(then);
                let seen = cl::EgoSeen {
                    centre_s: state.s + ego.axle_to_centre(),
                    v: state.v,
                    rear: ego_length / 2.0,
                };
                let ego_at = actors[0].motion.pose_at(then).map(|pose| pose.position);
                if let Motion::Follow(motion) = &mut actors[follower.user].motion {
                    // Followed while on the follower's route, within its lane.
                    let on_route = ego_at.is_some_and(|p| {
                        let seen_at = motion.route().path().project(p);
                        seen_at.distance <= motion.route().width_at(seen_at.s) / 2.0
                    });
                    follower.replan(motion, t, on_route.then_some(seen));
                }
            }
            if step % config.perception_every == 0 {
                let perceived = perceive.perceive(step, record);
                let poses = &record.poses[step as usize];
                let ego_at = poses[0].map_or(Vec2::ZERO, |pose| pose.position);
                let obstacles =
                    tracking.obstacles(t, &perceived, &self.road, (ego_at, prediction_reach));
                if config.tracker.kind == TrackerKind::Kalman {
                    let users = (1..poses.len())
                        .filter_map(|user| Some((user, poses[user]?.to_world(centres[user]))))
                        .collect();
                    let truth = track::TruthFrame { ego: ego_at, users };
                    let tracks = tracking.confirmed();
                    let radius = config.planner.lookahead;
                    track::score_frame(&mut quality, &mut last_match, &truth, &tracks, radius);
                }
                let Motion::Follow(ego) = &mut actors[0].motion else {
                    unreachable!("the ego follows")
                };
                intents.push(planner.decide(t, ego, &obstacles));
            }
        });
        let Motion::Follow(ego) = actors.swap_remove(0).motion else {
            unreachable!("the ego follows")
        };
        let tracking = (config.tracker.kind == TrackerKind::Kalman).then_some(quality);
        Some(ClosedLoopRun { record, intents, ego, tracking })
    }

    /// Step the world from t = 0 to the end, recording poses and contacts (open loop: every
    /// motion as planned).
    pub fn run(&self) -> Record {
        self.simulate(&mut self.actors.clone(), |_, _, _| {})
    }

    /// Step the world from t = 0 to the end with `actors` (this episode's, or a copy whose
    /// motions `after_step` extends), recording poses, contacts and scans; `after_step` sees
    /// each step's record as soon as it is written.
    fn simulate(
        &self,
        actors: &mut [Actor],
        mut after_step: impl FnMut(u64, &Record, &mut [Actor]),
    ) -> Record {
        // Bodies never change; only motions do.
        let outlines: Vec<&Outline> = self.actors.iter().map(|a| &a.outline).collect();
        let mut world = World::new(&outlines);
        let mut record = Record {
            dt: self.dt,
            poses: Vec::with_capacity(self.steps as usize + 1),
            contacts: Vec::new(),
            scans: Vec::new(),
        };
        let mut rng = draw::stream(self.noise_stream.0, self.noise_stream.1, "lidar");
        for step in 0..=self.steps {
            // Each step's time from its index, so no rounding accumulates.
            let t = step as f64 * self.dt;
            let now: Vec<Option<Pose2>> = actors.iter().map(|a| a.motion.pose_at(t)).collect();
            record.contacts.extend(world.step(&now).into_iter().map(|contact| (step, contact)));
            if let Some(lidar) = &self.lidar
                && step % lidar.every_steps == 0
                && step <= lidar.until_step
            {
                record.scans.push(lidar.scan(&world, step, &now, &outlines, &mut rng));
            }
            record.poses.push(now);
            after_step(step, &record, actors);
        }
        record
    }
}

/// The ego's motion: its replayed trajectory, or its drive followed to `horizon` (in closed
/// loop the planner sets the speed: the drive gives the route, start and top speed, and its
/// scripted changes are not followed), which must not leave the end of its route.
fn ego_motion(
    scenario: &Scenario,
    road: &RoadMap,
    outline: &Outline,
    horizon: f64,
) -> Result<Motion, FieldProblem> {
    let ego = &scenario.ego;
    let drive = match &ego.motion {
        EgoMotion::Trajectory(trajectory) => {
            return motion::samples(road, trajectory, ego.vehicle.kind, "ego.trajectory")
                .map(Motion::Samples);
        }
        EgoMotion::Drive(drive) => drive,
    };
    let mut drive = drive.clone();
    if scenario.mode == Mode::ClosedLoop {
        drive.speed_changes.clear();
        drive.stops.clear();
        drive.stop_and_go = None;
        drive.lane_changes.clear();
    }
    let follow = Follow::new(road, &drive, outline, horizon, "ego.drive")?;
    if follow.centre_s(horizon) > follow.route_length() {
        let t = first_time_past(&follow, follow.route_length(), horizon);
        return Err(FieldProblem::new(
            "ego.drive.route",
            format!(
                "the ego leaves the road: it reaches the end of its route ({:.1} m) at t = {t:.2} s, \
                 before the run ends at {horizon} s (extend the route or slow the ego)",
                follow.route_length()
            ),
        ));
    }
    Ok(Motion::Follow(follow))
}

/// The scenario's lidar as the simulator casts it. Open loop scans only while frames are
/// taken (the evaluation horizon provides future poses); in closed loop the ego drives on its
/// scans to the end, step `steps`.
fn lidar(scenario: &Scenario, steps: u64) -> LidarModel {
    let (lidar, timing) = (&scenario.lidar, &scenario.timing);
    LidarModel {
        range: lidar.range,
        rays: (std::f64::consts::TAU / lidar.resolution).round() as usize,
        // The reader checked that a scan period is a whole number of steps.
        every_steps: whole_multiple(1.0 / lidar.rate, timing.dt).unwrap_or(1).max(1),
        until_step: if scenario.mode == Mode::ClosedLoop {
            steps
        } else {
            (timing.duration / timing.dt + 1e-9).floor() as u64
        },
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
    }
}

/// What a closed-loop episode of `scenario` needs beyond its `actors`' planned motions: the
/// ego's planner and drive limits, the perception period, and the followers of the ego.
fn closed_loop(
    scenario: &Scenario,
    actors: &[Actor],
    road: &RoadMap,
    horizon: f64,
) -> Result<ClosedLoop, FieldProblem> {
    let timing = &scenario.timing;
    let drive = scenario
        .ego
        .drive()
        .ok_or_else(|| FieldProblem::new("ego.trajectory", "closed loop needs an `ego.drive`"))?;
    let followers = scenario
        .objects
        .iter()
        .enumerate()
        .filter_map(|(idx, object)| {
            let follows = object.follows_ego?;
            let drive = object.behaviour.drive()?;
            let front = actors.get(idx + 1)?.outline.tight_size().0 / 2.0;
            Some(cl::Follower {
                user: idx + 1,
                follows,
                top: drive.top_speed(),
                limits: drive.limits,
                front,
            })
        })
        .collect();
    Ok(ClosedLoop {
        planner: scenario.ego.planner,
        tracker: scenario.ego.tracker,
        traffic: scenario.traffic,
        // The reader checked that a perception period is a whole number of steps.
        perception_every: whole_multiple(1.0 / timing.perception_rate, timing.dt)
            .unwrap_or(1)
            .max(1),
        ego_top_speed: drive.top_speed(),
        ego_limits: drive.limits,
        followers,
        goal: scenario.ego.goal.clone(),
        // The scripted ego: its drive as written, speed changes and stops kept (open loop
        // would drive it so); no expert when that drive cannot be planned.
        expert_progress: Follow::new(road, drive, &actors[0].outline, horizon, "ego.drive")
            .ok()
            .map(|expert| {
                let end = expert.centre_s(horizon).min(expert.route_length());
                end - expert.centre_s(0.0)
            }),
    })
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
