//! From an episode's record to `egolab.frames/1` frames: the ego's and each object's poses at
//! the evaluation times, ground truth as a labelled data set has it (objects the lidar's
//! latest scan hit at least `min_points` times), and what the perception model reports.

use egolab_geom::{Box2, PointSet, Polygon, Pose2, Vec2};
use egolab_metrics::{Boundary, Ego, Frame, GroundTruth, TimedPose};
use egolab_perception::{Counts, FrameView, Noise, ObjectView, Tracks, perceive};
use egolab_scenario::{BoundarySource, Mirrors, Scenario, VehicleKind, draw, whole_multiple};
use egolab_sim::lidar::Scan;
use egolab_sim::{Actor, Episode, Record};
use std::collections::BTreeMap;

/// The class a type is evaluated as (the Waymo Open Dataset's classes, as the paper uses).
pub fn class(kind: VehicleKind) -> &'static str {
    match kind {
        VehicleKind::Cyclist => "cyclist",
        VehicleKind::Pedestrian => "pedestrian",
        VehicleKind::Sedan
        | VehicleKind::Suv
        | VehicleKind::Van
        | VehicleKind::Pickup
        | VehicleKind::Truck
        | VehicleKind::Bus => "vehicle",
    }
}

/// Steps between perception frames, frames, steps between evaluation times, and times.
struct Cadence {
    frame_steps: usize,
    n_frames: usize,
    eval_steps: usize,
    n_evals: usize,
    eval_step: f64,
}

impl Cadence {
    fn new(scenario: &Scenario) -> Cadence {
        let timing = scenario.timing;
        let period = 1.0 / timing.perception_rate;
        // The scenario reader checked that each of these is a whole number.
        let whole =
            |a: f64, b: f64| whole_multiple(a, b).expect("checked by the scenario reader") as usize;
        Cadence {
            frame_steps: whole(period, timing.dt),
            n_frames: (timing.duration / period + 1e-9).floor() as usize + 1,
            eval_steps: whole(timing.eval_step, timing.dt),
            n_evals: whole(timing.eval_horizon, timing.eval_step) + 1,
            eval_step: timing.eval_step,
        }
    }
}

/// Steps between perception frames.
pub fn frame_steps(scenario: &Scenario) -> usize {
    Cadence::new(scenario).frame_steps
}

/// Each perception frame's index and step.
pub fn perception_frames(scenario: &Scenario) -> impl Iterator<Item = (usize, usize)> {
    let cadence = Cadence::new(scenario);
    (0..cadence.n_frames).map(move |frame_idx| (frame_idx, frame_idx * cadence.frame_steps))
}

/// The frames of one episode, named `{name}/ep{episode}/t{time}`, and what perception
/// counted. Each frame's detections draw from their own stream, keyed by the episode's seed
/// and index and `perception/{frame}`.
pub fn episode_frames(
    scenario: &Scenario,
    name: &str,
    episode_idx: u64,
    episode: &Episode,
    record: &Record,
) -> (Vec<Frame>, Counts) {
    let mut counts = Counts::default();
    let cadence = Cadence::new(scenario);
    let ego = &episode.actors[0];
    let (ego_length, ego_width) = ego.outline.tight_size();
    let labeller = Labeller::new(&scenario.ground_truth, episode.noise_stream);
    let mut tracks = Tracks::default();
    let aggregated = (scenario.ground_truth.boundary == BoundarySource::Points).then(|| {
        aggregate(record, episode.actors.len(), scenario.ground_truth.points_cell, &labeller)
    });
    let frames = (0..cadence.n_frames)
        .map(|frame_idx| {
            let step = frame_idx * cadence.frame_steps;
            let future = |user: usize| -> Vec<TimedPose> {
                (0..cadence.n_evals)
                    .map_while(|k| {
                        let at = step + k * cadence.eval_steps;
                        let pose = if user == 0 {
                            record.poses.get(at)?[0]?
                        } else {
                            labeller.pose(record, user, at)?
                        };
                        Some(TimedPose { t_s: k as f64 * cadence.eval_step, pose })
                    })
                    .collect()
            };
            let ego_poses = future(0);
            // A ground truth lists the first of the ego's times (egolab.frames/1): one that
            // outlives a replayed ego is cut where the ego's recording ends.
            let object_future = |user: usize| {
                let mut poses = future(user);
                poses.truncate(ego_poses.len());
                poses
            };
            let boundary = |user: usize| match &aggregated {
                None => episode.actors[user].outline.polygon.vertices(),
                Some(points) => &points[user][..],
            };
            let seen = perceive_frame(
                scenario,
                episode,
                record,
                &labeller,
                (step, frame_idx),
                Labels { future: &object_future, boundary: &boundary },
                (&mut tracks, &mut counts),
            );
            let (ground_truth, detections) = (seen.ground_truth, seen.detections);
            let id = format!("{name}/ep{episode_idx}/t{:.2}", step as f64 * record.dt);
            Frame::new(
                id,
                Ego { length_m: ego_length, width_m: ego_width, poses: ego_poses },
                ground_truth,
                detections,
            )
            .expect("simulated frames are consistent by construction")
        })
        .collect();
    (frames, counts)
}

/// What one perception frame holds: the objects seen, as ground truth, the users they are,
/// and what the perception model reports (its `object` indexes `ground_truth`).
pub struct Seen {
    /// The road users seen, in order.
    pub users: Vec<usize>,
    /// Their labelled ground truth.
    pub ground_truth: Vec<GroundTruth>,
    /// The detections.
    pub detections: Vec<egolab_metrics::Detection>,
}

/// How a frame's ground truth is completed: each user's poses at the evaluation times, and
/// its true shape in its own frame.
pub struct Labels<'a, 'b> {
    /// Poses at the evaluation times (none in closed loop, where the future has not happened).
    pub future: &'a dyn Fn(usize) -> Vec<TimedPose>,
    /// The outline's vertices or the aggregated points.
    pub boundary: &'a dyn Fn(usize) -> &'b [Vec2],
}

/// Perception frame `frame_idx` at `step`: ground truth as a labelled data set has it (with
/// `labels_of`'s poses and shapes) and the model's detections, drawn from
/// the frame's own stream (`perception/{frame_idx}`) and each object's
/// (`perception/{frame_idx}/object/{user}`), with the objects' persistent errors in `tracks`
/// (frames in time order). Open loop calls it on the finished record, closed loop on the
/// record so far: the same frame gives the same detections.
pub fn perceive_frame(
    scenario: &Scenario,
    episode: &Episode,
    record: &Record,
    labeller: &Labeller,
    (step, frame_idx): (usize, usize),
    labels_of: Labels<'_, '_>,
    (tracks, counts): (&mut Tracks, &mut Counts),
) -> Seen {
    let objects = &episode.actors[1..];
    let ego_at = record.poses[step][0].expect("the ego is in the world").position;
    let latest = record.latest_scan(step);
    let (scan, points) = returns(latest, episode.actors.len());
    let labels = &scenario.ground_truth;
    let mut ground_truth = Vec::new();
    let mut users = Vec::new();
    for (idx, object) in objects.iter().enumerate() {
        let user = idx + 1;
        let Some(pose) = labeller.pose(record, user, step) else { continue };
        let seen = if labels.min_points == 0 {
            (pose.position - ego_at).length() <= scenario.lidar.range
        } else {
            points[user].len() as u64 >= labels.min_points
        };
        if !seen {
            continue;
        }
        let margin = labels.box_margin + labels.margin_per_m * (pose.position - ego_at).length();
        ground_truth.push(labelled(
            object,
            pose,
            (margin, labels.mirrors),
            labels.boundary,
            (labels_of.boundary)(user),
            (labels_of.future)(user),
        ));
        users.push(user);
    }
    let view = FrameView {
        time_s: step as f64 * record.dt,
        sensor: latest.map_or(ego_at, |scan| scan.origin),
        range: scenario.lidar.range,
        objects: users
            .iter()
            .zip(&ground_truth)
            .map(|(&user, gt)| ObjectView {
                track: user,
                pose: record.poses[step][user].expect("present"),
                gt_box: gt.bbox,
                outline: episode.actors[user].outline.polygon.vertices(),
                points: &points[user],
                class: gt.class.as_deref(),
            })
            .collect(),
        scan: &scan,
    };
    let (seed, episode_key) = episode.noise_stream;
    let mut rng = draw::stream(seed, episode_key, &format!("perception/{frame_idx}"));
    let noise = Noise { frame: &mut rng, keys: (seed, episode_key, frame_idx), tracks };
    let model = &scenario.perception.model;
    let detections = perceive(&view, model, scenario.detector_params.as_ref(), noise, counts);
    Seen { users, ground_truth, detections }
}

/// The returns of `scan`: all of them (clutter included), and each user's.
fn returns(scan: Option<&Scan>, n_users: usize) -> (Vec<Vec2>, Vec<Vec<Vec2>>) {
    let mut by_user = vec![Vec::new(); n_users];
    let mut all = Vec::new();
    if let Some(scan) = scan {
        for hit in &scan.hits {
            by_user[hit.user].push(hit.point);
            all.push(hit.point);
        }
        all.extend_from_slice(&scan.clutter);
    }
    (all, by_user)
}

/// Where an annotator puts each object: its true pose plus a seeded error per object and step,
/// growing with its distance from the ego (`ground_truth.pose_jitter`, `heading_jitter`,
/// `jitter_per_m`; none by default).
#[derive(Clone, Copy, Debug)]
pub struct Labeller {
    seed: u64,
    episode: u64,
    pose_jitter: f64,
    heading_jitter: f64,
    per_m: f64,
}

impl Labeller {
    /// The labeller of `episode` (its seed and index) under `labels`.
    pub fn new(labels: &egolab_scenario::GroundTruth, (seed, episode): (u64, u64)) -> Labeller {
        Labeller {
            seed,
            episode,
            pose_jitter: labels.pose_jitter,
            heading_jitter: labels.heading_jitter,
            per_m: labels.jitter_per_m,
        }
    }

    /// User `user`'s annotated pose at `step` (`None` when it is not in the world, or the
    /// run has no such step).
    pub fn pose(&self, record: &Record, user: usize, step: usize) -> Option<Pose2> {
        let pose = record.poses.get(step)?[user]?;
        if self.pose_jitter == 0.0 && self.heading_jitter == 0.0 {
            return Some(pose);
        }
        let ego = record.poses[step][0].map_or(pose.position, |p| p.position);
        let scale = 1.0 + self.per_m * (pose.position - ego).length();
        let mut rng = draw::stream(self.seed, self.episode, &format!("annotation/{user}/{step}"));
        let (dx, dy, dh) = (
            draw::standard_normal(&mut rng),
            draw::standard_normal(&mut rng),
            draw::standard_normal(&mut rng),
        );
        Some(Pose2 {
            position: pose.position + Vec2::new(dx, dy) * (self.pose_jitter * scale),
            theta: pose.theta + dh * self.heading_jitter * scale,
        })
    }
}

/// Every user's hits in every scan (one per perception frame at the default rates), in its
/// own frame as the labeller placed it (the paper's aggregated ground-truth shape, §3), thinned to the first point in
/// each `cell`-sided square.
pub fn aggregate(
    record: &Record,
    n_users: usize,
    cell: f64,
    labeller: &Labeller,
) -> Vec<Vec<Vec2>> {
    let mut cells: Vec<BTreeMap<(i64, i64), Vec2>> = vec![BTreeMap::new(); n_users];
    for scan in &record.scans {
        // Each user's annotated pose once per scan, not once per return.
        let poses: Vec<Option<Pose2>> =
            (0..n_users).map(|user| labeller.pose(record, user, scan.step as usize)).collect();
        for hit in &scan.hits {
            let Some(pose) = poses[hit.user] else { continue };
            let local = pose.to_local(hit.point);
            let key = ((local.x / cell).floor() as i64, (local.y / cell).floor() as i64);
            cells[hit.user].entry(key).or_insert(local);
        }
    }
    cells.into_iter().map(|points| points.into_values().collect()).collect()
}

/// An object as a labeller would box it: the outline's tight box (with its mirrors or
/// without, as `mirrors` says) plus `margin` on every side; its true shape is `boundary` (in
/// its own frame): the outline's vertices, or its aggregated lidar points.
fn labelled(
    object: &Actor,
    pose: Pose2,
    (margin, mirrors): (f64, Mirrors),
    source: BoundarySource,
    boundary: &[Vec2],
    poses: Vec<TimedPose>,
) -> GroundTruth {
    let (length, width) = match mirrors {
        Mirrors::Include => object.outline.tight_size(),
        Mirrors::Exclude => (object.outline.length, object.outline.width),
    };
    let bbox = Box2::new(pose.position, length + 2.0 * margin, width + 2.0 * margin, pose.theta)
        .expect("sizes are positive and poses finite");
    let world: Vec<Vec2> = boundary.iter().map(|v| pose.to_world(*v)).collect();
    // A rigid motion keeps a simple polygon simple; should rounding ever break that, or an
    // object have no points, the box stands for the shape, as eval-format.md allows.
    let boundary = match source {
        BoundarySource::Outline => Polygon::new(&world).ok().map(Boundary::Polygon),
        BoundarySource::Points => PointSet::new(world).ok().map(Boundary::Points),
    };
    GroundTruth {
        id: object.id.clone(),
        class: Some(class(object.outline.kind).to_owned()),
        bbox,
        boundary,
        poses,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use egolab_sim::Record;

    fn record() -> Record {
        let poses = vec![vec![Some(Pose2::ORIGIN), Some(Pose2::new(20.0, 0.0, 0.0))]; 3];
        Record { dt: 0.05, poses, contacts: Vec::new(), scans: Vec::new() }
    }

    #[test]
    fn without_jitter_the_annotated_pose_is_the_true_one() {
        let labels = egolab_scenario::GroundTruth::default();
        let labeller = Labeller::new(&labels, (1, 0));
        assert_eq!(labeller.pose(&record(), 1, 2), Some(Pose2::new(20.0, 0.0, 0.0)));
    }

    #[test]
    fn jitter_is_seeded_per_object_and_step_and_grows_with_distance() {
        let labels = egolab_scenario::GroundTruth {
            pose_jitter: 0.1,
            jitter_per_m: 0.05,
            ..Default::default()
        };
        let labeller = Labeller::new(&labels, (1, 0));
        let (a, b) =
            (labeller.pose(&record(), 1, 1).unwrap(), labeller.pose(&record(), 1, 2).unwrap());
        assert_ne!(a, b);
        assert_eq!(a, labeller.pose(&record(), 1, 1).unwrap());
        // At 20 m the sd is 0.1 * (1 + 0.05 * 20) = 0.2 m per axis: 400 draws' RMS within 15%.
        let rms = ((0..400)
            .map(|k| {
                let l = Labeller::new(&labels, (k, 0));
                (l.pose(&record(), 1, 0).unwrap().position - Vec2::new(20.0, 0.0)).length().powi(2)
                    / 2.0
            })
            .sum::<f64>()
            / 400.0)
            .sqrt();
        assert!((rms - 0.2).abs() < 0.03, "{rms}");
    }
}
