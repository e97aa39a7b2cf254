//! From an episode's record to `egolab.frames/1` frames: the ego's and each object's poses at
//! the evaluation times, ground truth within the sensor's range, and what the perception
//! model reports.

use egolab_geom::{Box2, Polygon, Pose2, Vec2};
use egolab_metrics::{Boundary, Detection, DetectionShape, Ego, Frame, GroundTruth, TimedPose};
use egolab_scenario::{PerceptionModel, Scenario, VehicleKind, whole_multiple};
use egolab_sim::{Actor, Episode, Record};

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

/// The frames of one episode, named `{name}/ep{episode}/t{time}`.
pub fn episode_frames(
    scenario: &Scenario,
    name: &str,
    episode_idx: u64,
    episode: &Episode,
    record: &Record,
) -> Vec<Frame> {
    let cadence = Cadence::new(scenario);
    let (ego, objects) = episode.actors.split_first().expect("the ego is always first");
    let (ego_length, ego_width) = ego.outline.tight_size();
    (0..cadence.n_frames)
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
            let mut ground_truth = Vec::new();
            for (idx, object) in objects.iter().enumerate() {
                let Some(pose) = record.poses[step][idx + 1] else { continue };
                if (pose.position - ego_at).length() > scenario.lidar.range {
                    continue;
                }
                ground_truth.push(labelled(
                    object,
                    pose,
                    scenario.ground_truth.box_margin,
                    future(idx + 1),
                ));
            }
            let detections = perceive(&scenario.perception.model, &ground_truth);
            let id = format!("{name}/ep{episode_idx}/t{:.2}", step as f64 * record.dt);
            Frame::new(
                id,
                Ego { length_m: ego_length, width_m: ego_width, poses: ego_poses },
                ground_truth,
                detections,
            )
            .expect("simulated frames are consistent by construction")
        })
        .collect()
}

/// An object as a labeller would box it: the outline's tight box plus the margin on every
/// side, and the outline itself as the true shape.
fn labelled(object: &Actor, pose: Pose2, margin: f64, poses: Vec<TimedPose>) -> GroundTruth {
    let (length, width) = object.outline.tight_size();
    let bbox = Box2::new(pose.position, length + 2.0 * margin, width + 2.0 * margin, pose.theta)
        .expect("sizes are positive and poses finite");
    let outline: Vec<Vec2> =
        object.outline.polygon.vertices().iter().map(|v| pose.to_world(*v)).collect();
    // A rigid motion keeps a simple polygon simple; should rounding ever break that, the box
    // stands for the shape, as eval-format.md allows.
    let boundary = Polygon::new(&outline).ok().map(Boundary::Polygon);
    GroundTruth {
        id: object.id.clone(),
        class: Some(class(object.outline.kind).to_owned()),
        bbox,
        boundary,
        poses,
    }
}

/// What the perception model reports for this ground truth.
fn perceive(model: &PerceptionModel, ground_truth: &[GroundTruth]) -> Vec<Detection> {
    match model {
        PerceptionModel::GroundTruth => ground_truth
            .iter()
            .enumerate()
            .map(|(idx, gt)| Detection {
                score: 1.0,
                shape: DetectionShape::Box(gt.bbox),
                object: Some(idx),
                class: gt.class.clone(),
            })
            .collect(),
    }
}
