//! Support distances of a shape to the ego's lateral and longitudinal lines.
//!
//! Source: metrics.md "Frames and poses", "Support distance (SD)"; paper Sec. 3, Eq. 1.

use egolab_geom::{ConvexHull, Pose2, RigidMotion, Vec2};

/// Which of the ego's two lines a support distance is measured to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    /// The lateral line `l_lat` (through the ego centre along its heading); distances to it
    /// are `|lat(p)|`.
    Lat,
    /// The longitudinal line `l_lon` (through the ego centre across its heading); distances to
    /// it are `|lon(p)|`.
    Lon,
}

/// Support distance from the extremes `m <= M` of a coordinate over a shape: 0 when
/// `m <= 0 <= M` (the line crosses or touches the shape), else `min(|m|, |M|)`.
///
/// Written without a branch: with `m <= M`, at most one of `max(m, 0)` (the shape lies on the
/// positive side, and its nearest value is `m`) and `max(-M, 0)` (the negative side, nearest
/// `-M`) is non-zero, and both are zero when the line crosses.
#[inline]
pub fn support_distance_of_range(m: f64, big_m: f64) -> f64 {
    m.max(0.0) + (-big_m).max(0.0)
}

/// Support distance of a shape given by its vertices or points to the ego's line `axis`
/// (metrics.md "Support distance"; paper Sec. 3): zero when the line touches or crosses the
/// shape, else the distance of the nearest vertex, since for a polygon the minimum distance
/// of its edges to a line is reached at a vertex.
///
/// # Units
/// Metres; `ego` and `points` in the world frame.
///
/// # Example
/// ```
/// use egolab_geom::{Pose2, Vec2};
/// use egolab_metrics::{support_distance, Axis};
/// // A unit square centred 10 m ahead: the nearest vertex has lon = 9.5.
/// let sq = [(9.5, -0.5), (10.5, -0.5), (10.5, 0.5), (9.5, 0.5)].map(|(x, y)| Vec2::new(x, y));
/// assert_eq!(support_distance(&sq, Pose2::ORIGIN, Axis::Lon), 9.5);
/// assert_eq!(support_distance(&sq, Pose2::ORIGIN, Axis::Lat), 0.0);
/// ```
pub fn support_distance(points: &[Vec2], ego: Pose2, axis: Axis) -> f64 {
    let frame = EgoAxes::at(ego);
    let dir = match axis {
        Axis::Lat => frame.lat,
        Axis::Lon => frame.lon,
    };
    let (lo, hi) = points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &p| {
        let v = (p - frame.origin).dot(dir);
        (lo.min(v), hi.max(v))
    });
    support_distance_of_range(lo, hi)
}

/// The ego's centre and unit axes as seen from an object's frame at t = 0: for a shape moved
/// by `R_t`, `lat(R_t(p)) = (p - origin) . lat`, so that the shape itself never moves.
///
/// Computing this once per (object, t) and sharing it among every shape that moves with that
/// object is what makes SDE@t cost a few dot products (issue 2's performance targets).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EgoAxes {
    /// The ego centre, in the object's frame at t = 0.
    pub origin: Vec2,
    /// The heading `u`.
    pub lon: Vec2,
    /// The left vector `v`.
    pub lat: Vec2,
    /// Whether this sees moved shapes (t > 0); at t = 0 support distances are computed from
    /// the vertices exactly as the definition writes them.
    pub moved: bool,
}

impl EgoAxes {
    /// The ego's own axes, for shapes that do not move.
    pub fn at(ego: Pose2) -> EgoAxes {
        let lon = ego.heading();
        EgoAxes { origin: ego.position, lon, lat: lon.perp(), moved: false }
    }

    /// The ego's axes for shapes moved by `motion`. The identity gives [`EgoAxes::at`] exactly.
    pub fn seen_through(ego: Pose2, motion: &RigidMotion) -> EgoAxes {
        let own = EgoAxes::at(ego);
        match motion {
            RigidMotion::Identity => own,
            RigidMotion::Move { .. } => EgoAxes {
                origin: motion.invert_point(own.origin),
                lon: motion.unrotate(own.lon),
                lat: motion.unrotate(own.lat),
                moved: true,
            },
        }
    }

    /// `(lon, lat)` coordinates of a point of the object's frame at t = 0.
    pub fn coordinates(&self, p: Vec2) -> (f64, f64) {
        let d = p - self.origin;
        (d.dot(self.lon), d.dot(self.lat))
    }
}

/// Lateral and longitudinal support distances of one shape under one view of the ego.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SupportDistances {
    /// `SD_lat`, metres.
    pub lat: f64,
    /// `SD_lon`, metres.
    pub lon: f64,
}

/// Both support distances of the shape whose convex hull is `hull`, seen through `axes`.
#[inline]
pub fn support_distances(hull: &ConvexHull, axes: &EgoAxes) -> SupportDistances {
    // lat is lon turned a quarter counter-clockwise (v = perp(u)), as ranges_along takes it.
    // Each branch finishes its own distances: joining the two branches' ranges instead made
    // the compiler pass them through the stack and stall on reloading them (perf annotate).
    let of = |((lon_lo, lon_hi), (lat_lo, lat_hi)): ((f64, f64), (f64, f64))| SupportDistances {
        lat: support_distance_of_range(lat_lo, lat_hi),
        lon: support_distance_of_range(lon_lo, lon_hi),
    };
    if axes.moved {
        of(hull.ranges_along(axes.origin, axes.lon))
    } else {
        of(hull.vertex_ranges_along(axes.origin, axes.lon))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(cx: f64, cy: f64, half: f64) -> Vec<Vec2> {
        vec![
            Vec2::new(cx - half, cy - half),
            Vec2::new(cx + half, cy - half),
            Vec2::new(cx + half, cy + half),
            Vec2::new(cx - half, cy + half),
        ]
    }

    #[test]
    fn sd_of_a_range_is_the_nearest_extreme_or_zero() {
        assert_eq!(support_distance_of_range(2.0, 4.0), 2.0);
        assert_eq!(support_distance_of_range(-4.0, -2.5), 2.5);
        assert_eq!(support_distance_of_range(-1.0, 3.0), 0.0);
        assert_eq!(support_distance_of_range(0.0, 3.0), 0.0);
        assert_eq!(support_distance_of_range(-3.0, 0.0), 0.0);
        assert_eq!(support_distance_of_range(1.5, 1.5), 1.5);
    }

    #[test]
    fn sd_is_zero_when_lateral_line_crosses_box() {
        // Square from x 9..11 and y -1..1: the lateral line y = 0 crosses it.
        assert_eq!(support_distance(&square(10.0, 0.0, 1.0), Pose2::ORIGIN, Axis::Lat), 0.0);
    }

    #[test]
    fn sd_is_zero_when_a_vertex_touches_the_line() {
        // Square y from 0 to 2: its lower edge lies on the lateral line.
        assert_eq!(support_distance(&square(10.0, 1.0, 1.0), Pose2::ORIGIN, Axis::Lat), 0.0);
    }

    #[test]
    fn sd_is_the_nearest_vertex_distance_on_either_side() {
        // Square at (10, 3), half side 1: lat from 2 to 4 -> SD_lat = 2; lon 9..11 -> 9.
        let sq = square(10.0, 3.0, 1.0);
        assert_eq!(support_distance(&sq, Pose2::ORIGIN, Axis::Lat), 2.0);
        assert_eq!(support_distance(&sq, Pose2::ORIGIN, Axis::Lon), 9.0);
        // Behind and to the right: square at (-10, -3): lat -4..-2 -> 2; lon -11..-9 -> 9.
        let sq = square(-10.0, -3.0, 1.0);
        assert_eq!(support_distance(&sq, Pose2::ORIGIN, Axis::Lat), 2.0);
        assert_eq!(support_distance(&sq, Pose2::ORIGIN, Axis::Lon), 9.0);
    }

    #[test]
    fn sd_uses_the_ego_heading() {
        // Ego at (1, 1) heading +y (u = (0, 1), v = (-1, 0)). Square at (1, 6), half side 1:
        // lon = y - 1 in 4..6 -> SD_lon = 4; lat = -(x - 1) in -1..1 -> crosses -> 0.
        let ego = Pose2::new(1.0, 1.0, std::f64::consts::FRAC_PI_2);
        let sq = square(1.0, 6.0, 1.0);
        assert!((support_distance(&sq, ego, Axis::Lon) - 4.0).abs() < 1e-15);
        assert_eq!(support_distance(&sq, ego, Axis::Lat), 0.0);
    }

    #[test]
    fn hull_path_agrees_with_the_definition_under_a_motion() {
        // Shape moved by a quarter turn about (10, 3) and 5 m forward; the hull path sees the
        // ego through the motion, the definition moves the points.
        let sq = square(10.0, 3.0, 1.0);
        let motion = RigidMotion::between(Pose2::new(10.0, 3.0, 0.0), Pose2::new(15.0, 3.0, 1.0));
        let moved: Vec<Vec2> = sq.iter().map(|&p| motion.apply(p)).collect();
        let ego = Pose2::new(2.0, -1.0, 0.3);
        let hull = ConvexHull::new(&sq);
        let sd = support_distances(&hull, &EgoAxes::seen_through(ego, &motion));
        assert!((sd.lat - support_distance(&moved, ego, Axis::Lat)).abs() < 1e-12);
        assert!((sd.lon - support_distance(&moved, ego, Axis::Lon)).abs() < 1e-12);
    }
}
