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
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum ShapeKind {
    /// The detection box alone.
    #[default]
    Box,
    /// The convex visible contour: the hull of this frame's lidar points inside the box
    /// (Sec. 4.2); the box where there are fewer than 3 non-collinear points.
    Cvc,
    /// An oracle's StarPoly (`starpoly-oracle`; `starpoly` before issue 21): the *true
    /// outline's* radii, with the preset's noise injected (Sec. 4.3's numbers fitted, not
    /// estimated: a reference, not a detector's).
    #[serde(alias = "starpoly")]
    StarpolyOracle,
    /// A star polygon fitted to this frame's visible points by minimising the StarPoly losses.
    StarpolyFit,
    /// The learned StarPoly (issue 21): the paper's PointNet, trained on simulated lidar with
    /// its own losses, reading the frame's points in the detection box padded by 30 cm (the
    /// model shipped in `crates/starnet/model/`).
    StarpolyLearned,
}

impl std::fmt::Display for ShapeKind {
    /// The name scenario files and `--shapes` use.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ShapeKind::Box => "box",
            ShapeKind::Cvc => "cvc",
            ShapeKind::StarpolyOracle => "starpoly-oracle",
            ShapeKind::StarpolyFit => "starpoly-fit",
            ShapeKind::StarpolyLearned => "starpoly-learned",
        })
    }
}

impl std::str::FromStr for ShapeKind {
    type Err = String;

    /// The names scenario files use (`starpoly` for the oracle's, as before issue 21).
    fn from_str(text: &str) -> Result<ShapeKind, String> {
        const ALL: [ShapeKind; 5] = [
            ShapeKind::Box,
            ShapeKind::Cvc,
            ShapeKind::StarpolyOracle,
            ShapeKind::StarpolyFit,
            ShapeKind::StarpolyLearned,
        ];
        let name = match text.trim() {
            "starpoly" => "starpoly-oracle",
            name => name,
        };
        match ALL.iter().find(|s| s.to_string() == name) {
            Some(&shape) => Ok(shape),
            None => Err(format!(
                "{name:?} is not a shape: use box, cvc, starpoly-oracle, starpoly-fit or starpoly-learned"
            )),
        }
    }
}

/// A detector preset: how its boxes and shapes err.
///
/// Errors scale with range and sparsity: a standard deviation `sd` below applies at range 0
/// with plenty of points and becomes `sd * (1 + range_growth * range) * max(1,
/// sqrt(points_full / points))`, times `scale`.
#[derive(Clone, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DetectorParams {
    /// What detector this imitates.
    pub description: Option<String>,
    /// Multiplies every error rate (default 1): each standard deviation of boxes and
    /// StarPoly radii (not the biases), the miss probability and the false-positive rates
    /// (clutter, split, ghost). The one knob by which presets that share an error model
    /// differ, set from each detector's published accuracy (`egolab calibrate
    /// --fit-scales`): a better detector errs less in every way, not only in its boxes.
    #[serde(default = "one")]
    pub scale: f64,
    /// Growth of every error with range, per metre (default 0).
    #[serde(default)]
    pub range_growth: f64,
    /// Lidar points at and above which an object counts as fully seen (default 1).
    #[serde(default = "one")]
    pub points_full: f64,
    /// Box centre, heading and size errors.
    #[serde(default, rename = "box")]
    pub bbox: BoxNoise,
    /// How much of the box errors persists from frame to frame for one object.
    #[serde(default)]
    pub track: TrackNoise,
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

/// The defaults of a preset file that sets nothing: the annotated box, never missed.
impl Default for DetectorParams {
    fn default() -> Self {
        DetectorParams {
            description: None,
            scale: one(),
            range_growth: 0.0,
            points_full: one(),
            bbox: BoxNoise::default(),
            track: TrackNoise::default(),
            miss: Miss::default(),
            false_positives: FalsePositives::default(),
            score: Score::default(),
            starpoly: StarNoise::default(),
        }
    }
}

/// Errors of a box (all default 0: the annotated box).
///
/// # Sources
/// - Centre error of lidar detectors is larger along the line of sight than across it (depth
///   is what a partial view leaves open), and the cross-range part is angular: a bearing error
///   moves the centre by `range x angle` (Hung et al. 2022, "LET-3D-AP", Sec. 3: localisation
///   error is mostly longitudinal and grows with range).
/// - Heading errors are mostly small with a heavy tail and flips by pi (the Waymo metrics'
///   APH weights heading errors in [0, pi] because flips occur; Sun et al. 2020, "Scalability
///   in Perception for Autonomous Driving: Waymo Open Dataset", Sec. 5).
/// - A near-square object's heading is confused by a quarter turn: its box alone does not
///   say which side is its front.
/// - Boxes of objects seen from one side only come out too small on the hidden side
///   (truncation), the opposite sign of the common oversizing.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BoxNoise {
    /// Centre error along the line of sight, standard deviation, metres.
    #[serde(default)]
    pub range_sd: f64,
    /// Centre error across the line of sight that does not depend on range, standard
    /// deviation, metres (this field was `bearing_sd` before the angular part existed).
    #[serde(default)]
    pub across_sd: f64,
    /// Bearing error, standard deviation, radians: the centre moves across the line of sight
    /// by `range x` this (added in quadrature to `across_sd`).
    #[serde(default)]
    pub angular_sd: f64,
    /// Heading error, standard deviation, radians.
    #[serde(default)]
    pub heading_sd: f64,
    /// Probability that the heading error comes from the tail instead (default 0).
    #[serde(default)]
    pub heading_tail: f64,
    /// Standard deviation of the tail's heading errors, radians (default 0).
    #[serde(default)]
    pub heading_tail_sd: f64,
    /// Probability that the heading is reported reversed, off by pi (default 0). The box's
    /// region does not change; its heading, and a StarPoly shape's front, do.
    #[serde(default)]
    pub flip: f64,
    /// Probability that a near-square object's heading is off by a quarter turn, its length
    /// and width staying along the reported heading (default 0).
    #[serde(default)]
    pub quarter_turn: f64,
    /// Objects whose length is at most this times their width count as near-square
    /// (default 1.25).
    #[serde(default = "default_square_aspect")]
    pub square_aspect: f64,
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
    /// Truncation: an object with `seen` of `points_full` returns loses up to `truncation x
    /// (1 - seen)` of its length and of its width (each a uniform share of that), on the side
    /// away from the sensor (default 0). CVC and StarPoly shapes come from the truncated box
    /// and shrink with it: one bad segmentation, three representations.
    #[serde(default)]
    pub truncation: f64,
}

impl Default for BoxNoise {
    fn default() -> Self {
        BoxNoise {
            range_sd: 0.0,
            across_sd: 0.0,
            angular_sd: 0.0,
            heading_sd: 0.0,
            heading_tail: 0.0,
            heading_tail_sd: 0.0,
            flip: 0.0,
            quarter_turn: 0.0,
            square_aspect: default_square_aspect(),
            length_bias: 0.0,
            width_bias: 0.0,
            length_sd: 0.0,
            width_sd: 0.0,
            truncation: 0.0,
        }
    }
}

/// Errors that persist: a network is wrong about the same car in the same way for many
/// frames (its input changes little from one frame to the next), so part of each box error
/// is an Ornstein-Uhlenbeck process per object instead of a fresh draw per frame.
///
/// Each unit-variance error draw is `sqrt(share) x(t) + sqrt(1 - share) w`, with `w` fresh
/// per frame and `x` the object's process of correlation time `tau`: the lag-1
/// autocorrelation of an object's errors at frame spacing `dt` is `share x exp(-dt / tau)`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TrackNoise {
    /// Share of each error's variance that persists, in [0, 1] (default 0: every frame
    /// afresh).
    #[serde(default)]
    pub share: f64,
    /// Correlation time of the persistent part, seconds (default 2).
    #[serde(default = "default_track_tau")]
    pub tau: f64,
}

impl Default for TrackNoise {
    fn default() -> Self {
        TrackNoise { share: 0.0, tau: default_track_tau() }
    }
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
    /// Returns at which sparsity alone misses half the objects (default 0: off). Adds
    /// `1 / (1 + (points / points_half)^2)`: detection rates rise with the points on an
    /// object as a logistic in their logarithm (Waymo's LEVEL_2 difficulty is defined by 5
    /// points or fewer for this reason).
    #[serde(default)]
    pub points_half: f64,
}

/// Detections of nothing, where real ones occur.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FalsePositives {
    /// Mean number per frame (Poisson) of clutter boxes, placed uniformly within the lidar's
    /// range.
    #[serde(default)]
    pub per_frame: f64,
    /// Probability that a detected vehicle longer than `split_length` also yields a second
    /// box over its rear part (a long vehicle split in two, default 0).
    #[serde(default)]
    pub split: f64,
    /// Vehicles at least this long may be split, metres (default 8).
    #[serde(default = "default_split_length")]
    pub split_length: f64,
    /// Probability that a detected object has a ghost beside it: a box of its size, one
    /// width and a gap to its side, as dense rows of parked cars produce (default 0).
    #[serde(default)]
    pub ghost: f64,
}

impl Default for FalsePositives {
    fn default() -> Self {
        FalsePositives {
            per_frame: 0.0,
            split: 0.0,
            split_length: default_split_length(),
            ghost: 0.0,
        }
    }
}

/// How confident a detection is: `base - error_weight * error + noise`, clamped to [0.01, 1],
/// where `error` is the centre error in metres plus the heading error in radians; false
/// positives (clutter, split and ghost boxes) score uniformly in [0.05, `false_positive_max`].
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
fn default_square_aspect() -> f64 {
    1.25
}
fn default_track_tau() -> f64 {
    2.0
}
fn default_split_length() -> f64 {
    8.0
}
