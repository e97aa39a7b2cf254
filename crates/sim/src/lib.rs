//! The simulated world: roads, vehicle outlines, jerk-limited motion and a rapier2d world.
//!
//! # Overview
//! [`Episode::new`] builds one episode of a resolved [`egolab_scenario::Scenario`]: the road
//! ([`road::RoadMap`]: lanes of lines and arcs, routes end to end), each road user's body
//! ([`outline::Outline`]: a real-looking outline sized from published distributions) and its
//! planned motion ([`motion::Motion`]: Ruckig speed and lane-change profiles along a route with
//! bicycle-model headings, a parked pose, or interpolated samples). [`Episode::run`] steps a
//! [`world::World`] (kinematic rapier bodies, collision events) with a fixed step, scans it with
//! the [`lidar::LidarModel`] (rays through rapier's query pipeline) and returns the [`Record`] of
//! every pose, contact and scan. Nothing reads a clock; the same scenario, seed and
//! episode give the same record, bit for bit.
//!
//! # Example
//! ```
//! use egolab_scenario::{Draw, ScenarioFile, Source};
//! let text = r#"
//! timing = { duration = 1.0, eval_horizon = 1.0 }
//! [road]
//! lanes = [{ id = "main", start = { x = 0, y = 0 }, segments = [{ line = 300 }] }]
//! [ego]
//! vehicle = { type = "sedan", length = 4.6, width = 1.9 }
//! drive = { route = ["main"], s = 10, speed = 10 }
//! "#;
//! let file = ScenarioFile::from_source(Source::new("demo.toml", text))?;
//! let scenario = file.resolve(Draw::Episode { seed: 0, episode: 0 })?;
//! let episode = egolab_sim::Episode::new(&scenario, 0, 0).expect("a valid world");
//! let record = episode.run();
//! // 2 s at 0.05 s: 41 recorded steps; at constant 10 m/s the ego's centre moves 20 m.
//! let last = record.poses[40][0].expect("the ego is always there");
//! assert!((last.position.x - 30.0).abs() < 1e-9);
//! # Ok::<(), egolab_scenario::ScenarioError>(())
//! ```
#![warn(missing_docs)]

mod actor;
pub mod closed_loop;
mod episode;
pub mod lidar;
pub mod motion;
pub mod outline;
mod record;
pub mod road;
pub mod world;

pub use actor::Actor;
pub use closed_loop::{ClosedLoop, ClosedLoopRun};
pub use episode::Episode;
pub use record::Record;
