//! Egocentric metrics of 3-D object detection (Deng et al., NeurIPS 2021).
//!
//! # Overview
//! A [`Frame`] holds the ego's poses at the evaluation times, the ground truth (box, true
//! shape, poses) and the detections (box and/or boundary, score). The definitions of
//! `shared/spec/metrics.md` are here, one per module: [`support_distance`], [`sde`] and
//! [`sde_at`], IoU (through `egolab-geom`), collisions and CDA ([`CollisionAccumulator`]),
//! greedy matching ([`Criterion`]), AP and APD ([`ApAccumulator`]), statistics ([`stats`]).
//! An [`Evaluation`] ties them together over a data set, frame by frame, in accumulators that
//! merge exactly, and [`Evaluation::finish`] gives the [`Report`].
//!
//! This crate does no IO, has no serde and cannot fail on a validated [`Frame`].
//!
//! # Example
//! ```
//! use egolab_geom::{Box2, Pose2, Vec2};
//! use egolab_metrics::{Config, Detection, DetectionShape, Ego, Evaluation, Frame, GroundTruth, TimedPose};
//! let ego = Ego { length_m: 4.8, width_m: 2.0, poses: vec![TimedPose { t_s: 0.0, pose: Pose2::ORIGIN }] };
//! let bbox = Box2::new(Vec2::new(12.0, 3.5), 4.6, 1.9, 0.1)?;
//! let gt = GroundTruth { id: "car-3".into(), class: None, bbox, boundary: None, poses: vec![] };
//! let det = Detection { score: 0.9, shape: DetectionShape::Box(bbox), object: Some(0), class: None };
//! let frame = Frame::new("f0".into(), ego, vec![gt], vec![det]).unwrap();
//! let mut eval = Evaluation::new(Config::default()).unwrap();
//! let pairs = eval.add_frame(&frame);
//! assert_eq!(pairs[0].by_t[0].sde.value(), 0.0);
//! assert_eq!(eval.finish().sde_ap, Some(1.0));
//! # Ok::<(), egolab_geom::GeomError>(())
//! ```
#![warn(missing_docs)]

mod ap;
mod collision;
mod config;
mod error;
mod evaluate;
mod exact_sum;
mod frame;
mod matching;
mod prepared;
mod report;
mod sde;
pub mod stats;
mod support_distance;

pub use ap::{ApAccumulator, ApPair, Interp};
pub use collision::{
    CaseStats, CollisionAccumulator, CollisionCase, CollisionSummary, Table1, table1,
};
pub use config::{CollisionTruth, Config, DistanceBucket, IouRegion};
pub use error::{FrameErrors, MetricsError};
pub use evaluate::{Evaluation, NO_CLASS, PairAtTime, PairResult, TimeKey};
pub use exact_sum::ExactSum;
pub use frame::{Boundary, Detection, DetectionShape, Ego, Frame, GroundTruth, TimedPose};
pub use matching::Criterion;
pub use report::{ApAtTime, BucketAp, ClassAp, CollisionAtTime, Report, SdeSummary};
pub use sde::{Sde, sde, sde_at};
pub use support_distance::{
    Axis, EgoAxes, SupportDistances, support_distance, support_distance_of_range, support_distances,
};
