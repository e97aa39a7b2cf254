//! Polygon IoU against shapely 2.1.2 (GEOS) on seeded random pairs: boxes at any heading,
//! 256-vertex star polygons, non-convex polygons that are not star-shaped about their
//! centroid (combs), and the degenerate cases of identical shapes and shared edges.

use crate::support::{python::python, root};
use egolab_geom::{Box2, Polygon, Pose2, Region, StarPolygon, Vec2, iou};
use std::io::Write;
use std::process::{Command, Stdio};

use crate::support::splitmix::SplitMix;

enum Shape {
    Box(Box2),
    Polygon(Polygon),
}

impl Shape {
    fn region(&self) -> Region<'_> {
        match self {
            Shape::Box(b) => Region::Box(b),
            Shape::Polygon(p) => Region::Polygon(p),
        }
    }

    fn ring(&self) -> Vec<[f64; 2]> {
        let v: Vec<Vec2> = match self {
            Shape::Box(b) => b.corners().to_vec(),
            Shape::Polygon(p) => p.vertices().to_vec(),
        };
        v.iter().map(|p| [p.x, p.y]).collect()
    }
}

fn random_box(rng: &mut SplitMix, near: Vec2) -> Shape {
    let c = near + Vec2::new(rng.range(-2.0, 2.0), rng.range(-2.0, 2.0));
    Shape::Box(
        Box2::new(c, rng.range(0.5, 6.0), rng.range(0.5, 3.0), rng.range(-4.0, 4.0)).unwrap(),
    )
}

fn random_star(rng: &mut SplitMix, near: Vec2, n: usize, spread: f64) -> Shape {
    let c = near + Vec2::new(rng.range(-1.5, 1.5), rng.range(-1.5, 1.5));
    let radii = (0..n).map(|_| rng.range(1.0 - spread, 1.0 + spread)).collect();
    let star = StarPolygon::new(
        Pose2 { position: c, theta: rng.range(-4.0, 4.0) },
        rng.range(1.0, 3.0),
        radii,
    )
    .unwrap();
    Shape::Polygon(star.to_polygon().unwrap())
}

/// Two 256-vertex stars as a good detection and its truth: centres 0.1 m apart, sizes and
/// headings close, radii off by 5%.
fn detection_like_stars(rng: &mut SplitMix, near: Vec2) -> (Shape, Shape) {
    let (scale, theta) = (rng.range(1.0, 3.0), rng.range(-4.0, 4.0));
    let mut one = |c: Vec2, scale: f64, theta: f64| {
        let radii = (0..256).map(|_| rng.range(0.95, 1.05)).collect();
        Shape::Polygon(
            StarPolygon::new(Pose2 { position: c, theta }, scale, radii)
                .unwrap()
                .to_polygon()
                .unwrap(),
        )
    };
    let truth = one(near, scale, theta);
    let offset = Vec2::new(0.07, -0.07);
    (truth, one(near + offset, scale * 1.03, theta + 0.02))
}

/// A comb: a base with 2 to 5 teeth of random widths, turned and placed at random.
fn random_comb(rng: &mut SplitMix, near: Vec2) -> Shape {
    let teeth = 2 + (rng.next() * 4.0) as usize;
    let (base, height) = (rng.range(0.3, 1.0), rng.range(1.0, 3.0));
    let mut pts = vec![Vec2::new(0.0, 0.0)];
    let width = teeth as f64 * 2.0;
    pts.push(Vec2::new(width, 0.0));
    for k in (0..teeth).rev() {
        let x0 = 2.0 * k as f64;
        let w = rng.range(0.3, 1.7);
        pts.push(Vec2::new(x0 + 2.0, height));
        pts.push(Vec2::new(x0 + 2.0 - w, height));
        pts.push(Vec2::new(x0 + 2.0 - w, base));
        if k > 0 {
            pts.push(Vec2::new(x0, base));
        }
    }
    pts.push(Vec2::new(0.0, height));
    let turn = Vec2::from_angle(rng.range(-4.0, 4.0));
    let scale = rng.range(0.3, 1.2);
    let c = near + Vec2::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
    let placed: Vec<Vec2> = pts
        .iter()
        .map(|p| {
            let q = *p * scale;
            c + Vec2::new(turn.x * q.x - turn.y * q.y, turn.y * q.x + turn.x * q.y)
        })
        .collect();
    Shape::Polygon(Polygon::new(&placed).unwrap())
}

fn cases() -> Vec<(Shape, Shape)> {
    let mut rng = SplitMix(20211206);
    let mut cases = Vec::new();
    for i in 0..1400 {
        let near = Vec2::new(rng.range(-50.0, 50.0), rng.range(-50.0, 50.0));
        let pair = match i % 7 {
            // A good star-polygon detection of a star-polygon truth: both star-shaped about
            // one point, the angular sweep's case.
            6 => detection_like_stars(&mut rng, near),
            0 => (random_box(&mut rng, near), random_box(&mut rng, near)),
            1 => (random_star(&mut rng, near, 256, 0.3), random_box(&mut rng, near)),
            2 => (random_star(&mut rng, near, 256, 0.3), random_star(&mut rng, near, 256, 0.3)),
            3 => (random_star(&mut rng, near, 24, 0.7), random_star(&mut rng, near, 40, 0.7)),
            4 => (random_comb(&mut rng, near), random_comb(&mut rng, near)),
            5 => (random_comb(&mut rng, near), random_star(&mut rng, near, 256, 0.5)),
            _ => unreachable!("i % 7 < 7"),
        };
        cases.push(pair);
    }
    // Degenerate input, where general polygon booleans go wrong: identical shapes, boxes
    // sharing an edge or part of one, nested boxes sharing a corner.
    for _ in 0..30 {
        let near = Vec2::new(rng.range(-50.0, 50.0), rng.range(-50.0, 50.0));
        let b = Box2::new(near, rng.range(1.0, 5.0), rng.range(1.0, 3.0), 0.0).unwrap();
        let beside =
            Box2::new(near + Vec2::new(b.length(), 0.0), b.length(), b.width() * 0.5, 0.0).unwrap();
        let inside = Box2::new(
            near + Vec2::new(b.length() * 0.25, b.width() * 0.25),
            b.length() * 0.5,
            b.width() * 0.5,
            0.0,
        )
        .unwrap();
        cases.push((Shape::Box(b), Shape::Box(b)));
        cases.push((Shape::Box(b), Shape::Box(beside)));
        cases.push((Shape::Box(b), Shape::Box(inside)));
        let star = random_star(&mut rng, near, 256, 0.3);
        let same = match &star {
            Shape::Polygon(p) => Shape::Polygon(p.clone()),
            Shape::Box(b) => Shape::Box(*b),
        };
        cases.push((star, same));
    }
    cases
}

#[test]
fn polygon_iou_agrees_with_shapely() {
    let cases = cases();
    let input: Vec<serde_json::Value> =
        cases.iter().map(|(a, b)| serde_json::json!({"a": a.ring(), "b": b.ring()})).collect();
    let script = root().join("tests/oracles/iou_shapely.py");
    let mut child = Command::new(python())
        .arg(&script)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(serde_json::to_string(&input).unwrap().as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "the shapely script failed");
    let reply: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let results = reply["results"].as_array().unwrap();
    assert_eq!(results.len(), cases.len());
    let mut worst = 0.0f64;
    let mut nontrivial = 0;
    for (i, ((a, b), want)) in cases.iter().zip(results).enumerate() {
        let got = iou(a.region(), b.region());
        let want = want["iou"].as_f64();
        match (got, want) {
            (Some(g), Some(w)) => {
                worst = worst.max((g - w).abs());
                assert!((g - w).abs() < 1e-9, "case {i}: egolab {g}, shapely {w}");
                nontrivial += usize::from(w > 0.05 && w < 0.95);
            }
            (g, w) => assert_eq!(g, w, "case {i}"),
        }
    }
    // The cases must exercise partial overlaps, not only disjoint or identical shapes.
    assert!(nontrivial > 500, "only {nontrivial} partial overlaps");
    eprintln!(
        "{} pairs against shapely {}: worst |difference| {worst:e}",
        cases.len(),
        reply["shapely"]
    );
}
