//! One frame's JSON tree, type-checked, into the metrics' `Frame`, every problem at its path.

use crate::json::Json;
use egolab_geom::{Box2, GeomError, PointSet, Polygon, Pose2, Vec2};
use egolab_metrics::{
    Boundary, Detection, DetectionShape, Ego, Frame, GroundTruth, MetricsError, TimedPose,
};

// The conversion below runs only on frames that passed the type check, so the `?`s on types
// never fire; they keep it total all the same.

type Found = Vec<(String, String)>;

fn num(json: &Json, key: &str) -> f64 {
    json.get(key).and_then(Json::as_f64).unwrap_or(0.0)
}

fn pose(json: &Json) -> TimedPose {
    TimedPose {
        t_s: num(json, "t"),
        pose: Pose2::new(num(json, "x"), num(json, "y"), num(json, "theta")),
    }
}

fn poses(json: Option<&Json>) -> Vec<TimedPose> {
    json.and_then(Json::as_array).map(|a| a.iter().map(pose).collect()).unwrap_or_default()
}

fn bbox(json: &Json, path: &str, found: &mut Found) -> Option<Box2> {
    let b = json.get("box")?;
    match Box2::new(
        Vec2::new(num(b, "x"), num(b, "y")),
        num(b, "length"),
        num(b, "width"),
        num(b, "theta"),
    ) {
        Ok(b) => Some(b),
        Err(e) => {
            found.push((format!("{path}box"), e.to_string()));
            None
        }
    }
}

fn points(json: &Json) -> Vec<Vec2> {
    json.as_array()
        .map(|a| a.iter().filter_map(|p| p.as_point().map(|(x, y)| Vec2::new(x, y))).collect())
        .unwrap_or_default()
}

fn boundary(json: &Json, path: &str, found: &mut Found) -> Option<Boundary> {
    let b = json.get("boundary")?;
    let (key, result): (&str, Result<Boundary, GeomError>) = if let Some(p) = b.get("polygon") {
        ("polygon", Polygon::new(&points(p)).map(Boundary::Polygon))
    } else {
        ("points", PointSet::new(points(b.get("points")?)).map(Boundary::Points))
    };
    match result {
        Ok(b) => Some(b),
        Err(e) => {
            found.push((format!("{path}boundary.{key}"), e.to_string()));
            None
        }
    }
}

fn text(json: &Json, key: &str) -> Option<String> {
    json.get(key).and_then(Json::as_str).map(str::to_owned)
}

pub(super) fn convert_frame(json: &Json) -> Result<Frame, Found> {
    let mut found = Found::new();
    let ego_json = json.get("ego").ok_or_else(Found::new)?;
    let ego = Ego {
        length_m: num(ego_json, "length"),
        width_m: num(ego_json, "width"),
        poses: poses(ego_json.get("poses")),
    };
    let empty = Vec::new();
    let list = |key: &str| json.get(key).and_then(Json::as_array).unwrap_or(&empty);
    let mut ground_truth = Vec::new();
    for (i, g) in list("ground_truth").iter().enumerate() {
        let path = format!("ground_truth[{i}].");
        let bbox = bbox(g, &path, &mut found);
        let boundary = boundary(g, &path, &mut found);
        if let Some(bbox) = bbox {
            let gt_poses = poses(g.get("poses"));
            if let Some(message) = gt_times_problem(&gt_poses, &ego.poses) {
                found.push((format!("{path}{}", message.0), message.1));
            }
            ground_truth.push(GroundTruth {
                id: text(g, "id").unwrap_or_default(),
                class: text(g, "class"),
                bbox,
                boundary,
                poses: gt_poses,
            });
        }
    }
    let mut detections = Vec::new();
    for (i, d) in list("detections").iter().enumerate() {
        let path = format!("detections[{i}].");
        let shape = match (bbox(d, &path, &mut found), boundary(d, &path, &mut found)) {
            (Some(b), Some(p)) => DetectionShape::Both(b, p),
            (Some(b), None) => DetectionShape::Box(b),
            (None, Some(p)) => DetectionShape::Boundary(p),
            (None, None) => continue,
        };
        let object = match d.get("object_id").and_then(Json::as_str) {
            None => None,
            Some(id) => match ground_truth.iter().position(|g| g.id == id) {
                Some(index) => Some(index),
                None => {
                    found.push((
                        format!("{path}object_id"),
                        format!("{id:?} names no ground truth of this frame"),
                    ));
                    None
                }
            },
        };
        detections.push(Detection {
            score: num(d, "score"),
            shape,
            object,
            class: text(d, "class"),
        });
    }
    if !found.is_empty() {
        return Err(found);
    }
    Frame::new(text(json, "id").unwrap_or_default(), ego, ground_truth, detections)
        .map_err(|errors| errors.into_iter().map(|e| locate_metrics_error(&e)).collect())
}

/// The first way a ground truth's times fail to be the first times of the ego's list.
fn gt_times_problem(gt: &[TimedPose], ego: &[TimedPose]) -> Option<(String, String)> {
    if gt.len() > ego.len() {
        return Some((
            "poses".to_owned(),
            format!("has {} poses, more than the ego's {}", gt.len(), ego.len()),
        ));
    }
    gt.iter().zip(ego).enumerate().find(|(_, (g, e))| g.t_s != e.t_s).map(|(i, (g, e))| {
        (
            format!("poses[{i}].t"),
            format!("time {} is not the ego's time {} at this index", g.t_s, e.t_s),
        )
    })
}

fn locate_metrics_error(error: &MetricsError) -> (String, String) {
    let field = match error {
        MetricsError::EgoSize { field, .. } => format!("ego.{field}"),
        MetricsError::NoEgoPose => "ego.poses".to_owned(),
        MetricsError::FirstTimeNotZero { .. } => "ego.poses[0].t".to_owned(),
        MetricsError::TimesNotIncreasing { index, .. } => format!("ego.poses[{index}].t"),
        MetricsError::DuplicateGroundTruthId { gt_idx, .. } => format!("ground_truth[{gt_idx}].id"),
        MetricsError::GroundTruthTimes { gt_idx } => format!("ground_truth[{gt_idx}].poses"),
        MetricsError::ScoreOutOfRange { det_idx, .. } => format!("detections[{det_idx}].score"),
        MetricsError::UnknownObject { det_idx, .. } => format!("detections[{det_idx}].object_id"),
        _ => String::new(),
    };
    // The field carries the location; drop the index prefix the message repeats.
    let message = error.to_string();
    let message = match message.split_once(": ") {
        Some((head, rest)) if head.starts_with("ground truth") || head.starts_with("detection") => {
            rest.to_owned()
        }
        _ => message,
    };
    (field, message)
}
