//! The metrics' input: frames of an ego, its ground truth and its detections.
//!
//! These are the validated counterparts of `egolab.frames/1` (eval-format.md); the `frames`
//! crate turns JSON into them. [`Frame::new`] checks the cross-field rules (times, links
//! between detections and ground truth), so that the evaluation cannot fail afterwards.

use crate::{FrameErrors, MetricsError};
use egolab_geom::{Box2, PointSet, Polygon, Pose2, Vec2};

/// A pose at an evaluation time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimedPose {
    /// Time in seconds since the frame (t = 0 is the frame itself).
    pub t_s: f64,
    /// The pose at that time.
    pub pose: Pose2,
}

/// An object's shape other than its box (metrics.md "Shapes").
#[derive(Clone, Debug, PartialEq)]
pub enum Boundary {
    /// A simple polygon (an outline, a contour, a star polygon).
    Polygon(Polygon),
    /// A set of points (for example aggregated lidar points).
    Points(PointSet),
}

impl Boundary {
    /// The vertices or points.
    pub fn points(&self) -> &[Vec2] {
        match self {
            Boundary::Polygon(p) => p.vertices(),
            Boundary::Points(p) => p.points(),
        }
    }
}

/// The ego vehicle: its size and its poses at the evaluation times (the first at t = 0).
#[derive(Clone, Debug, PartialEq)]
pub struct Ego {
    /// Length in metres.
    pub length_m: f64,
    /// Width in metres.
    pub width_m: f64,
    /// Poses at strictly increasing times, the first at t = 0.
    pub poses: Vec<TimedPose>,
}

/// An annotated object.
#[derive(Clone, Debug, PartialEq)]
pub struct GroundTruth {
    /// Unique within its frame.
    pub id: String,
    /// Optional class name.
    pub class: Option<String>,
    /// The annotated box; its centre is the object's centre (metrics.md rule 4).
    pub bbox: Box2,
    /// The true shape, if other than the box.
    pub boundary: Option<Boundary>,
    /// Poses at the first times of the ego's list; empty: the object exists at t = 0 only.
    pub poses: Vec<TimedPose>,
}

/// What a detection reports: a box, a boundary, or both (never neither).
#[derive(Clone, Debug, PartialEq)]
pub enum DetectionShape {
    /// Only a box.
    Box(Box2),
    /// Only a boundary.
    Boundary(Boundary),
    /// A box and a boundary (the boundary is the shape, the box gives the centre).
    Both(Box2, Boundary),
}

/// One detector output.
#[derive(Clone, Debug, PartialEq)]
pub struct Detection {
    /// Confidence in [0, 1].
    pub score: f64,
    /// The reported shape.
    pub shape: DetectionShape,
    /// Index of the ground truth it comes from, when known (never used for matching).
    pub object: Option<usize>,
    /// Optional class name.
    pub class: Option<String>,
}

impl Detection {
    /// The box, if reported.
    pub fn bbox(&self) -> Option<&Box2> {
        match &self.shape {
            DetectionShape::Box(b) | DetectionShape::Both(b, _) => Some(b),
            DetectionShape::Boundary(_) => None,
        }
    }

    /// The boundary, if reported.
    pub fn boundary(&self) -> Option<&Boundary> {
        match &self.shape {
            DetectionShape::Boundary(b) | DetectionShape::Both(_, b) => Some(b),
            DetectionShape::Box(_) => None,
        }
    }

    /// The detection's centre: its box centre, else its polygon's area centroid, else the mean
    /// of its points (metrics.md, exact rule 4).
    pub fn center(&self) -> Vec2 {
        match &self.shape {
            DetectionShape::Box(b) | DetectionShape::Both(b, _) => b.center(),
            DetectionShape::Boundary(Boundary::Polygon(p)) => p.centroid(),
            DetectionShape::Boundary(Boundary::Points(p)) => p.mean(),
        }
    }
}

/// One evaluated frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    id: String,
    ego: Ego,
    ground_truth: Vec<GroundTruth>,
    detections: Vec<Detection>,
}

impl Frame {
    /// A frame, checked against the rules that tie its parts together: the ego has poses at
    /// strictly increasing times starting at 0; each ground truth's times are the first times
    /// of the ego's; ground-truth ids are unique; scores lie in [0, 1]; `object` indices exist.
    /// Every problem is reported, not only the first.
    pub fn new(
        id: String,
        ego: Ego,
        ground_truth: Vec<GroundTruth>,
        detections: Vec<Detection>,
    ) -> Result<Frame, FrameErrors> {
        let mut problems = Vec::new();
        if !(ego.length_m.is_finite() && ego.length_m >= 0.0) {
            problems.push(MetricsError::EgoSize { field: "length", value: ego.length_m });
        }
        if !(ego.width_m.is_finite() && ego.width_m >= 0.0) {
            problems.push(MetricsError::EgoSize { field: "width", value: ego.width_m });
        }
        match ego.poses.first() {
            None => problems.push(MetricsError::NoEgoPose),
            Some(first) if first.t_s != 0.0 => {
                problems.push(MetricsError::FirstTimeNotZero { t_s: first.t_s })
            }
            Some(_) => {}
        }
        for (index, w) in ego.poses.windows(2).enumerate() {
            if w[0].t_s.partial_cmp(&w[1].t_s) != Some(std::cmp::Ordering::Less) {
                problems.push(MetricsError::TimesNotIncreasing { index: index + 1, t_s: w[1].t_s });
            }
        }
        for (gt_idx, gt) in ground_truth.iter().enumerate() {
            if ground_truth[..gt_idx].iter().any(|other| other.id == gt.id) {
                problems.push(MetricsError::DuplicateGroundTruthId { gt_idx, id: gt.id.clone() });
            }
            let prefix = gt.poses.len() <= ego.poses.len()
                && gt.poses.iter().zip(&ego.poses).all(|(g, e)| g.t_s == e.t_s);
            if !prefix {
                problems.push(MetricsError::GroundTruthTimes { gt_idx });
            }
        }
        for (det_idx, det) in detections.iter().enumerate() {
            if !(0.0 <= det.score && det.score <= 1.0) {
                problems.push(MetricsError::ScoreOutOfRange { det_idx, score: det.score });
            }
            if let Some(object) = det.object
                && object >= ground_truth.len()
            {
                problems.push(MetricsError::UnknownObject { det_idx, object });
            }
        }
        if problems.is_empty() {
            Ok(Frame { id, ego, ground_truth, detections })
        } else {
            Err(FrameErrors(problems))
        }
    }

    /// The frame's id.
    pub fn id(&self) -> &str {
        &self.id
    }

    /// The ego.
    pub fn ego(&self) -> &Ego {
        &self.ego
    }

    /// The ground truth, in input order.
    pub fn ground_truth(&self) -> &[GroundTruth] {
        &self.ground_truth
    }

    /// The detections, in input order.
    pub fn detections(&self) -> &[Detection] {
        &self.detections
    }
}
