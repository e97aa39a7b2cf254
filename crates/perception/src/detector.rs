//! One frame's detections for a perception model.

use crate::box_model::{Detected, Draws, ObjectDraws, Scored, beside, error_scale, noisy_box};
use crate::cvc::cvc;
use crate::starpoly::noisy_star;
use crate::starpoly_fit::fit;
use crate::starpoly_loss::LossWeights;
use crate::track::{COMPONENTS, Tracks};
use crate::view::{FrameView, ObjectView};
use egolab_geom::{Box2, Vec2};
use egolab_metrics::{Boundary, Detection, DetectionShape};
use egolab_scenario::{DetectorParams, PerceptionModel, ShapeKind, draw};
use egolab_starnet::Crop;
use rand_chacha::ChaCha8Rng;
use std::borrow::Cow;

/// What the report counts about a run's perception.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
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

/// Where one frame's detector draws its randomness.
pub struct Noise<'a> {
    /// The frame's stream: each object's miss, fresh box errors and score, in object order,
    /// then the clutter.
    pub frame: &'a mut ChaCha8Rng,
    /// The seed, episode and frame index that key each object's own stream for this frame
    /// (`perception/{frame}/object/{track}`): the structural errors and the false positives
    /// beside it.
    pub keys: (u64, u64, usize),
    /// The persistent part of each object's errors, carried from frame to frame.
    pub tracks: &'a mut Tracks,
}

impl Noise<'_> {
    fn object_stream(&self, track: usize) -> ChaCha8Rng {
        let (seed, episode, frame) = self.keys;
        draw::stream(seed, episode, &format!("perception/{frame}/object/{track}"))
    }
}

/// The detections of `view` under `model` (`params`: its preset, for a detector).
///
/// # Choices
/// Clutter false positives are boxes of a mid-size car (4.5 x 1.9 m) anywhere within the
/// sensor's range; they, split boxes and ghosts are reported as boxes whatever the
/// representation (they have no points of their own), without an object. A StarPoly
/// detection reports its box too (`DetectionShape::Both`), as does a CVC one.
pub fn perceive(
    view: &FrameView<'_>,
    model: &PerceptionModel,
    params: Option<&DetectorParams>,
    noise: Noise<'_>,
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
    let mut beside_objects = Vec::new();
    for (idx, object) in view.objects.iter().enumerate() {
        let frame = Draws::frame_draws(noise.frame);
        let structural = ObjectDraws::new(&mut noise.object_stream(object.track));
        let persistent = if params.track.share > 0.0 {
            noise.tracks.advance(object.track, view.time_s, params.track.tau, structural.track)
        } else {
            [0.0; COMPONENTS]
        };
        let draws = Draws { frame, persistent, object: structural };
        let Some(Detected { scored: Scored { bbox, score }, kept }) =
            noisy_box(object, view.sensor, params, &draws)
        else {
            continue;
        };
        beside_objects.extend(
            beside(object, &bbox, params, &structural).into_iter().map(|s| (s, object.class)),
        );
        let shape = shape(view, object, detector, params, (bbox, kept), noise.frame, counts);
        detections.push(Detection {
            score,
            shape,
            object: Some(idx),
            class: object.class.map(str::to_owned),
        });
    }
    detections.extend(beside_objects.into_iter().map(|(scored, class)| Detection {
        score: scored.score,
        shape: DetectionShape::Box(scored.bbox),
        object: None,
        class: class.map(str::to_owned),
    }));
    let rng = noise.frame;
    for _ in 0..draw::poisson(params.false_positives.per_frame * params.scale, rng) {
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

/// The shape `detector` reports for `object` detected as `bbox`, of which truncation `kept`
/// shares of length and width: the box, the CVC inside it, or a StarPoly of the outline
/// shrunk by the same shares.
fn shape(
    view: &FrameView<'_>,
    object: &ObjectView<'_>,
    detector: &egolab_scenario::Detector,
    params: &DetectorParams,
    (bbox, kept): (Box2, (f64, f64)),
    rng: &mut ChaCha8Rng,
    counts: &mut Counts,
) -> DetectionShape {
    match detector.shape {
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
        ShapeKind::StarpolyOracle => {
            let size = (object.gt_box.length(), object.gt_box.width());
            let range = (object.gt_box.center() - view.sensor).length();
            let scale = error_scale(params, range, object.points.len());
            let outline: Cow<'_, [Vec2]> = if kept == (1.0, 1.0) {
                Cow::Borrowed(object.outline)
            } else {
                Cow::Owned(
                    object.outline.iter().map(|v| Vec2::new(v.x * kept.0, v.y * kept.1)).collect(),
                )
            };
            let star = noisy_star(
                &outline,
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
        ShapeKind::StarpolyLearned => {
            let net = egolab_starnet::shipped();
            let crop = Crop::new(&bbox, view.scan, view.sensor, net.config().points);
            let star = net.predict(&[&crop]).ok().and_then(|s| s.into_iter().next());
            with_star(bbox, star.and_then(|s| s.to_polygon().ok()))
        }
    }
}

/// A StarPoly detection: its box and, when the radii make a simple polygon, the star.
fn with_star(bbox: Box2, star: Option<egolab_geom::Polygon>) -> DetectionShape {
    match star {
        Some(polygon) => DetectionShape::Both(bbox, Boundary::Polygon(polygon)),
        None => DetectionShape::Box(bbox),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use egolab_geom::Pose2;
    use egolab_scenario::Detector;

    #[test]
    fn a_truncated_detection_shrinks_its_starpoly_with_its_box() {
        // A 4 x 2 m rectangle 10 m ahead with no returns (seen 0) and truncation 0.5: the box
        // keeps shares (kl, kw) of its length and width, and the noiseless StarPoly is the
        // outline scaled by the same shares, so both have area 8 kl kw (the star to within its
        // sampling), below the outline's 8.
        let outline = [
            Vec2::new(2.0, 1.0),
            Vec2::new(-2.0, 1.0),
            Vec2::new(-2.0, -1.0),
            Vec2::new(2.0, -1.0),
        ];
        let gt_box = Box2::new(Vec2::new(10.0, 0.0), 4.0, 2.0, 0.0).unwrap();
        let view = FrameView {
            time_s: 0.0,
            sensor: Vec2::ZERO,
            range: 80.0,
            objects: vec![ObjectView {
                track: 1,
                pose: Pose2::new(10.0, 0.0, 0.0),
                gt_box,
                outline: &outline,
                points: &[],
                class: None,
            }],
            scan: &[],
        };
        let mut params = DetectorParams { points_full: 10.0, ..DetectorParams::default() };
        params.bbox.truncation = 0.5;
        let model = PerceptionModel::Detector(Detector {
            preset: "test".into(),
            shape: ShapeKind::StarpolyOracle,
            cvc_padding: 0.0,
        });
        let mut shrunk = 0;
        for seed in 0..20 {
            let mut tracks = Tracks::default();
            let noise = Noise {
                frame: &mut draw::stream(seed, 0, "f"),
                keys: (seed, 0, 0),
                tracks: &mut tracks,
            };
            let detections = perceive(&view, &model, Some(&params), noise, &mut Counts::default());
            let DetectionShape::Both(bbox, Boundary::Polygon(star)) = &detections[0].shape else {
                panic!("{:?}", detections[0].shape)
            };
            // The 256 vertices trace the scaled rectangle but cut its corners where they fall
            // between two directions: within 1% of its area, never above it.
            let box_area = bbox.length() * bbox.width();
            let star_area = star.area();
            assert!(
                star_area <= box_area + 1e-9 && star_area > 0.99 * box_area,
                "{star_area} vs {box_area}"
            );
            shrunk += usize::from(box_area < 8.0 - 1e-9);
        }
        assert!(shrunk >= 19, "{shrunk} of 20 shrank");
    }
}
