//! Exact two-dimensional geometry for egolab.
//!
//! # Overview
//! One `f64` world: [`Vec2`] points, [`Pose2`] poses and the [`RigidMotion`] between two poses;
//! oriented boxes ([`Box2`]); validated simple polygons ([`Polygon`], either winding in, stored
//! counter-clockwise); [`PointSet`]s of lidar points; [`StarPolygon`]s with the paper's square
//! directions; convex hulls with logarithmic extreme-vertex queries ([`ConvexHull`]); the exact
//! area of the intersection of two regions ([`intersection_area`], [`iou`]); and the closed-set
//! tests that decide collisions ([`ring_intersects_box`], [`points_intersect_box`]).
//!
//! Construction is the only fallible step: once a shape exists, everything on it is total.
//! Constructors take numbers within [`in_range`] (0, or magnitudes from 1e-100 to 1e9), where
//! the predicates are exact.
//! This crate knows nothing of metrics, JSON or randomness.
//!
//! # Example
//! ```
//! use egolab_geom::{iou, Box2, Region, Vec2};
//! let a = Box2::new(Vec2::new(0.0, 0.0), 2.0, 2.0, 0.0)?;
//! let b = Box2::new(Vec2::new(1.0, 0.0), 2.0, 2.0, 0.0)?;
//! // Overlap 2 m^2, union 6 m^2.
//! assert!((iou(Region::Box(&a), Region::Box(&b)).unwrap() - 1.0 / 3.0).abs() < 1e-15);
//! # Ok::<(), egolab_geom::GeomError>(())
//! ```
#![warn(missing_docs)]

mod error;
mod hull;
mod intersects;
mod oriented_box;
mod point_set;
mod polygon;
mod pose;
pub mod predicates;
mod range;
mod region;
mod star_overlap;
mod star_polygon;
mod vec2;

pub use error::GeomError;
pub use hull::ConvexHull;
pub use intersects::{
    SolidBox, distance_to_ring, distance_to_segment, nearest_on_segment, point_in_ring,
    point_in_ring_winding, points_intersect_box, ring_intersects_box,
};
pub use oriented_box::Box2;
pub use point_set::PointSet;
pub use polygon::Polygon;
pub use pose::{Pose2, RigidMotion, wrap_angle};
pub use range::{MAX_MAGNITUDE, MIN_MAGNITUDE, in_range};
pub use region::{Region, intersection_area, iou, triangulate};
pub use star_polygon::{
    DEFAULT_DIRECTIONS, StarPolygon, square_directions, square_wedge, wedge_coefficients,
};
pub use vec2::Vec2;
