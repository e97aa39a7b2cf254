//! A frame made ready for evaluation: every shape's hull, reach and IoU region computed once.

use crate::frame::{Boundary, Detection, Frame, GroundTruth};
use crate::support_distance::{EgoAxes, SupportDistances, support_distances};
use crate::{CollisionTruth, Config, IouRegion};
use egolab_geom::{
    Box2, ConvexHull, Region, RigidMotion, SolidBox, Vec2, iou, points_intersect_box,
    ring_intersects_box,
};
use std::borrow::Cow;

/// A shape's vertices or points: borrowed from the frame, or a box's corners held inline (a
/// data set has millions of boxes; a heap copy each would cost more than their SDE).
enum Points<'a> {
    Borrowed(&'a [Vec2]),
    Corners([Vec2; 4]),
}

impl Points<'_> {
    fn as_slice(&self) -> &[Vec2] {
        match self {
            Points::Borrowed(points) => points,
            Points::Corners(corners) => corners,
        }
    }
}

/// A shape as SDE and the collision test see it (metrics.md, exact rule 1: the boundary, else
/// the box's corners).
pub(crate) struct Shape<'a> {
    points: Points<'a>,
    /// Polygons and boxes collide as solids; point sets point by point.
    solid: bool,
    hull: ConvexHull,
    /// A disc `(centre, radius)` that holds the shape, for cheap collision rejection.
    reach: (Vec2, f64),
}

impl<'a> Shape<'a> {
    fn new(boundary: Option<&'a Boundary>, bbox: Option<&Box2>) -> Shape<'a> {
        let (points, solid) = match (boundary, bbox) {
            (Some(Boundary::Polygon(p)), _) => (Points::Borrowed(p.vertices()), true),
            (Some(Boundary::Points(p)), _) => (Points::Borrowed(p.points()), false),
            (None, Some(b)) => (Points::Corners(b.corners()), true),
            (None, None) => unreachable!("a detection has a box or a boundary by construction"),
        };
        let hull = match (boundary, bbox) {
            (Some(Boundary::Polygon(p)), _) => ConvexHull::of_polygon(p),
            (Some(Boundary::Points(p)), _) => ConvexHull::new(p.points()),
            (None, Some(b)) => ConvexHull::of_box(b),
            (None, None) => unreachable!("a detection has a box or a boundary by construction"),
        };
        let hv = hull.vertices();
        let center = hv.iter().fold(Vec2::ZERO, |s, &p| s + p) * (1.0 / hv.len() as f64);
        let radius = hv.iter().map(|&p| (p - center).length()).fold(0.0, f64::max);
        Shape { points, solid, hull, reach: (center, radius) }
    }

    /// `SD_lat` and `SD_lon` of the shape moved by the motion that `axes` sees it through.
    pub(crate) fn support_distances(&self, axes: &EgoAxes) -> SupportDistances {
        support_distances(&self.hull, axes)
    }

    /// Whether the shape moved by `motion` meets the closed box `ego_box` (metrics.md
    /// "Collision"; touching counts).
    pub(crate) fn collides(&self, motion: &RigidMotion, ego_box: &SolidBox) -> bool {
        // Reject far shapes without moving their points. The margin dwarfs rounding.
        let (ego_center, ego_radius) = ego_box.circle();
        let gap = (motion.apply(self.reach.0) - ego_center).length();
        if gap > (self.reach.1 + ego_radius) * (1.0 + 1e-9) + 1e-9 {
            return false;
        }
        let moved: Cow<'_, [Vec2]> = match motion {
            RigidMotion::Identity => Cow::Borrowed(self.points.as_slice()),
            RigidMotion::Move { .. } => {
                Cow::Owned(self.points.as_slice().iter().map(|&p| motion.apply(p)).collect())
            }
        };
        if self.solid {
            ring_intersects_box(&moved, ego_box)
        } else {
            points_intersect_box(&moved, ego_box)
        }
    }
}

/// A ground truth with its shape and its rigid motion at each of its times.
pub(crate) struct PreparedGt<'a> {
    pub(crate) gt: &'a GroundTruth,
    pub(crate) shape: Shape<'a>,
    /// The box's shape when the collision test uses the box but SDE the boundary
    /// (`collision_truth = "box"`, exact rule 17); `None`: the collision test uses `shape`.
    box_for_collision: Option<Shape<'a>>,
    motions: Vec<RigidMotion>,
    region: Region<'a>,
}

impl<'a> PreparedGt<'a> {
    fn new(gt: &'a GroundTruth, config: &Config) -> PreparedGt<'a> {
        // metrics.md, exact rule 3: P_0 is poses[0]; the motion at index 0 is the identity.
        let motions = match gt.poses.split_first() {
            None => vec![RigidMotion::Identity],
            Some((first, rest)) => std::iter::once(RigidMotion::Identity)
                .chain(rest.iter().map(|p| RigidMotion::between(first.pose, p.pose)))
                .collect(),
        };
        let region = match (config.iou_region, &gt.boundary) {
            (IouRegion::Boundary, Some(Boundary::Polygon(p))) => Region::Polygon(p),
            _ => Region::Box(&gt.bbox),
        };
        let box_for_collision = (config.collision_truth == CollisionTruth::Box
            && gt.boundary.is_some())
        .then(|| Shape::new(None, Some(&gt.bbox)));
        PreparedGt {
            gt,
            shape: Shape::new(gt.boundary.as_ref(), Some(&gt.bbox)),
            box_for_collision,
            motions,
            region,
        }
    }

    /// The shape the ground-truth collision test uses, and whether it is `shape` (whose
    /// support distances are then known and may reject cheaply).
    pub(crate) fn collision_shape(&self) -> (&Shape<'a>, bool) {
        match &self.box_for_collision {
            Some(bbox) => (bbox, false),
            None => (&self.shape, true),
        }
    }

    /// The motion to ego time index `k`, if the object is alive then.
    pub(crate) fn motion(&self, k: usize) -> Option<&RigidMotion> {
        self.motions.get(k)
    }

    /// The box centre (the object's centre, metrics.md rule 4) at t = 0.
    pub(crate) fn center(&self) -> Vec2 {
        self.gt.bbox.center()
    }
}

/// A detection with its shape, centre, anchor and IoU region.
pub(crate) struct PreparedDet<'a> {
    pub(crate) det: &'a Detection,
    pub(crate) shape: Shape<'a>,
    pub(crate) center: Vec2,
    /// The ground truth nearest at t = 0 within the gate, which it moves with (exact rule 6).
    pub(crate) anchor: Option<usize>,
    region: Option<Region<'a>>,
}

/// A frame's ground truths and detections, prepared.
pub(crate) struct PreparedFrame<'a> {
    pub(crate) gts: Vec<PreparedGt<'a>>,
    pub(crate) dets: Vec<PreparedDet<'a>>,
    /// Detection indices by score, descending; ties in input order.
    pub(crate) by_score: Vec<usize>,
}

/// `sqrt(dx*dx + dy*dy)`, as the gate is written (metrics.md, exact rule 5).
pub(crate) fn distance(a: Vec2, b: Vec2) -> f64 {
    let dx = a.x - b.x;
    let dy = a.y - b.y;
    (dx * dx + dy * dy).sqrt()
}

/// Whether `b` is within `gate_m` of `a`, as the gate is written: `sqrt(dx*dx + dy*dy) <= gate`
/// (metrics.md, exact rule 5). The square root is skipped when one coordinate alone is
/// farther: the computed root is never below `|dx|` or `|dy|`, so the answer is the same.
pub(crate) fn within(a: Vec2, b: Vec2, gate_m: f64) -> bool {
    let dx = a.x - b.x;
    let dy = a.y - b.y;
    dx.abs() <= gate_m && dy.abs() <= gate_m && (dx * dx + dy * dy).sqrt() <= gate_m
}

/// Index of the candidate nearest to `p` within `gate_m` (closed); ties to the first.
pub(crate) fn nearest_within(
    p: Vec2,
    candidates: impl Iterator<Item = (usize, Vec2)>,
    gate_m: f64,
) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (idx, c) in candidates {
        let d = distance(p, c);
        if d <= gate_m && best.is_none_or(|(_, bd)| d < bd) {
            best = Some((idx, d));
        }
    }
    best.map(|(idx, _)| idx)
}

impl<'a> PreparedFrame<'a> {
    pub(crate) fn new(frame: &'a Frame, config: &Config) -> PreparedFrame<'a> {
        let gts: Vec<PreparedGt<'a>> =
            frame.ground_truth().iter().map(|g| PreparedGt::new(g, config)).collect();
        let dets = frame
            .detections()
            .iter()
            .map(|det| {
                let center = det.center();
                let anchor = nearest_within(
                    center,
                    gts.iter().map(|g| g.center()).enumerate(),
                    config.gate_m,
                );
                let region = match (config.iou_region, det.bbox(), det.boundary()) {
                    (IouRegion::Box, Some(b), _) => Some(Region::Box(b)),
                    (_, _, Some(Boundary::Polygon(p))) => Some(Region::Polygon(p)),
                    (_, Some(b), _) => Some(Region::Box(b)),
                    (_, None, _) => None,
                };
                PreparedDet {
                    det,
                    shape: Shape::new(det.boundary(), det.bbox()),
                    center,
                    anchor,
                    region,
                }
            })
            .collect();
        let mut by_score: Vec<usize> = (0..frame.detections().len()).collect();
        by_score
            .sort_by(|&a, &b| frame.detections()[b].score.total_cmp(&frame.detections()[a].score));
        PreparedFrame { gts, dets, by_score }
    }

    /// IoU of detection `det_idx` with ground truth `gt_idx` (at t = 0; IoU@t is IoU@0).
    /// `None` for a detection with only points, or a union of area 0 (exact rule 2).
    pub(crate) fn iou(&self, det_idx: usize, gt_idx: usize) -> Option<f64> {
        let region = self.dets[det_idx].region?;
        iou(region, self.gts[gt_idx].region)
    }
}
