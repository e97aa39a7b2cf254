//! Benchmarks of issue 2's targets: SDE@t of a box pair and of a 256-vertex star polygon pair
//! (each (object, t) view of the ego computed once and shared), polygon IoU, and a data set
//! the size of the Waymo Open Dataset validation set evaluated at t = 0 on 2 threads.
//!
//! Run: `cargo bench -p egolab-metrics --bench metrics`; figures go to reports/perf.md.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use egolab_geom::{Box2, ConvexHull, Polygon, Pose2, Region, RigidMotion, StarPolygon, Vec2, iou};
use egolab_metrics::{
    Config, Detection, DetectionShape, Ego, EgoAxes, Evaluation, Frame, GroundTruth, Sde,
    TimedPose, support_distances,
};
use std::hint::black_box;

#[path = "../../../tests/support/splitmix.rs"]
mod splitmix;
use splitmix::SplitMix;

/// A 256-vertex star polygon with radii off by up to `noise` (relative).
fn star_with(rng: &mut SplitMix, center: Pose2, noise: f64) -> Polygon {
    let radii = (0..256).map(|_| rng.range(1.0 - noise, 1.0 + noise)).collect();
    StarPolygon::new(center, 2.3, radii).unwrap().to_polygon().unwrap()
}

fn star(rng: &mut SplitMix, center: Pose2) -> Polygon {
    star_with(rng, center, 0.2)
}

/// SDE@t over many (object, t) cases per iteration, as an evaluation meets them: each case
/// has its own pair of shapes and its own view of the ego (computed once per (object, t), as
/// the evaluation shares it between a ground truth and its detections). Reported per pair.
fn sde_at(c: &mut Criterion) {
    const CASES: usize = 256;
    let mut rng = SplitMix(7);
    let mut boxes = Vec::new();
    let mut stars = Vec::new();
    let mut views = Vec::new();
    for _ in 0..CASES {
        let object =
            Pose2::new(rng.range(-30.0, 30.0), rng.range(-30.0, 30.0), rng.range(-3.0, 3.0));
        let (l, w) = (rng.range(3.5, 5.5), rng.range(1.6, 2.2));
        let gt_box = Box2::new(object.position, l, w, object.theta).unwrap();
        let off = Vec2::new(rng.range(-0.3, 0.3), rng.range(-0.3, 0.3));
        let pred_box =
            Box2::new(object.position + off, l * 1.05, w * 1.05, object.theta + 0.02).unwrap();
        boxes.push((ConvexHull::of_box(&gt_box), ConvexHull::of_box(&pred_box)));
        let pred_pose = Pose2 { position: object.position + off, theta: object.theta + 0.02 };
        stars.push((
            ConvexHull::new(star(&mut rng, object).vertices()),
            ConvexHull::new(star(&mut rng, pred_pose).vertices()),
        ));
        // The object turns and moves over a few seconds; the ego drives on.
        let later = Pose2::new(
            object.position.x + rng.range(-20.0, 20.0),
            object.position.y + rng.range(-5.0, 5.0),
            object.theta + rng.range(-0.5, 0.5),
        );
        let motion = RigidMotion::between(object, later);
        views.push(EgoAxes::seen_through(
            Pose2::new(rng.range(0.0, 30.0), rng.range(-2.0, 2.0), rng.range(-0.2, 0.2)),
            &motion,
        ));
    }
    let sde = |gt: &ConvexHull, pred: &ConvexHull, axes: &EgoAxes| {
        let (g, p) = (support_distances(gt, axes), support_distances(pred, axes));
        Sde { lat: g.lat - p.lat, lon: g.lon - p.lon }.value()
    };
    // One pair repeated: everything in cache, the cost of the arithmetic alone.
    let mut group = c.benchmark_group("sde_at_one_pair");
    for (name, pairs) in [("box_pair", &boxes), ("star256_pair", &stars)] {
        let ((gt, pred), axes) = (&pairs[0], &views[0]);
        group.bench_function(name, |b| {
            b.iter(|| sde(black_box(gt), black_box(pred), black_box(axes)))
        });
    }
    group.finish();
    let mut group = c.benchmark_group("sde_at");
    group.throughput(Throughput::Elements(CASES as u64));
    for (name, pairs) in [("box_pair", &boxes), ("star256_pair", &stars)] {
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut total = 0.0;
                for ((gt, pred), axes) in black_box(pairs).iter().zip(black_box(&views)) {
                    total += sde(gt, pred, axes);
                }
                total
            })
        });
    }
    group.finish();
}

fn polygon_iou(c: &mut Criterion) {
    let mut rng = SplitMix(11);
    let a = Box2::new(Vec2::new(12.0, 3.0), 4.6, 1.9, 0.2).unwrap();
    let b = Box2::new(Vec2::new(12.3, 2.8), 4.8, 2.0, 0.35).unwrap();
    let sa = star(&mut rng, Pose2::new(12.0, 3.0, 0.2));
    let sb = star(&mut rng, Pose2::new(12.3, 2.8, 0.35));
    let mut group = c.benchmark_group("iou");
    group.bench_function("box_box", |bench| {
        bench.iter(|| iou(Region::Box(black_box(&a)), Region::Box(black_box(&b))))
    });
    group.bench_function("star256_box", |bench| {
        bench.iter(|| iou(Region::Polygon(black_box(&sa)), Region::Box(black_box(&b))))
    });
    // Radii off by 20% around centres 0.36 m apart: no point sees both whole, so one is
    // triangulated and the other clipped by each triangle.
    group.bench_function("star256_star256", |bench| {
        bench.iter(|| iou(Region::Polygon(black_box(&sa)), Region::Polygon(black_box(&sb))))
    });
    // Radii off by 5% around centres 0.1 m apart (a good detection of its truth): both are
    // star-shaped about one point, and the angular sweep applies.
    let ta = star_with(&mut rng, Pose2::new(12.0, 3.0, 0.2), 0.05);
    let tb = star_with(&mut rng, Pose2::new(12.1, 3.0, 0.25), 0.05);
    group.bench_function("star256_star256_common_centre", |bench| {
        bench.iter(|| iou(Region::Polygon(black_box(&ta)), Region::Polygon(black_box(&tb))))
    });
    group.finish();
}

/// About the Waymo Open Dataset validation set: 40,000 frames, 1.1M ground truths, 1.0M
/// detections (boxes), t = 0 only, detections unlabelled (no known pairs).
fn waymo_frames() -> Vec<Frame> {
    let mut rng = SplitMix(2021);
    (0..40_000)
        .map(|f| {
            let ego = Ego {
                length_m: 4.8,
                width_m: 2.1,
                poses: vec![TimedPose { t_s: 0.0, pose: Pose2::ORIGIN }],
            };
            let gts: Vec<GroundTruth> = (0..(22 + (rng.next() * 11.0) as usize))
                .map(|g| {
                    let c = Vec2::new(rng.range(-60.0, 60.0), rng.range(-60.0, 60.0));
                    let bbox = Box2::new(
                        c,
                        rng.range(3.5, 5.5),
                        rng.range(1.6, 2.2),
                        rng.range(-3.1, 3.1),
                    )
                    .unwrap();
                    GroundTruth {
                        id: format!("g{g}"),
                        class: None,
                        bbox,
                        boundary: None,
                        poses: vec![],
                    }
                })
                .collect();
            let mut dets: Vec<Detection> = Vec::new();
            for g in &gts {
                if rng.next() >= 0.82 {
                    continue;
                }
                let b = g.bbox;
                let c = b.center() + Vec2::new(rng.range(-0.3, 0.3), rng.range(-0.3, 0.3));
                let (l, w, dth) = (
                    b.length() * rng.range(0.95, 1.1),
                    b.width() * rng.range(0.95, 1.1),
                    rng.range(-0.05, 0.05),
                );
                let bbox = Box2::new(c, l, w, b.theta() + dth).unwrap();
                dets.push(Detection {
                    score: rng.next(),
                    shape: DetectionShape::Box(bbox),
                    object: None,
                    class: None,
                });
            }
            for _ in 0..(rng.next() * 6.0) as usize {
                let c = Vec2::new(rng.range(-60.0, 60.0), rng.range(-60.0, 60.0));
                let bbox = Box2::new(c, 4.5, 1.9, rng.range(-3.1, 3.1)).unwrap();
                dets.push(Detection {
                    score: rng.next() * 0.5,
                    shape: DetectionShape::Box(bbox),
                    object: None,
                    class: None,
                });
            }
            Frame::new(format!("frame-{f}"), ego, gts, dets).unwrap()
        })
        .collect()
}

fn waymo_scale(c: &mut Criterion) {
    let frames = waymo_frames();
    let n_gt: usize = frames.iter().map(|f| f.ground_truth().len()).sum();
    let n_det: usize = frames.iter().map(|f| f.detections().len()).sum();
    eprintln!("waymo-scale set: {} frames, {n_gt} ground truths, {n_det} detections", frames.len());
    let mut group = c.benchmark_group("waymo_scale");
    group.sample_size(10);
    group.bench_function("t0_ap_apd_2_threads", |b| {
        b.iter(|| {
            let (first, second) = frames.split_at(frames.len() / 2);
            let half = |part: &[Frame]| {
                let mut e = Evaluation::new(Config::default()).unwrap();
                part.iter().for_each(|f| drop(e.add_frame(f)));
                e
            };
            let (mut a, b) = std::thread::scope(|s| {
                let t = s.spawn(|| half(second));
                (half(first), t.join().unwrap())
            });
            a.merge(&b).unwrap();
            let r = a.finish();
            black_box((r.sde_ap, r.sde_apd, r.iou_ap, r.iou_apd))
        })
    });
    group.finish();
}

criterion_group!(benches, sde_at, polygon_iou, waymo_scale);
criterion_main!(benches);
