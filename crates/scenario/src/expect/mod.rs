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

mod metric;

pub use metric::{
    Ap, Bucket, Buckets, Class, Coefficient, CollisionMetric, CompositionMetric, Fig3Metric,
    Measure, Metric, Names, Part, Row, Statistic, Sweep, Table1Cases, Table1Metric,
};

use crate::perception::ShapeKind;
use schemars::JsonSchema;
use serde::Deserialize;
use std::fmt;

/// The distance buckets of the paper's Table 2, `[min, max)` metres: the rows of the study's
/// Table 2 and the buckets an expectation can name.
pub const BUCKETS: [[f64; 2]; 4] = [[0.0, 5.0], [5.0, 10.0], [10.0, 20.0], [20.0, 40.0]];

/// SDE thresholds of the supplement's delta sweep (SDE-APD at t = 0, beta = 3), metres: the
/// study's `sweep_delta` rows and the `delta` an expectation can name.
pub const DELTAS: [f64; 3] = [0.1, 0.2, 0.3];

/// Exponents of the supplement's beta sweep (SDE-APD and IoU-APD at t = 0, delta = 0.2 m): the
/// study's `sweep_beta` rows and the `beta` an expectation can name.
pub const BETAS: [f64; 4] = [0.0, 1.0, 2.0, 3.0];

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

// One `[[expect]]` table as written: what the reader deserializes and checks (in
// `validate::expect`) before it becomes an `Expectation`. The doc comment is the schema's.
/// One expectation: a metric of one detector configuration (or its difference from
/// another's) must lie within bounds, over enough cases.
#[derive(Clone, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "Expectation")]
pub(crate) struct ExpectationFields {
    /// How reports name it (default: built from the fields).
    pub name: Option<String>,
    /// The metric: one of those docs/scenario-format.md lists (`[[expect]]`).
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

/// One expectation, checked: a value of one detector configuration (or its difference from
/// another's) must lie within bounds, over enough cases.
#[derive(Clone, Debug, PartialEq)]
pub struct Expectation {
    /// How reports name it, if the file names it.
    pub name: Option<String>,
    /// Which value.
    pub reading: Reading,
    /// The configuration whose value it is (default: the scenario's perception model, which
    /// is then a detector).
    pub detector: Option<Subject>,
    /// A second configuration: the expectation then bounds the difference `detector - than`.
    pub than: Option<Subject>,
    /// Where the value (or difference) must lie, tolerance included.
    pub bounds: Bounds,
    /// Fewest cases behind the value; below it the expectation is "insufficient evidence".
    pub min_cases: u64,
}

/// The value an expectation reads: a metric and the one slice of the study it is taken over
/// (a time, a bucket, a class or a sweep row). Only the combinations the study has values for
/// can be made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reading {
    /// An AP over all distances and classes at `at` seconds (IoU-AP(D) at 0 only).
    Ap {
        /// Which AP.
        ap: Ap,
        /// Seconds ahead.
        at: f64,
    },
    /// SDE-AP or IoU-AP in a distance bucket, at t = 0.
    BucketAp {
        /// SDE-AP or IoU-AP.
        measure: Measure,
        /// The bucket.
        bucket: Bucket,
    },
    /// An AP of one class's items alone, at t = 0.
    ClassAp {
        /// Which AP.
        ap: Ap,
        /// The class.
        class: Class,
    },
    /// A row of `sweep_delta`: SDE-APD at this SDE threshold (beta = 3), t = 0.
    Delta(Row<f64>),
    /// A row of `sweep_beta`: SDE-APD or IoU-APD at this exponent (delta = 0.2 m), t = 0.
    Beta {
        /// SDE-APD or IoU-APD.
        measure: Measure,
        /// The exponent.
        beta: Row<f64>,
    },
    /// A value of the collision block at `at` seconds.
    Collision {
        /// Which value.
        metric: CollisionMetric,
        /// Seconds ahead.
        at: f64,
    },
    /// A cell of Table 1 (over all times).
    Table1(Table1Metric),
    /// A value of the SDE composition at t = 0.
    Composition(CompositionMetric),
    /// Table 2: the mean SDE at t = 0 of the known pairs in a bucket.
    MsdeBucket(Bucket),
    /// A Fig. 3 correlation.
    Fig3(Fig3Metric),
}

impl Reading {
    /// The metric it reads.
    pub fn metric(&self) -> Metric {
        match *self {
            Reading::Ap { ap, .. } | Reading::ClassAp { ap, .. } => Metric::Ap(ap),
            Reading::BucketAp { measure, .. } => Metric::Ap(Ap { measure, weighted: false }),
            Reading::Delta(_) => Metric::Ap(Ap { measure: Measure::Sde, weighted: true }),
            Reading::Beta { measure, .. } => Metric::Ap(Ap { measure, weighted: true }),
            Reading::Collision { metric, .. } => Metric::Collision(metric),
            Reading::Table1(t) => Metric::Table1(t),
            Reading::Composition(c) => Metric::Composition(c),
            Reading::MsdeBucket(_) => Metric::MsdeBucket,
            Reading::Fig3(f) => Metric::Fig3(f),
        }
    }
}

/// `sde_apd@2s`, `sde_ap in [0, 5) m`, `sde_apd at delta 0.1 m`, `iou_ap of cyclists`.
impl fmt::Display for Reading {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.metric())?;
        match self {
            Reading::Ap { at, .. } | Reading::Collision { at, .. } if *at != 0.0 => {
                write!(f, "@{at}s")
            }
            Reading::BucketAp { bucket, .. } | Reading::MsdeBucket(bucket) => {
                let [lo, hi] = bucket.value();
                write!(f, " in [{lo}, {hi}) m")
            }
            Reading::Delta(delta) => write!(f, " at delta {} m", delta.value()),
            Reading::Beta { beta, .. } => write!(f, " at beta {}", beta.value()),
            Reading::ClassAp { class, .. } => write!(f, " of {}s", class.name()),
            _ => Ok(()),
        }
    }
}

/// Where a value must lie, tolerance included: at least, at most, or between.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bounds {
    /// `>= lo`.
    AtLeast(f64),
    /// `<= hi`.
    AtMost(f64),
    /// In `[lo, hi]`.
    Within(f64, f64),
}

impl Bounds {
    /// Whether `value` lies within (NaN does not).
    pub fn contains(&self, value: f64) -> bool {
        match *self {
            Bounds::AtLeast(lo) => value >= lo,
            Bounds::AtMost(hi) => value <= hi,
            Bounds::Within(lo, hi) => lo <= value && value <= hi,
        }
    }
}

/// `>= 0.85`, `<= 0.2`, `in [0.1, 0.2]`.
impl fmt::Display for Bounds {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Bounds::AtLeast(lo) => write!(f, ">= {lo}"),
            Bounds::AtMost(hi) => write!(f, "<= {hi}"),
            Bounds::Within(lo, hi) => write!(f, "in [{lo}, {hi}]"),
        }
    }
}
