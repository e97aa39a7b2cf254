//! Greedy matching of detections to ground truth, per frame.
//!
//! Source: metrics.md "Matching and average precision", exact rule 5; paper Sec. 5 and its
//! footnote on IoU-AP.

use crate::prepared::within;
use egolab_geom::Vec2;

/// How a detection picks its ground truth among the candidates in its gate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Criterion {
    /// The candidate with the smallest SDE; a TP if that SDE < delta (SDE-AP).
    Sde,
    /// The candidate with the nearest centre; a TP if their IoU >= the threshold (IoU-AP).
    Iou,
}

/// What one detection's turn in the greedy matching decided.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Outcome {
    pub(crate) det_idx: usize,
    /// The ground truth it matched, or `None` for a false positive.
    pub(crate) matched: Option<usize>,
}

/// The per-pair questions the matching asks, at one time.
pub(crate) trait Judge {
    /// The candidate's rank key (smaller is better): its SDE or its centre distance.
    fn key(&self, det_idx: usize, gt_idx: usize) -> f64;
    /// Whether the chosen candidate makes the detection a TP.
    fn passes(&self, det_idx: usize, gt_idx: usize, key: f64) -> bool;
}

/// Matches `dets` (already in score order) against `gts` (in frame order): each detection
/// considers the still-unmatched ground truths whose centre lies within `gate_m` of its own
/// (closed), takes the best by `judge.key` (ties to the first in frame order), and matches it
/// only if `judge.passes`; otherwise it is a false positive and the ground truth stays free.
pub(crate) fn greedy_match(
    dets: &[usize],
    gts: &[usize],
    det_center: &dyn Fn(usize) -> Vec2,
    gt_center: &dyn Fn(usize) -> Vec2,
    gate_m: f64,
    judge: &dyn Judge,
) -> Vec<Outcome> {
    let mut taken = vec![false; gts.len()];
    dets.iter()
        .map(|&det_idx| {
            let c = det_center(det_idx);
            let mut best: Option<(usize, f64)> = None;
            for (slot, &gt_idx) in gts.iter().enumerate() {
                if taken[slot] || !within(c, gt_center(gt_idx), gate_m) {
                    continue;
                }
                let key = judge.key(det_idx, gt_idx);
                if best.is_none_or(|(_, k)| key < k) {
                    best = Some((slot, key));
                }
            }
            let matched = best.and_then(|(slot, key)| {
                judge.passes(det_idx, gts[slot], key).then(|| {
                    taken[slot] = true;
                    gts[slot]
                })
            });
            Outcome { det_idx, matched }
        })
        .collect()
}
