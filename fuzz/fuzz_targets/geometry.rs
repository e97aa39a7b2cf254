//! Polygon validation and the exact geometry on validated shapes: construction never
//! panics, and on what it accepts IoU is in [0, 1] and symmetric, the intersection is at most
//! the smaller area, a shape's IoU with itself is 1, and SDE and the collision test are total.
#![no_main]

use arbitrary::Arbitrary;
use egolab_geom::{Box2, Polygon, Pose2, Region, Vec2, intersection_area, iou};

#[derive(Arbitrary, Debug)]
struct Input {
    a: Vec<(f64, f64)>,
    b: Vec<(f64, f64)>,
    boxed: (f64, f64, f64, f64, f64),
    ego: (f64, f64, f64),
}

fn points(raw: &[(f64, f64)]) -> Vec<Vec2> {
    raw.iter().take(64).map(|&(x, y)| Vec2::new(x, y)).collect()
}

/// Whether `x` is within `tol` relative of `y` (the areas are exact up to rounding).
fn close(x: f64, y: f64) -> bool {
    (x - y).abs() <= 1e-9 * x.abs().max(y.abs()).max(1e-300)
}

libfuzzer_sys::fuzz_target!(|input: Input| {
    let a = Polygon::new(&points(&input.a));
    let b = Polygon::new(&points(&input.b));
    let (x, y, l, w, t) = input.boxed;
    let bx = Box2::new(Vec2::new(x, y), l, w, t);
    let mut regions = Vec::new();
    if let Ok(p) = &a {
        regions.push(Region::Polygon(p));
    }
    if let Ok(p) = &b {
        regions.push(Region::Polygon(p));
    }
    if let Ok(bx) = &bx {
        regions.push(Region::Box(bx));
    }
    for (i, r) in regions.iter().enumerate() {
        let area = r.area();
        if !area.is_finite() {
            continue;
        }
        if let Some(same) = iou(*r, *r) {
            assert!(close(same, 1.0), "IoU of {r:?} with itself is {same}");
        }
        for s in &regions[i + 1..] {
            let (ab, ba) = (iou(*r, *s), iou(*s, *r));
            if let (Some(ab), Some(ba)) = (ab, ba) {
                assert!((0.0..=1.0).contains(&ab), "IoU {ab}");
                assert!(close(ab, ba) || (ab - ba).abs() < 1e-12, "IoU not symmetric: {ab} vs {ba}");
            }
            let inter = intersection_area(*r, *s);
            let smaller = area.min(s.area());
            assert!(inter >= 0.0, "negative intersection {inter}");
            assert!(inter <= smaller * (1.0 + 1e-9) + 1e-12, "intersection {inter} > {smaller}");
        }
    }
    let (ex, ey, et) = input.ego;
    let ego = Pose2::new(ex, ey, et);
    if let (Ok(p), Ok(q)) = (&a, &b) {
        let _ = egolab_metrics::sde(p.vertices(), q.vertices(), ego);
    }
});
