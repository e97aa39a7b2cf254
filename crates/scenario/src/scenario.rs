//! The scenario file's top level: timing, sensing, episodes and sweeps.

use crate::actor::{Ego, Object};
use crate::perception::{DetectorParams, Perception};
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
    /// The seed of every random draw (sweeps, vehicle sizes, lidar noise); default 0.
    #[serde(default)]
    pub seed: u64,
    /// How many episodes a run has (default 1).
    #[serde(default = "default_episodes")]
    pub episodes: u64,
    /// Open loop (the ego follows its drive) or closed loop (its planner drives on what it
    /// perceives); default open loop.
    #[serde(default)]
    pub mode: crate::closed_loop::Mode,
    /// How the other road users drive in closed loop: as scripted (the default) or reacting
    /// to what is ahead of them.
    #[serde(default)]
    pub traffic: crate::closed_loop::Traffic,
    /// With perfect perception, the ego's planner neither collides nor brakes for nothing here
    /// (scripted traffic that would hit even a perfect driver is not marked); default false.
    #[serde(default)]
    pub closed_loop_safe: bool,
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
    /// Expectations on metric behaviour that `egolab check` holds the scenario to. Skipped
    /// here and read apart by [`crate::ScenarioFile`] with the plain TOML reader: they are
    /// bounds, not parameters, so a sweep in them would be a mistake the plain reader rejects.
    #[serde(default)]
    #[schemars(with = "Vec<crate::expect::ExpectationFields>")]
    pub expect: Vec<serde::de::IgnoredAny>,
    /// The distributions each episode's road, ego and objects are drawn from, instead of
    /// `road`, `ego` and `objects`. Read apart by [`crate::ScenarioFile`] (its scene is drawn
    /// before the rest is read), so skipped here.
    #[serde(default)]
    #[schemars(with = "Option<crate::Generate>")]
    pub generate: Option<serde::de::IgnoredAny>,
    /// The detector preset's parameters, read from its file (`perception.model.detector`).
    #[serde(skip)]
    #[schemars(skip)]
    pub detector_params: Option<DetectorParams>,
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

/// The sensor mounted on the ego: a 2-D scanning lidar whose rays rapier casts.
#[derive(Clone, Copy, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Lidar {
    /// Range, metres (default 80).
    #[serde(default = "default_range")]
    pub range: f64,
    /// Angle between neighbouring rays, radians (default 0.2 degrees: 1800 rays a turn).
    #[serde(default = "default_resolution")]
    pub resolution: f64,
    /// Scans per second (default 10); a scan every whole number of steps.
    #[serde(default = "default_lidar_rate")]
    pub rate: f64,
    /// Standard deviation of the range noise, metres (default 0.02), added along each ray.
    #[serde(default = "default_range_noise")]
    pub range_noise: f64,
    /// Added to `range_noise` per metre of range, metres per metre (default 0): weaker
    /// echoes from far away time less precisely.
    #[serde(default)]
    pub range_noise_per_m: f64,
    /// Probability that a ray returns nothing, in [0, 1) (default 0).
    #[serde(default)]
    pub dropout: f64,
    /// Added to `dropout` per metre of range, capped at 0.95 (default 0): weaker returns far
    /// away, so far objects get sparse.
    #[serde(default)]
    pub dropout_per_m: f64,
    /// Mean clutter returns per scan around each object that was hit, at 10 m or nearer,
    /// falling as (10 / range)^3 beyond (default 0): ground points left by ground removal,
    /// within 0.4 m outside the outline (Poisson); a spinning lidar's ground returns per
    /// square metre fall as 1 / r^3 (rings spread as r^2 apart and thin as r along).
    #[serde(default)]
    pub clutter: f64,
    /// Where the sensor sits in the ego's frame (x forward, y left from the body's centre;
    /// default the centre, as a roof-mounted lidar).
    #[serde(default)]
    pub mount: Mount,
    /// The lowest beam's angle below the horizontal, radians (default 0.307, 17.6 degrees, a
    /// Waymo-like roof lidar's); used only when `mount.height` is given.
    #[serde(default = "default_lowest_beam")]
    pub lowest_beam: f64,
    /// Where a return at normal incidence off a white body (reflectivity 1) fades out, metres
    /// (default: none, every return is kept). A return is kept when
    /// reflectivity * cos(incidence) >= (r / fade_range)^2: a Lambertian surface's echo
    /// weakens with its reflectivity, the angle and the square of the range, so far sides
    /// seen at a grazing angle, and dark bodies, go dark.
    #[serde(default)]
    pub fade_range: Option<f64>,
}

fn default_lowest_beam() -> f64 {
    17.6_f64.to_radians()
}

impl Default for Lidar {
    fn default() -> Self {
        Lidar {
            range: default_range(),
            resolution: default_resolution(),
            rate: default_lidar_rate(),
            range_noise: default_range_noise(),
            range_noise_per_m: 0.0,
            dropout: 0.0,
            dropout_per_m: 0.0,
            clutter: 0.0,
            mount: Mount::default(),
            lowest_beam: default_lowest_beam(),
            fade_range: None,
        }
    }
}

/// A position in the ego's frame, metres.
#[derive(Clone, Copy, Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Mount {
    /// Forward of the body's centre.
    #[serde(default)]
    pub x: f64,
    /// Left of the body's centre.
    #[serde(default)]
    pub y: f64,
    /// Height above the ground, metres (default: none, a planar sensor that sees every body
    /// at its full outline). With a height, the lowest beam (`lowest_beam`) reaches a body
    /// near by only above its shoulder: the sensor sees it narrower, without mirrors, or not
    /// at all.
    #[serde(default)]
    pub height: Option<f64>,
}

/// How ground truth is labelled.
#[derive(Clone, Copy, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GroundTruth {
    /// Added on every side of the outline's tight box, metres (default 0.05): an annotator's
    /// box is a little larger than the body, so boxes and shapes disagree at the corners.
    #[serde(default = "default_box_margin")]
    pub box_margin: f64,
    /// Added to the margin per metre of the object's distance from the ego, metres per metre
    /// (default 0): annotators box far, sparsely seen objects more loosely.
    #[serde(default)]
    pub margin_per_m: f64,
    /// Whether the box spans the side mirrors (default `include`, as the Waymo Open
    /// Dataset's labelling specification draws vehicle boxes; `exclude` as nuScenes' annotator
    /// instructions do).
    #[serde(default)]
    pub mirrors: Mirrors,
    /// Annotation error of each frame's box position, standard deviation per axis, metres
    /// (default 0). Aggregated points are brought into the object's frame with these
    /// annotated poses, as real data sets aggregate with their labels, so they smear.
    #[serde(default)]
    pub pose_jitter: f64,
    /// Annotation error of each frame's box heading, standard deviation, radians (default 0).
    #[serde(default)]
    pub heading_jitter: f64,
    /// Growth of both annotation errors per metre of distance from the ego (default 0).
    #[serde(default)]
    pub jitter_per_m: f64,
    /// Lidar hits an object needs in a frame's scan to be ground truth there (default 1, as
    /// labelled data sets keep objects with at least one point); 0 keeps every object whose
    /// centre is within the lidar's range, seen or not.
    #[serde(default = "default_min_points")]
    pub min_points: u64,
    /// The ground truth's true shape: the exact outline, or the paper's surrogate, the
    /// object's lidar points of every perception frame aggregated in its own frame.
    #[serde(default)]
    pub boundary: BoundarySource,
    /// Aggregated points are thinned to one per square cell of this side, metres
    /// (default 0.05), in the object's frame: enough to trace an outline, few enough to write.
    #[serde(default = "default_points_cell")]
    pub points_cell: f64,
}

impl Default for GroundTruth {
    fn default() -> Self {
        GroundTruth {
            box_margin: default_box_margin(),
            margin_per_m: 0.0,
            mirrors: Mirrors::default(),
            pose_jitter: 0.0,
            heading_jitter: 0.0,
            jitter_per_m: 0.0,
            min_points: default_min_points(),
            boundary: BoundarySource::default(),
            points_cell: default_points_cell(),
        }
    }
}

/// What a vehicle's ground-truth box spans at the sides, after a published labelling
/// specification.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Mirrors {
    /// The box includes the side mirrors: the Waymo Open Dataset's "3D Labeling
    /// Specifications" (docs/labeling_specifications.md of waymo-research/waymo-open-dataset:
    /// "The bounding box includes: side mirrors, but excludes small protruding parts"), the
    /// data set of the paper.
    #[default]
    Include,
    /// The box is the body's: nuScenes' annotator instructions
    /// (docs/instructions_nuscenes.md of nutonomy/nuscenes-devkit: "Do not include vehicle side
    /// view mirrors").
    Exclude,
}

/// Where a ground truth's boundary comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum BoundarySource {
    /// The object's exact outline polygon.
    #[default]
    Outline,
    /// Its aggregated lidar points (`egolab.frames/1` `points`).
    Points,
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
fn default_resolution() -> f64 {
    0.2_f64.to_radians()
}
fn default_lidar_rate() -> f64 {
    10.0
}
fn default_range_noise() -> f64 {
    0.02
}
fn default_min_points() -> u64 {
    1
}
fn default_points_cell() -> f64 {
    0.05
}
