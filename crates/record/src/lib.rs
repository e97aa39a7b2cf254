//! Recordings of episodes in MCAP, with Foxglove schemas, to open a run in Foxglove.
//!
//! # Overview
//! [`write_mcap`] turns a [`Recording`] (an episode, its record and its perception frames) into
//! the bytes of an MCAP file: topics [`TOPICS`] carry `foxglove.SceneUpdate` (the road; per
//! frame the outlines, ground-truth boxes, detections and the scaled ego collision box),
//! `foxglove.PointCloud` (per lidar scan) and `egolab.FrameStats` (numbers to plot), and in
//! closed loop [`PLANNER_TOPIC`] (`egolab.PlannerIntent`, with the planner's path in the scene), all JSON
//! with JSON Schemas generated from the message types in [`foxglove`]. Stamped with simulation
//! time; the same episode gives the same bytes.
//!
//! # Example
//! ```
//! use egolab_scenario::{Draw, ScenarioFile, Source};
//! let text = r#"
//! timing = { duration = 0.5, eval_horizon = 0.5 }
//! [road]
//! lanes = [{ id = "main", start = { x = 0, y = 0 }, segments = [{ line = 100 }] }]
//! [ego]
//! vehicle = { type = "sedan" }
//! drive = { route = ["main"], s = 10, speed = 5 }
//! "#;
//! let file = ScenarioFile::from_source(Source::new("demo.toml", text))?;
//! let scenario = file.resolve(Draw::Episode { seed: 0, episode: 0 })?;
//! let episode = egolab_sim::Episode::new(&scenario, 0, 0).expect("valid");
//! let record = episode.run();
//! let recording = egolab_record::Recording {
//!     episode: &episode,
//!     record: &record,
//!     frames: &[],
//!     frame_steps: 2,
//!     ego_scale: 0.8,
//!     intents: &[],
//! };
//! let bytes = egolab_record::write_mcap(&recording).expect("writes");
//! assert_eq!(&bytes[..8], b"\x89MCAP0\r\n");
//! # Ok::<(), egolab_scenario::ScenarioError>(())
//! ```
#![warn(missing_docs)]

mod error;
pub mod foxglove;
mod recording;

pub use error::RecordError;
pub use recording::{LIBRARY_MARK, PLANNER_TOPIC, Recording, TOPICS, write_mcap};
