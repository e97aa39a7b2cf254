//! Fig. 3's curves from per-episode collision sums, their correlations, and bootstrap
//! intervals over episodes.

use super::TimeKey;
use egolab_metrics::CollisionCase;
use egolab_metrics::stats::{pearson, spearman};
use egolab_scenario::draw;
use std::collections::BTreeMap;

/// The collision cases of one time (metrics.md "Collision"), as sums that add across episodes.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CollisionSums {
    /// Pair-times scored (every case, true negatives included).
    pub pairs: u64,
    /// TP cases.
    pub tp: u64,
    /// FP cases.
    pub fp: u64,
    /// FN cases.
    pub fn_: u64,
    /// Sum of IoU over the TP, FP and FN cases that have one.
    pub iou_sum: f64,
    /// How many of them have one.
    pub iou_n: u64,
    /// Sum of SDE@t over the TP, FP and FN cases.
    pub sde_sum: f64,
}

impl CollisionSums {
    /// Adds one (pair, t) case.
    pub fn add(&mut self, case: CollisionCase, iou: Option<f64>, sde: f64) {
        self.pairs += 1;
        match case {
            CollisionCase::TruePositive => self.tp += 1,
            CollisionCase::FalsePositive => self.fp += 1,
            CollisionCase::FalseNegative => self.fn_ += 1,
            CollisionCase::TrueNegative => return,
        }
        if let Some(iou) = iou {
            self.iou_sum += iou;
            self.iou_n += 1;
        }
        self.sde_sum += sde;
    }

    /// Adds `other` `times` times.
    fn add_sums(&mut self, other: &CollisionSums, times: u64) {
        self.pairs += other.pairs * times;
        self.tp += other.tp * times;
        self.fp += other.fp * times;
        self.fn_ += other.fn_ * times;
        self.iou_sum += other.iou_sum * times as f64;
        self.iou_n += other.iou_n * times;
        self.sde_sum += other.sde_sum * times as f64;
    }

    /// Adds `other` once.
    pub fn add_all(&mut self, other: &CollisionSums) {
        self.add_sums(other, 1);
    }

    /// TP + FP + FN.
    pub fn cases(&self) -> u64 {
        self.tp + self.fp + self.fn_
    }

    /// CDA; `None` without cases.
    pub fn cda(&self) -> Option<f64> {
        (self.cases() > 0).then(|| self.tp as f64 / self.cases() as f64)
    }

    /// Mean IoU over the cases with one.
    pub fn miou(&self) -> Option<f64> {
        (self.iou_n > 0).then(|| self.iou_sum / self.iou_n as f64)
    }

    /// Mean SDE@t over the cases.
    pub fn msde(&self) -> Option<f64> {
        (self.cases() > 0).then(|| self.sde_sum / self.cases() as f64)
    }
}

/// One episode's collision sums by time.
pub type Curve = BTreeMap<TimeKey, CollisionSums>;

/// The episodes' curves added, episode `i` counted `weights[i]` times, in episode order.
pub fn pooled(episodes: &[Curve], weights: &[u64]) -> Curve {
    let mut out = Curve::new();
    for (curve, &w) in episodes.iter().zip(weights) {
        if w == 0 {
            continue;
        }
        for (t, sums) in curve {
            out.entry(*t).or_default().add_sums(sums, w);
        }
    }
    out
}

/// A value with a bootstrap percentile interval.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Interval {
    /// On all episodes.
    pub estimate: Option<f64>,
    /// 2.5th percentile of the resampled values.
    pub low: Option<f64>,
    /// 97.5th percentile.
    pub high: Option<f64>,
}

/// Which mean IoU a correlation uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Against {
    /// mSDE@t.
    Sde,
    /// mIoU.
    Iou,
}

impl Against {
    /// The key of its bootstrap stream (default IoU regions), so that the report and
    /// `egolab check` draw the same resamples.
    pub fn key(self) -> &'static str {
        match self {
            Against::Sde => "bootstrap/sde",
            Against::Iou => "bootstrap/iou",
        }
    }
}

/// (metric, CDA) at the times at which both are defined: what Fig. 3 correlates.
fn paired(curve: &Curve, against: Against) -> (Vec<f64>, Vec<f64>) {
    curve
        .values()
        .filter_map(|sums| {
            let m = match against {
                Against::Sde => sums.msde(),
                Against::Iou => sums.miou(),
            };
            m.zip(sums.cda())
        })
        .unzip()
}

/// Pearson and Spearman correlation of mSDE@t (or mIoU) with CDA across the times at which
/// all are defined; `None` where undefined.
pub fn correlations(curve: &Curve, against: Against) -> (Option<f64>, Option<f64>) {
    let (metric, cda) = paired(curve, against);
    (pearson(&metric, &cda), spearman(&metric, &cda))
}

/// How many times the correlations of all `episodes` are taken over (as [`bootstrap`]'s
/// estimate pools them).
pub fn points(episodes: &[Curve], against: Against) -> usize {
    paired(&pooled(episodes, &vec![1; episodes.len()]), against).0.len()
}

/// Bootstrap resamples of a study's intervals.
pub const RESAMPLES: usize = 1000;

/// The correlations of `against` with CDA on all episodes, and their 95% percentile intervals
/// over `RESAMPLES` resamples of the episodes (with replacement), drawn from a ChaCha8
/// stream keyed by `seed` and `key`: [Pearson, Spearman].
pub fn bootstrap(episodes: &[Curve], against: Against, seed: u64, key: &str) -> [Interval; 2] {
    let n = episodes.len();
    let all = correlations(&pooled(episodes, &vec![1; n]), against);
    let mut rng = draw::stream(seed, 0, key);
    let (mut pearsons, mut spearmans) = (Vec::new(), Vec::new());
    if n > 0 {
        for _ in 0..RESAMPLES {
            let mut weights = vec![0u64; n];
            for _ in 0..n {
                weights[((draw::unit(&mut rng) * n as f64) as usize).min(n - 1)] += 1;
            }
            let (p, s) = correlations(&pooled(episodes, &weights), against);
            pearsons.extend(p);
            spearmans.extend(s);
        }
    }
    [interval(all.0, pearsons), interval(all.1, spearmans)]
}

pub(crate) fn interval(estimate: Option<f64>, mut values: Vec<f64>) -> Interval {
    values.sort_by(f64::total_cmp);
    let at = |q: f64| -> Option<f64> {
        if values.is_empty() {
            return None;
        }
        // The nearest-rank percentile.
        let rank = ((q * values.len() as f64).ceil() as usize).clamp(1, values.len());
        Some(values[rank - 1])
    };
    Interval { estimate, low: at(0.025), high: at(0.975) }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sums(tp: u64, fp: u64, fn_: u64, sde: f64) -> CollisionSums {
        let mut s = CollisionSums::default();
        for (case, n) in [
            (CollisionCase::TruePositive, tp),
            (CollisionCase::FalsePositive, fp),
            (CollisionCase::FalseNegative, fn_),
        ] {
            for _ in 0..n {
                s.add(case, Some(0.8), sde);
            }
        }
        s.add(CollisionCase::TrueNegative, Some(0.1), 9.0);
        s
    }

    #[test]
    fn sums_give_cda_and_means_over_the_counted_cases_only() {
        // 3 TP, 1 FP, 0 FN at SDE 0.1, one TN that must not count: CDA 3/4, mSDE 0.1.
        let s = sums(3, 1, 0, 0.1);
        assert_eq!((s.pairs, s.cases(), s.cda()), (5, 4, Some(0.75)));
        assert!((s.msde().unwrap() - 0.1).abs() < 1e-15);
        assert!((s.miou().unwrap() - 0.8).abs() < 1e-15);
        assert_eq!(CollisionSums::default().cda(), None);
    }

    #[test]
    fn pooling_with_weights_counts_an_episode_that_many_times() {
        let t = |s: f64| TimeKey::of(s);
        let a: Curve = [(t(0.0), sums(1, 0, 0, 0.1))].into();
        let b: Curve = [(t(0.0), sums(0, 1, 0, 0.3)), (t(1.0), sums(2, 0, 0, 0.2))].into();
        let p = pooled(&[a, b], &[2, 1]);
        // t = 0: 2 TP from a twice, 1 FP from b: CDA 2/3, mSDE (0.2 + 0.3) / 3.
        assert_eq!(p[&t(0.0)].cda(), Some(2.0 / 3.0));
        assert!((p[&t(0.0)].msde().unwrap() - 0.5 / 3.0).abs() < 1e-15);
        assert_eq!(p[&t(1.0)].tp, 2);
    }

    #[test]
    fn correlations_are_those_of_the_curves_and_intervals_bracket_them() {
        // CDA falls 1, 0.5, 0.25 while mSDE rises 0.1, 0.2, 0.3: Spearman -1; Pearson of
        // (0.1, 0.2, 0.3) with (1, 0.5, 0.25) is -0.9820 (by hand: deviations (-0.1, 0, 0.1)
        // and (0.41667, -0.08333, -0.33333); sxy = -0.075, sxx = 0.02, syy = 0.29167).
        let t = |s: f64| TimeKey::of(s);
        let curve: Curve = [
            (t(0.0), sums(4, 0, 0, 0.1)),
            (t(1.0), sums(2, 2, 0, 0.2)),
            (t(2.0), sums(1, 1, 2, 0.3)),
        ]
        .into();
        let (p, s) = correlations(&curve, Against::Sde);
        let expected = -0.075 / (0.02f64.sqrt() * 0.291_666_666_666_666_7f64.sqrt());
        assert!((p.unwrap() - expected).abs() < 1e-12, "{p:?} vs {expected}");
        let near = |v: Option<f64>, want: f64| v.is_some_and(|v| (v - want).abs() < 1e-12);
        assert!(near(s, -1.0), "{s:?}");
        // Every episode the same curve: every resample gives the same correlations.
        let [pi, si] = bootstrap(&[curve.clone(), curve.clone(), curve], Against::Sde, 1, "k");
        assert!((pi.low.unwrap() - expected).abs() < 1e-12);
        assert!((pi.high.unwrap() - expected).abs() < 1e-12);
        assert!(near(si.low, -1.0) && near(si.high, -1.0), "{si:?}");
    }
}
