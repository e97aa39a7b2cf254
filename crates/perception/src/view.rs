//! What a detector is shown of one frame.

use egolab_geom::{Box2, Pose2, Vec2};

/// One object the detector may report (a ground truth of the frame).
#[derive(Clone, Debug)]
pub struct ObjectView<'a> {
    /// Who it is across frames (its road user's index): what its persistent errors are
    /// keyed by.
    pub track: usize,
    /// The object's pose (its body's centre and heading).
    pub pose: Pose2,
    /// Its annotated box.
    pub gt_box: Box2,
    /// Its true outline in its own frame (x forward, y left, centre at the origin).
    pub outline: &'a [Vec2],
    /// This frame's lidar returns on it, world frame.
    pub points: &'a [Vec2],
    /// Its class, copied to the detection.
    pub class: Option<&'a str>,
}

/// A frame as the detector sees it.
#[derive(Clone, Debug)]
pub struct FrameView<'a> {
    /// The frame's time, seconds: how far the objects' persistent errors have moved since
    /// they were last seen.
    pub time_s: f64,
    /// The sensor's position, world frame.
    pub sensor: Vec2,
    /// The sensor's range, metres (false positives fall within it).
    pub range: f64,
    /// The frame's ground truths, in order (a detection's `object` indexes this list).
    pub objects: Vec<ObjectView<'a>>,
    /// Every lidar return of the frame's scan (CVC takes those inside a box, whoever they are
    /// on).
    pub scan: &'a [Vec2],
}
