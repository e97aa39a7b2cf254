//! Errors of shape construction: the only fallible step in this crate.

use thiserror::Error;

/// Why a shape could not be built from the given numbers.
#[derive(Clone, Debug, Error, PartialEq)]
#[non_exhaustive]
pub enum GeomError {
    /// A coordinate, size or heading of a box is NaN or infinite.
    #[error("non-finite number in box")]
    NonFiniteBox,
    /// A box has a negative length or width.
    #[error("negative box {field} {value} m")]
    NegativeSize {
        /// `length` or `width`.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// A coordinate, size or heading of a box is outside [`crate::in_range`].
    #[error(
        "box number {value} is outside the range the geometry computes with exactly (0, or a magnitude from 1e-100 to 1e9)"
    )]
    BoxOutOfRange {
        /// The value given.
        value: f64,
    },
    /// A vertex or point has a coordinate outside [`crate::in_range`].
    #[error(
        "coordinate {value} at vertex {index} is outside the range the geometry computes with exactly (0, or a magnitude from 1e-100 to 1e9)"
    )]
    VertexOutOfRange {
        /// Index in the input list.
        index: usize,
        /// The coordinate.
        value: f64,
    },
    /// A vertex or point has a NaN or infinite coordinate.
    #[error("non-finite coordinate at vertex {index}")]
    NonFiniteVertex {
        /// Index in the input list.
        index: usize,
    },
    /// Fewer than 3 distinct vertices remain after dropping consecutive repeats.
    #[error("polygon has {distinct} distinct vertices, at least 3 are needed")]
    TooFewVertices {
        /// How many remain.
        distinct: usize,
    },
    /// All vertices lie on one line.
    #[error("polygon vertices are all collinear")]
    Collinear,
    /// Two non-adjacent edges cross or touch, or adjacent edges overlap (a zero-width spike).
    #[error("polygon is not simple: edge from vertex {edge_a} and edge from vertex {edge_b} {how}")]
    SelfIntersection {
        /// Input index of the first edge's start vertex.
        edge_a: usize,
        /// Input index of the second edge's start vertex.
        edge_b: usize,
        /// `cross or touch` or `overlap (a zero-width spike)`.
        how: &'static str,
    },
    /// A point set with no point.
    #[error("point set is empty")]
    EmptyPointSet,
    /// A star polygon's radii or scale are invalid.
    #[error("star polygon needs at least 3 finite non-negative radii and a positive scale")]
    InvalidStarPolygon,
}
