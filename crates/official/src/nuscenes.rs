//! nuScenes' detection metrics, as its devkit's `DetectionEval` computes them with the
//! `detection_cvpr_2019` configuration (`eval/detection/algo.py`, `data_classes.py`,
//! `eval/common/utils.py`): mAP over the centre-distance thresholds 0.5, 1, 2 and 4 m, the
//! true-positive errors (translation, scale, orientation, velocity, attribute) at 2 m, and
//! the nuScenes detection score (NDS).
//!
//! # Matching (per class and threshold)
//! The predictions of the class, by descending score, each take the nearest ground truth of
//! the class in their sample not taken yet (centre distance in x-y; the first of equally
//! near ones); a pair nearer than the threshold is a TP, anything else an FP. A sample's
//! matches depend only on its own predictions' order, so each sample is matched when it is
//! added and the accumulator keeps one record per prediction: merging is concatenation, and
//! the order of equal scores is the devkit's (the later prediction first, samples in the
//! order they were added).
//!
//! # From the records to the metrics
//! - Precision and recall after each prediction of the class (all samples, by descending
//!   score), resampled at the 101 recalls `0, 0.01, ..., 1` as `numpy.interp` does
//!   (`crate::interp`; 0 beyond the highest recall), the confidence likewise;
//!   AP = the mean of `max(precision - 0.1, 0)` over the recalls above 0.1, over 0.9.
//! - A TP error: the running mean of the matched pairs' errors (at 2 m; an undefined error,
//!   such as a ground truth's unknown velocity, is left out of the mean; all undefined: 1),
//!   resampled at the 101 recalls by confidence, averaged from recall 0.11 to the highest
//!   recall reached (1 when that is below 0.11).
//!   Errors: translation the centre distance; scale `1 - IoU` of the two boxes aligned
//!   (`width`, `length`, `height`); orientation the yaw difference (its period pi for
//!   barriers); velocity the distance between the two velocities; attribute 0 when the
//!   prediction's attribute is the ground truth's, else 1 (undefined without a ground-truth
//!   attribute).
//! - A class without ground truth, or without a TP at a threshold, has AP 0 and TP errors 1
//!   there. Traffic cones have no orientation, velocity or attribute error; barriers no
//!   velocity or attribute error.
//! - mAP: the mean over classes of the mean over thresholds. A TP error: the mean over the
//!   classes that have it; its score `max(1 - error, 0)`. NDS = `(5 mAP + sum of the five
//!   scores) / 10`.
//!
//! # Choices
//! - Classes ([`Classes`]): the ten detection classes for nuScenes' own files (as the
//!   devkit, a class the data lacks counts with AP 0); for any other input, the classes its
//!   ground truths have, in name order (a class only detections have takes no part).
//! - The input's frame: the devkit measures in the global frame, egolab's frames are in the
//!   ego frame; distances and yaw differences are the same in both but for the ego's pitch
//!   and roll, so `--format nuscenes` gives the global boxes ([`EvalBox`]) and a frames file
//!   its ego-frame boxes.
//! - What an input cannot have ([`Known`]): a frames file has no heights (the scale error is
//!   then the boxes' aligned area IoU), no velocities and no attributes; those errors, and
//!   NDS, which needs all five, are reported as not computed (`None`).
//! - The devkit's range and points filters belong to reading nuScenes' files
//!   (`egolab_datasets::nuscenes`); the metric takes the boxes it is given.

use crate::interp::interp;
use egolab_metrics::Frame;
use std::collections::BTreeMap;

/// The detection classes, in the devkit's order.
pub const DETECTION_CLASSES: [&str; 10] = [
    "car",
    "truck",
    "bus",
    "trailer",
    "construction_vehicle",
    "pedestrian",
    "motorcycle",
    "bicycle",
    "traffic_cone",
    "barrier",
];
/// The centre-distance thresholds of AP, metres.
pub const DIST_THS: [f64; 4] = [0.5, 1.0, 2.0, 4.0];
/// The index in [`DIST_THS`] of the threshold (2 m) at which the TP errors are measured.
const TP_TH: usize = 2;
/// The threshold at which the TP errors are measured, metres (`dist_th_tp`).
pub const DIST_TH_TP: f64 = DIST_THS[TP_TH];
/// The true-positive errors, in the devkit's order.
pub const TP_METRICS: [&str; 5] = ["trans_err", "scale_err", "orient_err", "vel_err", "attr_err"];
const VEL: usize = 3;
const ATTR: usize = 4;
/// Recall and precision below these are left out (`min_recall`, `min_precision`).
pub const MIN_RECALL: f64 = 0.1;
/// See [`MIN_RECALL`].
pub const MIN_PRECISION: f64 = 0.1;
/// mAP's weight in NDS (`mean_ap_weight`).
pub const MEAN_AP_WEIGHT: f64 = 5.0;
/// Points of the resampled curves.
const NELEM: usize = 101;

/// Which classes are evaluated (module docs, "Choices").
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Classes {
    /// [`DETECTION_CLASSES`], present or not.
    Detection,
    /// The classes of the ground truths seen, in name order.
    OfGroundTruth,
}

/// What the input can hold (module docs, "Choices"); an error it cannot have is reported as
/// not computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Known {
    /// Velocities (of the predictions; a ground truth's may still be unknown).
    pub velocity: bool,
    /// Attributes.
    pub attribute: bool,
}

/// How the metrics are computed.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct NuscenesConfig {
    /// The classes evaluated.
    pub classes: Classes,
    /// What the input holds.
    pub known: Known,
}

impl NuscenesConfig {
    /// For nuScenes' own files, as the devkit evaluates them.
    pub fn devkit() -> Self {
        NuscenesConfig {
            classes: Classes::Detection,
            known: Known { velocity: true, attribute: true },
        }
    }

    /// For egolab's frames: bird's-eye boxes of any classes, no velocities or attributes.
    pub fn frames() -> Self {
        NuscenesConfig {
            classes: Classes::OfGroundTruth,
            known: Known { velocity: false, attribute: false },
        }
    }
}

/// A box as the devkit compares them.
#[derive(Clone, Debug, PartialEq)]
pub struct EvalBox {
    /// The detection class.
    pub class: String,
    /// Centre (x, y), metres.
    pub centre: [f64; 2],
    /// Width, length, height, metres (height 1 where unknown: the scale IoU is then the
    /// aligned area IoU).
    pub size: [f64; 3],
    /// Yaw, radians.
    pub yaw: f64,
    /// Velocity (x, y), m/s; `None` where unknown (the devkit's NaN).
    pub velocity: Option<[f64; 2]>,
    /// Attribute name; `None` where the box has none (the devkit's `''`).
    pub attribute: Option<String>,
    /// Detection score (predictions).
    pub score: f64,
}

/// One sample's boxes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sample {
    /// Ground truths.
    pub ground_truth: Vec<EvalBox>,
    /// Predictions.
    pub detections: Vec<EvalBox>,
}

impl Sample {
    /// A frame's boxes, in its ego frame: ground truths and detections with a class and a box (a
    /// contour-only detection has no centre or size to compare).
    pub fn from_frame(frame: &Frame) -> Sample {
        let eval_box = |class: &str, b: &egolab_geom::Box2, score: f64| EvalBox {
            class: class.to_owned(),
            centre: [b.center().x, b.center().y],
            size: [b.width(), b.length(), 1.0],
            yaw: b.theta(),
            velocity: None,
            attribute: None,
            score,
        };
        Sample {
            ground_truth: frame
                .ground_truth()
                .iter()
                .filter_map(|g| Some(eval_box(g.class.as_deref()?, &g.bbox, 0.0)))
                .collect(),
            detections: frame
                .detections()
                .iter()
                .filter_map(|d| Some(eval_box(d.class.as_deref()?, d.bbox()?, d.score)))
                .collect(),
        }
    }
}

/// A sample's ground truths of one class, and its predictions with their places.
type ClassBoxes<'a> = (Vec<&'a EvalBox>, Vec<(u32, &'a EvalBox)>);

/// One prediction after its sample's matching.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct Record {
    score: f64,
    /// The sample's place among those added, then the prediction's in its sample: the
    /// devkit's order of equal scores.
    sample: u64,
    index: u32,
    /// Bit `k`: a TP at `DIST_THS[k]`.
    tp: u8,
    /// At the TP threshold, when a TP: the five errors (NaN: undefined).
    errors: [f64; 5],
}

#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
struct ClassRecords {
    ground_truths: u64,
    predictions: Vec<Record>,
}

/// Accumulates samples; [`NuscenesAccumulator::merge`] of accumulators over consecutive runs
/// of samples equals one accumulator over all of them.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NuscenesAccumulator {
    config: NuscenesConfig,
    samples: u64,
    classes: BTreeMap<String, ClassRecords>,
}

/// The yaw difference of the devkit's `angle_diff`, in [0, pi].
fn yaw_diff(gt: f64, pred: f64, period: f64) -> f64 {
    let mut diff = (gt - pred + period / 2.0).rem_euclid(period) - period / 2.0;
    if diff > std::f64::consts::PI {
        diff -= 2.0 * std::f64::consts::PI;
    }
    diff.abs()
}

fn centre_distance(a: &EvalBox, b: &EvalBox) -> f64 {
    let (dx, dy) = (b.centre[0] - a.centre[0], b.centre[1] - a.centre[1]);
    (dx * dx + dy * dy).sqrt()
}

/// The five errors of a matched pair (module docs).
fn errors(gt: &EvalBox, pred: &EvalBox) -> [f64; 5] {
    let volume = |s: &[f64; 3]| s[0] * s[1] * s[2];
    let intersection: f64 = (0..3).map(|i| gt.size[i].min(pred.size[i])).product();
    let scale_iou = intersection / (volume(&gt.size) + volume(&pred.size) - intersection);
    let period = if gt.class == "barrier" { std::f64::consts::PI } else { std::f64::consts::TAU };
    let velocity = match (gt.velocity, pred.velocity) {
        (Some(g), Some(p)) => ((p[0] - g[0]).powi(2) + (p[1] - g[1]).powi(2)).sqrt(),
        _ => f64::NAN,
    };
    let attribute = match (&gt.attribute, &pred.attribute) {
        (None, _) => f64::NAN,
        (Some(g), p) => f64::from(p.as_ref() != Some(g)),
    };
    [
        centre_distance(gt, pred),
        1.0 - scale_iou,
        yaw_diff(gt.yaw, pred.yaw, period),
        velocity,
        attribute,
    ]
}

impl NuscenesAccumulator {
    /// An empty accumulator.
    pub fn new(config: NuscenesConfig) -> Self {
        NuscenesAccumulator { config, samples: 0, classes: BTreeMap::new() }
    }

    /// Matches one sample's predictions to its ground truths, class by class.
    pub fn add_sample(&mut self, sample: &Sample) {
        let n = self.samples;
        self.samples += 1;
        let mut by_class: BTreeMap<&str, ClassBoxes> = BTreeMap::new();
        for g in &sample.ground_truth {
            by_class.entry(&g.class).or_default().0.push(g);
        }
        for (i, d) in sample.detections.iter().enumerate() {
            let index = u32::try_from(i).expect("fewer than 2^32 detections in a sample");
            by_class.entry(&d.class).or_default().1.push((index, d));
        }
        for (class, (gts, mut preds)) in by_class {
            // Descending score, the later prediction first among equal scores.
            preds.sort_by(|a, b| b.1.score.total_cmp(&a.1.score).then(b.0.cmp(&a.0)));
            let mut records: Vec<Record> = preds
                .iter()
                .map(|(index, d)| Record {
                    score: d.score,
                    sample: n,
                    index: *index,
                    tp: 0,
                    errors: [f64::NAN; 5],
                })
                .collect();
            for (k, &threshold) in DIST_THS.iter().enumerate() {
                let mut taken = vec![false; gts.len()];
                for (record, (_, pred)) in records.iter_mut().zip(&preds) {
                    let mut nearest: Option<(usize, f64)> = None;
                    for (j, gt) in gts.iter().enumerate().filter(|(j, _)| !taken[*j]) {
                        let d = centre_distance(gt, pred);
                        if nearest.is_none_or(|(_, min)| d < min) {
                            nearest = Some((j, d));
                        }
                    }
                    if let Some((j, _)) = nearest.filter(|(_, d)| *d < threshold) {
                        taken[j] = true;
                        record.tp |= 1 << k;
                        if k == TP_TH {
                            record.errors = errors(gts[j], pred);
                        }
                    }
                }
            }
            let entry = self.classes.entry(class.to_owned()).or_default();
            entry.ground_truths += gts.len() as u64;
            entry.predictions.extend(records);
        }
    }

    /// Appends `other`'s samples after this one's.
    pub fn merge(&mut self, other: &NuscenesAccumulator) {
        for (class, theirs) in &other.classes {
            let mine = self.classes.entry(class.clone()).or_default();
            mine.ground_truths += theirs.ground_truths;
            mine.predictions.extend(
                theirs.predictions.iter().map(|r| Record { sample: r.sample + self.samples, ..*r }),
            );
        }
        self.samples += other.samples;
    }

    /// The metrics.
    pub fn finish(&self) -> NuscenesReport {
        let classes: Vec<String> = match self.config.classes {
            Classes::Detection => DETECTION_CLASSES.iter().map(|c| (*c).to_owned()).collect(),
            Classes::OfGroundTruth => self
                .classes
                .iter()
                .filter(|(_, r)| r.ground_truths > 0)
                .map(|(c, _)| c.clone())
                .collect(),
        };
        let empty = ClassRecords::default();
        let per_class: Vec<ClassMetrics> = classes
            .iter()
            .map(|c| class_metrics(c, self.classes.get(c).unwrap_or(&empty)))
            .collect();
        let known = [true, true, true, self.config.known.velocity, self.config.known.attribute];
        let mean_dist_aps: Vec<f64> =
            per_class.iter().map(|m| m.aps.iter().sum::<f64>() / DIST_THS.len() as f64).collect();
        let mean_ap = mean_dist_aps.iter().sum::<f64>() / mean_dist_aps.len() as f64;
        let tp_errors: [Option<f64>; 5] = std::array::from_fn(|m| {
            let defined: Vec<f64> =
                per_class.iter().map(|c| c.tp_errors[m]).filter(|e| !e.is_nan()).collect();
            (known[m] && !defined.is_empty())
                .then(|| defined.iter().sum::<f64>() / defined.len() as f64)
        });
        // The devkit's `max(0.0, 1.0 - error)`, which is 0 for a NaN error.
        let tp_scores = tp_errors.map(|e| e.map(|e| if 1.0 - e > 0.0 { 1.0 - e } else { 0.0 }));
        let nd_score = (!classes.is_empty() && known.iter().all(|k| *k)).then(|| {
            let scores: f64 = tp_scores.iter().map(|s| s.unwrap_or(0.0)).sum();
            (MEAN_AP_WEIGHT * mean_ap + scores) / (MEAN_AP_WEIGHT + TP_METRICS.len() as f64)
        });
        NuscenesReport {
            classes: classes.clone(),
            label_aps: classes.iter().cloned().zip(per_class.iter().map(|m| m.aps)).collect(),
            mean_dist_aps: classes.iter().cloned().zip(mean_dist_aps).collect(),
            mean_ap: (!classes.is_empty()).then_some(mean_ap),
            label_tp_errors: classes
                .iter()
                .cloned()
                .zip(per_class.iter().map(|m| {
                    std::array::from_fn(|i| {
                        (known[i] && !m.tp_errors[i].is_nan()).then_some(m.tp_errors[i])
                    })
                }))
                .collect(),
            tp_errors,
            tp_scores,
            nd_score,
        }
    }
}

/// One class's APs and TP errors (NaN: not defined for the class).
struct ClassMetrics {
    aps: [f64; 4],
    tp_errors: [f64; 5],
}

/// The devkit's `cummean`: the running mean of the defined values (0 before the first), or
/// 1 throughout when none is defined.
fn cummean(x: &[f64]) -> Vec<f64> {
    if x.iter().all(|v| v.is_nan()) {
        return vec![1.0; x.len()];
    }
    let (mut sum, mut count) = (0.0, 0u64);
    x.iter()
        .map(|v| {
            if !v.is_nan() {
                sum += v;
                count += 1;
            }
            if count == 0 { 0.0 } else { sum / count as f64 }
        })
        .collect()
}

fn class_metrics(class: &str, records: &ClassRecords) -> ClassMetrics {
    let mut aps = [0.0; 4];
    let mut tp_errors = [1.0; 5];
    if records.ground_truths > 0 {
        let mut sorted = records.predictions.clone();
        sorted.sort_by(|a, b| {
            b.score.total_cmp(&a.score).then(b.sample.cmp(&a.sample)).then(b.index.cmp(&a.index))
        });
        // numpy.linspace(0, 1, 101): `i * (1 / 100)`, the last exactly 1.
        let mut recalls: Vec<f64> =
            (0..NELEM).map(|i| i as f64 * (1.0 / (NELEM - 1) as f64)).collect();
        recalls[NELEM - 1] = 1.0;
        let npos = records.ground_truths as f64;
        let scores: Vec<f64> = sorted.iter().map(|r| r.score).collect();
        // Recall 0.1 and below left out.
        let first = (100.0 * MIN_RECALL).round() as usize + 1;
        for (k, ap) in aps.iter_mut().enumerate() {
            if !sorted.iter().any(|r| r.tp & (1 << k) != 0) {
                continue; // no TP: AP 0, errors 1
            }
            let (mut tp, mut fp) = (0.0, 0.0);
            let (mut rec, mut prec) = (Vec::new(), Vec::new());
            for r in &sorted {
                if r.tp & (1 << k) != 0 {
                    tp += 1.0;
                } else {
                    fp += 1.0;
                }
                prec.push(tp / (fp + tp));
                rec.push(tp / npos);
            }
            let prec = interp(&recalls, &rec, &prec, None, Some(0.0));
            let clipped: Vec<f64> =
                prec[first..].iter().map(|p| (p - MIN_PRECISION).max(0.0)).collect();
            *ap = clipped.iter().sum::<f64>() / clipped.len() as f64 / (1.0 - MIN_PRECISION);
            if k != TP_TH {
                continue;
            }
            let conf = interp(&recalls, &rec, &scores, None, Some(0.0));
            let matched: Vec<&Record> = sorted.iter().filter(|r| r.tp & (1 << k) != 0).collect();
            // Ascending confidence, as numpy.interp needs.
            let match_conf: Vec<f64> = matched.iter().rev().map(|r| r.score).collect();
            let conf_up: Vec<f64> = conf.iter().rev().copied().collect();
            let max_recall = conf.iter().rposition(|c| *c != 0.0).unwrap_or(0);
            for (m, err) in tp_errors.iter_mut().enumerate() {
                let values: Vec<f64> = matched.iter().map(|r| r.errors[m]).collect();
                let mut running = cummean(&values);
                running.reverse();
                let mut resampled = interp(&conf_up, &match_conf, &running, None, None);
                resampled.reverse();
                *err = if max_recall < first {
                    1.0
                } else {
                    let span = &resampled[first..=max_recall];
                    span.iter().sum::<f64>() / span.len() as f64
                };
            }
        }
    }
    let undefined: &[usize] = match class {
        "traffic_cone" => &[2, VEL, ATTR],
        "barrier" => &[VEL, ATTR],
        _ => &[],
    };
    for &m in undefined {
        tp_errors[m] = f64::NAN;
    }
    ClassMetrics { aps, tp_errors }
}

/// nuScenes' metrics ([`TP_METRICS`] order in the arrays; `None`: not computed, module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct NuscenesReport {
    /// The classes evaluated, in order.
    pub classes: Vec<String>,
    /// AP per class and [`DIST_THS`] threshold.
    pub label_aps: BTreeMap<String, [f64; 4]>,
    /// Per class, the mean over thresholds.
    pub mean_dist_aps: BTreeMap<String, f64>,
    /// mAP (`None` without classes).
    pub mean_ap: Option<f64>,
    /// Per class, its TP errors (`None` where the class has none, or the input cannot).
    pub label_tp_errors: BTreeMap<String, [Option<f64>; 5]>,
    /// The mean of each TP error over classes.
    pub tp_errors: [Option<f64>; 5],
    /// `max(1 - error, 0)`.
    pub tp_scores: [Option<f64>; 5],
    /// NDS (`None` when a TP error cannot be computed from the input).
    pub nd_score: Option<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn car(x: f64, score: f64) -> EvalBox {
        EvalBox {
            class: "car".into(),
            centre: [x, 0.0],
            size: [2.0, 4.0, 1.5],
            yaw: 0.0,
            velocity: None,
            attribute: None,
            score,
        }
    }

    /// Two cars at x = 0 and 10; predictions at 0.3 (score 0.9), 50 (0.8) and 11.5 (0.7).
    fn sample() -> Sample {
        Sample {
            ground_truth: vec![car(0.0, 0.0), car(10.0, 0.0)],
            detections: vec![car(50.0, 0.8), car(0.3, 0.9), car(11.5, 0.7)],
        }
    }

    /// Worked by hand. At 0.5 and 1 m only the 0.9 prediction is a TP: precision 1, 1/2,
    /// 1/3 at recall 1/2 throughout, so the curve is 1 below recall 0.5, 1/3 at it (numpy's
    /// interp takes a repeated point's last value) and 0 above: AP = (39 x 0.9 + 0.2333) / 90
    /// / 0.9 = 0.436214. At 2 and 4 m the 0.7 one too: precision 1, 1/2, 2/3 at recall 1/2,
    /// 1/2, 1; the curve 1 below 0.5, 1/2 at it, then the line to 2/3 at 1: AP = (35.1 + 0.4 +
    /// 24.25) / 90 / 0.9 = 0.737654. The translation error: running means 0.3, 0.9 at
    /// confidences 0.9, 0.7; the confidence at recall r in (0.5, 1] is 0.8 - 0.2 (r - 0.5),
    /// so the error there is 0.6 + 0.6 (r - 0.5), 0.6 at r = 0.5 and 0.3 below: the mean
    /// from recall 0.11 to 1 is (39 x 0.3 + 0.6 + 37.65) / 90 = 0.555.
    #[test]
    fn a_worked_example() {
        let mut acc = NuscenesAccumulator::new(NuscenesConfig::frames());
        acc.add_sample(&sample());
        let r = acc.finish();
        let aps = r.label_aps["car"];
        let close = |a: f64, b: f64| (a - b).abs() < 1e-6;
        assert!(close(aps[0], 0.436214) && close(aps[1], 0.436214), "{aps:?}");
        assert!(close(aps[2], 0.737654) && close(aps[3], 0.737654), "{aps:?}");
        assert!(close(r.mean_ap.unwrap(), (0.436214 + 0.737654) / 2.0));
        let errors = r.label_tp_errors["car"];
        assert!(close(errors[0].unwrap(), 0.555), "{errors:?}");
        assert_eq!(errors[1], Some(0.0), "equal sizes");
        assert_eq!(errors[2], Some(0.0), "equal yaws");
        assert_eq!((errors[3], errors[4]), (None, None), "frames have no velocity or attribute");
        assert_eq!(r.nd_score, None, "NDS needs all five errors");

        // As nuScenes' own data: ten classes (nine without ground truth, AP 0 and errors 1),
        // and NDS. Velocities unknown, attributes none: those errors are all undefined, so 1.
        let mut acc = NuscenesAccumulator::new(NuscenesConfig::devkit());
        acc.add_sample(&sample());
        let r = acc.finish();
        let map = (0.436214 + 0.737654) / 2.0 / 10.0;
        assert!(close(r.mean_ap.unwrap(), map));
        // trans: (0.555 + 9) / 10; scale and orientation 9 / 10 (car 0); cones have no
        // orientation error: 8 / 9; velocity and attribute: 1 for the 8 classes that have one.
        let want = [(0.555 + 9.0) / 10.0, 0.9, 8.0 / 9.0, 1.0, 1.0];
        for (got, want) in r.tp_errors.iter().zip(want) {
            assert!(close(got.unwrap(), want), "{:?}", r.tp_errors);
        }
        let scores: f64 = want.iter().map(|e| 1.0 - e).sum();
        assert!(close(r.nd_score.unwrap(), (5.0 * map + scores) / 10.0));
    }

    #[test]
    fn merging_halves_equals_the_whole() {
        let other = Sample {
            ground_truth: vec![car(3.0, 0.0)],
            detections: vec![car(3.2, 0.75), car(-4.0, 0.95)],
        };
        let mut whole = NuscenesAccumulator::new(NuscenesConfig::frames());
        whole.add_sample(&sample());
        whole.add_sample(&other);
        let mut first = NuscenesAccumulator::new(NuscenesConfig::frames());
        let mut second = first.clone();
        first.add_sample(&sample());
        second.add_sample(&other);
        first.merge(&second);
        // Debug, as the undefined errors are NaN: equal records, in the same order.
        assert_eq!(format!("{first:?}"), format!("{whole:?}"));
        assert_eq!(first.finish(), whole.finish());
    }

    /// Twenty samples of two classes, seeded, with ties in score: merged in groupings
    /// `((a + b) + c)` and `(a + (b + c))` they equal one accumulator of all twenty, records and
    /// metrics.
    #[test]
    fn any_grouping_merges_to_the_whole() {
        let mut state: u64 = 7;
        let mut next = move || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let samples: Vec<Sample> = (0..20)
            .map(|_| {
                let mut boxes = |n: usize, scored: bool| -> Vec<EvalBox> {
                    (0..n)
                        .map(|_| EvalBox {
                            class: if next() < 0.6 { "car".into() } else { "barrier".into() },
                            centre: [8.0 * next(), 8.0 * next()],
                            yaw: 6.0 * next(),
                            // Scores on a coarse grid, so that some are equal.
                            score: if scored { (10.0 * next()).floor() / 10.0 } else { 0.0 },
                            ..car(0.0, 0.0)
                        })
                        .collect()
                };
                Sample { ground_truth: boxes(4, false), detections: boxes(5, true) }
            })
            .collect();
        let accumulate = |range: std::ops::Range<usize>| {
            let mut acc = NuscenesAccumulator::new(NuscenesConfig::frames());
            samples[range].iter().for_each(|s| acc.add_sample(s));
            acc
        };
        let whole = accumulate(0..20);
        let (a, b, c) = (accumulate(0..7), accumulate(7..13), accumulate(13..20));
        let mut left = a.clone();
        left.merge(&b);
        left.merge(&c);
        let mut right = b.clone();
        right.merge(&c);
        let mut outer = a;
        outer.merge(&right);
        for merged in [&left, &outer] {
            assert_eq!(format!("{merged:?}"), format!("{whole:?}"));
            assert_eq!(merged.finish(), whole.finish());
        }
        assert!(whole.finish().mean_ap.unwrap() > 0.0, "the samples have matches");
    }

    /// The devkit's `angle_diff`: the smallest difference, modulo pi for barriers.
    #[test]
    fn yaw_differences() {
        use std::f64::consts::PI;
        assert!((yaw_diff(3.0, -3.0, 2.0 * PI) - (2.0 * PI - 6.0)).abs() < 1e-12);
        assert!((yaw_diff(0.1, PI, PI) - 0.1).abs() < 1e-12);
        assert!((yaw_diff(0.0, 0.5, 2.0 * PI) - 0.5).abs() < 1e-12);
    }
}
