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
//! - Counts and heading sums are added over frames exactly (integers; the sums in fixed
//!   point), so accumulators merge in any grouping.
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
//! # LET (`--metrics waymo` reports both)
//! With [`WaymoConfig::let_default`], the same counts with the longitudinal-error-tolerant
//! matching of Waymo's LET tool ([`LetConfig`]): LET-AP, LET-APH and LET-APL, APL's
//! precision the sum of the TPs' longitudinal affinities over `TP + FP`.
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
use egolab_metrics::Frame;
use std::collections::BTreeMap;

/// The object types, in `Label.Type` order (1 to 4).
pub const CLASSES: [&str; 4] = ["vehicle", "pedestrian", "sign", "cyclist"];
/// The range shards' names, as the library names them.
pub const RANGES: [&str; 3] = ["[0, 30)", "[30, 50)", "[50, +inf)"];
/// The difficulty levels.
pub const LEVELS: [&str; 2] = ["LEVEL_1", "LEVEL_2"];

const SHARDS: usize = 4 + 12;

/// How the metrics are computed.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WaymoConfig {
    /// IoU thresholds of vehicle, pedestrian, sign, cyclist.
    pub iou_thresholds: [f64; 4],
    /// Score cutoffs, ascending.
    pub score_cutoffs: Vec<f32>,
    /// The widest recall gap integrated without interpolated points.
    pub desired_recall_delta: f32,
    /// Longitudinal error tolerance (LET-AP, LET-APL, LET-APH); `None`: plain AP and APH.
    pub let_config: Option<LetConfig>,
}

/// The longitudinal-error-tolerant matching of Hung et al. (2022), as Waymo's library does it
/// (`iou.cc`: `ComputeLetIoU`, `ComputeLongitudinalAffinity`; `TYPE_RANGE_ALIGNED`).
///
/// Both centres are taken relative to the sensor (3-D: egolab's boxes lie at height 0, so
/// the sensor's height enters the line of sight as the library's `TYPE_2D` boxes make it).
/// The prediction's centre vector `P` is scaled along itself to the point nearest the ground
/// truth's `G`, `P * (G.P) / |P|^2`, for the IoU; the longitudinal affinity is
/// `1 - |(|P| cos(P, G) - |G|) / max(fraction |G|, min_m)|`, clamped to [0, 1]. A pair may
/// match when its affinity is above 0 and its aligned IoU reaches the threshold; its weight
/// is `round(IoU * affinity * 1e6)`; APL weighs each TP by its affinity.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LetConfig {
    /// The line of sight's origin in the vehicle frame, metres.
    pub sensor: [f64; 3],
    /// The tolerance as a fraction of the ground truth's range.
    pub fraction: f64,
    /// The least tolerance, metres.
    pub min_m: f64,
}

impl WaymoConfig {
    /// The configuration of Waymo's LET tool (`compute_detection_let_metrics_main`): IoU
    /// thresholds 0.5 (vehicle) and 0.3 (the others), tolerance 10% of the range but at
    /// least 0.5 m, the cameras' mean location (1.43, 0, 2.18) m as the sensor.
    pub fn let_default() -> WaymoConfig {
        WaymoConfig {
            iou_thresholds: [0.5, 0.3, 0.3, 0.3],
            let_config: Some(LetConfig { sensor: [1.43, 0.0, 2.18], fraction: 0.1, min_m: 0.5 }),
            ..WaymoConfig::default()
        }
    }
}

const EPSILON: f64 = 1e-6;

impl LetConfig {
    /// The centre vector from the sensor, `(x, y, 0) - sensor`.
    fn sight_line(&self, b: &Box2) -> [f64; 3] {
        [b.center().x - self.sensor[0], b.center().y - self.sensor[1], -self.sensor[2]]
    }

    /// The IoU of the prediction slid along its line of sight, and the longitudinal affinity,
    /// both as the library computes them (`f64`, then kept as `f32`).
    fn iou_and_affinity(&self, prediction: &Box2, ground_truth: &Box2) -> (f32, f32) {
        let (p, g) = (self.sight_line(prediction), self.sight_line(ground_truth));
        let dot = p[0] * g[0] + p[1] * g[1] + p[2] * g[2];
        let p_sq = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).max(EPSILON);
        let k = dot / p_sq;
        let aligned = Box2::new(
            egolab_geom::Vec2::new(self.sensor[0] + p[0] * k, self.sensor[1] + p[1] * k),
            prediction.length(),
            prediction.width(),
            prediction.theta(),
        )
        .expect("a finite centre and the prediction's own size");
        let iou = iou(Region::Box(&aligned), Region::Box(ground_truth)).unwrap_or(0.0) as f32;
        let g_range = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt().max(EPSILON);
        let p_range = p_sq.sqrt().max(EPSILON);
        let cos = dot / g_range / p_range;
        let tolerance = f64::from((self.fraction * g_range).max(self.min_m) as f32);
        let error = ((p_range * cos - g_range) / tolerance).abs();
        (iou, (1.0 - error).clamp(0.0, 1.0) as f32)
    }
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
            let_config: None,
        }
    }
}

/// One shard's counts at one level and cutoff.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
struct Counts {
    tp: u64,
    fp: u64,
    fn_: u64,
    /// Heading accuracies' and longitudinal affinities' sums, fixed point ([`fixed`]).
    sum_ha: u128,
    sum_la: u128,
}

/// A type's pairs in one frame.
struct Pairs {
    weight: Vec<i64>,
    affinity: Vec<f32>,
    /// Ground truths per prediction row.
    stride: usize,
}

/// A connected group of possible matches in one shard.
#[derive(Default)]
struct Component {
    /// Predictions, by score descending.
    rows: Vec<usize>,
    cols: Vec<usize>,
    /// The matching of the first `k` rows, once solved.
    solved: Vec<Option<Solved>>,
}

#[derive(Clone, Default)]
struct Solved {
    matched: Vec<usize>,
    fp: u64,
    sum_ha: u128,
    sum_la: u128,
}

/// `v` in [0, 1] as a multiple of 2^-64: every f32 of at least 2^-40 exactly, so that the
/// sums are integers, exact and the same in any grouping (the library sums `f32`s, whose
/// rounding drifts with the order: 3.6e-5 in AP on a Waymo-validation-sized set).
fn fixed(v: f32) -> u128 {
    (f64::from(v) * 2f64.powi(64)) as u128
}

/// A [`fixed`] sum as a number.
fn unfixed(v: u128) -> f64 {
    v as f64 * 2f64.powi(-64)
}

/// AP, APH and APL of one shard and level (with LET: LET-AP, LET-APH, LET-APL).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LevelMetrics {
    /// Average precision.
    pub ap: f64,
    /// Heading-accuracy-weighted average precision.
    pub aph: f64,
    /// Longitudinal-affinity-weighted average precision (AP itself without LET).
    pub apl: f64,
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
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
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
        for class in 0..4 {
            let g: Vec<&Object> = gts.iter().filter(|o| o.class == class).collect();
            let p: Vec<&Object> = pds.iter().filter(|o| o.class == class).collect();
            if g.is_empty() && p.is_empty() {
                continue;
            }
            // The pairs of the type, computed once for its type shard and its range shards.
            let pairs = self.pairs(self.config.iou_thresholds[class], &g, &p);
            let all = |n: usize| (0..n).collect::<Vec<_>>();
            self.add_shard(class, &pairs, &g, &p, &all(g.len()), &all(p.len()));
            for range in 0..3 {
                let in_range = |o: &[&Object]| {
                    (0..o.len()).filter(|&i| o[i].range == range).collect::<Vec<_>>()
                };
                let (gs, ps) = (in_range(&g), in_range(&p));
                if !gs.is_empty() || !ps.is_empty() {
                    self.add_shard(4 + class * 3 + range, &pairs, &g, &p, &gs, &ps);
                }
            }
        }
    }

    /// Every pair's matching weight, quantised as the library does (its IoU and affinity
    /// caches are f32; 0: no match), and its longitudinal affinity (1 without LET).
    fn pairs(&self, threshold: f64, gts: &[&Object], pds: &[&Object]) -> Pairs {
        let threshold = threshold as f32;
        let m = gts.len();
        let mut weight = vec![0i64; pds.len() * m];
        let mut affinity = vec![1.0f32; pds.len() * m];
        for (i, p) in pds.iter().enumerate() {
            for (j, g) in gts.iter().enumerate() {
                let k = i * m + j;
                match &self.config.let_config {
                    None => {
                        let v =
                            iou(Region::Box(&p.bbox), Region::Box(&g.bbox)).unwrap_or(0.0) as f32;
                        if v >= threshold {
                            weight[k] = (v * 1e6f32).round() as i64;
                        }
                    }
                    Some(let_config) => {
                        let (v, a) = let_config.iou_and_affinity(&p.bbox, &g.bbox);
                        affinity[k] = a;
                        if a != 0.0 && v >= threshold {
                            weight[k] = (v * a * 1e6f32).round() as i64;
                        }
                    }
                }
            }
        }
        Pairs { weight, affinity, stride: m }
    }

    /// One shard of one frame: the ground truths `gs` and predictions `ps` (indices into the
    /// type's `gts` and `pds`), matched at every cutoff.
    fn add_shard(
        &mut self,
        shard: usize,
        pairs: &Pairs,
        gts: &[&Object],
        pds: &[&Object],
        gs: &[usize],
        ps: &[usize],
    ) {
        let (n, m) = (ps.len(), gs.len());
        let weight = |i: usize, j: usize| pairs.weight[ps[i] * pairs.stride + gs[j]];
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
                if weight(i, j) > 0 {
                    let (a, b) = (root(&mut parent, i), root(&mut parent, n + j));
                    parent[a] = b;
                }
            }
        }
        let mut components: BTreeMap<usize, Component> = BTreeMap::new();
        for i in 0..n {
            let r = root(&mut parent, i);
            components.entry(r).or_default().rows.push(i);
        }
        for j in 0..m {
            let r = root(&mut parent, n + j);
            components.entry(r).or_default().cols.push(j);
        }
        // A component's predictions above a cutoff are a prefix of them by score: its
        // matching is solved once per prefix length.
        for c in components.values_mut() {
            c.rows.sort_by(|&a, &b| pds[ps[b]].score.total_cmp(&pds[ps[a]].score));
            c.solved = vec![None; c.rows.len() + 1];
        }
        let cutoffs = self.config.score_cutoffs.len();
        let mut matched_gt = vec![false; m];
        for (c, &cutoff) in self.config.score_cutoffs.iter().enumerate() {
            matched_gt.iter_mut().for_each(|x| *x = false);
            let (mut tp, mut fp, mut sum_ha, mut sum_la) = (0u64, 0u64, 0u128, 0u128);
            for component in components.values_mut() {
                let k = component.rows.iter().take_while(|&&i| pds[ps[i]].score >= cutoff).count();
                if k == 0 {
                    continue;
                }
                if component.solved[k].is_none() {
                    let active = &component.rows[..k];
                    let cols = &component.cols;
                    let mut solved = Solved::default();
                    let w: Vec<i64> = active
                        .iter()
                        .flat_map(|&i| cols.iter().map(move |&j| (i, j)))
                        .map(|(i, j)| weight(i, j))
                        .collect();
                    for (row, assigned) in max_weight(k, cols.len(), &w).into_iter().enumerate() {
                        match assigned.filter(|&jj| w[row * cols.len() + jj] > 0) {
                            Some(jj) => {
                                let (i, j) = (active[row], cols[jj]);
                                solved.matched.push(j);
                                let ha = heading_accuracy(
                                    pds[ps[i]].bbox.theta(),
                                    gts[gs[j]].bbox.theta(),
                                );
                                solved.sum_ha += fixed(ha);
                                solved.sum_la +=
                                    fixed(pairs.affinity[ps[i] * pairs.stride + gs[j]]);
                            }
                            None => solved.fp += 1,
                        }
                    }
                    component.solved[k] = Some(solved);
                }
                let solved = component.solved[k].as_ref().expect("solved above");
                tp += solved.matched.len() as u64;
                fp += solved.fp;
                sum_ha += solved.sum_ha;
                sum_la += solved.sum_la;
                for &j in &solved.matched {
                    matched_gt[j] = true;
                }
            }
            for (level_index, level) in [1u8, 2].into_iter().enumerate() {
                let fn_ =
                    (0..m).filter(|&j| !matched_gt[j] && gts[gs[j]].level <= level).count() as u64;
                let counts = &mut self.counts[(shard * 2 + level_index) * cutoffs + c];
                counts.tp += tp;
                counts.fp += fp;
                counts.fn_ += fn_;
                counts.sum_ha += sum_ha;
                counts.sum_la += sum_la;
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
            a.sum_ha += b.sum_ha;
            a.sum_la += b.sum_la;
        }
    }

    fn level_metrics(&self, shard: usize, level: usize) -> LevelMetrics {
        let cutoffs = self.config.score_cutoffs.len();
        let counts = &self.counts[(shard * 2 + level) * cutoffs..(shard * 2 + level + 1) * cutoffs];
        let (mut precisions, mut precisions_ha, mut precisions_la, mut recalls) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for c in counts {
            let detected = c.tp + c.fp;
            let (mut p, mut p_ha, mut p_la) = if detected == 0 {
                (0.0f32, 0.0f32, 0.0f32)
            } else {
                let d = detected as f32;
                (c.tp as f32 / d, unfixed(c.sum_ha) as f32 / d, unfixed(c.sum_la) as f32 / d)
            };
            let truth = c.tp + c.fn_;
            let r = if truth == 0 { 0.0f32 } else { c.tp as f32 / truth as f32 };
            if r == 0.0 {
                (p, p_ha, p_la) = (1.0, 1.0, 1.0);
            }
            precisions.push(p);
            precisions_ha.push(p_ha);
            precisions_la.push(p_la);
            recalls.push(r);
        }
        let delta = self.config.desired_recall_delta;
        let ap = |precisions: &[f32]| f64::from(average_precision(precisions, &recalls, delta));
        LevelMetrics { ap: ap(&precisions), aph: ap(&precisions_ha), apl: ap(&precisions_la) }
    }

    /// AP, APH and APL of every shard and level.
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

    /// LET with the sensor at the origin: a ground truth 20 m ahead, its prediction 1 m too
    /// far along the same line of sight. Slid along it by (G . P) / |P|^2 = 420 / 441 it lands
    /// on the ground truth: aligned IoU 1. Affinity 1 - |21 - 20| / max(0.1 x 20, 0.5) = 0.5.
    /// Off the line of sight (1 m to the side at 20 m) the slide cannot help: P = (20, 1),
    /// k = 400 / 401, the aligned centre (19.95, 0.998) overlaps a 4 x 2 box by
    /// (4 - 0.05) x (2 - 0.998) of 8 + 8 minus it; affinity 1 - |20 cos - 20| / 2 = 1.
    #[test]
    fn let_slides_along_the_line_of_sight() {
        let l = LetConfig { sensor: [0.0, 0.0, 0.0], fraction: 0.1, min_m: 0.5 };
        let b = |x: f64, y: f64| Box2::new(egolab_geom::Vec2::new(x, y), 4.0, 2.0, 0.0).unwrap();
        let (v, a) = l.iou_and_affinity(&b(21.0, 0.0), &b(20.0, 0.0));
        assert!((v - 1.0).abs() < 1e-6 && (a - 0.5).abs() < 1e-6, "{v} {a}");
        let (v, a) = l.iou_and_affinity(&b(20.0, 1.0), &b(20.0, 0.0));
        let k = 400.0 / 401.0;
        let overlap = (4.0 - (20.0 - 20.0 * k)) * (2.0 - k);
        assert!((f64::from(v) - overlap / (16.0 - overlap)).abs() < 1e-6, "{v}");
        assert!((a - 1.0).abs() < 1e-6, "{a}");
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
