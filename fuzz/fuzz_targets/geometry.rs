//! Polygon validation and the exact geometry on validated shapes: construction never
//! panics, and on what it accepts IoU is in [0, 1] and SDE is total; on well-conditioned
//! shapes (area large against the rounding of their coordinates: `well_conditioned`) IoU is
//! also symmetric, the intersection at most the smaller area and
//! a shape's IoU with itself 1. A box 1e-76 m wide at 5e-61 m from the origin has corners
//! that rounding has moved by its own width: no exact area survives that, here or in GEOS.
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

/// The rounding scale of a shape: its reach (largest coordinate magnitude) times its
/// perimeter. Clipped areas err by about 1e-16 of it.
fn scale(region: &Region<'_>) -> f64 {
    let reach = |points: &[Vec2]| points.iter().map(|p| p.x.abs().max(p.y.abs())).fold(0.0, f64::max);
    match region {
        // The box's own sizes, not its corners: rounding may have merged those.
        Region::Box(b) => {
            let perimeter = 2.0 * (b.length() + b.width());
            reach(&b.corners()).max(perimeter) * perimeter
        }
        Region::Polygon(p) => {
            let v = p.vertices();
            let perimeter: f64 =
                v.iter().zip(v.iter().cycle().skip(1)).map(|(a, b)| (*b - *a).length()).sum();
            reach(v).max(perimeter) * perimeter
        }
    }
}

/// Whether a shape's area is large against the rounding of its coordinates: at least 1e-6 of
/// its [`scale`], so that rounding errs by less than 1e-10 of it.
fn conditioned(region: &Region<'_>) -> bool {
    let area = region.area();
    area > 0.0 && area >= 1e-6 * scale(region)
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
        assert!(area.is_finite() && area >= 0.0, "area {area} of {r:?}");
        let same = iou(*r, *r);
        if let Some(same) = same {
            assert!((0.0..=1.0).contains(&same), "IoU {same}");
        }
        if !conditioned(r) {
            continue;
        }
        if let Some(same) = same {
            assert!(close(same, 1.0), "IoU of {r:?} with itself is {same}");
        }
        for s in regions[i + 1..].iter().filter(|s| conditioned(s)) {
            // Rounding at the larger shape's scale bounds the error of any area of the pair.
            let tolerance = 1e-12 * scale(r).max(scale(s));
            let inter = intersection_area(*r, *s);
            let smaller = area.min(s.area());
            assert!(inter >= 0.0, "negative intersection {inter}");
            assert!(inter <= smaller + tolerance, "intersection {inter} > {smaller}: {r:?} and {s:?}");
            let (ab, ba) = (iou(*r, *s), iou(*s, *r));
            if let (Some(ab), Some(ba)) = (ab, ba) {
                assert!((0.0..=1.0).contains(&ab), "IoU {ab}");
                let union = area + s.area() - inter;
                assert!((ab - ba).abs() <= 1e-9 + 2.0 * tolerance / union, "IoU not symmetric: {ab} vs {ba}");
            }
        }
    }
    let (ex, ey, et) = input.ego;
    let ego = Pose2::new(ex, ey, et);
    if let (Ok(p), Ok(q)) = (&a, &b) {
        let _ = egolab_metrics::sde(p.vertices(), q.vertices(), ego);
    }
});
