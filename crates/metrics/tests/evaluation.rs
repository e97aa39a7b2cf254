//! Whole-evaluation cases worked out by hand: APD weights and the d_min clamp, the closed
//! gate, tie rules, detections moving with their anchor (SDE-AP@t), classes and buckets.

use egolab_geom::Polygon;
use egolab_geom::{Box2, Pose2, Vec2};
use egolab_metrics::{
    Boundary, CollisionTruth, Config, Detection, DetectionShape, Ego, Evaluation, Frame,
    GroundTruth, NO_CLASS, Report, TimedPose,
};

fn bx(x: f64, y: f64, length: f64, width: f64) -> Box2 {
    Box2::new(Vec2::new(x, y), length, width, 0.0).unwrap()
}

fn ego(poses: &[(f64, f64, f64)]) -> Ego {
    Ego {
        length_m: 4.0,
        width_m: 2.0,
        poses: poses
            .iter()
            .map(|&(t_s, x, y)| TimedPose { t_s, pose: Pose2::new(x, y, 0.0) })
            .collect(),
    }
}

fn gt(id: &str, b: Box2, poses: &[(f64, f64, f64)]) -> GroundTruth {
    GroundTruth {
        id: id.into(),
        class: None,
        bbox: b,
        boundary: None,
        poses: poses
            .iter()
            .map(|&(t_s, x, y)| TimedPose { t_s, pose: Pose2::new(x, y, 0.0) })
            .collect(),
    }
}

fn det(score: f64, b: Box2, object: Option<usize>) -> Detection {
    Detection { score, shape: DetectionShape::Box(b), object, class: None }
}

fn run(config: Config, frames: &[Frame]) -> Report {
    let mut e = Evaluation::new(config).unwrap();
    for f in frames {
        e.add_frame(f);
    }
    e.finish()
}

#[test]
fn apd_weights_clamp_near_objects_at_d_min() {
    // Ego at the origin heading +x.
    // GT a: 0.2 x 0.2 box at (0.3, 0.2): x 0.2..0.4 (SD_lon 0.2), y 0.1..0.3 (SD_lat 0.1);
    //   Manhattan distance 0.5, clamped to d_min = 1: weight 1.
    // GT b: 2 x 2 box at (2, 2): Manhattan 4, weight 1 / 4^3 = 1/64.
    // Detection 0 (score 0.9): 0.2 x 0.2 at (0.3, 0.6): SD_lat 0.5, SD_lon 0.2. Against a:
    //   SDE 0.4; against b (2.2 m away, also in the gate): SD 1 and 1, SDE 0.8. It picks a,
    //   0.4 >= 0.2 -> FP; its own Manhattan distance 0.9 is clamped to 1: weight 1.
    // Detection 1 (score 0.8): exactly b -> TP, weight 1/64.
    // IDG = 65/64. Curve: (r 0, p 0), then (r (1/64)/(65/64) = 1/65, p (1/64)/(1 + 1/64) = 1/65).
    // SDE-APD = 1/65 * 1/65 = 1/4225. SDE-AP (unit weights): (1/2, 1/2) -> 1/4.
    let frame = Frame::new(
        "f".into(),
        ego(&[(0.0, 0.0, 0.0)]),
        vec![gt("a", bx(0.3, 0.2, 0.2, 0.2), &[]), gt("b", bx(2.0, 2.0, 2.0, 2.0), &[])],
        vec![det(0.9, bx(0.3, 0.6, 0.2, 0.2), None), det(0.8, bx(2.0, 2.0, 2.0, 2.0), None)],
    )
    .unwrap();
    let r = run(Config::default(), &[frame]);
    assert_eq!(r.sde_ap, Some(0.25));
    let want = 1.0 / 4225.0;
    assert!((r.sde_apd.unwrap() - want).abs() < 1e-15, "{:?}", r.sde_apd);
}

#[test]
fn the_gate_is_closed() {
    // GT 2 x 2 at (10, 0): SD_lon 9, SD_lat 0. Detection 8 x 2 centred at (13, 0): x 9..17,
    // SD_lon 9, SDE 0. Centre distance sqrt(3^2) = 3 exactly: a candidate at gate 3 (AP 1),
    // not at gate 2.999 (AP 0).
    let frame = Frame::new(
        "f".into(),
        ego(&[(0.0, 0.0, 0.0)]),
        vec![gt("g", bx(10.0, 0.0, 2.0, 2.0), &[])],
        vec![det(0.5, bx(13.0, 0.0, 8.0, 2.0), None)],
    )
    .unwrap();
    assert_eq!(run(Config::default(), std::slice::from_ref(&frame)).sde_ap, Some(1.0));
    let narrow = Config { gate_m: 2.999, ..Config::default() };
    assert_eq!(run(narrow, &[frame]).sde_ap, Some(0.0));
}

#[test]
fn equal_sde_goes_to_the_first_ground_truth() {
    // Two 2 x 2 GTs at (10, 0) and (10, 0.5): both cross the lateral line and span lon 9..11,
    // so a detection equal to the first has SDE 0 against both. The tie goes to the first
    // listed, whose APD weight is 1/10^3; IDG = 1/1000 + 1/10.5^3; precision is 1, so
    // SDE-APD = recall = (1/1000) / IDG. Listed the other way round, recall is
    // (1/10.5^3) / IDG.
    let make = |first: (&str, f64), second: (&str, f64)| {
        Frame::new(
            "f".into(),
            ego(&[(0.0, 0.0, 0.0)]),
            vec![
                gt(first.0, bx(10.0, first.1, 2.0, 2.0), &[]),
                gt(second.0, bx(10.0, second.1, 2.0, 2.0), &[]),
            ],
            vec![det(0.5, bx(10.0, 0.0, 2.0, 2.0), None)],
        )
        .unwrap()
    };
    let (w1, w2) = (1.0 / 1000.0, 1.0 / 10.5f64.powi(3));
    let r = run(Config::default(), &[make(("near", 0.0), ("off", 0.5))]);
    assert!((r.sde_apd.unwrap() - w1 / (w1 + w2)).abs() < 1e-12);
    let r = run(Config::default(), &[make(("off", 0.5), ("near", 0.0))]);
    assert!((r.sde_apd.unwrap() - w2 / (w1 + w2)).abs() < 1e-12);
}

#[test]
fn detections_move_with_their_anchor_at_t() {
    // Ego stays at the origin at t = 0 and t = 1. GT "mover" 2 x 2 goes from (10, 0) to
    // (20, 0); GT "static" 2 x 2 at (10, 6) has no poses (exists at t = 0 only).
    // Detection 0 equals the mover: at t = 1 it moves with it (anchor), SDE 0 -> TP.
    // Detection 1 equals the static one: at t = 1 its anchor is gone, it stays at (10, 6),
    // and no alive GT is within 3 m -> FP.
    // t = 0: 2 TPs of 2 GTs -> SDE-AP 1. t = 1: one GT; ranked TP (0.9), FP (0.8): AP 1.
    // Swap the scores: FP first, then TP: (r 1, p 1/2) -> AP@1 = 1/2.
    let make = |s0: f64, s1: f64| {
        Frame::new(
            "f".into(),
            ego(&[(0.0, 0.0, 0.0), (1.0, 0.0, 0.0)]),
            vec![
                gt("mover", bx(10.0, 0.0, 2.0, 2.0), &[(0.0, 10.0, 0.0), (1.0, 20.0, 0.0)]),
                gt("static", bx(10.0, 6.0, 2.0, 2.0), &[]),
            ],
            vec![
                det(s0, bx(10.0, 0.0, 2.0, 2.0), Some(0)),
                det(s1, bx(10.0, 6.0, 2.0, 2.0), Some(1)),
            ],
        )
        .unwrap()
    };
    let r = run(Config::default(), &[make(0.9, 0.8)]);
    assert_eq!(
        r.ap_by_t.iter().map(|a| (a.t_s, a.sde_ap)).collect::<Vec<_>>(),
        vec![(0.0, Some(1.0)), (1.0, Some(1.0))]
    );
    let r = run(Config::default(), &[make(0.8, 0.9)]);
    assert_eq!(r.ap_by_t[1].sde_ap, Some(0.5));
    // The known pair of the static GT exists at t = 0 only; the mover's at both times.
    let mut e = Evaluation::new(Config::default()).unwrap();
    let pairs = e.add_frame(&make(0.9, 0.8));
    assert_eq!(pairs.iter().map(|p| p.by_t.len()).collect::<Vec<_>>(), vec![2, 1]);
}

#[test]
fn collisions_with_the_scaled_ego_box() {
    // Ego 4 x 2 at the origin, scaled by 1.8: half-length 3.6, half-width 1.8.
    // GT 2 x 2 at (4.6, 0): x from 3.6 -> its rear edge touches the scaled box: collides.
    // Its detection 2 x 2 at (4.7, 0): x from 3.7: does not -> FN.
    // Second GT 2 x 2 at (0, 5): y 4..6, no collision; its detection 2 x 4 at (0, 4): y 2..6:
    // no collision either -> TN, not counted.
    // CDA(0) = 0 / 1 = 0; mSDE(0) = the FN's SDE = 3.7 - 3.6 = 0.1 (lon).
    let frame = Frame::new(
        "f".into(),
        ego(&[(0.0, 0.0, 0.0)]),
        vec![gt("touch", bx(4.6, 0.0, 2.0, 2.0), &[]), gt("side", bx(0.0, 5.0, 2.0, 2.0), &[])],
        vec![det(0.9, bx(4.7, 0.0, 2.0, 2.0), Some(0)), det(0.9, bx(0.0, 4.0, 2.0, 4.0), Some(1))],
    )
    .unwrap();
    let r = run(Config::default(), &[frame]);
    let c = r.collision_by_t[0].summary;
    assert_eq!((c.tp, c.fp, c.fn_, c.cda), (0, 0, 1, Some(0.0)));
    assert!((c.msde.unwrap() - 0.1).abs() < 1e-12);
    assert_eq!(r.table1.tp.sde_mean, None);
}

#[test]
fn collision_truth_box_tests_the_ground_truth_box_and_nothing_else() {
    // Ego 4 x 2 at the origin, scaled by 1.8: x up to 3.6. The object's box 2 x 2 at (4.5, 0)
    // spans x 3.5..5.5 and reaches into the scaled box; its boundary, a square x 3.8..5.2,
    // y -0.7..0.7, stays 0.2 m clear. The detection, the boundary's square itself, does not
    // collide. Boundary truth: TN (no case). Box truth: FN, with SDE@0 = 3.8 - 3.8 = 0: the
    // SDE (boundary against detection) is unchanged, only the truth side of the test moved.
    let square = |x0: f64, x1: f64| {
        Polygon::new(&[
            Vec2::new(x0, -0.7),
            Vec2::new(x1, -0.7),
            Vec2::new(x1, 0.7),
            Vec2::new(x0, 0.7),
        ])
        .unwrap()
    };
    let mut truth = gt("car", bx(4.5, 0.0, 2.0, 2.0), &[]);
    truth.boundary = Some(Boundary::Polygon(square(3.8, 5.2)));
    let detection = Detection {
        score: 0.9,
        shape: DetectionShape::Boundary(Boundary::Polygon(square(3.8, 5.2))),
        object: Some(0),
        class: None,
    };
    let frame =
        Frame::new("f".into(), ego(&[(0.0, 0.0, 0.0)]), vec![truth], vec![detection]).unwrap();
    let boundary = run(Config::default(), std::slice::from_ref(&frame));
    let c = boundary.collision_by_t[0].summary;
    assert_eq!((c.tp, c.fp, c.fn_), (0, 0, 0));
    let config = Config { collision_truth: CollisionTruth::Box, ..Config::default() };
    let boxed = run(config, &[frame]);
    let c = boxed.collision_by_t[0].summary;
    assert_eq!((c.tp, c.fp, c.fn_, c.cda), (0, 0, 1, Some(0.0)));
    assert_eq!(c.msde, Some(0.0));
}

#[test]
fn classes_and_unclassed_items() {
    // One car GT with its exact detection, one unclassed GT missed: by_class has "car" with
    // AP 1 and "(none)" with AP 0 (ground truth but no detection).
    let mut car = gt("car", bx(10.0, 0.0, 4.0, 2.0), &[]);
    car.class = Some("car".into());
    let mut d = det(0.9, bx(10.0, 0.0, 4.0, 2.0), Some(0));
    d.class = Some("car".into());
    let frame = Frame::new(
        "f".into(),
        ego(&[(0.0, 0.0, 0.0)]),
        vec![car, gt("thing", bx(-10.0, 0.0, 1.0, 1.0), &[])],
        vec![d],
    )
    .unwrap();
    let r = run(Config::default(), &[frame]);
    let classes = r.by_class.unwrap();
    assert_eq!(classes["car"].sde_ap, Some(1.0));
    assert_eq!(classes[NO_CLASS].sde_ap, Some(0.0));
    assert_eq!(classes[NO_CLASS].iou_ap, Some(0.0));
}

#[test]
fn buckets_filter_both_sides_by_their_own_distance() {
    // GT at 4.9 m (bucket [0, 5)), its detection at 5.1 m (bucket [5, 10)): in [0, 5) the GT
    // is missed (AP 0), in [5, 10) the detection has no GT (AP undefined).
    let frame = Frame::new(
        "f".into(),
        ego(&[(0.0, 0.0, 0.0)]),
        vec![gt("g", bx(4.9, 0.0, 1.0, 1.0), &[])],
        vec![det(0.9, bx(5.1, 0.0, 1.0, 1.0), None)],
    )
    .unwrap();
    let r = run(Config::default(), &[frame]);
    assert_eq!((r.buckets[0].sde_ap, r.buckets[0].iou_ap), (Some(0.0), Some(0.0)));
    assert_eq!((r.buckets[1].sde_ap, r.buckets[1].iou_ap), (None, None));
}

#[test]
fn no_ground_truth_gives_undefined_everywhere() {
    let frame = Frame::new(
        "f".into(),
        ego(&[(0.0, 0.0, 0.0)]),
        vec![],
        vec![det(0.9, bx(5.0, 0.0, 1.0, 1.0), None)],
    )
    .unwrap();
    let r = run(Config::default(), &[frame]);
    assert_eq!((r.sde_ap, r.sde_apd, r.iou_ap, r.iou_apd), (None, None, None, None));
    assert_eq!(r.collision_by_t[0].summary.cda, None);
    assert!(r.by_class.is_none());
}
