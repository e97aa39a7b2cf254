//! The convex visible contour (paper Sec. 4.2): the convex hull of the current frame's lidar
//! points inside the detection box.

use egolab_geom::{Box2, ConvexHull, Polygon, Vec2};

/// The CVC of the points of `scan` inside `bbox` grown by `padding` on every side; `None`
/// when fewer than 3 of them are not collinear (the caller falls back to the box).
pub fn cvc(bbox: &Box2, scan: &[Vec2], padding: f64) -> Option<Polygon> {
    let pose = bbox.pose();
    let (hl, hw) = (bbox.length() / 2.0 + padding, bbox.width() / 2.0 + padding);
    let inside: Vec<Vec2> = scan
        .iter()
        .copied()
        .filter(|p| {
            let local = pose.to_local(*p);
            local.x.abs() <= hl && local.y.abs() <= hw
        })
        .collect();
    if inside.len() < 3 {
        return None;
    }
    Polygon::new(ConvexHull::new(&inside).vertices()).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_box() -> Box2 {
        Box2::new(Vec2::ZERO, 2.0, 2.0, 0.0).unwrap()
    }

    #[test]
    fn the_cvc_of_an_l_of_points_is_their_triangle_and_outside_points_are_ignored() {
        // An L-shaped scan of a box's corner: (0.9, -0.9) .. (0.9, 0.5) and (0.9, -0.9) ..
        // (-0.5, -0.9), plus a point outside. The hull is the triangle of the three extremes,
        // area 1.4 * 1.4 / 2 = 0.98.
        let scan = [
            Vec2::new(0.9, -0.9),
            Vec2::new(0.9, 0.0),
            Vec2::new(0.9, 0.5),
            Vec2::new(0.2, -0.9),
            Vec2::new(-0.5, -0.9),
            Vec2::new(3.0, 3.0),
        ];
        let hull = cvc(&unit_box(), &scan, 0.0).unwrap();
        assert_eq!(hull.vertices().len(), 3);
        assert!((hull.area() - 0.98).abs() < 1e-12, "{}", hull.area());
    }

    #[test]
    fn padding_lets_points_just_outside_count() {
        let scan = [Vec2::new(1.05, 0.0), Vec2::new(0.0, 1.05), Vec2::new(-1.05, -1.05)];
        assert!(cvc(&unit_box(), &scan, 0.0).is_none());
        assert_eq!(cvc(&unit_box(), &scan, 0.1).unwrap().vertices().len(), 3);
    }

    #[test]
    fn collinear_or_too_few_points_fall_back() {
        let line = [Vec2::new(-0.5, 0.0), Vec2::new(0.0, 0.0), Vec2::new(0.5, 0.0)];
        assert!(cvc(&unit_box(), &line, 0.0).is_none());
        assert!(cvc(&unit_box(), &line[..2], 0.0).is_none());
    }
}
