//! Expectations on metric behaviour: what `egolab check` holds a scenario to.
//!
//! ```toml
//! [[expect]]
//! metric = "sde_apd"
//! at = 2.0
//! min = 0.85
//! detector = { preset = "pvrcnn-like", shape = "box" }
//!
//! [[expect]]            # near-range SDE-AP: PointPillars-like beats PV-RCNN-like
//! metric = "sde_ap"
//! bucket = [0, 5]
//! detector = { preset = "pointpillars-like" }
//! than = { preset = "pvrcnn-like" }
//! min = 0.0
//! ```

use crate::perception::ShapeKind;
use schemars::JsonSchema;
use serde::Deserialize;

/// Whether a metric has values by distance bucket.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Buckets {
    /// Only by bucket: an expectation must name one.
    Required,
    /// Over all distances, or by bucket at t = 0.
    Optional,
    /// Over all distances only.
    Unsupported,
}

/// What an expectation's `metric` can name, and what it needs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MetricSpec {
    /// The name.
    pub name: &'static str,
    /// Whether it has a value at every evaluation time (`at`), or only at t = 0.
    pub by_time: bool,
    /// Whether it has values by distance bucket.
    pub buckets: Buckets,
    /// What it is, and what its cases are (for docs and errors).
    pub about: &'static str,
}

const fn spec(
    name: &'static str,
    by_time: bool,
    buckets: Buckets,
    about: &'static str,
) -> MetricSpec {
    MetricSpec { name, by_time, buckets, about }
}

/// Every metric an expectation can name: the aggregates of `egolab.metrics/1` (`ap`,
/// `collision`, the SDE composition), the study's Table 2 and Fig. 3's correlations (with
/// `delta` or `beta`, `sde_apd` and `iou_apd` also name the study's sweep tables).
pub const METRICS: [MetricSpec; 38] = {
    use Buckets::{Optional, Required, Unsupported as No};
    [
        spec("sde_ap", true, Optional, "SDE-AP at t, or in a distance bucket at t = 0"),
        spec("sde_apd", true, No, "SDE-APD at t"),
        spec("iou_ap", false, Optional, "IoU-AP, or in a distance bucket"),
        spec("iou_apd", false, No, "IoU-APD"),
        spec("cda", true, No, "collision detection accuracy at t"),
        spec("miou", true, No, "mean IoU of the collision cases at t"),
        spec("msde", true, No, "mean SDE@t of the collision cases at t"),
        spec("collision_tp", true, No, "true-positive collision cases at t"),
        spec("collision_fp", true, No, "false-positive collision cases at t"),
        spec("collision_fn", true, No, "false-negative collision cases at t"),
        spec("tp_iou_mean", false, No, "Table 1: mean IoU of the TP collision cases"),
        spec("tp_iou_median", false, No, "Table 1: median IoU of the TP collision cases"),
        spec("tp_sde_mean", false, No, "Table 1: mean SDE of the TP collision cases"),
        spec("tp_sde_median", false, No, "Table 1: median SDE of the TP collision cases"),
        spec("fpfn_iou_mean", false, No, "Table 1: mean IoU of the FP and FN cases"),
        spec("fpfn_iou_median", false, No, "Table 1: median IoU of the FP and FN cases"),
        spec("fpfn_sde_mean", false, No, "Table 1: mean SDE of the FP and FN cases"),
        spec("fpfn_sde_median", false, No, "Table 1: median SDE of the FP and FN cases"),
        spec("sde_mean", false, No, "mean SDE of the known pairs at t = 0"),
        spec("sde_median", false, No, "median SDE of the known pairs at t = 0"),
        spec("lat_mean", false, No, "mean |SDE_lat| of the known pairs at t = 0"),
        spec("lat_median", false, No, "median |SDE_lat| of the known pairs at t = 0"),
        spec("lon_mean", false, No, "mean |SDE_lon| of the known pairs at t = 0"),
        spec("lon_median", false, No, "median |SDE_lon| of the known pairs at t = 0"),
        spec("lat_max_share", false, No, "share of the known pairs whose |SDE_lat| is the larger"),
        spec("msde_bucket", false, Required, "Table 2: mean SDE at t = 0 of the known pairs"),
        spec("fig3_msde_pearson", false, No, "Fig. 3: Pearson r of mSDE@t with CDA over t"),
        spec("fig3_msde_pearson_low", false, No, "its 95% bootstrap interval's lower end"),
        spec("fig3_msde_pearson_high", false, No, "its 95% bootstrap interval's upper end"),
        spec("fig3_msde_spearman", false, No, "Fig. 3: Spearman rho of mSDE@t with CDA over t"),
        spec("fig3_msde_spearman_low", false, No, "its 95% bootstrap interval's lower end"),
        spec("fig3_msde_spearman_high", false, No, "its 95% bootstrap interval's upper end"),
        spec("fig3_miou_pearson", false, No, "Fig. 3: Pearson r of mIoU with CDA over t"),
        spec("fig3_miou_pearson_low", false, No, "its 95% bootstrap interval's lower end"),
        spec("fig3_miou_pearson_high", false, No, "its 95% bootstrap interval's upper end"),
        spec("fig3_miou_spearman", false, No, "Fig. 3: Spearman rho of mIoU with CDA over t"),
        spec("fig3_miou_spearman_low", false, No, "its 95% bootstrap interval's lower end"),
        spec("fig3_miou_spearman_high", false, No, "its 95% bootstrap interval's upper end"),
    ]
};

/// The metric named `name`.
pub fn metric(name: &str) -> Option<&'static MetricSpec> {
    METRICS.iter().find(|m| m.name == name)
}

/// The metrics' names, comma-separated, for messages. Written out one by one: collecting them
/// and calling `join` let the optimiser constant-fold the whole list, which took a release
/// build of this crate minutes instead of seconds.
pub struct MetricNames;

impl std::fmt::Display for MetricNames {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for (idx, m) in METRICS.iter().enumerate() {
            if idx > 0 {
                f.write_str(", ")?;
            }
            f.write_str(m.name)?;
        }
        Ok(())
    }
}

/// The distance buckets of the paper's Table 2, `[min, max)` metres: the rows of the study's
/// Table 2 and the buckets an expectation can name.
pub const BUCKETS: [[f64; 2]; 4] = [[0.0, 5.0], [5.0, 10.0], [10.0, 20.0], [20.0, 40.0]];

/// SDE thresholds of the supplement's delta sweep (SDE-APD at t = 0, beta = 3), metres: the
/// study's `sweep_delta` rows and the `delta` an expectation can name.
pub const DELTAS: [f64; 3] = [0.1, 0.2, 0.3];

/// Exponents of the supplement's beta sweep (SDE-APD and IoU-APD at t = 0, delta = 0.2 m): the
/// study's `sweep_beta` rows and the `beta` an expectation can name.
pub const BETAS: [f64; 4] = [0.0, 1.0, 2.0, 3.0];

/// The metrics a `delta` applies to (the study's `sweep_delta` table).
pub const DELTA_METRICS: [&str; 1] = ["sde_apd"];

/// The metrics a `beta` applies to (the study's `sweep_beta` table).
pub const BETA_METRICS: [&str; 2] = ["sde_apd", "iou_apd"];

/// A detector configuration an expectation is about: a preset and the shape it reports. (The
/// scenario's own detector may carry a `cvc_padding`; a check runs presets as the study
/// does, without one, so a subject has none to set.)
#[derive(Clone, Debug, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Subject {
    /// A preset name (`detectors/NAME.toml` beside the scenario) or a path ending in `.toml`.
    pub preset: String,
    /// The shape representation (default `box`).
    #[serde(default)]
    pub shape: ShapeKind,
}

/// One expectation: a metric of one detector configuration (or its difference from
/// another's) must lie within bounds, over enough cases.
#[derive(Clone, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Expectation {
    /// How reports name it (default: built from the fields).
    pub name: Option<String>,
    /// The metric: one of [`METRICS`].
    pub metric: String,
    /// Seconds ahead, for metrics with a value at every evaluation time: a multiple of
    /// `timing.eval_step` within `timing.eval_horizon` (default 0).
    #[serde(default)]
    pub at: f64,
    /// A distance bucket `[min, max]` in metres (read as `[min, max)`): one of [`BUCKETS`].
    pub bucket: Option<[f64; 2]>,
    /// The delta sweep's SDE threshold, metres: `sde_apd` with this delta (beta = 3) at t = 0,
    /// one of [`DELTAS`]; box representations only, as the study sweeps them.
    pub delta: Option<f64>,
    /// The beta sweep's exponent: `sde_apd` or `iou_apd` with this beta (delta = 0.2 m) at
    /// t = 0, one of [`BETAS`]; box representations only.
    pub beta: Option<f64>,
    /// A class (`vehicle`, `cyclist`, `pedestrian`): SDE-AP, SDE-APD, IoU-AP or IoU-APD of
    /// that class's items alone, at t = 0.
    pub class: Option<String>,
    /// The configuration whose metric it is (default: the scenario's perception model, which
    /// must then be a detector).
    pub detector: Option<Subject>,
    /// A second configuration: the expectation then bounds the difference `detector - than`.
    pub than: Option<Subject>,
    /// Lower bound: the value may be as low as `min - tolerance`.
    pub min: Option<f64>,
    /// Upper bound: the value may be as high as `max + tolerance`.
    pub max: Option<f64>,
    /// Slack on both bounds (default 0).
    #[serde(default)]
    pub tolerance: f64,
    /// Fewest cases behind the value (ground truths, collision cases, pairs: `egolab check
    /// --help` says which); below it the expectation fails as "insufficient evidence", never
    /// passes (default 1).
    #[serde(default = "one")]
    pub min_cases: u64,
}

fn one() -> u64 {
    1
}
