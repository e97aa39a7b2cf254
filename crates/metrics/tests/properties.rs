//! Invariants of the geometry and the metrics (issue 2, "What it must show"; style.md §5).

mod strategies;

use egolab_geom::{Box2, Polygon, Pose2, Region, RigidMotion, StarPolygon, Vec2, iou};
use egolab_metrics::sde_at;
use egolab_metrics::{
    Boundary, Config, Detection, DetectionShape, Ego, Evaluation, Frame, GroundTruth, PairResult,
    TimedPose,
};
use proptest::prelude::*;
use strategies::{ANGLE, car_outline_near, oriented_box_near, pose, star_polygon_near};

fn moved_box(m: &RigidMotion, b: &Box2) -> Box2 {
    Box2::new(m.apply(b.center()), b.length(), b.width(), b.theta() + m.rotation()).unwrap()
}

fn moved_polygon(m: &RigidMotion, p: &Polygon) -> Polygon {
    Polygon::new(&p.vertices().iter().map(|&v| m.apply(v)).collect::<Vec<_>>()).unwrap()
}

fn moved_pose(m: &RigidMotion, p: Pose2) -> Pose2 {
    Pose2 { position: m.apply(p.position), theta: p.theta + m.rotation() }
}

/// A one-object scene: ego poses at 0, 0.5, 1 s; the object's poses; its truth (star
/// polygon) and a prediction (a box or a star polygon).
#[derive(Clone, Debug)]
struct Scene {
    ego: Vec<Pose2>,
    object: Vec<Pose2>,
    gt_box: Box2,
    gt_shape: Polygon,
    pred_box: Box2,
    pred_shape: Option<Polygon>,
}

impl Scene {
    fn frame(&self) -> Frame {
        let times = [0.0, 0.5, 1.0];
        let timed = |poses: &[Pose2]| {
            poses.iter().zip(times).map(|(&pose, t_s)| TimedPose { t_s, pose }).collect::<Vec<_>>()
        };
        let shape = match &self.pred_shape {
            Some(p) => DetectionShape::Both(self.pred_box, Boundary::Polygon(p.clone())),
            None => DetectionShape::Box(self.pred_box),
        };
        Frame::new(
            "scene".into(),
            Ego { length_m: 4.8, width_m: 2.0, poses: timed(&self.ego) },
            vec![GroundTruth {
                id: "g".into(),
                class: None,
                bbox: self.gt_box,
                boundary: Some(Boundary::Polygon(self.gt_shape.clone())),
                poses: timed(&self.object),
            }],
            vec![Detection { score: 0.7, shape, object: Some(0), class: None }],
        )
        .unwrap()
    }

    fn moved(&self, m: &RigidMotion) -> Scene {
        Scene {
            ego: self.ego.iter().map(|&p| moved_pose(m, p)).collect(),
            object: self.object.iter().map(|&p| moved_pose(m, p)).collect(),
            gt_box: moved_box(m, &self.gt_box),
            gt_shape: moved_polygon(m, &self.gt_shape),
            pred_box: moved_box(m, &self.pred_box),
            pred_shape: self.pred_shape.as_ref().map(|p| moved_polygon(m, p)),
        }
    }
}

fn scene() -> impl Strategy<Value = Scene> {
    let moves = proptest::collection::vec((-20.0..=20.0f64, -20.0..=20.0f64, ANGLE), 3);
    (pose(), moves, any::<bool>(), any::<bool>()).prop_flat_map(
        |(ego0, moves, star_pred, outline_gt)| {
            let c = ego0.position;
            let shapes = (
                star_polygon_near(c, 64),
                car_outline_near(c, 96),
                oriented_box_near(c),
                star_polygon_near(c, 64),
            );
            shapes.prop_map(
                move |(
                    (gt_star, star_shape),
                    (outline_pose, outline),
                    pred_box,
                    (_, pred_star),
                )| {
                    // The truth is a star polygon or a car outline with nearly collinear sides.
                    let (g, gt_shape, size) = if outline_gt {
                        (outline_pose, outline, 5.0)
                    } else {
                        (gt_star.center(), star_shape, 3.0 * gt_star.scale_m())
                    };
                    let gt_box = Box2::new(g.position, size, size, g.theta).unwrap();
                    let ego = moves
                        .iter()
                        .map(|&(dx, dy, th)| Pose2::new(c.x + dx, c.y + dy, ego0.theta + th))
                        .collect();
                    let object = std::iter::once(g)
                        .chain(moves.iter().skip(1).map(|&(dx, dy, th)| {
                            Pose2::new(g.position.x + dy, g.position.y + dx, g.theta - th)
                        }))
                        .collect();
                    Scene {
                        ego,
                        object,
                        gt_box,
                        gt_shape,
                        pred_box,
                        pred_shape: star_pred.then_some(pred_star),
                    }
                },
            )
        },
    )
}

fn pairs(scene: &Scene) -> Vec<PairResult> {
    Evaluation::new(Config::default()).unwrap().add_frame(&scene.frame())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn sde_at_t_agrees_with_the_literal_definition(s in scene()) {
        // The evaluation sees the ego through each object's motion and searches convex
        // hulls; the definition moves every vertex and scans them all (metrics.md "SDE@t").
        let pred: Vec<Vec2> = match &s.pred_shape {
            Some(p) => p.vertices().to_vec(),
            None => s.pred_box.corners().to_vec(),
        };
        let result = &pairs(&s)[0];
        prop_assert_eq!(result.by_t.len(), 3);
        for (k, at) in result.by_t.iter().enumerate() {
            let want = sde_at(s.gt_shape.vertices(), &pred, s.object[0], s.object[k], s.ego[k]);
            prop_assert!((at.sde.lat - want.lat).abs() < 1e-9 && (at.sde.lon - want.lon).abs() < 1e-9, "t index {k}: {at:?} vs {want:?}");
        }
    }

    #[test]
    fn iou_is_symmetric_bounded_and_one_with_itself(
        (a, b) in (pose(), pose()).prop_flat_map(|(p, _)| (star_polygon_near(p.position, 48), oriented_box_near(p.position)))
    ) {
        let (_, star) = a;
        let v = iou(Region::Polygon(&star), Region::Box(&b)).unwrap();
        let w = iou(Region::Box(&b), Region::Polygon(&star)).unwrap();
        prop_assert!((0.0..=1.0).contains(&v));
        prop_assert!((v - w).abs() < 1e-12);
        prop_assert!((iou(Region::Polygon(&star), Region::Polygon(&star)).unwrap() - 1.0).abs() < 1e-12);
        prop_assert!((iou(Region::Box(&b), Region::Box(&b)).unwrap() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn area_ignores_winding_and_the_starting_vertex((_, poly) in star_polygon_near(Vec2::ZERO, 32), shift in 0usize..32) {
        let mut v = poly.vertices().to_vec();
        v.rotate_left(shift);
        let rotated = Polygon::new(&v).unwrap();
        v.reverse();
        let reversed = Polygon::new(&v).unwrap();
        prop_assert!((rotated.area() - poly.area()).abs() < 1e-12 * poly.area());
        prop_assert!((reversed.area() - poly.area()).abs() < 1e-12 * poly.area());
    }

    #[test]
    fn sde_and_iou_are_unchanged_when_the_whole_scene_moves(s in scene(), m in (pose(), pose())) {
        let motion = RigidMotion::between(m.0, m.1);
        let (before, after) = (pairs(&s), pairs(&s.moved(&motion)));
        let (b, a) = (&before[0], &after[0]);
        match (b.iou, a.iou) {
            (Some(x), Some(y)) => prop_assert!((x - y).abs() < 1e-9, "iou {x} vs {y}"),
            (x, y) => prop_assert_eq!(x, y),
        }
        prop_assert_eq!(b.by_t.len(), a.by_t.len());
        for (x, y) in b.by_t.iter().zip(&a.by_t) {
            prop_assert!((x.sde.lat - y.sde.lat).abs() < 1e-9 && (x.sde.lon - y.sde.lon).abs() < 1e-9, "{x:?} vs {y:?}");
        }
    }

    #[test]
    fn sde_is_zero_for_the_true_outline(s in scene()) {
        let perfect = Scene { pred_box: s.gt_box, pred_shape: Some(s.gt_shape.clone()), ..s };
        for at in &pairs(&perfect)[0].by_t {
            prop_assert_eq!(at.sde.value(), 0.0);
        }
        prop_assert!((pairs(&perfect)[0].iou.unwrap() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn dilating_a_prediction_never_lowers_its_signed_sde(
        s in scene(), grow in 0.0..=0.5f64, radii in proptest::collection::vec(0.5..=1.5f64, 64)
    ) {
        // A star polygon about the prediction's box centre, and the same one with every
        // radius grown: the second contains the first, so its support distances are no
        // larger and SDE_lat, SDE_lon no smaller. Likewise a box grown in length and width.
        let centre = s.pred_box.pose();
        let small = StarPolygon::new(centre, 1.0, radii.clone()).unwrap().to_polygon().unwrap();
        let large = StarPolygon::new(centre, 1.0, radii.iter().map(|r| r * (1.0 + grow)).collect()).unwrap().to_polygon().unwrap();
        let with = |shape: Polygon| pairs(&Scene { pred_shape: Some(shape), ..s.clone() });
        let grown_box = Box2::new(s.pred_box.center(), s.pred_box.length() + grow, s.pred_box.width() + grow, s.pred_box.theta()).unwrap();
        let box_pairs = |b: Box2| pairs(&Scene { pred_box: b, pred_shape: None, ..s.clone() });
        for (lo, hi) in [(with(small), with(large)), (box_pairs(s.pred_box), box_pairs(grown_box))] {
            for (a, b) in lo[0].by_t.iter().zip(&hi[0].by_t) {
                prop_assert!(b.sde.lat >= a.sde.lat - 1e-9 && b.sde.lon >= a.sde.lon - 1e-9, "{a:?} then {b:?}");
            }
        }
    }

    #[test]
    fn accumulators_merged_in_order_equal_the_whole(scenes in proptest::collection::vec(scene(), 2..8), split in 0usize..8) {
        let frames: Vec<Frame> = scenes.iter().map(Scene::frame).collect();
        let split = split.min(frames.len());
        let mut whole = Evaluation::new(Config::default()).unwrap();
        frames.iter().for_each(|f| { whole.add_frame(f); });
        let mut first = Evaluation::new(Config::default()).unwrap();
        let mut second = Evaluation::new(Config::default()).unwrap();
        frames[..split].iter().for_each(|f| { first.add_frame(f); });
        frames[split..].iter().for_each(|f| { second.add_frame(f); });
        first.merge(&second).unwrap();
        // Debug prints each f64 in shortest round-trip form, so equal text is equal bits.
        // (The accumulators themselves may hold the same exact sums in other partials.)
        prop_assert_eq!(format!("{:?}", first.finish()), format!("{:?}", whole.finish()));
    }
}
