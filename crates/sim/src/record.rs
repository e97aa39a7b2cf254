//! What an episode leaves: every pose, contact and scan, step by step. Its own module because
//! both the stepping (`episode.rs`) and closed-loop perception (`closed_loop/`) read it.

use crate::lidar::Scan;
use crate::world::Contact;
use egolab_geom::Pose2;

/// Everything that happened in an episode.
#[derive(Clone, Debug)]
pub struct Record {
    /// The step, seconds; step `k` is at time `k * dt`.
    pub dt: f64,
    /// `poses[k][i]`: user `i`'s pose at step `k` (`None`: not in the world).
    pub poses: Vec<Vec<Option<Pose2>>>,
    /// Contacts that began, with the step at which rapier reported them.
    pub contacts: Vec<(u64, Contact)>,
    /// Every lidar scan, in time order.
    pub scans: Vec<Scan>,
}

impl Record {
    /// The latest scan taken at or before `step` (what a frame at `step` sees).
    pub fn latest_scan(&self, step: usize) -> Option<&Scan> {
        let after = self.scans.partition_point(|scan| scan.step as usize <= step);
        after.checked_sub(1).map(|idx| &self.scans[idx])
    }
}
