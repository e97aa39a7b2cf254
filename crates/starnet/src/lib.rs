//! StarPoly, learned (paper Sec. 4.3 and supplement A): a PointNet on candle (CPU) that reads
//! the lidar points cropped around a detection box and predicts the radii of a star polygon
//! along the square directions, trained without shape labels on the coverage, accuracy and
//! tightness losses.
//!
//! # Overview
//! [`Sample`] is one detection: its [`Crop`] (the frame's returns within the box padded by
//! 30 cm, canonicalised by the box and scaled by its longest side) and its targets (the
//! object's aggregated points, this frame's returns on it, as [`Terms`]). [`StarNet`] is the
//! network, [`Trainer`] trains it with Adam, [`evaluate`] scores it (or the boxes) on samples,
//! and [`StarNet::predict`] gives star polygons. Weights are safetensors files
//! ([`StarNet::to_safetensors`]); [`shipped`] is the model trained in the repository
//! (`crates/starnet/model/README.md` says how).
//!
//! # Example
//! ```
//! use egolab_geom::{Box2, Vec2};
//! use egolab_starnet::{Crop, NetConfig, StarNet};
//! let net = StarNet::new(NetConfig::default(), 7).unwrap();
//! let bbox = Box2::new(Vec2::new(10.0, 0.0), 4.5, 1.9, 0.0).unwrap();
//! let crop = Crop::new(&bbox, &[Vec2::new(7.8, 0.5), Vec2::new(7.8, -0.5)], Vec2::ZERO, 128);
//! let star = &net.predict(&[&crop]).unwrap()[0];
//! // An untrained network reports (nearly) the detection box.
//! let area = star.to_polygon().unwrap().area();
//! assert!((area - 4.5 * 1.9).abs() < 0.5, "{area}");
//! ```
#![warn(missing_docs)]

mod config;
mod error;
mod loss;
mod net;
mod sample;
mod shipped;
mod train;

pub use config::NetConfig;
pub use error::StarNetError;
pub use loss::{LossWeights, Losses, PAPER_UNITS, TermTensors, losses};
pub use net::{FORMAT, StarNet};
pub use sample::{
    BOUNDARY_SLOTS, BoxFrame, COVERAGE_SLOTS, CROP_PADDING_M, Crop, EXTRAS, Sample, Terms,
};
pub use shipped::{SHIPPED_NAME, shipped};
pub use train::{LossValues, TrainOptions, Trainer, evaluate};

#[cfg(test)]
mod tests;
