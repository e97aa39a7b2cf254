//! Average precision over a precision-recall curve, plain or inverse-distance weighted.
//!
//! Source: metrics.md "Matching and average precision", exact rule 7; paper Sec. 5, Eq. 4
//! (SDE-APD's IDTP, IDFP and IDG).

use crate::exact_sum::ExactSum;

/// How the area under the precision-recall curve is taken.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Interp {
    /// Every recall step, times the monotone precision envelope at it (the default).
    #[default]
    AllPoint,
    /// The mean over r = 0, 0.01, ..., 1 of the best precision at recall >= r.
    ///
    /// # Choices
    /// The levels are computed as `i / 100`, the doubles nearest to the decimals the spec
    /// writes, not as `0.01 * i` (COCO's `linspace`), which differ in the last bit for some
    /// `i`: a recall of exactly 7/100 reaches the level 0.07 here.
    Point101,
}

/// One scored detection on the curve.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct Entry {
    score: f64,
    frame_seq: u64,
    det_idx: u32,
    tp: bool,
    /// `1 / d^beta` of the matched ground truth (TP) or of the detection (FP).
    weight: f64,
}

/// What AP needs of a data set: every detection's outcome and weight, and the ground truths'
/// count and weight. Mergeable: two halves merged equal the whole, bit for bit, because the
/// curve is built only at the end, in one total order, and weights are summed exactly.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ApAccumulator {
    entries: Vec<Entry>,
    n_gt: u64,
    gt_weight: ExactSum,
}

/// AP and its weighted variant from one accumulator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ApPair {
    /// beta = 0: SDE-AP or IoU-AP.
    pub ap: Option<f64>,
    /// beta > 0: SDE-APD or IoU-APD.
    pub apd: Option<f64>,
}

impl ApAccumulator {
    /// Records a ground truth with weight `1 / d(g)^beta`.
    pub fn add_ground_truth(&mut self, weight: f64) {
        self.n_gt += 1;
        self.gt_weight.add(weight);
    }

    /// Records a detection of frame number `frame_seq` (in data-set order).
    pub fn add_detection(
        &mut self,
        score: f64,
        frame_seq: u64,
        det_idx: usize,
        tp: bool,
        weight: f64,
    ) {
        self.entries.push(Entry { score, frame_seq, det_idx: det_idx as u32, tp, weight });
    }

    /// Appends `other`, whose frames come after this one's `frame_offset` frames.
    pub fn merge(&mut self, other: &ApAccumulator, frame_offset: u64) {
        self.entries.extend(
            other.entries.iter().map(|e| Entry { frame_seq: e.frame_seq + frame_offset, ..*e }),
        );
        self.n_gt += other.n_gt;
        self.gt_weight.merge(&other.gt_weight);
    }

    /// Number of ground truths recorded.
    pub fn n_ground_truth(&self) -> u64 {
        self.n_gt
    }

    /// AP (unit weights) and APD (the recorded weights). `None` without ground truth; 0 with
    /// ground truth but no detection (metrics.md, exact rule 7).
    pub fn average_precision(&self, interp: Interp) -> ApPair {
        if self.n_gt == 0 {
            return ApPair { ap: None, apd: None };
        }
        // Score descending; ties in frame order, then detection order: an integer key, so
        // that the sort moves plain values (a million of them for a large data set). Scores
        // are in [0, 1], where the bits of a double order like the numbers (+ 0.0 folds -0).
        let key = |e: &Entry| (u64::MAX - (e.score + 0.0).to_bits(), e.frame_seq, e.det_idx);
        let mut order: Vec<((u64, u64, u32), bool, f64)> =
            self.entries.iter().map(|e| (key(e), e.tp, e.weight)).collect();
        // The keys are unique, so an unstable sort gives the one order.
        order.sort_unstable_by_key(|e| e.0);
        let ap = area(order.iter().map(|e| (e.1, 1.0)), self.n_gt as f64, interp);
        let apd = area(order.iter().map(|e| (e.1, e.2)), self.gt_weight.value(), interp);
        ApPair { ap: Some(ap), apd: Some(apd) }
    }
}

/// The area under the curve of detections `(tp, weight)` in rank order, with total
/// ground-truth weight `idg`.
fn area(ranked: impl Iterator<Item = (bool, f64)>, idg: f64, interp: Interp) -> f64 {
    let mut idtp = 0.0;
    let mut idfp = 0.0;
    let mut curve: Vec<(f64, f64)> = Vec::new();
    for (tp, w) in ranked {
        if tp {
            idtp += w;
        } else {
            idfp += w;
        }
        curve.push((idtp / idg, idtp / (idtp + idfp)));
    }
    // The monotone envelope: best precision at this recall or beyond.
    let mut best = 0.0f64;
    for point in curve.iter_mut().rev() {
        best = best.max(point.1);
        point.1 = best;
    }
    match interp {
        Interp::AllPoint => {
            let mut previous_recall = 0.0;
            let mut sum = 0.0;
            for &(recall, precision) in &curve {
                sum += (recall - previous_recall) * precision;
                previous_recall = recall;
            }
            // The true area is at most 1; with weights, the running sum of true positives'
            // weights can overtake the (exactly summed) ground-truth weight by a few ulps, and
            // the area with it (the fuzzer found 1.0000000000000002, an NGSIM study
            // 1.0000000000000018). Within the spec's 1e-9.
            sum.min(1.0)
        }
        Interp::Point101 => {
            let mut sum = 0.0;
            for i in 0..=100 {
                let r = i as f64 / 100.0;
                // The envelope is non-increasing, so the first point reaching r is the best.
                sum += curve.iter().find(|p| p.0 >= r).map_or(0.0, |p| p.1);
            }
            sum / 101.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn acc(n_gt: usize, ranked: &[(f64, bool)]) -> ApAccumulator {
        let mut a = ApAccumulator::default();
        (0..n_gt).for_each(|_| a.add_ground_truth(1.0));
        for (i, &(score, tp)) in ranked.iter().enumerate() {
            a.add_detection(score, 0, i, tp, 1.0);
        }
        a
    }

    #[test]
    fn weighted_recall_rounding_never_lifts_the_area_above_one() {
        // Ground-truth weights 0.1, 0.2, 0.3 sum exactly to the double 0.6; the detections'
        // running sum 0.1 + 0.2 + 0.3 is 0.6000000000000001, a recall of 1 + 2e-16. Every
        // detection is a true positive: the area is 1.
        let mut a = ApAccumulator::default();
        for (i, w) in [0.1, 0.2, 0.3].into_iter().enumerate() {
            a.add_ground_truth(w);
            a.add_detection(0.9 - 0.1 * i as f64, 0, i, true, w);
        }
        assert_eq!(a.average_precision(Interp::AllPoint).apd, Some(1.0));
    }

    #[test]
    fn ap_of_a_known_curve() {
        // 4 ground truths; ranked TP, FP, TP, FP, TP.
        // Points (recall, precision): (1/4, 1), (1/4, 1/2), (2/4, 2/3), (2/4, 1/2), (3/4, 3/5).
        // Envelope: 1, 2/3, 2/3, 3/5, 3/5. Area: 1/4 * 1 + 1/4 * 2/3 + 1/4 * 3/5
        // = 0.25 + 0.1666.. + 0.15 = 0.5666...
        let a = acc(4, &[(0.9, true), (0.8, false), (0.7, true), (0.6, false), (0.5, true)]);
        let want = 0.25 + 0.25 * 2.0 / 3.0 + 0.25 * 0.6;
        assert!((a.average_precision(Interp::AllPoint).ap.unwrap() - want).abs() < 1e-15);
    }

    #[test]
    fn order_is_by_score_then_frame_then_detection() {
        // Equal scores: frame 0's FP ranks before frame 1's TP. 1 ground truth.
        // Curve: (0, 0) then (1, 1/2): AP = 1 * 1/2.
        let mut a = ApAccumulator::default();
        a.add_ground_truth(1.0);
        a.add_detection(0.5, 1, 0, true, 1.0);
        a.add_detection(0.5, 0, 3, false, 1.0);
        assert_eq!(a.average_precision(Interp::AllPoint).ap, Some(0.5));
    }

    #[test]
    fn weighted_ap_uses_the_weights() {
        // 2 ground truths of weight 1 and 1/8 (d = 1 and 2, beta = 3). Ranked: FP of weight 1,
        // TP on the far one (1/8). IDG = 9/8. Points: (0, 0), (1/9, (1/8)/(9/8) = 1/9).
        // APD = 1/9 * 1/9 = 1/81. Unweighted: (1/2, 1/2): AP = 1/4.
        let mut a = ApAccumulator::default();
        a.add_ground_truth(1.0);
        a.add_ground_truth(0.125);
        a.add_detection(0.9, 0, 0, false, 1.0);
        a.add_detection(0.8, 0, 1, true, 0.125);
        let r = a.average_precision(Interp::AllPoint);
        assert_eq!(r.ap, Some(0.25));
        assert!((r.apd.unwrap() - 1.0 / 81.0).abs() < 1e-16);
    }

    #[test]
    fn undefined_without_ground_truth_and_zero_without_detections() {
        assert_eq!(acc(0, &[(0.9, false)]).average_precision(Interp::AllPoint).ap, None);
        assert_eq!(acc(3, &[]).average_precision(Interp::AllPoint).ap, Some(0.0));
        assert_eq!(acc(3, &[]).average_precision(Interp::Point101).ap, Some(0.0));
    }

    #[test]
    fn point_101_of_a_perfect_detector_is_one_and_of_half_recall() {
        assert_eq!(
            acc(2, &[(0.9, true), (0.8, true)]).average_precision(Interp::Point101).ap,
            Some(1.0)
        );
        // 1 of 2 found, precision 1: r = 0..0.5 (51 points) have precision 1, the rest 0.
        let v = acc(2, &[(0.9, true)]).average_precision(Interp::Point101).ap.unwrap();
        assert!((v - 51.0 / 101.0).abs() < 1e-15);
    }
}
