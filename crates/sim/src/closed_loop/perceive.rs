//! What the ego's planner is shown: the interface through which the simulator asks for
//! perception (the models live above it), and perfect perception.

use crate::record::Record;
use egolab_geom::{Pose2, Vec2};

/// One shape the ego's planner is shown, world frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Perceived {
    /// The road user it was detected from (`None`: a false positive), for the velocity
    /// estimate: the association a tracker would make.
    pub user: Option<usize>,
    /// Its vertices, world frame (a box's corners, a contour, a StarPoly).
    pub shape: Vec<Vec2>,
}

/// How the simulator asks for perception in closed loop (the perception models live above
/// the simulator; `egolab-study` implements this).
pub trait Perceive {
    /// The shapes perceived at `step`, from the record so far (poses up to `step`, scans up
    /// to the latest at or before it).
    fn perceive(&mut self, step: u64, record: &Record) -> Vec<Perceived>;
}

/// Perfect perception: every road user's true outline.
pub struct TrueOutlines<'a> {
    /// The users' outlines (local frame), ego first.
    pub outlines: Vec<&'a [Vec2]>,
}

impl Perceive for TrueOutlines<'_> {
    fn perceive(&mut self, step: u64, record: &Record) -> Vec<Perceived> {
        let poses = &record.poses[step as usize];
        (1..poses.len())
            .filter_map(|user| {
                let pose = poses[user]?;
                Some(Perceived { user: Some(user), shape: world(self.outlines[user], pose) })
            })
            .collect()
    }
}

/// `local` vertices placed at `pose`.
pub fn world(local: &[Vec2], pose: Pose2) -> Vec<Vec2> {
    local.iter().map(|&p| pose.to_world(p)).collect()
}
