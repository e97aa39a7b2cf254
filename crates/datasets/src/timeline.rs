//! From a data set's sequence of annotated instants to egolab frames: each instant's boxes in
//! its own ego frame, and the ego's and every object's future poses at the evaluation times
//! `k * dt`, all expressed in that frame.
//!
//! Data sets give the ego's pose in a world frame (Waymo's and nuScenes' global frame,
//! Argoverse 2's city frame) and the objects' boxes in the vehicle frame of their instant.
//! SDE@t needs, for a frame at time `t_i`, the ego and each object at `t_i + t`: the object
//! from the instants that bracket that time (the same id in both), the ego from its pose track,
//! both carried into the vehicle frame at `t_i`.
//!
//! # Choices
//! - Times are integer nanoseconds, so that "the instant 0.5 s later" is found exactly when the
//!   data has one there (Waymo's and Argoverse 2's 10 Hz, nuScenes' 2 Hz keyframes are not
//!   exact multiples in floating point).
//! - Between two instants a pose is interpolated linearly (position, and heading the short way
//!   round); the paper's Waymo segments are 10 Hz, so this moves nothing by more than a
//!   tenth of a second's straight-line motion.
//! - No interpolation across a hole: two neighbouring poses farther apart than 1.5 times the
//!   track's median spacing end the track there (an object that leaves the labels and comes
//!   back is not invented in between), and nothing is extrapolated past a track's end. An
//!   object's list of poses stops at its first missing time (eval-format.md: a ground truth
//!   may stop early, never skip).
//! - The ego's box is centred `center_ahead_m` ahead of the data set's vehicle origin (a rear
//!   axle, for nuScenes and Argoverse 2): the ego pose written is that centre's, so metrics.md's
//!   lateral and longitudinal lines pass through the middle of the car.
//! - Numbers below `egolab_geom::MIN_MAGNITUDE` in magnitude (1e-100), the residue of a
//!   rotation, are written as 0, which the geometry's exact range requires.

use crate::DatasetError;
use egolab_geom::{Box2, MIN_MAGNITUDE, Pose2, Vec2, wrap_angle};
use egolab_metrics::{Detection, DetectionShape, Ego, Frame, GroundTruth, TimedPose};
use std::collections::HashMap;
use std::path::Path;

/// The evaluation times: `0, dt, 2 dt, ...` up to `horizon`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// Spacing of the evaluation times, seconds (> 0).
    pub dt_s: f64,
    /// The last evaluation time, seconds (>= 0).
    pub horizon_s: f64,
}

impl Default for Timing {
    /// metrics.md exact rule 14's simulator times: every 0.5 s up to 10 s.
    fn default() -> Self {
        Timing { dt_s: 0.5, horizon_s: 10.0 }
    }
}

impl Timing {
    /// `(t_s, t_ns)` of every evaluation time: `t_s = k * dt` (a product, as the simulator
    /// writes them), `t_ns` rounded to the nanosecond.
    fn times(&self) -> Vec<(f64, i64)> {
        let n = (self.horizon_s / self.dt_s + 1e-9).floor() as i64;
        (0..=n)
            .map(|k| {
                let t = k as f64 * self.dt_s;
                (t, (t * 1e9).round() as i64)
            })
            .collect()
    }
}

/// The ego's size and where its box sits on the data set's vehicle frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EgoShape {
    /// Length, metres.
    pub length_m: f64,
    /// Width, metres.
    pub width_m: f64,
    /// The box centre's distance ahead of the vehicle frame's origin, metres.
    pub center_ahead_m: f64,
}

/// A bird's-eye box in the vehicle frame of its instant (x forward, y left, heading
/// counter-clockwise from +x).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cuboid {
    /// Centre, metres.
    pub x: f64,
    /// Centre, metres.
    pub y: f64,
    /// Along the heading, metres.
    pub length: f64,
    /// Across the heading, metres.
    pub width: f64,
    /// Radians.
    pub heading: f64,
}

/// A ground-truth object at one instant.
#[derive(Clone, Debug, PartialEq)]
pub struct Labelled {
    /// The id that follows the object across the sequence's instants.
    pub id: String,
    /// Its class, as the data set names it (or as egolab maps it).
    pub class: Option<String>,
    /// Its box.
    pub cuboid: Cuboid,
    /// Its Waymo difficulty level (1 or 2; 1 where the data set has none), which egolab's
    /// frames do not hold: [`crate::Dataset::levels`].
    pub level: u8,
}

/// A detection at one instant.
#[derive(Clone, Debug, PartialEq)]
pub struct Detected {
    /// Confidence in [0, 1].
    pub score: f64,
    /// Its class.
    pub class: Option<String>,
    /// Its box.
    pub cuboid: Cuboid,
}

/// One annotated instant of a sequence.
#[derive(Clone, Debug, PartialEq)]
pub struct Instant {
    /// The frame id egolab writes.
    pub id: String,
    /// Time, nanoseconds (any origin shared by the sequence and its ego track).
    pub time_ns: i64,
    /// The labels.
    pub ground_truth: Vec<Labelled>,
    /// The detections.
    pub detections: Vec<Detected>,
}

/// A sequence of instants (one Waymo context, nuScenes scene, Argoverse 2 log) and, when
/// known, the ego's poses in the world.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sequence {
    /// Sorted by time, no two at the same time.
    pub instants: Vec<Instant>,
    /// `(time_ns, world pose of the vehicle frame)`, sorted by time; `None`: only t = 0.
    pub ego_track: Option<Vec<(i64, Pose2)>>,
}

/// Poses at irregular times, read at any time between its first and last.
struct Track<'a> {
    poses: &'a [(i64, Pose2)],
    max_gap_ns: i64,
}

impl<'a> Track<'a> {
    fn new(poses: &'a [(i64, Pose2)], max_gap_ns: i64) -> Track<'a> {
        Track { poses, max_gap_ns }
    }

    /// The pose at `t_ns`: exact at a sample's time, linear between two samples no farther
    /// apart than the track's gap, else none.
    fn at(&self, t_ns: i64) -> Option<Pose2> {
        let i = self.poses.partition_point(|p| p.0 < t_ns);
        let after = self.poses.get(i)?;
        if after.0 == t_ns {
            return Some(after.1);
        }
        let before = self.poses.get(i.checked_sub(1)?)?;
        if after.0 - before.0 > self.max_gap_ns {
            return None;
        }
        let s = (t_ns - before.0) as f64 / (after.0 - before.0) as f64;
        let (a, b) = (before.1, after.1);
        Some(Pose2 {
            position: a.position + (b.position - a.position) * s,
            theta: a.theta + wrap_angle(b.theta - a.theta) * s,
        })
    }
}

/// 1.5 times the median spacing of sorted times (`i64::MAX` with fewer than two).
fn max_gap(times: impl Iterator<Item = i64>) -> i64 {
    let times: Vec<i64> = times.collect();
    let mut gaps: Vec<i64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    if gaps.is_empty() {
        return i64::MAX;
    }
    gaps.sort_unstable();
    let median = gaps[gaps.len() / 2];
    median.saturating_add(median / 2)
}

fn clean(x: f64) -> f64 {
    if x.abs() < MIN_MAGNITUDE { 0.0 } else { x }
}

fn pose(t_s: f64, p: Pose2) -> TimedPose {
    TimedPose { t_s, pose: Pose2::new(clean(p.position.x), clean(p.position.y), clean(p.theta)) }
}

/// `local` (a pose in the vehicle frame at `from`) in the world.
fn to_world(from: Pose2, local: Pose2) -> Pose2 {
    Pose2 { position: from.to_world(local.position), theta: from.theta + local.theta }
}

/// `world` in the vehicle frame at `to`.
fn to_local(to: Pose2, world: Pose2) -> Pose2 {
    Pose2 { position: to.to_local(world.position), theta: wrap_angle(world.theta - to.theta) }
}

fn cuboid_pose(c: &Cuboid) -> Pose2 {
    Pose2::new(c.x, c.y, c.heading)
}

fn to_box(c: &Cuboid) -> Result<Box2, egolab_geom::GeomError> {
    Box2::new(Vec2::new(clean(c.x), clean(c.y)), c.length, c.width, clean(c.heading))
}

/// The frames of `sequence`, in its order. `path` locates problems (the file the sequence was
/// read from).
pub fn frames(
    path: &Path,
    sequence: &Sequence,
    timing: &Timing,
    ego: &EgoShape,
) -> Result<Vec<Frame>, DatasetError> {
    let times = timing.times();
    let ego_track = sequence
        .ego_track
        .as_deref()
        .map(|poses| Track::new(poses, max_gap(poses.iter().map(|p| p.0))));
    // An object's hole is measured against the sequence's own spacing, not the object's.
    let instant_gap = max_gap(sequence.instants.iter().map(|i| i.time_ns));
    // Each object's world poses across the sequence (only needed with an ego track).
    let mut object_poses: HashMap<&str, Vec<(i64, Pose2)>> = HashMap::new();
    let mut world_at: Vec<Option<Pose2>> = Vec::with_capacity(sequence.instants.len());
    for instant in &sequence.instants {
        let world = match &ego_track {
            Some(track) => Some(track.at(instant.time_ns).ok_or_else(|| {
                DatasetError::invalid(
                    path,
                    format!("frame {:?}", instant.id),
                    format!(
                        "no ego pose at or around its time ({} ns): the poses given cover {}",
                        instant.time_ns,
                        cover(track.poses)
                    ),
                )
            })?),
            None => None,
        };
        if let Some(world) = world {
            for gt in &instant.ground_truth {
                object_poses
                    .entry(gt.id.as_str())
                    .or_default()
                    .push((instant.time_ns, to_world(world, cuboid_pose(&gt.cuboid))));
            }
        }
        world_at.push(world);
    }
    let object_tracks: HashMap<&str, Track> =
        object_poses.iter().map(|(id, poses)| (*id, Track::new(poses, instant_gap))).collect();
    let ego_center = Pose2::new(ego.center_ahead_m, 0.0, 0.0);

    let mut frames = Vec::with_capacity(sequence.instants.len());
    for (instant, world) in sequence.instants.iter().zip(world_at) {
        let at = |what: String| format!("frame {:?}, {what}", instant.id);
        // The ego at each evaluation time, in this instant's vehicle frame.
        let mut ego_poses = vec![pose(0.0, ego_center)];
        if let (Some(track), Some(world)) = (&ego_track, world) {
            for &(t_s, t_ns) in &times[1..] {
                let Some(later) = track.at(instant.time_ns + t_ns) else { break };
                ego_poses.push(pose(t_s, to_local(world, to_world(later, ego_center))));
            }
        }
        let mut ground_truth = Vec::with_capacity(instant.ground_truth.len());
        for (index, gt) in instant.ground_truth.iter().enumerate() {
            let bbox = to_box(&gt.cuboid).map_err(|e| {
                DatasetError::invalid(
                    path,
                    at(format!("ground truth {index} ({:?})", gt.id)),
                    e.to_string(),
                )
            })?;
            let mut poses = vec![pose(0.0, cuboid_pose(&gt.cuboid))];
            if let Some(world) = world {
                let track = &object_tracks[gt.id.as_str()];
                for &(t_s, t_ns) in &times[1..ego_poses.len()] {
                    let Some(later) = track.at(instant.time_ns + t_ns) else { break };
                    poses.push(pose(t_s, to_local(world, later)));
                }
            }
            ground_truth.push(GroundTruth {
                id: gt.id.clone(),
                class: gt.class.clone(),
                bbox,
                boundary: None,
                poses,
            });
        }
        let mut detections = Vec::with_capacity(instant.detections.len());
        for (index, det) in instant.detections.iter().enumerate() {
            let bbox = to_box(&det.cuboid).map_err(|e| {
                DatasetError::invalid(path, at(format!("detection {index}")), e.to_string())
            })?;
            detections.push(Detection {
                score: det.score,
                shape: DetectionShape::Box(bbox),
                object: None,
                class: det.class.clone(),
            });
        }
        let ego = Ego { length_m: ego.length_m, width_m: ego.width_m, poses: ego_poses };
        let frame = Frame::new(instant.id.clone(), ego, ground_truth, detections).map_err(|e| {
            DatasetError::invalid(path, format!("frame {:?}", instant.id), e.to_string())
        })?;
        frames.push(frame);
    }
    Ok(frames)
}

fn cover(poses: &[(i64, Pose2)]) -> String {
    match (poses.first(), poses.last()) {
        (Some(a), Some(b)) => format!("{} ns to {} ns", a.0, b.0),
        _ => "nothing".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cuboid(x: f64, y: f64, heading: f64) -> Cuboid {
        Cuboid { x, y, length: 4.0, width: 2.0, heading }
    }

    /// The ego drives +x at 10 m/s from the world origin, turning its heading to pi/2 over
    /// the second; a car parked at world (20, 5) is labelled at 0, 0.5 and 1 s.
    /// Worked by hand: at t = 0 the car is at (20, 5) in the vehicle frame; the ego's box
    /// centre (1 m ahead of the origin) at 0.5 s is at world (6, 0) with heading pi/4
    /// (linear between the poses at 0 and 1 s: (0,0,0) and (10,0,pi/2) give (5,0,pi/4), its
    /// centre 1 m ahead at (5 + cos pi/4, sin pi/4)); the car at 0.5 s stays at (20, 5).
    /// From the frame at 0.5 s (ego origin (5, 0), heading pi/4), the car is at
    /// Rot(-pi/4) (15, 5) = (20/sqrt 2, -10/sqrt 2) = (14.142..., -7.071...).
    #[test]
    fn futures_are_carried_into_the_frame_of_their_instant() {
        let world = |t: f64| Pose2::new(10.0 * t, 0.0, std::f64::consts::FRAC_PI_2 * t);
        let track: Vec<(i64, Pose2)> =
            [0.0, 1.0].iter().map(|&t| ((t * 1e9) as i64, world(t))).collect();
        let instants = [0.0, 0.5, 1.0]
            .iter()
            .map(|&t| {
                let local = to_local(world(t), Pose2::new(20.0, 5.0, 0.0));
                Instant {
                    id: format!("f{t}"),
                    time_ns: (t * 1e9) as i64,
                    ground_truth: vec![Labelled {
                        id: "car".into(),
                        class: None,
                        cuboid: cuboid(local.position.x, local.position.y, local.theta),
                        level: 1,
                    }],
                    detections: vec![],
                }
            })
            .collect();
        let sequence = Sequence { instants, ego_track: Some(track) };
        let timing = Timing { dt_s: 0.5, horizon_s: 10.0 };
        let ego = EgoShape { length_m: 4.0, width_m: 2.0, center_ahead_m: 1.0 };
        let frames = frames(Path::new("x"), &sequence, &timing, &ego).unwrap();
        assert_eq!(frames.len(), 3);
        let first = &frames[0];
        // Track ends at 1 s: times 0, 0.5, 1.
        let ego_times: Vec<f64> = first.ego().poses.iter().map(|p| p.t_s).collect();
        assert_eq!(ego_times, [0.0, 0.5, 1.0]);
        let half = first.ego().poses[1].pose;
        let r = std::f64::consts::FRAC_1_SQRT_2;
        assert!((half.position.x - (5.0 + r)).abs() < 1e-12 && (half.position.y - r).abs() < 1e-12);
        assert!((half.theta - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
        // The parked car never moves in the first frame's coordinates.
        for p in &first.ground_truth()[0].poses {
            assert!(
                (p.pose.position.x - 20.0).abs() < 1e-12 && (p.pose.position.y - 5.0).abs() < 1e-12
            );
        }
        // From the frame at 0.5 s the car is at (14.142, -7.071) and stays there.
        let middle = &frames[1];
        let car = &middle.ground_truth()[0];
        assert_eq!(car.poses.len(), 2, "0 and 0.5 s: the labels end at 1 s");
        let b = car.bbox.center();
        assert!((b.x - 20.0 * r).abs() < 1e-12 && (b.y + 10.0 * r).abs() < 1e-12);
        assert_eq!(middle.ego().poses[0].pose, Pose2::new(1.0, 0.0, 0.0));
        // The last frame: t = 0 only.
        assert_eq!(frames[2].ego().poses.len(), 1);
    }

    /// An object missing from the middle instant stops there: its poses are a prefix.
    #[test]
    fn an_object_stops_at_its_first_hole() {
        let instants = (0..3)
            .map(|k| Instant {
                id: format!("f{k}"),
                time_ns: k * 500_000_000,
                ground_truth: if k == 1 {
                    vec![]
                } else {
                    vec![Labelled {
                        id: "a".into(),
                        class: None,
                        cuboid: cuboid(10.0, 0.0, 0.0),
                        level: 1,
                    }]
                },
                detections: vec![],
            })
            .collect();
        let track = (0..3).map(|k| (k * 500_000_000, Pose2::ORIGIN)).collect();
        let sequence = Sequence { instants, ego_track: Some(track) };
        let ego = EgoShape { length_m: 4.0, width_m: 2.0, center_ahead_m: 0.0 };
        let frames = frames(Path::new("x"), &sequence, &Timing::default(), &ego).unwrap();
        assert_eq!(frames[0].ego().poses.len(), 3);
        assert_eq!(frames[0].ground_truth()[0].poses.len(), 1);
    }

    /// Without an ego track every frame has t = 0 only.
    #[test]
    fn no_track_means_t_zero_only() {
        let sequence = Sequence {
            instants: vec![Instant {
                id: "f".into(),
                time_ns: 0,
                ground_truth: vec![Labelled {
                    id: "a".into(),
                    class: None,
                    cuboid: cuboid(1e-200, 0.0, 0.0),
                    level: 1,
                }],
                detections: vec![],
            }],
            ego_track: None,
        };
        let ego = EgoShape { length_m: 4.0, width_m: 2.0, center_ahead_m: 0.0 };
        let frames = frames(Path::new("x"), &sequence, &Timing::default(), &ego).unwrap();
        assert_eq!(frames[0].ego().poses.len(), 1);
        assert_eq!(frames[0].ground_truth()[0].bbox.center().x, 0.0, "1e-200 is written as 0");
    }
}
