//! One frame's detections for a perception model.

use crate::box_model::{Scored, error_scale, noisy_box};
use crate::cvc::cvc;
use crate::starpoly::noisy_star;
use crate::starpoly_fit::fit;
use crate::starpoly_loss::LossWeights;
use crate::view::FrameView;
use egolab_geom::{Box2, Vec2};
use egolab_metrics::{Boundary, Detection, DetectionShape};
use egolab_scenario::{DetectorParams, PerceptionModel, ShapeKind, draw};
use rand_chacha::ChaCha8Rng;

/// What the report counts about a run's perception.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    /// Detections that asked for a CVC.
    pub cvc: u64,
    /// Of those, how many fell back to the box (fewer than 3 non-collinear points).
    pub cvc_fallbacks: u64,
}

impl std::ops::AddAssign for Counts {
    fn add_assign(&mut self, other: Counts) {
        self.cvc += other.cvc;
        self.cvc_fallbacks += other.cvc_fallbacks;
    }
}

/// The detections of `view` under `model` (`params`: its preset, for a detector).
///
/// # Choices
/// False positives are boxes of a mid-size car (4.5 x 1.9 m) anywhere within the sensor's
/// range, reported as boxes whatever the representation (they have no points of their own).
/// A StarPoly detection reports its box too (`DetectionShape::Both`), as does a CVC one.
pub fn perceive(
    view: &FrameView<'_>,
    model: &PerceptionModel,
    params: Option<&DetectorParams>,
    rng: &mut ChaCha8Rng,
    counts: &mut Counts,
) -> Vec<Detection> {
    let detector = match model {
        PerceptionModel::GroundTruth => {
            return view
                .objects
                .iter()
                .enumerate()
                .map(|(idx, object)| Detection {
                    score: 1.0,
                    shape: DetectionShape::Box(object.gt_box),
                    object: Some(idx),
                    class: object.class.map(str::to_owned),
                })
                .collect();
        }
        PerceptionModel::Detector(detector) => detector,
    };
    let params = params.expect("a detector's preset is read with the scenario");
    let mut detections = Vec::new();
    for (idx, object) in view.objects.iter().enumerate() {
        let Some(Scored { bbox, score }) =
            noisy_box(&object.gt_box, view.sensor, object.points.len(), params, rng)
        else {
            continue;
        };
        let shape = match detector.shape {
            ShapeKind::Box => DetectionShape::Box(bbox),
            ShapeKind::Cvc => {
                counts.cvc += 1;
                match cvc(&bbox, view.scan, detector.cvc_padding) {
                    Some(hull) => DetectionShape::Both(bbox, Boundary::Polygon(hull)),
                    None => {
                        counts.cvc_fallbacks += 1;
                        DetectionShape::Box(bbox)
                    }
                }
            }
            ShapeKind::Starpoly => {
                let size = (object.gt_box.length(), object.gt_box.width());
                let range = (object.gt_box.center() - view.sensor).length();
                let scale = error_scale(params, range, object.points.len());
                let star = noisy_star(
                    object.outline,
                    object.pose,
                    size,
                    bbox.pose(),
                    view.sensor,
                    &params.starpoly,
                    scale,
                    rng,
                );
                with_star(bbox, star.to_polygon().ok())
            }
            ShapeKind::StarpolyFit => {
                let star = fit(&bbox, object.points, LossWeights::default());
                with_star(bbox, star.to_polygon().ok())
            }
        };
        detections.push(Detection {
            score,
            shape,
            object: Some(idx),
            class: object.class.map(str::to_owned),
        });
    }
    for _ in 0..draw::poisson(params.false_positives.per_frame, rng) {
        let (u, v, w, s) = (draw::unit(rng), draw::unit(rng), draw::unit(rng), draw::unit(rng));
        let at =
            view.sensor + Vec2::from_angle(std::f64::consts::TAU * v) * (view.range * u.sqrt());
        let bbox = Box2::new(at, 4.5, 1.9, std::f64::consts::TAU * w).expect("a valid box");
        let score = 0.05 + s * (params.score.false_positive_max - 0.05);
        detections.push(Detection {
            score,
            shape: DetectionShape::Box(bbox),
            object: None,
            class: Some("vehicle".to_owned()),
        });
    }
    detections
}

/// A StarPoly detection: its box and, when the radii make a simple polygon, the star.
fn with_star(bbox: Box2, star: Option<egolab_geom::Polygon>) -> DetectionShape {
    match star {
        Some(polygon) => DetectionShape::Both(bbox, Boundary::Polygon(polygon)),
        None => DetectionShape::Box(bbox),
    }
}
