//! The scenario file's top level: timing, sensing, episodes and sweeps.

use crate::actor::{Ego, Object};
use crate::road::Road;
use schemars::JsonSchema;
use serde::Deserialize;

/// One scenario, every sweep drawn (see [`crate::ScenarioFile::resolve`]).
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// A short name, used in frame ids (default: the file's stem).
    pub name: Option<String>,
    /// What the scenario is for.
    pub description: Option<String>,
    /// The seed of every random draw (sweeps, vehicle sizes, later sensor noise); default 0.
    #[serde(default)]
    pub seed: u64,
    /// How many episodes a run has (default 1).
    #[serde(default = "default_episodes")]
    pub episodes: u64,
    /// Steps, perception frames and evaluation times.
    #[serde(default)]
    pub timing: Timing,
    /// The lanes.
    pub road: Road,
    /// The vehicle under test.
    pub ego: Ego,
    /// The other road users.
    #[serde(default)]
    pub objects: Vec<Object>,
    /// The detector model.
    #[serde(default)]
    pub perception: Perception,
    /// The sensor.
    #[serde(default)]
    pub lidar: Lidar,
    /// How ground truth is labelled.
    #[serde(default)]
    pub ground_truth: GroundTruth,
}

/// Time in a run. Every time is a whole number of steps.
#[derive(Clone, Copy, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Timing {
    /// The simulation step, seconds (default 0.05).
    #[serde(default = "default_dt")]
    pub dt: f64,
    /// Perception frames are taken from t = 0 to `duration`, seconds (default 10); the world
    /// runs on for `eval_horizon` more so every frame has its future poses.
    #[serde(default = "default_duration")]
    pub duration: f64,
    /// Perception frames per second (default 10).
    #[serde(default = "default_perception_rate")]
    pub perception_rate: f64,
    /// The evaluation times of a frame are `k * eval_step` for k = 0, 1, ... up to
    /// `eval_horizon` (defaults 0.5 s and 10 s: the paper's 0 to 10 s).
    #[serde(default = "default_eval_step")]
    pub eval_step: f64,
    /// The last evaluation time, seconds (default 10).
    #[serde(default = "default_eval_horizon")]
    pub eval_horizon: f64,
}

impl Default for Timing {
    fn default() -> Self {
        Timing {
            dt: default_dt(),
            duration: default_duration(),
            perception_rate: default_perception_rate(),
            eval_step: default_eval_step(),
            eval_horizon: default_eval_horizon(),
        }
    }
}

/// The detector model and its parameters.
#[derive(Clone, Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Perception {
    /// The model (default `ground-truth`).
    #[serde(default)]
    pub model: PerceptionModel,
}

/// Detector models.
#[derive(Clone, Debug, Default, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum PerceptionModel {
    /// Reports each ground-truth object's true box, with score 1.
    #[default]
    GroundTruth,
}

/// The sensor mounted on the ego.
#[derive(Clone, Copy, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Lidar {
    /// Range, metres (default 80): objects whose centre is farther from the ego's are not
    /// ground truth in a frame.
    #[serde(default = "default_range")]
    pub range: f64,
}

impl Default for Lidar {
    fn default() -> Self {
        Lidar { range: default_range() }
    }
}

/// How ground truth is labelled.
#[derive(Clone, Copy, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GroundTruth {
    /// Added on every side of the outline's tight box, metres (default 0.05): an annotator's
    /// box is a little larger than the body, so boxes and shapes disagree at the corners.
    #[serde(default = "default_box_margin")]
    pub box_margin: f64,
}

impl Default for GroundTruth {
    fn default() -> Self {
        GroundTruth { box_margin: default_box_margin() }
    }
}

fn default_episodes() -> u64 {
    1
}
fn default_dt() -> f64 {
    0.05
}
fn default_duration() -> f64 {
    10.0
}
fn default_perception_rate() -> f64 {
    10.0
}
fn default_eval_step() -> f64 {
    0.5
}
fn default_eval_horizon() -> f64 {
    10.0
}
fn default_range() -> f64 {
    80.0
}
fn default_box_margin() -> f64 {
    0.05
}
