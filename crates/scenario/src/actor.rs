//! Road users: the ego and the other objects, their vehicles and how they move.

use schemars::JsonSchema;
use serde::Deserialize;

/// The vehicle under test, read: its body, how it moves (exactly one of `drive` and
/// `trajectory`: a file with both or neither is refused as it is read), its planner.
#[derive(Clone, Debug, Deserialize)]
#[serde(try_from = "EgoFields")]
pub struct Ego {
    /// Its body.
    pub vehicle: Vehicle,
    /// Its drive or its replayed trajectory.
    pub motion: EgoMotion,
    /// Its planner, in closed loop.
    pub planner: crate::closed_loop::Planner,
    /// Its tracker, between perception and the planner, in closed loop.
    pub tracker: crate::closed_loop::Tracker,
    /// Where it is to get, in closed loop (a CommonRoad planning problem's goal).
    pub goal: Option<crate::closed_loop::Goal>,
}

/// How the ego moves.
#[derive(Clone, Debug)]
pub enum EgoMotion {
    /// Along its route, by its speed plan (in closed loop: its route, start and top speed).
    Drive(Drive),
    /// Replaying recorded poses (open loop only).
    Trajectory(Trajectory),
}

impl Ego {
    /// Its route and speed plan, unless it replays a trajectory.
    pub fn drive(&self) -> Option<&Drive> {
        match &self.motion {
            EgoMotion::Drive(drive) => Some(drive),
            EgoMotion::Trajectory(_) => None,
        }
    }

    /// The trajectory it replays, unless it drives.
    pub fn trajectory(&self) -> Option<&Trajectory> {
        match &self.motion {
            EgoMotion::Drive(_) => None,
            EgoMotion::Trajectory(trajectory) => Some(trajectory),
        }
    }
}

/// The vehicle under test.
// The `[ego]` table as written, before its motion is one of the two; its doc comments are the
// schema's (`Ego`'s schema is this one's).
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
struct EgoFields {
    /// Its body.
    vehicle: Vehicle,
    /// Its route and speed plan (in closed loop: its route, start and top speed). Either this
    /// or `trajectory`.
    drive: Option<Drive>,
    /// Recorded poses of its box centre that it replays, as the paper scores detectors along
    /// the real driving trajectory (open loop only; a recorded vehicle of a CommonRoad file,
    /// say). It must be in the world from t = 0 to `timing.duration`; after its last sample
    /// it is gone, so the evaluation times of late frames stop there. Either this or `drive`.
    trajectory: Option<Trajectory>,
    /// Its planner, in closed loop.
    #[serde(default)]
    planner: crate::closed_loop::Planner,
    /// Its tracker, between perception and the planner, in closed loop.
    #[serde(default)]
    tracker: crate::closed_loop::Tracker,
    /// Where it is to get, in closed loop (a CommonRoad planning problem's goal): the
    /// outcomes say whether it got there.
    goal: Option<crate::closed_loop::Goal>,
}

impl TryFrom<EgoFields> for Ego {
    type Error = &'static str;

    fn try_from(fields: EgoFields) -> Result<Ego, Self::Error> {
        let motion = match (fields.drive, fields.trajectory) {
            (Some(drive), None) => EgoMotion::Drive(drive),
            (None, Some(trajectory)) => EgoMotion::Trajectory(trajectory),
            (Some(_), Some(_)) => return Err("the ego has a `drive` or a `trajectory`, not both"),
            (None, None) => {
                return Err("the ego needs a `drive` (a route and speed plan) or a `trajectory` \
                            (poses to replay)");
            }
        };
        Ok(Ego {
            vehicle: fields.vehicle,
            motion,
            planner: fields.planner,
            tracker: fields.tracker,
            goal: fields.goal,
        })
    }
}

impl JsonSchema for Ego {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "Ego".into()
    }

    fn json_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
        EgoFields::json_schema(generator)
    }
}

/// Another road user.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Object {
    /// A name unique among the objects; the frames' ground-truth id.
    pub id: String,
    /// Its body.
    pub vehicle: Vehicle,
    /// How it moves.
    pub behaviour: Behaviour,
    /// In closed loop, it follows the ego by the intelligent driver model (a lane-based
    /// behaviour on the ego's route, behind the ego).
    pub follows_ego: Option<crate::closed_loop::FollowsEgo>,
}

/// A body: a type from the outline library, sized from the type's real-world distribution
/// unless `length` and `width` are given.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Vehicle {
    /// The outline type.
    #[serde(rename = "type")]
    pub kind: VehicleKind,
    /// Overall length, metres (mirrors excluded); drawn per episode when absent.
    pub length: Option<f64>,
    /// Overall width, metres (mirrors excluded); drawn per episode when absent.
    pub width: Option<f64>,
    /// Front corner radius, metres; the type's default when absent.
    pub front_rounding: Option<f64>,
    /// Rear corner radius, metres; the type's default when absent.
    pub rear_rounding: Option<f64>,
    /// How much narrower the front is than the body, as a fraction of the width (0 to 0.5).
    pub taper: Option<f64>,
    /// Whether the outline has side mirrors; the type's default when absent.
    pub mirrors: Option<bool>,
    /// The surface's reflectivity in (0, 1] (what a lidar's echo strength scales with: black
    /// paint about 0.1, white about 1); drawn uniformly from [0.1, 1] per episode when absent.
    pub reflectivity: Option<f64>,
}

/// The outline library's types.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum VehicleKind {
    /// A passenger car.
    Sedan,
    /// A sport-utility vehicle.
    Suv,
    /// A light van.
    Van,
    /// A pickup truck.
    Pickup,
    /// A heavy truck.
    Truck,
    /// A city bus.
    Bus,
    /// A person on a bicycle.
    Cyclist,
    /// A person on foot.
    Pedestrian,
}

/// How an object moves. The lane-based kinds share [`Drive`]; their names say what the
/// scenario means and are checked (`cut-in` and `lane-change` need a lane change,
/// `stop-and-go` a cycle).
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Behaviour {
    /// Lane following with speed changes and stops.
    Follow(Drive),
    /// Lane following with at least one lane change.
    LaneChange(Drive),
    /// A lane change into a lane of the ego's route, ahead of the ego.
    CutIn(Drive),
    /// Lane following on a lane against the ego's direction.
    Oncoming(Drive),
    /// Lane following on a lane that crosses the ego's route.
    Crossing(Drive),
    /// Lane following in a cycle of driving and standing.
    StopAndGo(Drive),
    /// Standing still on a lane.
    Parked(Parked),
    /// Timed samples of the box centre's pose, interpolated (recorded traffic, or anything).
    Trajectory(Trajectory),
}

impl Behaviour {
    /// The behaviour's name as written in the file.
    pub fn name(&self) -> &'static str {
        match self {
            Behaviour::Follow(_) => "follow",
            Behaviour::LaneChange(_) => "lane-change",
            Behaviour::CutIn(_) => "cut-in",
            Behaviour::Oncoming(_) => "oncoming",
            Behaviour::Crossing(_) => "crossing",
            Behaviour::StopAndGo(_) => "stop-and-go",
            Behaviour::Parked(_) => "parked",
            Behaviour::Trajectory(_) => "trajectory",
        }
    }

    /// The route and speed plan of the lane-based kinds.
    pub fn drive(&self) -> Option<&Drive> {
        match self {
            Behaviour::Follow(d)
            | Behaviour::LaneChange(d)
            | Behaviour::CutIn(d)
            | Behaviour::Oncoming(d)
            | Behaviour::Crossing(d)
            | Behaviour::StopAndGo(d) => Some(d),
            Behaviour::Parked(_) | Behaviour::Trajectory(_) => None,
        }
    }
}

/// A route and a jerk-limited speed plan along it.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Drive {
    /// The lanes driven, in order; each must be linked to the next.
    pub route: Vec<String>,
    /// Where the vehicle's centre starts along the route, metres from the route's start.
    #[serde(default)]
    pub s: f64,
    /// Lateral offset from the lane's reference line, metres, positive to the left.
    #[serde(default)]
    pub offset: f64,
    /// Initial speed and cruise speed, m/s.
    pub speed: f64,
    /// Highest speed ever planned, m/s (default: the largest speed the plan names).
    pub speed_limit: Option<f64>,
    /// Acceleration and jerk limits.
    #[serde(default)]
    pub limits: Limits,
    /// New cruise speeds from given times on.
    #[serde(default)]
    pub speed_changes: Vec<SpeedChange>,
    /// Stops at lines along the route.
    #[serde(default)]
    pub stops: Vec<Stop>,
    /// Lane changes.
    #[serde(default)]
    pub lane_changes: Vec<LaneChange>,
    /// A cycle of driving and standing, from t = 0 (driving first).
    pub stop_and_go: Option<StopAndGo>,
}

impl Drive {
    /// The highest speed ever planned: `speed_limit`, else the largest speed the plan names.
    pub fn top_speed(&self) -> f64 {
        self.speed_limit.unwrap_or_else(|| {
            self.speed_changes.iter().map(|c| c.speed).fold(self.speed, f64::max)
        })
    }
}

/// Kinematic limits. Defaults are comfortable driving (longitudinal acceleration 2 m/s^2,
/// braking 3.5 m/s^2, jerk 2.5 m/s^3; a lane change's lateral speed 2.5 m/s, acceleration
/// 3 m/s^2 and jerk 6 m/s^3, enough for a 3.5 m cut-in in under 3 s).
#[derive(Clone, Copy, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    /// m/s^2.
    #[serde(default = "default_acceleration")]
    pub acceleration: f64,
    /// Braking, m/s^2 (a positive number).
    #[serde(default = "default_deceleration")]
    pub deceleration: f64,
    /// m/s^3.
    #[serde(default = "default_jerk")]
    pub jerk: f64,
    /// m/s.
    #[serde(default = "default_lateral_velocity")]
    pub lateral_velocity: f64,
    /// m/s^2.
    #[serde(default = "default_lateral_acceleration")]
    pub lateral_acceleration: f64,
    /// m/s^3.
    #[serde(default = "default_lateral_jerk")]
    pub lateral_jerk: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            acceleration: default_acceleration(),
            deceleration: default_deceleration(),
            jerk: default_jerk(),
            lateral_velocity: default_lateral_velocity(),
            lateral_acceleration: default_lateral_acceleration(),
            lateral_jerk: default_lateral_jerk(),
        }
    }
}

/// A new cruise speed.
#[derive(Clone, Copy, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SpeedChange {
    /// When the change begins, seconds.
    pub at: f64,
    /// The new cruise speed, m/s.
    pub speed: f64,
}

/// A stop at a line: the vehicle's front comes to rest at `s`.
#[derive(Clone, Copy, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Stop {
    /// The line, metres along the route.
    pub s: f64,
    /// From when the stop is planned, seconds (default 0): the vehicle keeps its cruise speed
    /// and brakes as late as its limits allow.
    #[serde(default)]
    pub at: f64,
    /// How long it stands before driving on, seconds; it stays when absent.
    pub wait: Option<f64>,
}

/// A lane change, jerk-limited laterally, finishing at `at + duration`.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LaneChange {
    /// The lane moved into (beside the current one).
    pub to: String,
    /// When it begins, seconds.
    pub at: f64,
    /// How long it takes, seconds.
    pub duration: f64,
}

/// Driving `go` seconds, then braking and standing until `stop` seconds later, over and over.
#[derive(Clone, Copy, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StopAndGo {
    /// Seconds from driving off to braking.
    pub go: f64,
    /// Seconds from braking to driving off again (braking included).
    pub stop: f64,
}

/// Standing on a lane.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Parked {
    /// The lane.
    pub lane: String,
    /// Where the centre is along the lane, metres.
    pub s: f64,
    /// Lateral offset of the centre, metres, positive to the left.
    #[serde(default)]
    pub offset: f64,
    /// Heading relative to the lane, radians.
    #[serde(default)]
    pub heading: f64,
}

/// Timed poses of the box centre, interpolated linearly (heading the short way round); the
/// object exists from the first sample's time to the last's.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Trajectory {
    /// `[t, x, y, heading]` rows, times increasing.
    pub samples: Vec<[f64; 4]>,
}

fn default_acceleration() -> f64 {
    2.0
}
fn default_deceleration() -> f64 {
    3.5
}
fn default_jerk() -> f64 {
    2.5
}
fn default_lateral_velocity() -> f64 {
    2.5
}
fn default_lateral_acceleration() -> f64 {
    3.0
}
fn default_lateral_jerk() -> f64 {
    6.0
}
