//! From an episode's record to `egolab.frames/1` frames: the ego's and each object's poses at
//! the evaluation times, ground truth as a labelled data set has it (objects the lidar's
//! latest scan hit at least `min_points` times), and what the perception model reports.

use egolab_geom::{Box2, PointSet, Polygon, Pose2, Vec2};
use egolab_metrics::{Boundary, Ego, Frame, GroundTruth, TimedPose};
use egolab_perception::{Counts, FrameView, ObjectView, perceive};
use egolab_scenario::{BoundarySource, Scenario, VehicleKind, draw, whole_multiple};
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
    let (ego, objects) = episode.actors.split_first().expect("the ego is always first");
    let (ego_length, ego_width) = ego.outline.tight_size();
    let aggregated = (scenario.ground_truth.boundary == BoundarySource::Points)
        .then(|| aggregate(record, episode.actors.len(), scenario.ground_truth.points_cell));
    let frames = (0..cadence.n_frames)
        .map(|frame_idx| {
            let step = frame_idx * cadence.frame_steps;
            let future = |user: usize| -> Vec<TimedPose> {
                (0..cadence.n_evals)
                    .map_while(|k| {
                        let pose = record.poses.get(step + k * cadence.eval_steps)?[user]?;
                        Some(TimedPose { t_s: k as f64 * cadence.eval_step, pose })
                    })
                    .collect()
            };
            let ego_poses = future(0);
            let ego_at = ego_poses[0].pose.position;
            let (scan, points) = latest_scan(record, step, episode.actors.len());
            let labels = &scenario.ground_truth;
            let mut ground_truth = Vec::new();
            let mut users = Vec::new();
            for (idx, object) in objects.iter().enumerate() {
                let user = idx + 1;
                let Some(pose) = record.poses[step][user] else { continue };
                let seen = if labels.min_points == 0 {
                    (pose.position - ego_at).length() <= scenario.lidar.range
                } else {
                    points[user].len() as u64 >= labels.min_points
                };
                if !seen {
                    continue;
                }
                let boundary = match &aggregated {
                    None => object.outline.polygon.vertices(),
                    Some(points) => &points[user][..],
                };
                let margin =
                    labels.box_margin + labels.margin_per_m * (pose.position - ego_at).length();
                ground_truth.push(labelled(
                    object,
                    pose,
                    margin,
                    labels.boundary,
                    boundary,
                    future(user),
                ));
                users.push(user);
            }
            let view = FrameView {
                sensor: scan_origin(record, step).unwrap_or(ego_at),
                range: scenario.lidar.range,
                objects: users
                    .iter()
                    .zip(&ground_truth)
                    .map(|(&user, gt)| ObjectView {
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
            let model = &scenario.perception.model;
            let detections =
                perceive(&view, model, scenario.detector_params.as_ref(), &mut rng, &mut counts);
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

/// The returns of the latest scan at or before `step`: all of them (clutter included), and
/// each user's.
fn latest_scan(record: &Record, step: usize, n_users: usize) -> (Vec<Vec2>, Vec<Vec<Vec2>>) {
    let mut by_user = vec![Vec::new(); n_users];
    let mut all = Vec::new();
    let latest = record.scans.partition_point(|scan| scan.step as usize <= step);
    if let Some(scan) = latest.checked_sub(1).map(|idx| &record.scans[idx]) {
        for hit in &scan.hits {
            by_user[hit.user].push(hit.point);
            all.push(hit.point);
        }
        all.extend_from_slice(&scan.clutter);
    }
    (all, by_user)
}

/// Where the sensor was at the latest scan at or before `step`.
fn scan_origin(record: &Record, step: usize) -> Option<Vec2> {
    let latest = record.scans.partition_point(|scan| scan.step as usize <= step);
    latest.checked_sub(1).map(|idx| record.scans[idx].origin)
}

/// Every user's hits in every scan (one per perception frame at the default rates), in its
/// own frame (the paper's aggregated ground-truth shape, §3), thinned to the first point in
/// each `cell`-sided square.
pub fn aggregate(record: &Record, n_users: usize, cell: f64) -> Vec<Vec<Vec2>> {
    let mut cells: Vec<BTreeMap<(i64, i64), Vec2>> = vec![BTreeMap::new(); n_users];
    for scan in &record.scans {
        for hit in &scan.hits {
            let Some(pose) = record.poses[scan.step as usize][hit.user] else { continue };
            let local = pose.to_local(hit.point);
            let key = ((local.x / cell).floor() as i64, (local.y / cell).floor() as i64);
            cells[hit.user].entry(key).or_insert(local);
        }
    }
    cells.into_iter().map(|points| points.into_values().collect()).collect()
}

/// An object as a labeller would box it: the outline's tight box plus `margin` on every
/// side; its true shape is `boundary` (in its own frame): the outline's vertices, or its
/// aggregated lidar points.
fn labelled(
    object: &Actor,
    pose: Pose2,
    margin: f64,
    source: BoundarySource,
    boundary: &[Vec2],
    poses: Vec<TimedPose>,
) -> GroundTruth {
    let (length, width) = object.outline.tight_size();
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
