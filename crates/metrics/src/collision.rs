//! Collision detection accuracy: does a prediction get right whether the object collides with
//! the (enlarged) ego?
//!
//! Source: metrics.md "Collision (the paper's gold standard)", exact rules 8 and 15; paper
//! Sec. 3.1 and Table 1.

use crate::stats::{mean, median};

/// The four outcomes of a (pair, t) collision case.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CollisionCase {
    /// Both the truth and the prediction collide.
    TruePositive,
    /// Only the prediction collides.
    FalsePositive,
    /// Only the truth collides.
    FalseNegative,
    /// Neither collides.
    TrueNegative,
}

impl CollisionCase {
    /// The case from the two collision tests.
    pub fn of(gt_collision: bool, pred_collision: bool) -> CollisionCase {
        match (gt_collision, pred_collision) {
            (true, true) => CollisionCase::TruePositive,
            (false, true) => CollisionCase::FalsePositive,
            (true, false) => CollisionCase::FalseNegative,
            (false, false) => CollisionCase::TrueNegative,
        }
    }
}

/// The collision cases of one time, in the order they were added. Mergeable by appending.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CollisionAccumulator {
    tp: u64,
    fp: u64,
    fn_: u64,
    /// `(is TP, IoU, SDE@t)` of each TP, FP or FN case.
    cases: Vec<(bool, Option<f64>, f64)>,
}

/// CDA and the means of one time (metrics.md "Collision").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CollisionSummary {
    /// TP count.
    pub tp: u64,
    /// FP count.
    pub fp: u64,
    /// FN count.
    pub fn_: u64,
    /// `TP / (TP + FP + FN)`; `None` with no such case.
    pub cda: Option<f64>,
    /// Mean IoU over the TP, FP and FN cases (IoU nulls skipped).
    pub miou: Option<f64>,
    /// Mean SDE@t over the same cases.
    pub msde: Option<f64>,
}

/// Mean and median of IoU and SDE over a set of cases (one half of the paper's Table 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CaseStats {
    /// Mean IoU.
    pub iou_mean: Option<f64>,
    /// Median IoU.
    pub iou_median: Option<f64>,
    /// Mean SDE, metres.
    pub sde_mean: Option<f64>,
    /// Median SDE, metres.
    pub sde_median: Option<f64>,
}

impl CaseStats {
    /// The statistics of `(iou, sde)` values.
    pub fn of<'a>(cases: impl Iterator<Item = &'a (Option<f64>, f64)>) -> CaseStats {
        let (mut ious, mut sdes) = (Vec::new(), Vec::new());
        for &(iou, sde) in cases {
            ious.extend(iou);
            sdes.push(sde);
        }
        CaseStats {
            iou_mean: mean(&ious),
            iou_median: median(&ious),
            sde_mean: mean(&sdes),
            sde_median: median(&sdes),
        }
    }
}

/// The paper's Table 1: TP collisions against FP or FN collisions, pooled over all times.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Table1 {
    /// TP cases.
    pub tp: CaseStats,
    /// FP and FN cases.
    pub fpfn: CaseStats,
}

impl CollisionAccumulator {
    /// Records one (pair, t) case with the pair's IoU and its SDE@t.
    pub fn add(&mut self, case: CollisionCase, iou: Option<f64>, sde: f64) {
        match case {
            CollisionCase::TruePositive => self.tp += 1,
            CollisionCase::FalsePositive => self.fp += 1,
            CollisionCase::FalseNegative => self.fn_ += 1,
            CollisionCase::TrueNegative => return,
        }
        self.cases.push((case == CollisionCase::TruePositive, iou, sde));
    }

    /// Appends `other`'s cases after this one's.
    pub fn merge(&mut self, other: &CollisionAccumulator) {
        self.tp += other.tp;
        self.fp += other.fp;
        self.fn_ += other.fn_;
        self.cases.extend_from_slice(&other.cases);
    }

    /// CDA, mIoU and mSDE of this time.
    pub fn summary(&self) -> CollisionSummary {
        let n = self.tp + self.fp + self.fn_;
        let ious: Vec<f64> = self.cases.iter().filter_map(|c| c.1).collect();
        let sdes: Vec<f64> = self.cases.iter().map(|c| c.2).collect();
        CollisionSummary {
            tp: self.tp,
            fp: self.fp,
            fn_: self.fn_,
            cda: (n > 0).then(|| self.tp as f64 / n as f64),
            miou: mean(&ious),
            msde: mean(&sdes),
        }
    }

    /// The cases, `(is TP, IoU, SDE@t)`.
    pub fn cases(&self) -> &[(bool, Option<f64>, f64)] {
        &self.cases
    }
}

/// Table 1 from the accumulators of every time, pooled in time order.
pub fn table1<'a>(times: impl Iterator<Item = &'a CollisionAccumulator> + Clone) -> Table1 {
    let pooled = |tp: bool| -> Vec<(Option<f64>, f64)> {
        times
            .clone()
            .flat_map(|acc| acc.cases.iter().filter(move |c| c.0 == tp).map(|c| (c.1, c.2)))
            .collect()
    };
    Table1 { tp: CaseStats::of(pooled(true).iter()), fpfn: CaseStats::of(pooled(false).iter()) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cda_counts_and_undefined_without_cases() {
        // 3 TP, 1 FP, 0 FN, 2 TN: CDA = 3 / 4.
        let mut acc = CollisionAccumulator::default();
        for (g, p, iou, sde) in [
            (true, true, Some(0.9), 0.1),
            (true, true, Some(0.8), 0.2),
            (true, true, None, 0.3),
            (false, true, Some(0.5), 0.4),
            (false, false, Some(0.1), 9.0),
            (false, false, Some(0.1), 9.0),
        ] {
            acc.add(CollisionCase::of(g, p), iou, sde);
        }
        let s = acc.summary();
        assert_eq!((s.tp, s.fp, s.fn_, s.cda), (3, 1, 0, Some(0.75)));
        // mIoU over the 4 counted cases with the null skipped: (0.9 + 0.8 + 0.5) / 3.
        assert!((s.miou.unwrap() - 2.2 / 3.0).abs() < 1e-15);
        // mSDE over the same 4 cases: (0.1 + 0.2 + 0.3 + 0.4) / 4 = 0.25.
        assert!((s.msde.unwrap() - 0.25).abs() < 1e-15);
        let t = table1([&acc].into_iter());
        // TP SDEs 0.1, 0.2, 0.3: median 0.2; FP/FN: the one FP.
        assert_eq!(t.tp.sde_median, Some(0.2));
        assert_eq!(t.fpfn.sde_mean, Some(0.4));
        let empty = CollisionAccumulator::default().summary();
        assert_eq!((empty.cda, empty.miou, empty.msde), (None, None, None));
    }
}
