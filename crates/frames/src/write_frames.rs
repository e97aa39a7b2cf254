//! Writing `egolab.frames/1` (shared/spec/eval-format.md), as the simulator's output: every
//! field the reader accepts, floats in shortest round-trip form, so reading the file back
//! gives the same frames bit for bit.

use crate::spec::FORMAT;
use egolab_geom::Box2;
use egolab_metrics::{Boundary, DetectionShape, Frame, TimedPose};
use serde::Serialize;
use std::io::Write;

#[derive(Serialize)]
struct FileOut<'a> {
    format: &'static str,
    frames: Vec<FrameOut<'a>>,
}

#[derive(Serialize)]
struct FrameOut<'a> {
    id: &'a str,
    ego: EgoOut,
    ground_truth: Vec<GroundTruthOut<'a>>,
    detections: Vec<DetectionOut<'a>>,
}

#[derive(Serialize)]
struct EgoOut {
    length: f64,
    width: f64,
    poses: Vec<PoseOut>,
}

#[derive(Serialize)]
struct GroundTruthOut<'a> {
    id: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    class: Option<&'a str>,
    #[serde(rename = "box")]
    bbox: BoxOut,
    #[serde(skip_serializing_if = "Option::is_none")]
    boundary: Option<BoundaryOut>,
    poses: Vec<PoseOut>,
}

#[derive(Serialize)]
struct DetectionOut<'a> {
    score: f64,
    #[serde(rename = "box", skip_serializing_if = "Option::is_none")]
    bbox: Option<BoxOut>,
    #[serde(skip_serializing_if = "Option::is_none")]
    boundary: Option<BoundaryOut>,
    #[serde(skip_serializing_if = "Option::is_none")]
    object_id: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    class: Option<&'a str>,
}

#[derive(Serialize)]
struct PoseOut {
    t: f64,
    x: f64,
    y: f64,
    theta: f64,
}

#[derive(Serialize)]
struct BoxOut {
    x: f64,
    y: f64,
    length: f64,
    width: f64,
    theta: f64,
}

#[derive(Serialize)]
enum BoundaryOut {
    #[serde(rename = "polygon")]
    Polygon(Vec<[f64; 2]>),
    #[serde(rename = "points")]
    Points(Vec<[f64; 2]>),
}

fn poses(poses: &[TimedPose]) -> Vec<PoseOut> {
    poses
        .iter()
        .map(|p| PoseOut {
            t: p.t_s,
            x: p.pose.position.x,
            y: p.pose.position.y,
            theta: p.pose.theta,
        })
        .collect()
}

fn box_out(b: &Box2) -> BoxOut {
    BoxOut {
        x: b.center().x,
        y: b.center().y,
        length: b.length(),
        width: b.width(),
        theta: b.theta(),
    }
}

fn boundary_out(boundary: &Boundary) -> BoundaryOut {
    let points = boundary.points().iter().map(|p| [p.x, p.y]).collect();
    match boundary {
        Boundary::Polygon(_) => BoundaryOut::Polygon(points),
        Boundary::Points(_) => BoundaryOut::Points(points),
    }
}

/// Writes `frames` as an `egolab.frames/1` document to `out` (pretty JSON, final newline).
pub fn write_frames_json(out: &mut dyn Write, frames: &[Frame]) -> std::io::Result<()> {
    let file = FileOut {
        format: FORMAT,
        frames: frames
            .iter()
            .map(|frame| FrameOut {
                id: frame.id(),
                ego: EgoOut {
                    length: frame.ego().length_m,
                    width: frame.ego().width_m,
                    poses: poses(&frame.ego().poses),
                },
                ground_truth: frame
                    .ground_truth()
                    .iter()
                    .map(|gt| GroundTruthOut {
                        id: &gt.id,
                        class: gt.class.as_deref(),
                        bbox: box_out(&gt.bbox),
                        boundary: gt.boundary.as_ref().map(boundary_out),
                        poses: poses(&gt.poses),
                    })
                    .collect(),
                detections: frame
                    .detections()
                    .iter()
                    .map(|det| {
                        let (bbox, boundary) = match &det.shape {
                            DetectionShape::Box(b) => (Some(box_out(b)), None),
                            DetectionShape::Boundary(s) => (None, Some(boundary_out(s))),
                            DetectionShape::Both(b, s) => (Some(box_out(b)), Some(boundary_out(s))),
                        };
                        DetectionOut {
                            score: det.score,
                            bbox,
                            boundary,
                            object_id: det.object.map(|idx| frame.ground_truth()[idx].id.as_str()),
                            class: det.class.as_deref(),
                        }
                    })
                    .collect(),
            })
            .collect(),
    };
    serde_json::to_writer_pretty(&mut *out, &file).map_err(std::io::Error::other)?;
    out.write_all(b"\n")
}
