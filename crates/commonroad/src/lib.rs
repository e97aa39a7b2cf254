//! CommonRoad scenario files, read: the format in which the motion-planning community shares
//! recorded traffic (NGSIM, highD, ...). Both the 2020a format and the legacy 2018b one, whose
//! obstacles are `<obstacle>` elements with a `<role>` where 2020a has `<dynamicObstacle>` and
//! `<staticObstacle>`.
//!
//! # Choices
//! - Only what egolab uses is read: the time step, lanelets (bounds and links), obstacles
//!   (type, rectangle shape, initial state and trajectory: position, orientation, time step,
//!   velocity where given) and planning problems (initial state; goals: time, rectangles or
//!   lanelets, velocity and orientation intervals). Other elements are skipped.
//! - A state's values must be exact (`<exact>`); an obstacle's shape must be a rectangle (the
//!   NGSIM files' only kind). Anything else is an error naming the file, line and element.

mod ego;
mod import;
mod lane;
mod read;
mod settings;
mod values;

pub use ego::Ego;
pub use import::scenarios_toml;
pub use read::{parse, read};
pub use settings::Settings;

use egolab_geom::Vec2;

/// The two versions of the format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Version {
    /// The legacy format: `<obstacle>` with a `<role>`.
    V2018b,
    /// `<dynamicObstacle>` and `<staticObstacle>`.
    V2020a,
}

/// A scenario file, read.
#[derive(Clone, Debug, PartialEq)]
pub struct CommonRoad {
    /// The format version.
    pub version: Version,
    /// `benchmarkID`.
    pub benchmark_id: String,
    /// `timeStepSize`, seconds.
    pub time_step_size: f64,
    /// The road, in file order.
    pub lanelets: Vec<Lanelet>,
    /// Moving obstacles, in file order.
    pub dynamic_obstacles: Vec<Obstacle>,
    /// Standing obstacles, in file order (their trajectories are empty).
    pub static_obstacles: Vec<Obstacle>,
    /// The planning problems, in file order.
    pub planning_problems: Vec<PlanningProblem>,
}

/// A lanelet: a piece of lane between two bounds.
#[derive(Clone, Debug, PartialEq)]
pub struct Lanelet {
    /// Its id.
    pub id: i64,
    /// The left bound's points, in driving direction.
    pub left_bound: Vec<Vec2>,
    /// The right bound's points.
    pub right_bound: Vec<Vec2>,
    /// Lanelets leading into it.
    pub predecessors: Vec<i64>,
    /// Lanelets it leads into.
    pub successors: Vec<i64>,
    /// The lanelet beside it on the left.
    pub adjacent_left: Option<Adjacent>,
    /// On the right.
    pub adjacent_right: Option<Adjacent>,
}

/// A neighbouring lanelet.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Adjacent {
    /// Its id.
    pub lanelet: i64,
    /// Whether it is driven the same way.
    pub same_direction: bool,
}

/// An obstacle: a rectangle moving along its states.
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    /// Its id.
    pub id: i64,
    /// Its `<type>` (`car`, `truck`, `pedestrian`, ...).
    pub kind: String,
    /// Its length, metres.
    pub length: f64,
    /// Its width, metres.
    pub width: f64,
    /// Its state at its first time step.
    pub initial_state: State,
    /// Its later states, in file order (empty for a static obstacle).
    pub trajectory: Vec<State>,
}

/// A state: where a body's centre is and which way it points at a time step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    /// The time step (times `time_step_size` seconds).
    pub time_step: i64,
    /// The centre, metres.
    pub position: Vec2,
    /// Heading, radians.
    pub orientation: f64,
    /// Speed, m/s, where given.
    pub velocity: Option<f64>,
}

/// A planning problem: where the vehicle to plan for starts, and the goals it may reach.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanningProblem {
    /// Its id.
    pub id: i64,
    /// Its initial state.
    pub initial_state: State,
    /// Its goal states, in file order (reaching any one is success).
    pub goals: Vec<Goal>,
}

/// A goal state: every part is optional, and all the given parts must hold at once.
#[derive(Clone, Debug, PartialEq)]
pub struct Goal {
    /// Time steps `[start, end]`.
    pub time: Option<[i64; 2]>,
    /// Where.
    pub area: Option<GoalArea>,
    /// Speed interval, m/s.
    pub velocity: Option<[f64; 2]>,
    /// Heading interval, radians.
    pub orientation: Option<[f64; 2]>,
}

/// Where a goal is.
#[derive(Clone, Debug, PartialEq)]
pub enum GoalArea {
    /// Inside any of these rectangles.
    Rectangles(Vec<Rectangle>),
    /// On any of these lanelets.
    Lanelets(Vec<i64>),
}

/// An oriented rectangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rectangle {
    /// Its centre, metres.
    pub centre: Vec2,
    /// Along its orientation, metres.
    pub length: f64,
    /// Across it, metres.
    pub width: f64,
    /// Radians (0 where the file gives none).
    pub orientation: f64,
}

/// A file that is not a CommonRoad scenario egolab can read.
#[derive(Debug, thiserror::Error)]
pub enum CommonRoadError {
    /// The file could not be read.
    #[error("cannot read {file}")]
    Io {
        /// The file.
        file: String,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// A problem in a settings file that goes with a CommonRoad file.
    #[error("{file}:{line}:{column}: {field}: {message}")]
    Settings {
        /// The settings file.
        file: String,
        /// 1-based line.
        line: u32,
        /// 1-based column.
        column: u32,
        /// The field concerned.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// A readable file that cannot become a scenario (no road, no such obstacle, ...).
    #[error("{file}: {message}")]
    Import {
        /// The CommonRoad file.
        file: String,
        /// What is missing.
        message: String,
    },
    /// A problem at a place in the file.
    #[error("{file}:{line}:{column}: <{element}>: {message}")]
    Invalid {
        /// The file.
        file: String,
        /// 1-based line.
        line: u32,
        /// 1-based column.
        column: u32,
        /// The element concerned.
        element: String,
        /// What is wrong.
        message: String,
    },
}
