//! The perception model: which detector, which shape representation, and the detector
//! presets' parameters (files under `scenarios/detectors/`, not code).

use schemars::JsonSchema;
use serde::Deserialize;

/// The detector model of a scenario.
#[derive(Clone, Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Perception {
    /// The model (default `ground-truth`).
    #[serde(default)]
    pub model: PerceptionModel,
}

/// Detector models.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum PerceptionModel {
    /// Reports each ground-truth object's true box, with score 1 (no misses, no false
    /// positives).
    #[default]
    GroundTruth,
    /// A simulated detector: `model.detector = { preset = "pvrcnn-like", shape = "box" }`.
    Detector(Detector),
}

/// A simulated detector: its preset and the shape it reports.
#[derive(Clone, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Detector {
    /// A preset name (`pvrcnn-like`: the file `detectors/pvrcnn-like.toml` beside the scenario
    /// file) or a path ending in `.toml` (relative to the scenario file).
    pub preset: String,
    /// The shape representation reported (default `box`).
    #[serde(default)]
    pub shape: ShapeKind,
    /// CVC: how far outside the detection box lidar points still count, metres (default 0).
    #[serde(default)]
    pub cvc_padding: f64,
}

/// The shape representations of the paper's Sec. 4.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum ShapeKind {
    /// The detection box alone.
    #[default]
    Box,
    /// The convex visible contour: the hull of this frame's lidar points inside the box
    /// (Sec. 4.2); the box where there are fewer than 3 non-collinear points.
    Cvc,
    /// A StarPoly shape: the true outline's radii with the preset's noise (Sec. 4.3).
    Starpoly,
    /// A star polygon fitted to this frame's visible points by minimising the StarPoly losses.
    StarpolyFit,
}

/// A detector preset: how its boxes and shapes err.
///
/// Errors scale with range and sparsity: a standard deviation `sd` below applies at range 0
/// with plenty of points and becomes `sd * (1 + range_growth * range) * max(1,
/// sqrt(points_full / points))`.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DetectorParams {
    /// What detector this imitates.
    pub description: Option<String>,
    /// Growth of every error with range, per metre (default 0).
    #[serde(default)]
    pub range_growth: f64,
    /// Lidar points at and above which an object counts as fully seen (default 1).
    #[serde(default = "one")]
    pub points_full: f64,
    /// Box centre, heading and size errors.
    #[serde(default, rename = "box")]
    pub bbox: BoxNoise,
    /// Misses.
    #[serde(default)]
    pub miss: Miss,
    /// False positives.
    #[serde(default)]
    pub false_positives: FalsePositives,
    /// Scores.
    #[serde(default)]
    pub score: Score,
    /// StarPoly radius errors.
    #[serde(default)]
    pub starpoly: StarNoise,
}

/// Errors of a box (all default 0: the annotated box).
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BoxNoise {
    /// Centre error along the line of sight, standard deviation, metres.
    #[serde(default)]
    pub range_sd: f64,
    /// Centre error across the line of sight, standard deviation, metres.
    #[serde(default)]
    pub bearing_sd: f64,
    /// Heading error, standard deviation, radians.
    #[serde(default)]
    pub heading_sd: f64,
    /// Mean excess length, metres (real detectors' boxes are mostly too large).
    #[serde(default)]
    pub length_bias: f64,
    /// Mean excess width, metres.
    #[serde(default)]
    pub width_bias: f64,
    /// Length error, standard deviation, metres.
    #[serde(default)]
    pub length_sd: f64,
    /// Width error, standard deviation, metres.
    #[serde(default)]
    pub width_sd: f64,
}

/// When an object is missed (all default 0).
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Miss {
    /// Probability at range 0, fully seen.
    #[serde(default)]
    pub base: f64,
    /// Added per metre of range.
    #[serde(default)]
    pub per_m: f64,
    /// Added in full for an object with a single point, scaled by the missing share of
    /// `points_full`.
    #[serde(default)]
    pub occluded: f64,
}

/// Detections of nothing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FalsePositives {
    /// Mean number per frame (Poisson), placed uniformly within the lidar's range.
    #[serde(default)]
    pub per_frame: f64,
}

/// How confident a detection is: `base - error_weight * error + noise`, clamped to [0.01, 1],
/// where `error` is the centre error in metres plus the heading error in radians; false
/// positives score uniformly in [0.05, `false_positive_max`].
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Score {
    /// Default 0.95.
    #[serde(default = "default_score_base")]
    pub base: f64,
    /// Default 1.
    #[serde(default = "one")]
    pub error_weight: f64,
    /// Standard deviation of the score noise (default 0.03).
    #[serde(default = "default_score_noise")]
    pub noise_sd: f64,
    /// Default 0.5.
    #[serde(default = "default_false_positive_max")]
    pub false_positive_max: f64,
}

impl Default for Score {
    fn default() -> Self {
        Score {
            base: default_score_base(),
            error_weight: one(),
            noise_sd: default_score_noise(),
            false_positive_max: default_false_positive_max(),
        }
    }
}

/// Errors of StarPoly radii (paper Sec. 4.3): small and smooth where the sensor sees the
/// outline, larger where it does not.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StarNoise {
    /// Radius error on the visible side, standard deviation, metres (default 0).
    #[serde(default)]
    pub visible_sd: f64,
    /// Radius error on the occluded side, standard deviation, metres (default 0).
    #[serde(default)]
    pub occluded_sd: f64,
    /// Correlation length of the errors along the outline, in directions (default 16 of 256).
    #[serde(default = "default_correlation")]
    pub correlation: f64,
    /// Mean outward offset of every radius, metres (default 0): a StarPoly network learns to
    /// cover the aggregated points, which lie outside the true outline by the lidar's noise.
    /// Negative: a shape inside the outline, as an under-segmenting network makes (radii stay
    /// at least 2 cm).
    #[serde(default)]
    pub bias: f64,
}

impl Default for StarNoise {
    fn default() -> Self {
        StarNoise {
            visible_sd: 0.0,
            occluded_sd: 0.0,
            correlation: default_correlation(),
            bias: 0.0,
        }
    }
}

fn one() -> f64 {
    1.0
}
fn default_score_base() -> f64 {
    0.95
}
fn default_score_noise() -> f64 {
    0.03
}
fn default_false_positive_max() -> f64 {
    0.5
}
fn default_correlation() -> f64 {
    16.0
}
