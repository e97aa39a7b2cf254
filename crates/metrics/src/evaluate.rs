//! The whole evaluation of a data set: per-pair SDE@t and collisions, SDE-AP/APD(@t),
//! IoU-AP/APD, distance buckets and per-class results, in mergeable accumulators.
//!
//! Source: metrics.md (all sections) and metrics-output.md; paper Sec. 3 and 5.

use crate::ap::ApAccumulator;
use crate::collision::{CollisionAccumulator, CollisionCase, table1};
use crate::matching::{Criterion, Judge, Outcome, greedy_match};
use crate::prepared::{PreparedFrame, distance};
use crate::report::{ApAtTime, BucketAp, ClassAp, CollisionAtTime, Report, SdeSummary};
use crate::support_distance::{EgoAxes, SupportDistances};
use crate::{Config, Frame, MetricsError, Sde};
use egolab_geom::{Box2, RigidMotion, SolidBox, Vec2};
use std::cell::RefCell;
use std::collections::{BTreeMap, HashMap};

/// The class name of items without one (metrics.md, exact rule 10).
pub const NO_CLASS: &str = "(none)";

/// SDE@t and collisions of one known (detection, ground truth) pair at one time.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PairAtTime {
    /// The time, seconds.
    pub t_s: f64,
    /// Signed SDE_lat@t and SDE_lon@t.
    pub sde: Sde,
    /// Whether the moved truth meets the scaled ego box.
    pub gt_collision: bool,
    /// Whether the moved prediction meets it.
    pub pred_collision: bool,
}

/// A detection with `object` set and the ground truth it names (metrics-output.md `pairs`).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PairResult {
    /// The ground truth's index in its frame.
    pub gt_idx: usize,
    /// The detection's index in its frame.
    pub det_idx: usize,
    /// IoU at t = 0 (IoU@t is IoU@0).
    pub iou: Option<f64>,
    /// Every time at which the ground truth is alive.
    pub by_t: Vec<PairAtTime>,
}

/// A time, as an exact ordered key (times are compared exactly, metrics.md rule 14).
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
pub struct TimeKey(u64);

impl TimeKey {
    /// The key of `t_s` (non-negative seconds).
    pub fn of(t_s: f64) -> TimeKey {
        // Non-negative doubles order like their bits; + 0.0 folds -0 into 0.
        TimeKey((t_s + 0.0).to_bits())
    }

    /// Seconds.
    pub fn seconds(self) -> f64 {
        f64::from_bits(self.0)
    }
}

#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
struct TimeAccumulator {
    sde: ApAccumulator,
    collision: CollisionAccumulator,
}

#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
struct CriteriaAccumulator {
    sde: ApAccumulator,
    iou: ApAccumulator,
}

impl CriteriaAccumulator {
    fn merge(&mut self, other: &CriteriaAccumulator, frame_offset: u64) {
        self.sde.merge(&other.sde, frame_offset);
        self.iou.merge(&other.iou, frame_offset);
    }
}

/// Everything the metrics need of the frames seen so far. Add frames in data-set order;
/// [`Evaluation::merge`] appends another evaluation's frames after this one's, with a result
/// identical, bit for bit, to adding all frames to one evaluation.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Evaluation {
    config: Config,
    n_frames: u64,
    n_ground_truth: u64,
    n_detections: u64,
    by_time: BTreeMap<TimeKey, TimeAccumulator>,
    /// IoU matching at t = 0 (the SDE one at t = 0 lives in `by_time`).
    iou: ApAccumulator,
    buckets: Vec<CriteriaAccumulator>,
    classes: BTreeMap<String, CriteriaAccumulator>,
    has_class: bool,
    /// SDE at t = 0 of every known pair, for the lat/lon composition.
    pair_sde: Vec<Sde>,
}

impl Evaluation {
    /// An empty evaluation; `config` must be valid ([`Config::validate`]).
    pub fn new(config: Config) -> Result<Evaluation, MetricsError> {
        config.validate()?;
        let buckets = vec![CriteriaAccumulator::default(); config.buckets.len()];
        Ok(Evaluation {
            config,
            n_frames: 0,
            n_ground_truth: 0,
            n_detections: 0,
            by_time: BTreeMap::new(),
            iou: ApAccumulator::default(),
            buckets,
            classes: BTreeMap::new(),
            has_class: false,
            pair_sde: Vec::new(),
        })
    }

    /// The settings.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// Evaluates one frame into the accumulators and returns its known pairs.
    pub fn add_frame(&mut self, frame: &Frame) -> Vec<PairResult> {
        let seq = self.n_frames;
        self.n_frames += 1;
        self.n_ground_truth += frame.ground_truth().len() as u64;
        self.n_detections += frame.detections().len() as u64;
        let config = self.config.clone();
        let pf = PreparedFrame::new(frame, &config);
        let ious = IouMemo { pf: &pf, memo: RefCell::new(HashMap::new()) };
        let mut pairs: Vec<PairResult> = pf
            .dets
            .iter()
            .enumerate()
            .filter_map(|(det_idx, d)| {
                let gt_idx = d.det.object?;
                Some(PairResult {
                    gt_idx,
                    det_idx,
                    iou: ious.get(det_idx, gt_idx),
                    by_t: Vec::new(),
                })
            })
            .collect();
        let ego = frame.ego();
        let ego_reach = EgoReach::new(ego.length_m, ego.width_m, config.ego_scale);
        for (k, timed) in ego.poses.iter().enumerate() {
            let at = TimeView::new(&pf, k, timed.pose, &config);
            let ego_box = SolidBox::new(
                &Box2::new(timed.pose.position, ego.length_m, ego.width_m, timed.pose.theta)
                    .expect("ego sizes are checked by Frame::new")
                    .scaled(config.ego_scale),
            );
            let alive: Vec<usize> = (0..pf.gts.len()).filter(|&g| at.gt[g].is_some()).collect();
            let slot = self.by_time.entry(TimeKey::of(timed.t_s)).or_default();
            let outcomes = at.greedy(&pf.by_score, &alive, Criterion::Sde, &ious);
            at.record(&mut slot.sde, &outcomes, &alive, seq);
            for pair in &mut pairs {
                let Some(gt_at) = &at.gt[pair.gt_idx] else { continue };
                let det = &pf.dets[pair.det_idx];
                let pred_sd = if det.anchor == Some(pair.gt_idx) {
                    at.det[pair.det_idx].sd
                } else {
                    det.shape.support_distances(&gt_at.axes)
                };
                let sde = Sde { lat: gt_at.sd.lat - pred_sd.lat, lon: gt_at.sd.lon - pred_sd.lon };
                let gt_collision = *gt_at.collision.get_or_init(|| {
                    let (truth, same_as_sde) = pf.gts[pair.gt_idx].collision_shape();
                    !(same_as_sde && ego_reach.separates(&gt_at.sd))
                        && truth.collides(&gt_at.motion, &ego_box)
                });
                let pred_collision =
                    !ego_reach.separates(&pred_sd) && det.shape.collides(&gt_at.motion, &ego_box);
                slot.collision.add(
                    CollisionCase::of(gt_collision, pred_collision),
                    pair.iou,
                    sde.value(),
                );
                pair.by_t.push(PairAtTime { t_s: timed.t_s, sde, gt_collision, pred_collision });
                if k == 0 {
                    self.pair_sde.push(sde);
                }
            }
            if k == 0 {
                self.add_frame_at_zero(
                    &pf,
                    &at,
                    &alive,
                    &ious,
                    timed.pose.position,
                    seq,
                    &outcomes,
                );
            }
        }
        pairs
    }

    /// The t = 0 parts: IoU matching, distance buckets, classes. `sde_outcomes` is the SDE
    /// matching of the whole frame at t = 0, reused for a frame whose items are all in one
    /// class.
    #[allow(clippy::too_many_arguments)]
    fn add_frame_at_zero(
        &mut self,
        pf: &PreparedFrame<'_>,
        at: &TimeView,
        alive: &[usize],
        ious: &IouMemo<'_>,
        ego_position: Vec2,
        seq: u64,
        sde_outcomes: &[Outcome],
    ) {
        let iou_outcomes = at.greedy(&pf.by_score, alive, Criterion::Iou, ious);
        at.record(&mut self.iou, &iou_outcomes, alive, seq);
        for (bucket, acc) in self.config.buckets.iter().zip(&mut self.buckets) {
            let gts: Vec<usize> = alive
                .iter()
                .copied()
                .filter(|&g| bucket.contains(distance(pf.gts[g].center(), ego_position)))
                .collect();
            let dets: Vec<usize> = pf
                .by_score
                .iter()
                .copied()
                .filter(|&d| bucket.contains(distance(pf.dets[d].center, ego_position)))
                .collect();
            at.record_both(acc, &dets, &gts, ious, seq);
        }
        let gt_class = |g: usize| pf.gts[g].gt.class.as_deref();
        let det_class = |d: usize| pf.dets[d].det.class.as_deref();
        let mut names: Vec<&str> = alive
            .iter()
            .map(|&g| gt_class(g))
            .chain(pf.by_score.iter().map(|&d| det_class(d)))
            .map(|c| c.unwrap_or(NO_CLASS))
            .collect();
        self.has_class |= alive.iter().any(|&g| gt_class(g).is_some())
            || pf.by_score.iter().any(|&d| det_class(d).is_some());
        names.sort_unstable();
        names.dedup();
        if let [only] = names[..] {
            // Every item has the same class: its matching is the whole frame's.
            let acc = self.classes.entry(only.to_string()).or_default();
            at.record(&mut acc.sde, sde_outcomes, alive, seq);
            at.record(&mut acc.iou, &iou_outcomes, alive, seq);
            return;
        }
        for name in names {
            let of = |c: Option<&str>| c.unwrap_or(NO_CLASS) == name;
            let gts: Vec<usize> = alive.iter().copied().filter(|&g| of(gt_class(g))).collect();
            let dets: Vec<usize> =
                pf.by_score.iter().copied().filter(|&d| of(det_class(d))).collect();
            let acc = self.classes.entry(name.to_string()).or_default();
            at.record_both(acc, &dets, &gts, ious, seq);
        }
    }

    /// The number of frames added (merged ones included).
    pub fn frames(&self) -> u64 {
        self.n_frames
    }

    /// Appends `other`'s frames after this one's. Both must have the same config.
    pub fn merge(&mut self, other: &Evaluation) -> Result<(), MetricsError> {
        if self.config != other.config {
            return Err(MetricsError::ConfigMismatch);
        }
        let offset = self.n_frames;
        self.n_frames += other.n_frames;
        self.n_ground_truth += other.n_ground_truth;
        self.n_detections += other.n_detections;
        for (key, acc) in &other.by_time {
            let slot = self.by_time.entry(*key).or_default();
            slot.sde.merge(&acc.sde, offset);
            slot.collision.merge(&acc.collision);
        }
        self.iou.merge(&other.iou, offset);
        for (mine, theirs) in self.buckets.iter_mut().zip(&other.buckets) {
            mine.merge(theirs, offset);
        }
        for (name, acc) in &other.classes {
            self.classes.entry(name.clone()).or_default().merge(acc, offset);
        }
        self.has_class |= other.has_class;
        self.pair_sde.extend_from_slice(&other.pair_sde);
        Ok(())
    }

    /// The metrics of all frames added so far.
    pub fn finish(&self) -> Report {
        let interp = self.config.interp;
        let by_t: Vec<ApAtTime> = self
            .by_time
            .iter()
            .map(|(key, acc)| {
                let r = acc.sde.average_precision(interp);
                ApAtTime { t_s: key.seconds(), sde_ap: r.ap, sde_apd: r.apd }
            })
            .collect();
        let at_zero =
            self.by_time.get(&TimeKey::of(0.0)).map(|acc| acc.sde.average_precision(interp));
        let iou = self.iou.average_precision(interp);
        let buckets = self
            .config
            .buckets
            .iter()
            .zip(&self.buckets)
            .map(|(b, acc)| BucketAp {
                min_m: b.min_m,
                max_m: b.max_m,
                sde_ap: acc.sde.average_precision(interp).ap,
                iou_ap: acc.iou.average_precision(interp).ap,
            })
            .collect();
        let by_class = self.has_class.then(|| {
            self.classes
                .iter()
                .map(|(name, acc)| {
                    let sde = acc.sde.average_precision(interp);
                    let iou = acc.iou.average_precision(interp);
                    (
                        name.clone(),
                        ClassAp {
                            sde_ap: sde.ap,
                            sde_apd: sde.apd,
                            iou_ap: iou.ap,
                            iou_apd: iou.apd,
                            n_ground_truth: acc.sde.n_ground_truth(),
                        },
                    )
                })
                .collect()
        });
        let collision = self
            .by_time
            .iter()
            .map(|(key, acc)| CollisionAtTime {
                t_s: key.seconds(),
                summary: acc.collision.summary(),
            })
            .collect();
        Report {
            n_frames: self.n_frames,
            n_ground_truth: self.n_ground_truth,
            n_detections: self.n_detections,
            sde_ap: at_zero.and_then(|r| r.ap),
            sde_apd: at_zero.and_then(|r| r.apd),
            iou_ap: iou.ap,
            iou_apd: iou.apd,
            ap_by_t: by_t,
            buckets,
            collision_by_t: collision,
            table1: table1(self.by_time.values().map(|acc| &acc.collision)),
            by_class,
            sde_summary: SdeSummary::of(&self.pair_sde),
        }
    }
}

/// The half extents of the scaled ego box along the ego's own axes, for a cheap collision
/// rejection: a shape whose support distance to the lateral line exceeds the half-width (or
/// to the longitudinal line the half-length) lies wholly beside (or ahead of or behind) the
/// box. The support distances are already known for every pair and time.
struct EgoReach {
    half_length: f64,
    half_width: f64,
}

impl EgoReach {
    fn new(length_m: f64, width_m: f64, ego_scale: f64) -> EgoReach {
        EgoReach {
            half_length: 0.5 * length_m * (1.0 + ego_scale),
            half_width: 0.5 * width_m * (1.0 + ego_scale),
        }
    }

    /// Whether the shape with support distances `sd` certainly misses the box. The margin
    /// (1e-9 relative) dwarfs the rounding between the support distances and the exact
    /// collision test, so a touching shape is always left to the exact test.
    fn separates(&self, sd: &SupportDistances) -> bool {
        let beyond = |d: f64, half: f64| d > half * (1.0 + 1e-9) + 1e-9;
        beyond(sd.lon, self.half_length) || beyond(sd.lat, self.half_width)
    }
}

/// A ground truth at one time: its motion, the ego seen through it, its support distances,
/// moved centre and APD weight.
struct GtAt {
    motion: RigidMotion,
    axes: EgoAxes,
    sd: SupportDistances,
    center: Vec2,
    weight: f64,
    collision: std::cell::OnceCell<bool>,
}

/// A detection at one time, moved with its anchor (metrics.md, exact rule 6).
struct DetAt {
    sd: SupportDistances,
    center: Vec2,
    weight: f64,
}

/// One frame at one ego time.
struct TimeView {
    gt: Vec<Option<GtAt>>,
    det: Vec<DetAt>,
    scores: Vec<f64>,
    gate_m: f64,
    delta_m: f64,
    /// Each ground truth's IoU threshold (its class's, else `iou_thr`).
    iou_thr: Vec<f64>,
}

/// `1 / d^beta` with `d = |lon(c)| + |lat(c)|` clamped below at `d_min` (metrics.md
/// "Matching and average precision").
fn apd_weight(own: &EgoAxes, c: Vec2, config: &Config) -> f64 {
    let (lon, lat) = own.coordinates(c);
    let d = (lon.abs() + lat.abs()).max(config.d_min_m);
    // An integer exponent (the default 3) by multiplication: pow costs more than the rest
    // of the weight, and the two agree to an ulp.
    if config.beta.fract() == 0.0 && config.beta.abs() <= 64.0 {
        1.0 / d.powi(config.beta as i32)
    } else {
        1.0 / d.powf(config.beta)
    }
}

impl TimeView {
    fn new(pf: &PreparedFrame<'_>, k: usize, ego: egolab_geom::Pose2, config: &Config) -> TimeView {
        let own = EgoAxes::at(ego);
        let gt: Vec<Option<GtAt>> = pf
            .gts
            .iter()
            .map(|g| {
                let motion = *g.motion(k)?;
                let axes = EgoAxes::seen_through(ego, &motion);
                let center = motion.apply(g.center());
                Some(GtAt {
                    motion,
                    axes,
                    sd: g.shape.support_distances(&axes),
                    center,
                    weight: apd_weight(&own, center, config),
                    collision: std::cell::OnceCell::new(),
                })
            })
            .collect();
        let det = pf
            .dets
            .iter()
            .map(|d| {
                let (motion, axes) = match d.anchor.and_then(|a| gt[a].as_ref()) {
                    Some(anchor) => (anchor.motion, anchor.axes),
                    None => (RigidMotion::Identity, own),
                };
                let center = motion.apply(d.center);
                DetAt {
                    sd: d.shape.support_distances(&axes),
                    center,
                    weight: apd_weight(&own, center, config),
                }
            })
            .collect();
        TimeView {
            gt,
            det,
            scores: pf.dets.iter().map(|d| d.det.score).collect(),
            gate_m: config.gate_m,
            delta_m: config.delta_m,
            iou_thr: pf
                .gts
                .iter()
                .map(|g| {
                    let by_class = g.gt.class.as_ref().and_then(|c| config.iou_thr_by_class.get(c));
                    by_class.copied().unwrap_or(config.iou_thr)
                })
                .collect(),
        }
    }

    fn sde(&self, det_idx: usize, gt_idx: usize) -> Sde {
        let g = self.gt[gt_idx].as_ref().expect("only alive ground truths are candidates");
        let d = &self.det[det_idx];
        Sde { lat: g.sd.lat - d.sd.lat, lon: g.sd.lon - d.sd.lon }
    }

    fn greedy(
        &self,
        dets: &[usize],
        gts: &[usize],
        criterion: Criterion,
        ious: &IouMemo<'_>,
    ) -> Vec<Outcome> {
        let det_center = |d: usize| self.det[d].center;
        let gt_center = |g: usize| self.gt[g].as_ref().map_or(Vec2::ZERO, |g| g.center);
        let judge: &dyn Judge = match criterion {
            Criterion::Sde => &SdeJudge(self),
            Criterion::Iou => &IouJudge { view: self, ious },
        };
        greedy_match(dets, gts, &det_center, &gt_center, self.gate_m, judge)
    }

    fn record(&self, acc: &mut ApAccumulator, outcomes: &[Outcome], gts: &[usize], seq: u64) {
        for &g in gts {
            acc.add_ground_truth(self.gt[g].as_ref().map_or(0.0, |g| g.weight));
        }
        for o in outcomes {
            let weight = match o.matched {
                Some(g) => self.gt[g].as_ref().map_or(0.0, |g| g.weight),
                None => self.det[o.det_idx].weight,
            };
            acc.add_detection(self.scores[o.det_idx], seq, o.det_idx, o.matched.is_some(), weight);
        }
    }

    fn record_both(
        &self,
        acc: &mut CriteriaAccumulator,
        dets: &[usize],
        gts: &[usize],
        ious: &IouMemo<'_>,
        seq: u64,
    ) {
        let sde = self.greedy(dets, gts, Criterion::Sde, ious);
        self.record(&mut acc.sde, &sde, gts, seq);
        let iou = self.greedy(dets, gts, Criterion::Iou, ious);
        self.record(&mut acc.iou, &iou, gts, seq);
    }
}

struct SdeJudge<'v>(&'v TimeView);

impl Judge for SdeJudge<'_> {
    fn key(&self, det_idx: usize, gt_idx: usize) -> f64 {
        self.0.sde(det_idx, gt_idx).value()
    }
    fn passes(&self, _det_idx: usize, _gt_idx: usize, sde: f64) -> bool {
        sde < self.0.delta_m
    }
}

struct IouJudge<'v, 'f> {
    view: &'v TimeView,
    ious: &'v IouMemo<'f>,
}

impl Judge for IouJudge<'_, '_> {
    fn key(&self, det_idx: usize, gt_idx: usize) -> f64 {
        let g = self.view.gt[gt_idx].as_ref().map_or(Vec2::ZERO, |g| g.center);
        distance(self.view.det[det_idx].center, g)
    }
    fn passes(&self, det_idx: usize, gt_idx: usize, _distance: f64) -> bool {
        self.ious.get(det_idx, gt_idx).is_some_and(|v| v >= self.view.iou_thr[gt_idx])
    }
}

/// IoU per (detection, ground truth) of a frame, computed at most once: the pairs, the IoU
/// matching, its buckets and classes ask for the same ones.
struct IouMemo<'f> {
    pf: &'f PreparedFrame<'f>,
    memo: RefCell<HashMap<(usize, usize), Option<f64>>>,
}

impl IouMemo<'_> {
    fn get(&self, det_idx: usize, gt_idx: usize) -> Option<f64> {
        *self
            .memo
            .borrow_mut()
            .entry((det_idx, gt_idx))
            .or_insert_with(|| self.pf.iou(det_idx, gt_idx))
    }
}
