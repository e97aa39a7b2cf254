//! Simulated detectors: what a perception model reports for a frame.
//!
//! # Overview
//! [`perceive`] takes a [`FrameView`] (each ground truth's box, true outline and this frame's
//! lidar returns, the sensor) and its [`Noise`] (the frame's seeded stream, the keys of each
//! object's own stream, the objects' persistent errors in [`Tracks`]), and returns
//! `egolab_metrics` detections as the scenario's [`egolab_scenario::PerceptionModel`] says:
//! the annotated boxes, or a detector preset's noisy boxes ([`box_model`]: errors along and
//! across the line of sight, heavy-tailed headings with flips, sizes too large or truncated,
//! errors that persist per object ([`track`]), misses with range, occlusion and sparsity,
//! false positives in clutter and beside real objects, scores) reported as boxes,
//! convex visible contours ([`cvc`]) or StarPoly shapes ([`starpoly`], by noise injection;
//! [`starpoly_fit`], fitted to the visible points by the StarPoly losses of
//! [`starpoly_loss`]).
//!
//! # Example
//! ```
//! use egolab_geom::{Box2, Pose2, Vec2};
//! use egolab_perception::{FrameView, Noise, ObjectView, Tracks, perceive, Counts};
//! use egolab_scenario::PerceptionModel;
//! let gt_box = Box2::new(Vec2::new(10.0, 0.0), 4.5, 1.9, 0.0).unwrap();
//! let outline = gt_box.corners().map(|c| c - Vec2::new(10.0, 0.0));
//! let view = FrameView {
//!     time_s: 0.0,
//!     sensor: Vec2::ZERO,
//!     range: 80.0,
//!     objects: vec![ObjectView { track: 1, pose: Pose2::new(10.0, 0.0, 0.0), gt_box, outline: &outline, points: &[], class: None }],
//!     scan: &[],
//! };
//! let (mut counts, mut tracks) = (Counts::default(), Tracks::default());
//! let noise = Noise { frame: &mut egolab_scenario::draw::stream(0, 0, "f"), keys: (0, 0, 0), tracks: &mut tracks };
//! let detections = perceive(&view, &PerceptionModel::GroundTruth, None, noise, &mut counts);
//! assert_eq!(detections[0].bbox(), Some(&gt_box));
//! ```
#![warn(missing_docs)]

pub mod box_model;
pub mod cvc;
mod detector;
pub mod starpoly;
pub mod starpoly_fit;
pub mod starpoly_loss;
pub mod track;
mod view;

pub use detector::{Counts, Noise, perceive};
pub use track::Tracks;
pub use view::{FrameView, ObjectView};
