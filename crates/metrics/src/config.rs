//! The knobs of the evaluation, with the spec's defaults.

use std::collections::BTreeMap;

use crate::{Interp, MetricsError};

/// Which regions IoU compares (metrics.md, exact rule 16).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum IouRegion {
    /// Ground truth: its boundary polygon, else its box; detection: its polygon, else its box
    /// (exact rule 2). The default.
    #[default]
    Boundary,
    /// Boxes wherever there is one, as the paper's IoU; a detection without a box uses its
    /// polygon.
    Box,
}

/// Which ground-truth shape the collision test uses (metrics.md, exact rule 17).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum CollisionTruth {
    /// The ground truth's boundary, else its box (exact rule 1). The default.
    #[default]
    Boundary,
    /// The ground truth's box corners, moved by its rigid motion: the protocol the paper's
    /// supplement gives for its Table 1 (its Table 6 repeats it with contours). Only the
    /// ground-truth side changes; SDE, IoU and the predicted collision are as before.
    Box,
}

/// A distance bucket `[min_m, max_m)` of Euclidean centre distance to the ego.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DistanceBucket {
    /// Inclusive lower bound, metres.
    pub min_m: f64,
    /// Exclusive upper bound, metres.
    pub max_m: f64,
}

impl DistanceBucket {
    /// Whether `d` lies in `[min_m, max_m)`.
    pub fn contains(&self, d: f64) -> bool {
        self.min_m <= d && d < self.max_m
    }
}

/// Evaluation settings. `Default` gives metrics.md's defaults.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Config {
    /// SDE threshold of a TP, `delta` (default 0.2 m).
    pub delta_m: f64,
    /// Inverse-distance exponent of SDE-APD and IoU-APD (default 3).
    pub beta: f64,
    /// Matching gate on centre distance (default 3 m, closed).
    pub gate_m: f64,
    /// Lower clamp of the APD distance (default 1 m).
    pub d_min_m: f64,
    /// IoU threshold of an IoU TP (default 0.7).
    pub iou_thr: f64,
    /// IoU thresholds of the ground truths of some classes, in place of `iou_thr` (empty by
    /// default). metrics.md makes the threshold "configurable"; per class is how the data
    /// sets configure it (Waymo: vehicle 0.7, pedestrian and cyclist 0.5). A pair is judged
    /// by its ground truth's class, since that is what is being detected.
    pub iou_thr_by_class: BTreeMap<String, f64>,
    /// Ego box growth for the collision test: length and width times `1 + ego_scale`
    /// (default 0.8).
    pub ego_scale: f64,
    /// IoU regions (default: boundaries).
    pub iou_region: IouRegion,
    /// The ground-truth shape of the collision test (default: its boundary).
    pub collision_truth: CollisionTruth,
    /// PR-curve area (default: all-point).
    pub interp: Interp,
    /// Distance breakdowns (default [0,5), [5,10), [10,20), [20,40) m).
    pub buckets: Vec<DistanceBucket>,
}

impl Default for Config {
    fn default() -> Config {
        let bucket = |min_m, max_m| DistanceBucket { min_m, max_m };
        Config {
            delta_m: 0.2,
            beta: 3.0,
            gate_m: 3.0,
            d_min_m: 1.0,
            iou_thr: 0.7,
            iou_thr_by_class: BTreeMap::new(),
            ego_scale: 0.8,
            iou_region: IouRegion::Boundary,
            collision_truth: CollisionTruth::Boundary,
            interp: Interp::AllPoint,
            buckets: vec![
                bucket(0.0, 5.0),
                bucket(5.0, 10.0),
                bucket(10.0, 20.0),
                bucket(20.0, 40.0),
            ],
        }
    }
}

impl Config {
    /// Checks that every knob has a meaningful value.
    pub fn validate(&self) -> Result<(), MetricsError> {
        let check = |name: &'static str, value: f64, ok: bool, expected: &'static str| {
            if value.is_finite() && ok {
                Ok(())
            } else {
                Err(MetricsError::Config { name, value, expected })
            }
        };
        check("delta", self.delta_m, self.delta_m >= 0.0, "a non-negative number of metres")?;
        check("beta", self.beta, self.beta >= 0.0, "a non-negative exponent")?;
        check("gate", self.gate_m, self.gate_m >= 0.0, "a non-negative number of metres")?;
        check("dmin", self.d_min_m, self.d_min_m > 0.0, "a positive number of metres")?;
        check("iou_thr", self.iou_thr, (0.0..=1.0).contains(&self.iou_thr), "a number in [0, 1]")?;
        for &v in self.iou_thr_by_class.values() {
            check("iou_thr", v, (0.0..=1.0).contains(&v), "a number in [0, 1]")?;
        }
        check("ego_scale", self.ego_scale, self.ego_scale > -1.0, "a number above -1")?;
        for b in &self.buckets {
            let ok = 0.0 <= b.min_m && b.min_m < b.max_m;
            check("bucket", b.min_m, ok && !b.max_m.is_nan(), "0 <= min < max")?;
        }
        Ok(())
    }
}
