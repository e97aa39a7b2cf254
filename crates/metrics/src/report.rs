//! The results of an evaluation, as plain values (metrics-output.md gives their JSON form).

use crate::Sde;
use crate::collision::{CollisionSummary, Table1};
use crate::stats::{mean, median};
use std::collections::BTreeMap;

/// SDE-AP@t and SDE-APD@t at one time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ApAtTime {
    /// Seconds.
    pub t_s: f64,
    /// SDE-AP@t (beta = 0).
    pub sde_ap: Option<f64>,
    /// SDE-APD@t.
    pub sde_apd: Option<f64>,
}

/// AP of one distance bucket at t = 0 (beta = 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BucketAp {
    /// Lower bound, metres.
    pub min_m: f64,
    /// Upper bound (exclusive), metres.
    pub max_m: f64,
    /// SDE-AP.
    pub sde_ap: Option<f64>,
    /// IoU-AP.
    pub iou_ap: Option<f64>,
}

/// AP metrics of one class at t = 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClassAp {
    /// SDE-AP.
    pub sde_ap: Option<f64>,
    /// SDE-APD.
    pub sde_apd: Option<f64>,
    /// IoU-AP.
    pub iou_ap: Option<f64>,
    /// IoU-APD.
    pub iou_apd: Option<f64>,
    /// Ground truths of the class.
    pub n_ground_truth: u64,
}

/// Collision counts and CDA at one time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CollisionAtTime {
    /// Seconds.
    pub t_s: f64,
    /// Counts, CDA, mIoU and mSDE.
    pub summary: CollisionSummary,
}

/// How SDE splits into its lateral and longitudinal parts over the known pairs at t = 0
/// (metrics.md "Support distance error" and exact rule 15).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SdeSummary {
    /// Number of pairs.
    pub n: usize,
    /// Mean SDE.
    pub sde_mean: Option<f64>,
    /// Median SDE.
    pub sde_median: Option<f64>,
    /// Mean |SDE_lat|.
    pub lat_mean: Option<f64>,
    /// Median |SDE_lat|.
    pub lat_median: Option<f64>,
    /// Mean |SDE_lon|.
    pub lon_mean: Option<f64>,
    /// Median |SDE_lon|.
    pub lon_median: Option<f64>,
    /// Cases with `|SDE_lat| > |SDE_lon|`.
    pub lat_max: usize,
    /// Cases with `|SDE_lat| < |SDE_lon|`.
    pub lon_max: usize,
    /// Cases with `|SDE_lat| == |SDE_lon|`.
    pub ties: usize,
}

impl SdeSummary {
    /// The summary of a list of SDEs.
    pub fn of(sdes: &[Sde]) -> SdeSummary {
        let total: Vec<f64> = sdes.iter().map(Sde::value).collect();
        let lat: Vec<f64> = sdes.iter().map(|s| s.lat.abs()).collect();
        let lon: Vec<f64> = sdes.iter().map(|s| s.lon.abs()).collect();
        let count =
            |f: fn(f64, f64) -> bool| sdes.iter().filter(|s| f(s.lat.abs(), s.lon.abs())).count();
        SdeSummary {
            n: sdes.len(),
            sde_mean: mean(&total),
            sde_median: median(&total),
            lat_mean: mean(&lat),
            lat_median: median(&lat),
            lon_mean: mean(&lon),
            lon_median: median(&lon),
            lat_max: count(|a, b| a > b),
            lon_max: count(|a, b| a < b),
            ties: count(|a, b| a == b),
        }
    }
}

/// Every aggregate metric of an evaluation (metrics-output.md `ap`, `collision`, `by_class`).
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    /// Frames evaluated.
    pub n_frames: u64,
    /// Ground truths seen.
    pub n_ground_truth: u64,
    /// Detections seen.
    pub n_detections: u64,
    /// SDE-AP at t = 0.
    pub sde_ap: Option<f64>,
    /// SDE-APD at t = 0.
    pub sde_apd: Option<f64>,
    /// IoU-AP.
    pub iou_ap: Option<f64>,
    /// IoU-APD.
    pub iou_apd: Option<f64>,
    /// SDE-AP@t and SDE-APD@t at every ego time.
    pub ap_by_t: Vec<ApAtTime>,
    /// The distance breakdowns.
    pub buckets: Vec<BucketAp>,
    /// Collision counts per time.
    pub collision_by_t: Vec<CollisionAtTime>,
    /// TP vs FP/FN collision cases, pooled over times.
    pub table1: Table1,
    /// Per-class AP when any item has a class.
    pub by_class: Option<BTreeMap<String, ClassAp>>,
    /// The lat/lon composition of SDE over the known pairs at t = 0.
    pub sde_summary: SdeSummary,
}
