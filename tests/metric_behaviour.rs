//! What a metric means must not change silently (issue 7): behaviours the definitions imply,
//! checked on the public metric functions. The invariances under rigid motion, SDE = 0 for the
//! true outline and dilation monotonicity are property tests in
//! `crates/metrics/tests/properties.rs`; these add the rest.

use crate::support::splitmix::SplitMix;
use egolab_geom::{Box2, Pose2, Region, RigidMotion, Vec2, iou};
use egolab_metrics::sde;

fn random_box(rng: &mut SplitMix) -> Box2 {
    let center = Vec2::new(rng.range(-30.0, 30.0), rng.range(-30.0, 30.0));
    Box2::new(center, rng.range(1.0, 6.0), rng.range(0.5, 2.5), rng.range(-3.1, 3.1)).unwrap()
}

#[test]
fn iou_at_t_equals_iou_at_0_as_both_shapes_move_together() {
    let mut rng = SplitMix(11);
    for _ in 0..500 {
        let gt = random_box(&mut rng);
        let pred = Box2::new(
            gt.center() + Vec2::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5)),
            gt.length() * rng.range(0.8, 1.2),
            gt.width() * rng.range(0.8, 1.2),
            gt.theta() + rng.range(-0.2, 0.2),
        )
        .unwrap();
        let at_0 = iou(Region::Box(&gt), Region::Box(&pred)).unwrap();
        let to = Pose2 {
            position: Vec2::new(rng.range(-50.0, 50.0), rng.range(-50.0, 50.0)),
            theta: rng.range(-3.1, 3.1),
        };
        let motion = RigidMotion::between(gt.pose(), to);
        let moved = |b: &Box2| {
            Box2::new(
                motion.apply(b.center()),
                b.length(),
                b.width(),
                b.theta() + motion.rotation(),
            )
            .unwrap()
        };
        let at_t = iou(Region::Box(&moved(&gt)), Region::Box(&moved(&pred))).unwrap();
        assert!((at_0 - at_t).abs() < 1e-9, "{at_0} vs {at_t}");
    }
}

#[test]
fn moving_a_protruding_prediction_towards_the_lateral_line_never_lowers_its_sde_lat() {
    // The ego at the origin heading +x; the truth entirely left of the lateral line (y > 0).
    // A prediction that already protrudes (reaches closer to the line than the truth) and is
    // moved further towards it (-y) has SD_lat shrinking, so SDE_lat = SD_gt - SD_pred grows.
    let mut rng = SplitMix(12);
    for _ in 0..500 {
        let gt = Box2::new(
            Vec2::new(rng.range(-20.0, 20.0), rng.range(3.0, 12.0)),
            rng.range(3.0, 6.0),
            rng.range(1.5, 2.2),
            rng.range(-0.3, 0.3),
        )
        .unwrap();
        let mut pred = Box2::new(
            gt.center() - Vec2::new(0.0, rng.range(0.0, 0.5)),
            gt.length() + 0.2,
            gt.width() + 0.2,
            gt.theta(),
        )
        .unwrap();
        let mut last = sde(&gt.corners(), &pred.corners(), Pose2::ORIGIN).lat;
        assert!(last >= 0.0, "the prediction protrudes: {last}");
        for _ in 0..10 {
            // Towards the line, not past it: the centre stays on the truth's side.
            let step = rng.range(0.0, 0.4);
            if pred.center().y - step <= 0.0 {
                break;
            }
            pred = Box2::new(
                pred.center() - Vec2::new(0.0, step),
                pred.length(),
                pred.width(),
                pred.theta(),
            )
            .unwrap();
            let now = sde(&gt.corners(), &pred.corners(), Pose2::ORIGIN).lat;
            assert!(now >= last - 1e-12, "{now} < {last}");
            last = now;
        }
    }
}

#[test]
fn the_papers_figure_1_high_iou_can_hide_a_high_sde_and_low_iou_an_accurate_near_boundary() {
    // Paper Fig. 1. The ego at the origin heading +x.
    // Object 3: a 4.5 x 1.8 m car ahead-left, its right side 1.5 m from the lateral line
    // (lat 1.5 to 3.3). The box is 0.3 m wider towards the ego (lat 1.2 to 3.3): IoU =
    // 1.8 / 2.1 = 0.857, yet SDE_lat = 1.5 - 1.2 = 0.3 m, a false collision in the making.
    let car = Box2::new(Vec2::new(20.0, 2.4), 4.5, 1.8, 0.0).unwrap();
    let protruding = Box2::new(Vec2::new(20.0, 2.25), 4.5, 2.1, 0.0).unwrap();
    let i3 = iou(Region::Box(&car), Region::Box(&protruding)).unwrap();
    assert!((i3 - 1.8 / 2.1).abs() < 1e-12, "{i3}");
    let s3 = sde(&car.corners(), &protruding.corners(), Pose2::ORIGIN);
    assert!((s3.value() - 0.3).abs() < 1e-12, "{s3:?}");
    // Object 2: the same car, a box that gets its near (right) side and rear exactly but is
    // 1.5 m too short and 0.6 m too narrow on the far sides: IoU = (3 x 1.2) / (4.5 x 1.8)
    // = 0.444, a miss for IoU-AP, yet SDE = 0: the boundary that matters to the ego is exact.
    let short = Box2::new(Vec2::new(17.75 + 1.5, 2.1), 3.0, 1.2, 0.0).unwrap();
    let i2 = iou(Region::Box(&car), Region::Box(&short)).unwrap();
    assert!((i2 - 3.6 / 8.1).abs() < 1e-12, "{i2}");
    let s2 = sde(&car.corners(), &short.corners(), Pose2::ORIGIN);
    assert_eq!((s2.lat, s2.lon), (0.0, 0.0));
    assert!(i3 > 0.7 && i2 < 0.7 && s3.value() > s2.value());
}
