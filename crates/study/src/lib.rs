//! Runs of scenarios: simulation, perception and metrics put together.
//!
//! # Overview
//! [`run`] resolves each episode of a [`egolab_scenario::ScenarioFile`] (its sweeps drawn for
//! that episode), plans and steps it with [`egolab_sim::Episode`] on a rayon pool (episodes are
//! independent, so results do not depend on the thread count), turns each record into
//! `egolab.frames/1` frames ([`frames::episode_frames`]: ground truth within the sensor's
//! range, the perception model's detections) and evaluates them in episode order into one
//! [`egolab_metrics::Report`].
//!
//! # Example
//! ```
//! use egolab_scenario::{ScenarioFile, Source};
//! let text = r#"
//! timing = { duration = 1.0, eval_horizon = 2.0 }
//! [road]
//! lanes = [{ id = "main", start = { x = 0, y = 0 }, segments = [{ line = 300 }] }]
//! [ego]
//! vehicle = { type = "sedan" }
//! drive = { route = ["main"], s = 10, speed = 10 }
//! [[objects]]
//! id = "lead"
//! vehicle = { type = "suv" }
//! behaviour.follow = { route = ["main"], s = 30, speed = 10 }
//! "#;
//! let file = ScenarioFile::from_source(Source::new("demo.toml", text))?;
//! let out = egolab_study::run(&file, Default::default())?;
//! // Frames at 0, 0.1, ..., 1.0 s, each with the lead car as ground truth and detection.
//! assert_eq!(out.frames.len(), 11);
//! assert_eq!(out.pairs.len(), 11);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

pub mod calibration;
pub mod check;
pub mod closed_loop;
pub mod correlation;
mod error;
pub mod frames;
pub mod paper;
mod plan;
mod run;
pub mod search;
pub mod starpoly_data;

pub use error::RunError;
pub use plan::check;
pub use run::{Collision, RunOptions, RunOutput, run};
