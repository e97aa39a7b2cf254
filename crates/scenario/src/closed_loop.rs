//! Closed loop: the ego's planner, which drives on what it perceives, and road users that react
//! to the ego.

use schemars::JsonSchema;
use serde::Deserialize;

/// Whether the ego follows its scripted drive (`open-loop`) or its planner (`closed-loop`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// The ego follows `ego.drive` whatever it perceives (the paper's setting).
    #[default]
    OpenLoop,
    /// The ego's speed along its route comes from its planner, which sees only the perceived
    /// shapes.
    ClosedLoop,
}

/// Car following by the intelligent driver model (Treiber, Hennecke and Helbing, 2000):
/// `a = a_max (1 - (v / v0)^4 - (s* / gap)^2)`, `s* = min_gap + v T + v dv / (2 sqrt(a_max b))`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Idm {
    /// Desired time gap `T`, seconds (default 1.5).
    #[serde(default = "default_time_gap")]
    pub time_gap: f64,
    /// Gap kept at standstill, metres (default 2).
    #[serde(default = "default_min_gap")]
    pub min_gap: f64,
    /// Largest acceleration `a_max`, m/s^2 (default 1.5).
    #[serde(default = "default_max_accel")]
    pub max_accel: f64,
    /// Comfortable braking `b`, m/s^2 (default 2).
    #[serde(default = "default_comfort_decel")]
    pub comfort_decel: f64,
}

impl Default for Idm {
    fn default() -> Idm {
        Idm {
            time_gap: default_time_gap(),
            min_gap: default_min_gap(),
            max_accel: default_max_accel(),
            comfort_decel: default_comfort_decel(),
        }
    }
}

/// The ego's planner (closed loop only). It sees the perceived shapes at the perception rate,
/// `latency` seconds late, follows its route at `ego.drive.speed` at most, and brakes for
/// whatever it perceives in its swept path: the band of the ego's width plus `path_margin`
/// on each side along its route.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Planner {
    /// Car following on the nearest perceived shape in the swept path.
    #[serde(default)]
    pub idm: Idm,
    /// From perception to action, seconds (default 0.1).
    #[serde(default = "default_latency")]
    pub latency: f64,
    /// Added to half the ego's width on each side of its path, metres (default 0.2).
    #[serde(default = "default_path_margin")]
    pub path_margin: f64,
    /// The farthest it nudges from its lane's centre around a shape beside its path, metres
    /// (default: as far as the lane leaves room; 0 keeps the centre and only brakes).
    pub max_nudge: Option<f64>,
    /// How far ahead along the route shapes are considered, metres (default 60).
    #[serde(default = "default_lookahead")]
    pub lookahead: f64,
    /// Emergency braking when the time to collision with a shape in the path falls below
    /// this, seconds (default 1.5).
    #[serde(default = "default_emergency_ttc")]
    pub emergency_ttc: f64,
    /// Emergency braking's deceleration, m/s^2 (default 8).
    #[serde(default = "default_emergency_decel")]
    pub emergency_decel: f64,
    /// Emergency braking's jerk, m/s^3 (default 30).
    #[serde(default = "default_emergency_jerk")]
    pub emergency_jerk: f64,
    /// A deceleration beyond this is a hard-braking event in the outcomes, m/s^2 (default 4).
    #[serde(default = "default_hard_braking")]
    pub hard_braking: f64,
}

impl Default for Planner {
    fn default() -> Planner {
        Planner {
            idm: Idm::default(),
            latency: default_latency(),
            path_margin: default_path_margin(),
            max_nudge: None,
            lookahead: default_lookahead(),
            emergency_ttc: default_emergency_ttc(),
            emergency_decel: default_emergency_decel(),
            emergency_jerk: default_emergency_jerk(),
            hard_braking: default_hard_braking(),
        }
    }
}

/// The ego's multi-object tracker (closed loop only): between perception and the planner, as
/// in an AV stack. Each shape's centroid is one measurement of a constant-velocity Kalman
/// filter (white-noise acceleration), associated with the tracks by gated Mahalanobis
/// distance, greedily, nearest pair first; a track is shown to the planner once confirmed,
/// coasts through short misses and is deleted after `coast`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Tracker {
    /// `kalman` (the default), or `none`: each shape goes to the planner as it is, its speed
    /// from the same road user's shape one frame earlier (the simulator's own association, 0
    /// for a shape seen first or a false positive): no tracker, the reference before one.
    #[serde(default)]
    pub kind: TrackerKind,
    /// The standard deviation of the acceleration the constant-velocity model allows, m/s^2
    /// (default 2: urban traffic's accelerations and braking, within comfort).
    #[serde(default = "default_acceleration_sd")]
    pub acceleration_sd: f64,
    /// The standard deviation of a shape centroid's measured position, metres (default 0.5:
    /// a visible contour's centroid moves as the visible part of the body changes).
    #[serde(default = "default_position_sd")]
    pub position_sd: f64,
    /// A shape is associated with a track only within this squared Mahalanobis distance of
    /// the track's predicted position (default 9.21, 99% of a 2-d Gaussian's mass).
    #[serde(default = "default_gate")]
    pub gate: f64,
    /// How long a new track must have had a shape in every frame before it is confirmed and
    /// shown to the planner, seconds (default 0.2: three frames at 10 Hz, SORT's and AB3DMOT's
    /// `min_hits`; at least two frames whatever the rate, unless 0); a track missed before
    /// then is deleted, so a one-frame false positive never reaches the planner. In time, not
    /// frames, so that the delay a new object waits does not grow as perception slows (three
    /// frames at the paper study's 2 Hz would be a second).
    #[serde(default = "default_confirm")]
    pub confirm: f64,
    /// How long a confirmed track without shapes is predicted on and shown, seconds (default
    /// 0.5); then it is deleted.
    #[serde(default = "default_coast")]
    pub coast: f64,
    /// The newest shape's weight in the track's smoothed shape, in (0, 1] (default 0.5; 1
    /// shows the newest shape as it is).
    #[serde(default = "default_shape_weight")]
    pub shape_weight: f64,
    /// How each confirmed track is extrapolated for the planner.
    #[serde(default)]
    pub prediction: Prediction,
}

impl Default for Tracker {
    fn default() -> Tracker {
        Tracker {
            kind: TrackerKind::default(),
            acceleration_sd: default_acceleration_sd(),
            position_sd: default_position_sd(),
            gate: default_gate(),
            confirm: default_confirm(),
            coast: default_coast(),
            shape_weight: default_shape_weight(),
            prediction: Prediction::default(),
        }
    }
}

/// Whether a tracker runs between perception and the planner.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum TrackerKind {
    /// A constant-velocity Kalman filter per track.
    #[default]
    Kalman,
    /// No tracker: shapes as perceived, speeds from the simulator's association.
    None,
}

/// How each confirmed track is extrapolated over the planner's horizon: the planner brakes
/// for a track whose predicted shape enters its swept path where the ego, at its present
/// speed, would be by then.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Prediction {
    /// How far ahead, seconds (default 3; 0 plans on the shapes where they are).
    #[serde(default = "default_prediction_horizon")]
    pub horizon: f64,
    /// Between predicted shapes, seconds (default 0.5).
    #[serde(default = "default_prediction_step")]
    pub step: f64,
    /// `lane` (the default): a track on a lane whose direction it moves in (within 45
    /// degrees) keeps its speed along that lane and its offset from the lane's centre;
    /// others, and all with `constant-velocity`, keep their velocity.
    #[serde(default)]
    pub model: PredictionModel,
}

impl Default for Prediction {
    fn default() -> Prediction {
        Prediction {
            horizon: default_prediction_horizon(),
            step: default_prediction_step(),
            model: PredictionModel::default(),
        }
    }
}

/// How a track moves in prediction.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum PredictionModel {
    /// Along its lane at its speed, where it moves along one; else constant velocity.
    #[default]
    Lane,
    /// Constant velocity.
    ConstantVelocity,
}

/// Where the ego is to get (closed loop): a CommonRoad planning problem's goal states, any
/// one of which, reached, is success.
#[derive(Clone, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Goal {
    /// Every given part must hold at once, at a step of the run.
    pub states: Vec<GoalState>,
}

/// One goal state: each part optional, all the given ones at once.
#[derive(Clone, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GoalState {
    /// The time interval, seconds from the run's start.
    pub time: Option<[f64; 2]>,
    /// The ego's centre on any of these lanes (within half the lane's width of its centre).
    #[serde(default)]
    pub lanes: Vec<String>,
    /// The ego's centre inside any of these rectangles.
    #[serde(default)]
    pub rectangles: Vec<GoalRectangle>,
    /// The speed interval, m/s.
    pub speed: Option<[f64; 2]>,
    /// The heading interval, radians.
    pub heading: Option<[f64; 2]>,
}

/// An oriented rectangle of a goal.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GoalRectangle {
    /// Its centre's x, metres.
    pub x: f64,
    /// Its centre's y, metres.
    pub y: f64,
    /// Along its heading, metres.
    pub length: f64,
    /// Across it, metres.
    pub width: f64,
    /// Radians (default 0).
    #[serde(default)]
    pub heading: f64,
}

/// How the other road users drive in closed loop.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Traffic {
    /// `scripted` (the default: every road user keeps its script or recording, but those
    /// marked `follows_ego`) or `reactive`.
    #[serde(default)]
    pub kind: TrafficKind,
    /// How a reactive road user drives behind what is ahead of it (default: `follows_ego`'s
    /// car following, a time gap of 1 s, braking up to 3 m/s^2 comfortably and 6 m/s^2 at
    /// most, but replanning every 0.1 s on what it saw 0.1 s before, as nuPlan's IDM agents
    /// replan at every step of its 0.1 s simulation: a driver model, not a late human).
    #[serde(default = "default_driver")]
    pub driver: FollowsEgo,
}

impl Default for Traffic {
    fn default() -> Traffic {
        Traffic { kind: TrafficKind::default(), driver: default_driver() }
    }
}

fn default_driver() -> FollowsEgo {
    FollowsEgo { reaction: 0.1, ..FollowsEgo::default() }
}

/// Whether the other road users react (closed loop only).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum TrafficKind {
    /// Scripts and recordings as written.
    #[default]
    Scripted,
    /// Every moving road user but the ego (and those marked `follows_ego`, which follow it
    /// their own way) keeps to its script's path and never gets ahead of its script, but
    /// falls behind it where the road user ahead of it on that path (the ego or any other)
    /// makes the intelligent driver model brake harder than the script does, as nuPlan's IDM
    /// agents and Waymax's IDM route agents do; it drives up to its script's top speed until
    /// it is back on its script.
    Reactive,
}

/// A road user that follows the ego by the intelligent driver model (closed loop only): its
/// drive's speed is its desired speed, and every `reaction` seconds it replans on the ego's
/// true position and speed, so that a hard-braking ego can be hit from behind.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FollowsEgo {
    /// Its car following (default: a time gap of 1 s, braking up to 3 m/s^2 comfortably).
    #[serde(default = "follower_idm")]
    pub idm: Idm,
    /// How often it replans, and how late it sees the ego, seconds (default 0.8).
    #[serde(default = "default_reaction")]
    pub reaction: f64,
    /// Its hardest braking, m/s^2 (default 6).
    #[serde(default = "default_follower_max_decel")]
    pub max_decel: f64,
}

impl Default for FollowsEgo {
    fn default() -> FollowsEgo {
        FollowsEgo {
            idm: follower_idm(),
            reaction: default_reaction(),
            max_decel: default_follower_max_decel(),
        }
    }
}

fn follower_idm() -> Idm {
    Idm { time_gap: 1.0, min_gap: 2.0, max_accel: 1.5, comfort_decel: 3.0 }
}
fn default_reaction() -> f64 {
    0.8
}
fn default_follower_max_decel() -> f64 {
    6.0
}
fn default_acceleration_sd() -> f64 {
    2.0
}
fn default_position_sd() -> f64 {
    0.5
}
fn default_gate() -> f64 {
    9.21
}
fn default_confirm() -> f64 {
    0.2
}
fn default_coast() -> f64 {
    0.5
}
fn default_shape_weight() -> f64 {
    0.5
}
fn default_prediction_horizon() -> f64 {
    3.0
}
fn default_prediction_step() -> f64 {
    0.5
}
fn default_time_gap() -> f64 {
    1.5
}
fn default_min_gap() -> f64 {
    2.0
}
fn default_max_accel() -> f64 {
    1.5
}
fn default_comfort_decel() -> f64 {
    2.0
}
fn default_latency() -> f64 {
    0.1
}
fn default_path_margin() -> f64 {
    0.2
}
fn default_lookahead() -> f64 {
    60.0
}
fn default_emergency_ttc() -> f64 {
    1.5
}
fn default_emergency_decel() -> f64 {
    8.0
}
fn default_emergency_jerk() -> f64 {
    30.0
}
fn default_hard_braking() -> f64 {
    4.0
}
