//! An episode as an MCAP file that Foxglove opens as a 3-D scene with plots: the road once,
//! then per perception frame the outlines, ground-truth boxes, detections and the scaled ego
//! collision box (`/scene`), per scan the lidar returns (`/lidar`), and per frame numbers to
//! plot (`/stats`). Messages are JSON (Foxglove's `json` message encoding with `jsonschema`
//! schemas) stamped with simulation time from 0.
//!
//! The file is byte-identical across reruns: no compression (mcap's default zstd would use one
//! thread per core, `shared/notes/dependencies.md`), no wall-clock time, maps in key order.

use crate::error::RecordError;
use crate::foxglove::{
    Color, FrameStats, LinePrimitive, PackedElementField, PlannerIntent, PointCloud, Pose,
    SceneEntity, SceneUpdate, TextPrimitive, Time, Vector3, base64,
};
use egolab_geom::{Box2, Vec2};
use egolab_metrics::{DetectionShape, Frame};
use egolab_sim::Episode;
use egolab_sim::Record;
use egolab_sim::closed_loop::Intent;
use egolab_sim::lidar::Scan;
use mcap::records::MessageHeader;
use std::collections::BTreeMap;
use std::io::Cursor;

/// The topics, in the order their channels are written.
pub const TOPICS: [&str; 4] = ["/road", "/scene", "/lidar", "/stats"];

/// What one recording shows.
pub struct Recording<'a> {
    /// The episode (its users' outlines and ids, the road).
    pub episode: &'a Episode,
    /// What happened.
    pub record: &'a Record,
    /// The episode's perception frames, in time order.
    pub frames: &'a [Frame],
    /// Steps between frames.
    pub frame_steps: usize,
    /// The collision test's ego growth (metrics.md: length and width times `1 + ego_scale`).
    pub ego_scale: f64,
    /// In closed loop, the planner's decision at each frame (empty in open loop): written to
    /// [`PLANNER_TOPIC`], and its path ahead drawn in `/scene`.
    pub intents: &'a [Intent],
}

/// The closed-loop planner's decisions (`egolab.PlannerIntent`), only in closed-loop
/// recordings.
pub const PLANNER_TOPIC: &str = "/planner";

const GREY: Color = Color { r: 0.55, g: 0.55, b: 0.55, a: 1.0 };
const WHITE: Color = Color { r: 0.9, g: 0.9, b: 0.9, a: 1.0 };
const BLUE: Color = Color { r: 0.2, g: 0.5, b: 1.0, a: 1.0 };
const GREEN: Color = Color { r: 0.2, g: 0.85, b: 0.3, a: 1.0 };
const RED: Color = Color { r: 1.0, g: 0.25, b: 0.2, a: 1.0 };
const YELLOW: Color = Color { r: 1.0, g: 0.85, b: 0.1, a: 0.8 };
const CYAN: Color = Color { r: 0.1, g: 0.9, b: 0.9, a: 0.9 };

fn nanos(t_s: f64) -> u64 {
    (t_s * 1e9).round() as u64
}

fn line(
    kind: u8,
    points: impl IntoIterator<Item = Vec2>,
    color: Color,
    thickness: f64,
) -> LinePrimitive {
    LinePrimitive {
        kind,
        pose: Pose::IDENTITY,
        thickness,
        scale_invariant: false,
        points: points.into_iter().map(|p| Vector3 { x: p.x, y: p.y, z: 0.0 }).collect(),
        color,
        colors: Vec::new(),
        indices: Vec::new(),
    }
}

fn loop_of(points: impl IntoIterator<Item = Vec2>, color: Color) -> LinePrimitive {
    line(1, points, color, 0.05)
}

fn entity(
    t_ns: u64,
    id: String,
    lifetime_ns: u64,
    lines: Vec<LinePrimitive>,
    texts: Vec<TextPrimitive>,
) -> SceneEntity {
    SceneEntity {
        timestamp: Time::from_nanos(t_ns),
        frame_id: "world".to_owned(),
        id,
        lifetime: Time::from_nanos(lifetime_ns),
        frame_locked: false,
        lines,
        texts,
    }
}

fn label(at: Vec2, text: &str) -> TextPrimitive {
    TextPrimitive {
        pose: Pose { position: Vector3 { x: at.x, y: at.y, z: 1.5 }, ..Pose::IDENTITY },
        billboard: true,
        font_size: 14.0,
        scale_invariant: true,
        color: WHITE,
        text: text.to_owned(),
    }
}

/// What an egolab recording's MCAP header names as its library (followed by the version), so
/// that `egolab run --record` recognises an earlier recording as its own to replace.
pub const LIBRARY_MARK: &str = "egolab-recording/";

/// The MCAP bytes of `recording`.
pub fn write_mcap(recording: &Recording<'_>) -> Result<Vec<u8>, RecordError> {
    let library = format!("{LIBRARY_MARK}{} (mcap-rust)", env!("CARGO_PKG_VERSION"));
    let mut writer = mcap::WriteOptions::new()
        .compression(None)
        .profile("")
        .library(library)
        .create(Cursor::new(Vec::new()))?;
    let mut channels = BTreeMap::new();
    let mut schema = |writer: &mut mcap::Writer<Cursor<Vec<u8>>>,
                      topic: &str,
                      name: &str,
                      schema: serde_json::Value|
     -> Result<(), RecordError> {
        let id = writer.add_schema(name, "jsonschema", &serde_json::to_vec(&schema)?)?;
        channels.insert(topic.to_owned(), writer.add_channel(id, topic, "json", &BTreeMap::new())?);
        Ok(())
    };
    let scene_schema = schemars::schema_for!(SceneUpdate).to_value();
    schema(&mut writer, "/road", "foxglove.SceneUpdate", scene_schema.clone())?;
    schema(&mut writer, "/scene", "foxglove.SceneUpdate", scene_schema)?;
    schema(
        &mut writer,
        "/lidar",
        "foxglove.PointCloud",
        schemars::schema_for!(PointCloud).to_value(),
    )?;
    schema(
        &mut writer,
        "/stats",
        "egolab.FrameStats",
        schemars::schema_for!(FrameStats).to_value(),
    )?;
    if !recording.intents.is_empty() {
        schema(
            &mut writer,
            PLANNER_TOPIC,
            "egolab.PlannerIntent",
            schemars::schema_for!(PlannerIntent).to_value(),
        )?;
    }
    let mut sequence = 0u32;
    let mut write = |writer: &mut mcap::Writer<Cursor<Vec<u8>>>,
                     topic: &str,
                     t_ns: u64,
                     message: Vec<u8>|
     -> Result<(), RecordError> {
        sequence += 1;
        let header = MessageHeader {
            channel_id: channels[topic],
            sequence,
            log_time: t_ns,
            publish_time: t_ns,
        };
        writer.write_to_known_channel(&header, &message)?;
        Ok(())
    };

    let (episode, record) = (recording.episode, recording.record);
    let dt = record.dt;
    let frame_period_ns = nanos(recording.frame_steps as f64 * dt);
    write(&mut writer, "/road", 0, serde_json::to_vec(&road(episode))?)?;
    let mut scans = record.scans.iter().peekable();
    let mut intents = recording.intents.iter().peekable();
    for (step, poses) in record.poses.iter().enumerate() {
        let t_ns = nanos(step as f64 * dt);
        let frame = (step % recording.frame_steps == 0)
            .then(|| recording.frames.get(step / recording.frame_steps))
            .flatten();
        let intent = intents.next_if(|i| (i.t / dt).round() as usize == step);
        if let Some(frame) = frame {
            let mut update = scene(recording, frame, poses, t_ns, frame_period_ns);
            if let (Some(intent), Some(ego)) = (intent, poses[0]) {
                update.entities.push(intent_path(episode, intent, ego, t_ns, frame_period_ns));
            }
            write(&mut writer, "/scene", t_ns, serde_json::to_vec(&update)?)?;
        }
        if let Some(intent) = intent {
            let message = PlannerIntent {
                t: intent.t,
                target_speed: intent.target_speed,
                gap: intent.gap,
                emergency: intent.emergency,
            };
            write(&mut writer, PLANNER_TOPIC, t_ns, serde_json::to_vec(&message)?)?;
        }
        if let Some(scan) = scans.next_if(|scan| scan.step as usize == step) {
            write(&mut writer, "/lidar", t_ns, serde_json::to_vec(&cloud(scan, t_ns))?)?;
        }
        if let Some(frame) = frame {
            write(&mut writer, "/stats", t_ns, serde_json::to_vec(&stats(record, frame, step))?)?;
        }
    }
    writer.finish()?;
    Ok(writer.into_inner().into_inner())
}

/// A scan's returns as a point cloud: float32 x, y, z (0), little-endian, base64.
fn cloud(scan: &Scan, t_ns: u64) -> PointCloud {
    let mut data = Vec::with_capacity(scan.hits.len() * 12);
    for hit in &scan.hits {
        for v in [hit.point.x as f32, hit.point.y as f32, 0.0] {
            data.extend_from_slice(&v.to_le_bytes());
        }
    }
    let fields = [("x", 0), ("y", 4), ("z", 8)]
        .map(|(name, offset)| PackedElementField { name: name.to_owned(), offset, kind: 7 })
        .to_vec();
    PointCloud {
        timestamp: Time::from_nanos(t_ns),
        frame_id: "world".to_owned(),
        pose: Pose::IDENTITY,
        point_stride: 12,
        fields,
        data: base64(&data),
    }
}

/// The lanes' edges (grey) and centre lines (thin), sampled every metre; shown for good.
fn road(episode: &Episode) -> SceneUpdate {
    let mut lines = Vec::new();
    for (_, path, width) in episode.road.lanes() {
        let n = (path.length().ceil() as usize).max(1);
        let at = |i: usize| path.at(path.length() * i as f64 / n as f64);
        for offset in [-width / 2.0, width / 2.0] {
            lines.push(line(0, (0..=n).map(|i| at(i).offset(offset)), GREY, 0.1));
        }
        lines.push(line(0, (0..=n).map(|i| at(i).position), GREY, 0.02));
    }
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![entity(0, "road".to_owned(), 0, lines, Vec::new())],
    }
}

/// One frame: outlines and ids of every user in the world, ground-truth boxes, detections,
/// the scaled ego box; each lives one frame period.
fn scene(
    recording: &Recording<'_>,
    frame: &Frame,
    poses: &[Option<egolab_geom::Pose2>],
    t_ns: u64,
    life_ns: u64,
) -> SceneUpdate {
    let mut entities = Vec::new();
    for (actor, pose) in recording.episode.actors.iter().zip(poses) {
        let Some(pose) = pose else { continue };
        let outline = actor.outline.polygon.vertices().iter().map(|v| pose.to_world(*v));
        let color = if actor.id == "ego" { BLUE } else { WHITE };
        entities.push(entity(
            t_ns,
            format!("outline/{}", actor.id),
            life_ns,
            vec![loop_of(outline, color)],
            vec![label(pose.position, &actor.id)],
        ));
    }
    for gt in frame.ground_truth() {
        entities.push(entity(
            t_ns,
            format!("ground-truth/{}", gt.id),
            life_ns,
            vec![loop_of(gt.bbox.corners(), GREEN)],
            Vec::new(),
        ));
    }
    for (idx, det) in frame.detections().iter().enumerate() {
        let shape = match &det.shape {
            DetectionShape::Box(b) | DetectionShape::Both(b, _) => loop_of(b.corners(), RED),
            DetectionShape::Boundary(boundary) => loop_of(boundary.points().iter().copied(), RED),
        };
        entities.push(entity(t_ns, format!("detection/{idx}"), life_ns, vec![shape], Vec::new()));
    }
    let ego = frame.ego();
    let pose = ego.poses[0].pose;
    let scaled = Box2::new(pose.position, ego.length_m, ego.width_m, pose.theta)
        .expect("the ego's size is valid")
        .scaled(recording.ego_scale);
    entities.push(entity(
        t_ns,
        "ego/collision-box".to_owned(),
        life_ns,
        vec![loop_of(scaled.corners(), YELLOW)],
        Vec::new(),
    ));
    SceneUpdate { deletions: Vec::new(), entities }
}

/// The planner's path ahead: its route from the ego's front to the nearest perceived shape in
/// its path (or 30 m on a free path), cyan, red when it brakes for an emergency.
fn intent_path(
    episode: &Episode,
    intent: &Intent,
    ego: egolab_geom::Pose2,
    t_ns: u64,
    life_ns: u64,
) -> SceneEntity {
    let egolab_sim::motion::Motion::Follow(follow) = &episode.actors[0].motion else {
        unreachable!("the ego follows a route")
    };
    let path = follow.route().path();
    let front = path.project(ego.position).s + episode.actors[0].outline.tight_size().0 / 2.0;
    let ahead = intent.gap.unwrap_or(30.0).max(0.0);
    let n = (ahead.ceil() as usize).max(1);
    let points = (0..=n).map(|i| path.at(front + ahead * i as f64 / n as f64).position);
    let color = if intent.emergency { RED } else { CYAN };
    entity(t_ns, "ego/intent".to_owned(), life_ns, vec![line(0, points, color, 0.15)], Vec::new())
}

fn stats(record: &Record, frame: &Frame, step: usize) -> FrameStats {
    let ego = |k: usize| record.poses[k][0].map(|p| p.position);
    let ego_speed = match (ego(step), ego(step + 1)) {
        (Some(a), Some(b)) => (b - a).length() / record.dt,
        _ => 0.0,
    };
    let at = frame.ego().poses[0].pose.position;
    FrameStats {
        t: step as f64 * record.dt,
        ego_speed,
        ground_truth: frame.ground_truth().len(),
        detections: frame.detections().len(),
        lidar_hits: record.latest_scan(step).map_or(0, |scan| scan.hits.len()),
        nearest_ground_truth: frame
            .ground_truth()
            .iter()
            .map(|gt| (gt.bbox.center() - at).length())
            .min_by(f64::total_cmp),
    }
}
