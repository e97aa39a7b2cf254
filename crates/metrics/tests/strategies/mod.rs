//! Bounded proptest strategies shared by the property tests.

use egolab_geom::{Box2, Polygon, Pose2, StarPolygon, Vec2};
use proptest::prelude::*;
use std::ops::RangeInclusive;

pub const COORD: RangeInclusive<f64> = -100.0..=100.0;
pub const ANGLE: RangeInclusive<f64> = -std::f64::consts::PI..=std::f64::consts::PI;

pub fn pose() -> impl Strategy<Value = Pose2> {
    (COORD, COORD, ANGLE).prop_map(|(x, y, theta)| Pose2::new(x, y, theta))
}

/// A box near `center` (within 30 m), car-sized or smaller.
pub fn oriented_box_near(center: Vec2) -> impl Strategy<Value = Box2> {
    (-30.0..=30.0f64, -30.0..=30.0f64, 0.2..=8.0f64, 0.2..=3.0f64, ANGLE).prop_map(
        move |(dx, dy, l, w, theta)| Box2::new(center + Vec2::new(dx, dy), l, w, theta).unwrap(),
    )
}

/// A star polygon of `n` radii in [0.5, 1.5] about a box-like centre, as a validated polygon.
pub fn star_polygon_near(center: Vec2, n: usize) -> impl Strategy<Value = (StarPolygon, Polygon)> {
    (
        -30.0..=30.0f64,
        -30.0..=30.0f64,
        ANGLE,
        0.5..=3.0f64,
        proptest::collection::vec(0.5..=1.5f64, n),
    )
        .prop_map(move |(dx, dy, theta, scale, radii)| {
            let c = center + Vec2::new(dx, dy);
            let star = StarPolygon::new(Pose2 { position: c, theta }, scale, radii).unwrap();
            let poly = star.to_polygon().unwrap();
            (star, poly)
        })
}

/// A car outline near `center`: a rectangle's boundary sampled at `n` evenly spread angles and
/// pulled in by 3%, so that its long sides are rows of nearly (not exactly) collinear points,
/// the case that once broke the hull search.
pub fn car_outline_near(center: Vec2, n: usize) -> impl Strategy<Value = (Pose2, Polygon)> {
    (-30.0..=30.0f64, -30.0..=30.0f64, ANGLE, 3.5..=5.5f64, 1.6..=2.2f64).prop_map(
        move |(dx, dy, theta, l, w)| {
            let c = center + Vec2::new(dx, dy);
            let pts: Vec<Vec2> = (0..n)
                .map(|i| {
                    let a = std::f64::consts::TAU * i as f64 / n as f64;
                    let r = 0.97
                        * (0.5 * l / a.cos().abs().max(1e-9))
                            .min(0.5 * w / a.sin().abs().max(1e-9));
                    c + Vec2::from_angle(a + theta) * r
                })
                .collect();
            (Pose2 { position: c, theta }, Polygon::new(&pts).unwrap())
        },
    )
}
