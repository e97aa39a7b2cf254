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

fn follower_idm() -> Idm {
    Idm { time_gap: 1.0, min_gap: 2.0, max_accel: 1.5, comfort_decel: 3.0 }
}
fn default_reaction() -> f64 {
    0.8
}
fn default_follower_max_decel() -> f64 {
    6.0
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
