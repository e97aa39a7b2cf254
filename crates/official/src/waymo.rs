//! The Waymo Open Dataset's detection metrics in bird's-eye view, AP and APH, as its metrics
//! library computes them (`detection_metrics.cc`, `metrics_utils.cc`, `matcher.cc`) with
//! `box_type: TYPE_2D`, the configuration of its own evaluation tools: breakdowns by object
//! type and by range, difficulty levels LEVEL_1 and LEVEL_2, Hungarian matching, 101 score
//! cutoffs, `desired_recall_delta` 0.05.
//!
//! # What is computed, per frame, per breakdown shard and per score cutoff
//! - The shard's ground truths and predictions: those of one object type (`OBJECT_TYPE`), or
//!   of one type whose centre lies at a range of `[0, 30)`, `[30, 50)` or `[50, +inf)` m from
//!   the frame's origin (`RANGE`; both sides by their own centre). The predictions are those
//!   of score `>= cutoff`.
//! - The matching: an assignment of maximum total weight, a pair's weight its IoU quantised
//!   to `round(IoU * 1e6)` when the IoU reaches the type's threshold (vehicle 0.7,
//!   pedestrian, sign, cyclist 0.5), else 0; a pair of weight 0 is no match.
//! - TP: a matched prediction, whatever its ground truth's level (the library counts it at
//!   both levels); its heading accuracy `1 - |dheading| / pi` (the difference wrapped to
//!   [0, pi]) is APH's weight. FP: an unmatched prediction. FN at a level: an unmatched
//!   ground truth of that level or lower. So LEVEL_1 leaves out the misses of LEVEL_2
//!   objects but keeps the detections of them: "don't care".
//! - Counts and heading sums are added over frames (exactly: integers, and
//!   [`egolab_metrics::ExactSum`]), so accumulators merge in any grouping.
//!
//! # From the counts to AP (`ComputeMeanAveragePrecision`)
//! Per cutoff, precision `TP / (TP + FP)` (0 without predictions) and recall
//! `TP / (TP + FN)` (0 without ground truth), precision 1 where recall is 0; APH's precision
//! is the heading sum over `TP + FP`. The curve keeps the best precision per recall, starts
//! from (recall 0, precision 1), is made monotone from high recall down, gets a point every
//! `desired_recall_delta` across wider recall gaps, takes the first real precision at recall
//! 0, and is integrated by trapezoids. Precisions, recalls and the integral are `f32`, as in
//! the library.
//!
//! # Choices
//! - Object types are the classes named `vehicle`, `pedestrian`, `sign`, `cyclist`
//!   (as `--format waymo` writes them); other classes take no part.
//! - A detection without a box (a contour only) takes no part: Waymo's boxes are boxes.
//! - The range is measured from the origin of the frame's coordinates (Waymo's vehicle
//!   frame); boxes have no height in egolab, so it is the planar distance (the library's
//!   `Hypot3` with `center_z` 0, as its `TYPE_2D` boxes have).
//! - No-label zones are not known to egolab's frames: no prediction is excused by one.
//! - Ground truths of frames files have no difficulty: LEVEL_1 (the library's UNKNOWN,
//!   counted at both levels) unless the reader gives their levels.

use crate::assignment::max_weight;
use egolab_geom::{Box2, Region, iou};
use egolab_metrics::{ExactSum, Frame};
use std::collections::BTreeMap;

/// The object types, in `Label.Type` order (1 to 4).
pub const CLASSES: [&str; 4] = ["vehicle", "pedestrian", "sign", "cyclist"];
/// The range shards' names, as the library names them.
pub const RANGES: [&str; 3] = ["[0, 30)", "[30, 50)", "[50, +inf)"];
/// The difficulty levels.
pub const LEVELS: [&str; 2] = ["LEVEL_1", "LEVEL_2"];

const SHARDS: usize = 4 + 12;

/// How the metrics are computed.
#[derive(Clone, Debug, PartialEq)]
pub struct WaymoConfig {
    /// IoU thresholds of vehicle, pedestrian, sign, cyclist.
    pub iou_thresholds: [f64; 4],
    /// Score cutoffs, ascending.
    pub score_cutoffs: Vec<f32>,
    /// The widest recall gap integrated without interpolated points.
    pub desired_recall_delta: f32,
}

impl Default for WaymoConfig {
    /// The thresholds and cutoffs of Waymo's evaluation tools (`wod_detection_evaluator`):
    /// 0.7, 0.5, 0.5, 0.5; cutoffs 0, 0.01, ..., 0.99, 1; delta 0.05.
    fn default() -> WaymoConfig {
        let mut score_cutoffs: Vec<f32> = (0..100).map(|i| (f64::from(i) * 0.01) as f32).collect();
        score_cutoffs.push(1.0);
        WaymoConfig {
            iou_thresholds: [0.7, 0.5, 0.5, 0.5],
            score_cutoffs,
            desired_recall_delta: 0.05,
        }
    }
}

/// One shard's counts at one level and cutoff.
#[derive(Clone, Debug, Default)]
struct Counts {
    tp: u64,
    fp: u64,
    fn_: u64,
    sum_ha: ExactSum,
}

/// AP and APH of one shard and level.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LevelMetrics {
    /// Average precision.
    pub ap: f64,
    /// Heading-accuracy-weighted average precision.
    pub aph: f64,
}

/// The results: per class and level, and per class, range and level.
#[derive(Clone, Debug, PartialEq)]
pub struct WaymoReport {
    /// `(class, [LEVEL_1, LEVEL_2])`, in [`CLASSES`] order.
    pub by_class: Vec<(&'static str, [LevelMetrics; 2])>,
    /// `(class, range, [LEVEL_1, LEVEL_2])`.
    pub by_range: Vec<(&'static str, &'static str, [LevelMetrics; 2])>,
}

/// Waymo's counts over the frames added, mergeable exactly.
#[derive(Clone, Debug)]
pub struct WaymoAccumulator {
    config: WaymoConfig,
    /// Indexed `(shard * 2 + level) * cutoffs + cutoff`.
    counts: Vec<Counts>,
}

struct Object {
    class: usize,
    level: u8,
    bbox: Box2,
    score: f32,
    range: usize,
}

fn class_index(class: Option<&str>) -> Option<usize> {
    CLASSES.iter().position(|c| Some(*c) == class)
}

fn range_index(b: &Box2) -> usize {
    let r = b.center().x.hypot(b.center().y);
    if r < 30.0 {
        0
    } else if r < 50.0 {
        1
    } else {
        2
    }
}

/// An angle wrapped to [-pi, pi), as the library's `NormalizeAngle`.
fn normalize_angle(a: f64) -> f64 {
    let tau = 2.0 * std::f64::consts::PI;
    let x = a + std::f64::consts::PI;
    let m = x - (x * (1.0 / tau)).trunc() * tau;
    let m = if m >= 0.0 {
        m
    } else if tau + m >= tau {
        0.0
    } else {
        tau + m
    };
    m - std::f64::consts::PI
}

/// The library's `ComputeHeadingAccuracy`, in its mix of `f32` and `f64`.
fn heading_accuracy(prediction: f64, ground_truth: f64) -> f32 {
    let (p, g) = (normalize_angle(prediction) as f32, normalize_angle(ground_truth) as f32);
    let mut diff = (p - g).abs();
    if f64::from(diff) > std::f64::consts::PI {
        diff = (2.0 * std::f64::consts::PI - f64::from(diff)) as f32;
    }
    (1.0 - f64::from(diff) / std::f64::consts::PI).clamp(0.0, 1.0) as f32
}

impl WaymoAccumulator {
    /// An empty accumulator.
    pub fn new(config: WaymoConfig) -> WaymoAccumulator {
        let counts = vec![Counts::default(); SHARDS * 2 * config.score_cutoffs.len()];
        WaymoAccumulator { config, counts }
    }

    /// Adds a frame; `levels[j]` is ground truth `j`'s difficulty level (1 or 2; `None`: all
    /// LEVEL_1).
    pub fn add_frame(&mut self, frame: &Frame, levels: Option<&[u8]>) {
        let gts: Vec<Object> = frame
            .ground_truth()
            .iter()
            .enumerate()
            .filter_map(|(j, g)| {
                let class = class_index(g.class.as_deref())?;
                let level = levels.map_or(1, |l| l[j]);
                Some(Object { class, level, bbox: g.bbox, score: 1.0, range: range_index(&g.bbox) })
            })
            .collect();
        let pds: Vec<Object> = frame
            .detections()
            .iter()
            .filter_map(|d| {
                let class = class_index(d.class.as_deref())?;
                let bbox = *d.bbox()?;
                Some(Object {
                    class,
                    level: 0,
                    bbox,
                    score: d.score as f32,
                    range: range_index(&bbox),
                })
            })
            .collect();
        for shard in 0..SHARDS {
            let member = |o: &&Object| {
                if shard < 4 {
                    o.class == shard
                } else {
                    o.class == (shard - 4) / 3 && o.range == (shard - 4) % 3
                }
            };
            let g: Vec<&Object> = gts.iter().filter(member).collect();
            let p: Vec<&Object> = pds.iter().filter(member).collect();
            if !g.is_empty() || !p.is_empty() {
                let class = if shard < 4 { shard } else { (shard - 4) / 3 };
                self.add_shard(shard, self.config.iou_thresholds[class], &g, &p);
            }
        }
    }

    fn add_shard(&mut self, shard: usize, threshold: f64, gts: &[&Object], pds: &[&Object]) {
        let (n, m) = (pds.len(), gts.len());
        // Quantised weights of the pairs that may match (the library's IoU cache is f32).
        let threshold = threshold as f32;
        let mut weight = vec![0i64; n * m];
        for (i, p) in pds.iter().enumerate() {
            for (j, g) in gts.iter().enumerate() {
                let v = iou(Region::Box(&p.bbox), Region::Box(&g.bbox)).unwrap_or(0.0) as f32;
                if v >= threshold {
                    weight[i * m + j] = (v * 1e6f32).round() as i64;
                }
            }
        }
        // Components of the graph of possible matches: each is assigned on its own.
        let mut parent: Vec<usize> = (0..n + m).collect();
        fn root(parent: &mut [usize], mut x: usize) -> usize {
            while parent[x] != x {
                parent[x] = parent[parent[x]];
                x = parent[x];
            }
            x
        }
        for i in 0..n {
            for j in 0..m {
                if weight[i * m + j] > 0 {
                    let (a, b) = (root(&mut parent, i), root(&mut parent, n + j));
                    parent[a] = b;
                }
            }
        }
        let mut components: BTreeMap<usize, (Vec<usize>, Vec<usize>)> = BTreeMap::new();
        for i in 0..n {
            let r = root(&mut parent, i);
            components.entry(r).or_default().0.push(i);
        }
        for j in 0..m {
            let r = root(&mut parent, n + j);
            components.entry(r).or_default().1.push(j);
        }
        let cutoffs = self.config.score_cutoffs.len();
        let mut matched_gt = vec![false; m];
        for (c, &cutoff) in self.config.score_cutoffs.iter().enumerate() {
            matched_gt.iter_mut().for_each(|x| *x = false);
            let (mut tp, mut fp) = (0u64, 0u64);
            let mut has = Vec::new();
            for (rows, cols) in components.values() {
                let active: Vec<usize> =
                    rows.iter().copied().filter(|&i| pds[i].score >= cutoff).collect();
                if active.is_empty() {
                    continue;
                }
                if cols.is_empty() {
                    fp += active.len() as u64;
                    continue;
                }
                let w: Vec<i64> = active
                    .iter()
                    .flat_map(|&i| cols.iter().map(move |&j| (i, j)))
                    .map(|(i, j)| weight[i * m + j])
                    .collect();
                for (k, assigned) in
                    max_weight(active.len(), cols.len(), &w).into_iter().enumerate()
                {
                    match assigned.filter(|&jj| w[k * cols.len() + jj] > 0) {
                        Some(jj) => {
                            let (i, j) = (active[k], cols[jj]);
                            tp += 1;
                            matched_gt[j] = true;
                            let ha = heading_accuracy(pds[i].bbox.theta(), gts[j].bbox.theta());
                            has.push(f64::from(ha));
                        }
                        None => fp += 1,
                    }
                }
            }
            for (level_index, level) in [1u8, 2].into_iter().enumerate() {
                let fn_ =
                    (0..m).filter(|&j| !matched_gt[j] && gts[j].level <= level).count() as u64;
                let counts = &mut self.counts[(shard * 2 + level_index) * cutoffs + c];
                counts.tp += tp;
                counts.fp += fp;
                counts.fn_ += fn_;
                for &h in &has {
                    counts.sum_ha.add(h);
                }
            }
        }
    }

    /// Adds another accumulator's counts (the same configuration).
    pub fn merge(&mut self, other: &WaymoAccumulator) {
        debug_assert_eq!(self.config, other.config);
        for (a, b) in self.counts.iter_mut().zip(&other.counts) {
            a.tp += b.tp;
            a.fp += b.fp;
            a.fn_ += b.fn_;
            a.sum_ha.merge(&b.sum_ha);
        }
    }

    fn level_metrics(&self, shard: usize, level: usize) -> LevelMetrics {
        let cutoffs = self.config.score_cutoffs.len();
        let counts = &self.counts[(shard * 2 + level) * cutoffs..(shard * 2 + level + 1) * cutoffs];
        let (mut precisions, mut precisions_ha, mut recalls) = (Vec::new(), Vec::new(), Vec::new());
        for c in counts {
            let detected = c.tp + c.fp;
            let (mut p, mut p_ha) = if detected == 0 {
                (0.0f32, 0.0f32)
            } else {
                (c.tp as f32 / detected as f32, c.sum_ha.value() as f32 / detected as f32)
            };
            let truth = c.tp + c.fn_;
            let r = if truth == 0 { 0.0f32 } else { c.tp as f32 / truth as f32 };
            if r == 0.0 {
                p = 1.0;
                p_ha = 1.0;
            }
            precisions.push(p);
            precisions_ha.push(p_ha);
            recalls.push(r);
        }
        let delta = self.config.desired_recall_delta;
        LevelMetrics {
            ap: f64::from(average_precision(&precisions, &recalls, delta)),
            aph: f64::from(average_precision(&precisions_ha, &recalls, delta)),
        }
    }

    /// AP and APH of every shard and level.
    pub fn finish(&self) -> WaymoReport {
        let levels = |shard: usize| [self.level_metrics(shard, 0), self.level_metrics(shard, 1)];
        WaymoReport {
            by_class: (0..4).map(|c| (CLASSES[c], levels(c))).collect(),
            by_range: (0..12).map(|s| (CLASSES[s / 3], RANGES[s % 3], levels(4 + s))).collect(),
        }
    }
}

/// The area under the PR curve as the library's `ComputeMeanAveragePrecision` integrates it
/// (module docs), in `f32`.
fn average_precision(precisions: &[f32], recalls: &[f32], max_recall_delta: f32) -> f32 {
    if precisions.is_empty() {
        return 0.0;
    }
    // Recall -> best precision; recalls are >= 0, so their bits order as the numbers do.
    let mut best: BTreeMap<u32, f32> = BTreeMap::new();
    best.insert(0.0f32.to_bits(), 1.0);
    for (&p, &r) in precisions.iter().zip(recalls) {
        let e = best.entry(r.to_bits()).or_insert(0.0);
        *e = e.max(p);
    }
    const ERROR: f32 = 1e-6;
    let mut curve: Vec<(f32, f32)> = Vec::new(); // (precision, recall), recall descending
    let mut last_recall = f32::from_bits(*best.keys().next().expect("recall 0 is in"));
    let mut max_precision = 0.0f32;
    for (&bits, &p) in best.iter().rev() {
        let r = f32::from_bits(bits);
        while last_recall - r > max_recall_delta + ERROR {
            last_recall -= max_recall_delta;
            curve.push((max_precision, last_recall));
        }
        max_precision = max_precision.max(p);
        curve.push((max_precision, r));
        last_recall = r;
    }
    if curve.len() >= 2 {
        let n = curve.len();
        curve[n - 1].0 = curve[n - 2].0;
    }
    let mut area = 0.0f32;
    for w in curve.windows(2) {
        area = (f64::from(area) + 0.5 * f64::from(w[0].1 - w[1].1) * f64::from(w[0].0 + w[1].0))
            as f32;
    }
    area
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two cutoffs: (P, R) = (0.5, 1) at the low one, (1, 0.5) at the high one. The curve from
    /// high recall down: (0.5, 1), a gap of 0.5 > 0.05 filled every 0.05 with precision 0.5
    /// down to recall 0.55 (9 points), then (1, 0.5), then recall 0 takes 1. Area: 0.5 x 0.5
    /// from 1 to 0.5 (the fill's precision 0.5 up to 0.55, then the trapezoid to (1, 0.5):
    /// 0.05 x 0.75) and 0.5 x 1 below: 0.45 x 0.5 + 0.0375 + 0.5 = 0.7625.
    #[test]
    fn integration_fills_wide_recall_gaps() {
        let ap = average_precision(&[0.5, 1.0], &[1.0, 0.5], 0.05);
        assert!((ap - 0.7625).abs() < 1e-5, "{ap}");
        // No gap wider than delta: plain trapezoids of the monotone curve, 0.5 x 0.5 + 0.5 x
        // 1 with the middle segment a trapezoid ((0.5 + 1) / 2 x 0.5 = 0.375) -> 0.875.
        let ap = average_precision(&[0.5, 1.0], &[1.0, 0.5], 1.0);
        assert!((ap - 0.875).abs() < 1e-6, "{ap}");
        // Nothing detected and nothing to detect: only (1, 0): 0.
        assert_eq!(average_precision(&[1.0], &[0.0], 0.05), 0.0);
    }

    /// Opposite headings are accuracy 0, equal ones 1, a quarter turn 0.5; wrapping across
    /// -pi/pi is the short way.
    #[test]
    fn heading_accuracy_wraps() {
        use std::f64::consts::PI;
        assert_eq!(heading_accuracy(0.3, 0.3), 1.0);
        assert!((heading_accuracy(0.0, PI / 2.0) - 0.5).abs() < 1e-7);
        assert!(heading_accuracy(0.0, PI).abs() < 1e-7);
        assert!((heading_accuracy(PI - 0.1, -PI + 0.1) - (1.0 - 0.2 / PI) as f32).abs() < 1e-6);
    }
}
