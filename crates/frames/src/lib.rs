//! The file formats at egolab's boundary: `egolab.frames/1` in, `egolab.metrics/1` out.
//!
//! # Overview
//! [`read_frames`] streams a frames file (shared/spec/eval-format.md): the file's top level is
//! walked as it is read, each frame is cut out, parsed into a small JSON tree, checked against
//! the format's declaration, turned into a validated [`egolab_metrics::Frame`] and handed to
//! the caller, so memory holds only the frames in flight. [`read_frames_with`] does the same
//! with frames parsed on several threads, delivered in file order. Every problem is collected with its frame, object and field ([`Problem`]).
//! An [`Evaluator`] runs every metric family asked for over frames, mergeably, and writes
//! its results; [`write_metrics_json`] writes the output of shared/spec/metrics-output.md, and
//! [`write_frames_json`] writes frames files (the simulator's output), and
//! [`frames_schema`] generates the JSON Schema of the input from the same declaration the
//! validator uses.
//!
//! # Example
//! ```
//! let text = r#"{"format": "egolab.frames/1", "frames": [{"id": "f0",
//!   "ego": {"length": 4.8, "width": 2.0, "poses": [{"t": 0, "x": 0, "y": 0, "theta": 0}]},
//!   "ground_truth": [{"id": "car", "box": {"x": 10, "y": 0, "length": 4, "width": 2, "theta": 0}}],
//!   "detections": [{"score": 0.9, "box": {"x": 10, "y": 0.1, "length": 4, "width": 2, "theta": 0}}]}]}"#;
//! let mut frames = Vec::new();
//! let n = egolab_frames::read_frames(text.as_bytes(), |f| frames.push(f))?;
//! assert_eq!((n, frames[0].detections().len()), (1, 1));
//! # Ok::<(), egolab_frames::FramesError>(())
//! ```
#![warn(missing_docs)]

mod error;
mod evaluator;
mod fast;
mod json;
mod partial;
mod read;
mod spec;
mod split;
mod write;
mod write_frames;

pub use error::{FramesError, Problem};
pub use evaluator::{Evaluator, Families, Results, SettingsMismatch};
pub use partial::{
    EVAL_MAGIC, EvalDefinition, EvalMergeError, EvalPartial, PartialError, partial_bytes,
    read_partial,
};
pub use read::{MAX_PROBLEMS, count_frames, read_frames, read_frames_with};
pub use spec::{FORMAT, frames_schema};
pub use write::{
    METRICS_FORMAT, NamedPair, WaymoResults, write_metrics_json, write_metrics_json_with,
};
pub use write_frames::write_frames_json;
