//! Point sets: aggregated lidar points standing in for an object's shape.

use crate::{GeomError, Vec2};

/// The first coordinate outside [`crate::in_range`], as an error.
pub(crate) fn check_range(points: &[Vec2]) -> Result<(), GeomError> {
    for (index, p) in points.iter().enumerate() {
        if let Some(&value) = [p.x, p.y].iter().find(|x| !crate::in_range(**x)) {
            return Err(GeomError::VertexOutOfRange { index, value });
        }
    }
    Ok(())
}

/// A non-empty set of finite points (metrics.md "Shapes": a boundary may be a point set).
#[derive(Clone, Debug, PartialEq)]
pub struct PointSet {
    points: Vec<Vec2>,
}

impl PointSet {
    /// Checks that there is at least one point and that every coordinate is finite.
    pub fn new(points: Vec<Vec2>) -> Result<PointSet, GeomError> {
        if points.is_empty() {
            return Err(GeomError::EmptyPointSet);
        }
        if let Some(index) = points.iter().position(|p| !p.is_finite()) {
            return Err(GeomError::NonFiniteVertex { index });
        }
        check_range(&points)?;
        Ok(PointSet { points })
    }

    /// The points, in input order.
    pub fn points(&self) -> &[Vec2] {
        &self.points
    }

    /// The mean of the points (a points-only detection's centre, metrics.md rule 4).
    pub fn mean(&self) -> Vec2 {
        let n = self.points.len() as f64;
        let (sx, sy) = self.points.iter().fold((0.0, 0.0), |(sx, sy), p| (sx + p.x, sy + p.y));
        Vec2::new(sx / n, sy / n)
    }
}
