//! What the study's curves rest on (issue 19): the primary configuration's collision cases by
//! encounter type and by the object's distance at t = 0, the objects that make them, and
//! Fig. 4 (mSDE@t of the objects near the ego, by representation).
//!
//! The encounter type is read off a frame's own poses, not from the scenario, so a recorded
//! scene (CommonRoad) or a generated one is broken down the same way as a scripted one.

use super::stats::CollisionSums;
use super::tables::{Cell, Table, num, text};
use super::{Study, TimeKey};
use egolab_geom::{Vec2, wrap_angle};
use egolab_metrics::{CollisionCase, Ego, GroundTruth, PairResult};
use egolab_scenario::BUCKETS;
use std::collections::BTreeMap;
use std::f64::consts::FRAC_PI_4;

/// Half the width of the ego's lane, metres: the default lane width (3.5 m) halved. An object
/// whose centre lies within this of the ego's heading line is in the ego's lane.
pub const LANE_HALF_M: f64 = 1.75;

/// Below this speed over the frame's first step an object counts as standing, m/s.
pub const STANDING_MPS: f64 = 0.5;

/// Fig. 4's range: objects whose centre lies within this of the ego at t = 0 (Table 2's first
/// two buckets, [0, 10) m: the paper's Fig. 4 stands beside Table 2 and names its range).
pub const NEAR_M: f64 = 10.0;

/// What an object is to the ego in one frame, from the poses at t = 0 and later, in the ego's
/// frame at t = 0 (x ahead, y left).
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
pub enum Encounter {
    /// Moving ahead in the ego's lane, the same way.
    Lead,
    /// Standing ahead in the ego's lane: a queue, or a car stopped at a line, that the ego
    /// closes on.
    Queue,
    /// Standing outside the ego's lane: parked, or waiting in another lane.
    Parked,
    /// Moving the same way outside the ego's lane at t = 0 and in it (in the ego's frame of
    /// that time) at a later time of the frame.
    CutIn,
    /// Heading against the ego (more than 135 degrees off).
    Oncoming,
    /// Heading across the ego (45 to 135 degrees off).
    Crossing,
    /// Moving the same way in another lane, and staying out of the ego's.
    Adjacent,
    /// Moving the same way in the ego's lane, behind it.
    Behind,
}

impl Encounter {
    /// Every type, in report order.
    pub const ALL: [Encounter; 8] = [
        Encounter::Lead,
        Encounter::Queue,
        Encounter::Parked,
        Encounter::CutIn,
        Encounter::Oncoming,
        Encounter::Crossing,
        Encounter::Adjacent,
        Encounter::Behind,
    ];

    /// How reports name it.
    pub fn name(self) -> &'static str {
        match self {
            Encounter::Lead => "lead",
            Encounter::Queue => "queue",
            Encounter::Parked => "parked",
            Encounter::CutIn => "cut-in",
            Encounter::Oncoming => "oncoming",
            Encounter::Crossing => "crossing",
            Encounter::Adjacent => "adjacent",
            Encounter::Behind => "behind",
        }
    }

    /// `gt`'s encounter with `ego` in one frame. An object with poses at t = 0 only stands.
    pub fn of(ego: &Ego, gt: &GroundTruth) -> Encounter {
        let ego0 = ego.poses[0].pose;
        let pose0 = gt.poses.first().map_or(gt.bbox.pose(), |p| p.pose);
        let speed = match (gt.poses.first(), gt.poses.get(1)) {
            (Some(a), Some(b)) => (b.pose.position - a.pose.position).length() / (b.t_s - a.t_s),
            _ => 0.0,
        };
        let at = ego0.to_local(pose0.position);
        let in_lane = |p: Vec2| p.y.abs() < LANE_HALF_M;
        if speed < STANDING_MPS {
            return if in_lane(at) && at.x > 0.0 { Encounter::Queue } else { Encounter::Parked };
        }
        let turn = wrap_angle(pose0.theta - ego0.theta).abs();
        if turn > 3.0 * FRAC_PI_4 {
            return Encounter::Oncoming;
        }
        if turn > FRAC_PI_4 {
            return Encounter::Crossing;
        }
        if in_lane(at) {
            return if at.x > 0.0 { Encounter::Lead } else { Encounter::Behind };
        }
        let enters = gt
            .poses
            .iter()
            .zip(&ego.poses)
            .skip(1)
            .any(|(g, e)| in_lane(e.pose.to_local(g.pose.position)));
        if enters { Encounter::CutIn } else { Encounter::Adjacent }
    }
}

/// One road user's part of the collision cases.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Contribution {
    /// Its collision cases.
    pub cases: u64,
    /// The episodes in which it has any.
    pub episodes: u64,
}

/// The primary configuration's breakdown of its collision cases, summed over episodes.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Breakdown {
    /// Collision sums by encounter type and time.
    pub by_encounter: BTreeMap<(Encounter, TimeKey), CollisionSums>,
    /// By Table 2's distance bucket at t = 0 (index into `BUCKETS`; beyond the last: its
    /// length) and time.
    pub by_distance: BTreeMap<(usize, TimeKey), CollisionSums>,
    /// Per road user of a scenario (scenario, object id: a scripted role, over every episode it
    /// appears in): its collision cases (pair-times that are TP, FP or FN) and the episodes
    /// with any.
    pub contributors: BTreeMap<(String, String), Contribution>,
}

impl Breakdown {
    /// Adds one frame of one episode's scored pairs: `encounters` and `buckets` per ground
    /// truth of the frame.
    pub fn add(
        &mut self,
        scenario: &str,
        ground_truth: &[GroundTruth],
        pairs: &[PairResult],
        (encounters, buckets): (&[Encounter], &[usize]),
    ) {
        for pair in pairs {
            let mut cases = 0;
            for at in &pair.by_t {
                let case = CollisionCase::of(at.gt_collision, at.pred_collision);
                let t = TimeKey::of(at.t_s);
                let sde = at.sde.value();
                let e = encounters[pair.gt_idx];
                self.by_encounter.entry((e, t)).or_default().add(case, pair.iou, sde);
                let b = buckets[pair.gt_idx];
                self.by_distance.entry((b, t)).or_default().add(case, pair.iou, sde);
                cases += u64::from(case != CollisionCase::TrueNegative);
            }
            if cases > 0 {
                let id = ground_truth[pair.gt_idx].id.clone();
                let c = self.contributors.entry((scenario.to_owned(), id)).or_default();
                c.cases += cases;
                c.episodes = 1;
            }
        }
    }

    /// Appends `later`'s sums.
    pub fn merge(&mut self, later: Breakdown) {
        for (key, sums) in later.by_encounter {
            self.by_encounter.entry(key).or_default().add_all(&sums);
        }
        for (key, sums) in later.by_distance {
            self.by_distance.entry(key).or_default().add_all(&sums);
        }
        for (key, c) in later.contributors {
            let mine = self.contributors.entry(key).or_default();
            mine.cases += c.cases;
            mine.episodes += c.episodes;
        }
    }

    /// Collision cases over every road user.
    pub fn cases(&self) -> u64 {
        self.contributors.values().map(|c| c.cases).sum()
    }

    /// The road users, most collision cases first (ties in (scenario, id) order).
    pub fn ranked(&self) -> Vec<(&(String, String), &Contribution)> {
        let mut ranked: Vec<_> = self.contributors.iter().collect();
        ranked.sort_by(|a, b| b.1.cases.cmp(&a.1.cases).then(a.0.cmp(b.0)));
        ranked
    }

    /// The road user with the most collision cases and its share of them all, `None` without
    /// cases.
    pub fn largest_contributor(&self) -> Option<(&(String, String), f64)> {
        let total = self.cases();
        self.ranked().first().map(|(key, c)| (*key, c.cases as f64 / total as f64))
    }
}

/// A pooled mean's change from t = 0 to a later time, split by encounter type (a shift-share
/// split): `within` is the sum over the types with cases at both times of their share of the
/// later cases times their own mean's change, `mix` the rest, the part that comes from which
/// types make the cases. Fig. 3's curves pool every type, so a CDA that falls only because the
/// cases move from a type seen well to one seen badly shows as `mix`; the paper's reading of
/// its Fig. 3 (the objects that come close later were farther at t = 0, so seen worse) is a
/// change `within`.
#[derive(Clone, Debug, PartialEq)]
pub struct Split {
    /// The pooled mean at t = 0 and at the later time.
    pub from: f64,
    pub to: f64,
    /// The part of `to - from` that comes from the mix of types.
    pub mix: f64,
    /// The part that comes from the means within types.
    pub within: f64,
    /// Each type's share of the cases at t = 0 and at the later time, in report order.
    pub shares: Vec<(Encounter, f64, f64)>,
}

impl Breakdown {
    /// `mean`'s [`Split`] from t = 0 to `later`; `None` when either time has no cases.
    pub fn split(
        &self,
        later: TimeKey,
        mean: impl Fn(&CollisionSums) -> Option<f64>,
    ) -> Option<Split> {
        let at = |t: TimeKey| -> (CollisionSums, Vec<Option<&CollisionSums>>) {
            let each: Vec<_> =
                Encounter::ALL.iter().map(|e| self.by_encounter.get(&(*e, t))).collect();
            let mut all = CollisionSums::default();
            each.iter().flatten().for_each(|s| all.add_all(s));
            (all, each)
        };
        let (all0, each0) = at(TimeKey::of(0.0));
        let (all1, each1) = at(later);
        let (from, to) = (mean(&all0)?, mean(&all1)?);
        let share = |s: Option<&CollisionSums>, all: &CollisionSums| {
            s.map_or(0.0, |s| s.cases() as f64 / all.cases() as f64)
        };
        let mut within = 0.0;
        let mut shares = Vec::new();
        for (k, e) in Encounter::ALL.iter().enumerate() {
            let (w0, w1) = (share(each0[k], &all0), share(each1[k], &all1));
            if let (Some(m0), Some(m1)) = (each0[k].and_then(&mean), each1[k].and_then(&mean)) {
                within += w1 * (m1 - m0);
            }
            shares.push((*e, w0, w1));
        }
        Some(Split { from, to, mix: to - from - within, within, shares })
    }
}

/// Fig. 4's sums of one configuration: SDE@t of the pairs whose object lies within [`NEAR_M`]
/// of the ego at t = 0, by time: (sum, pairs).
pub type NearCurve = BTreeMap<TimeKey, (f64, u64)>;

/// How many objects [`contributors`] lists.
pub const CONTRIBUTORS_LISTED: usize = 20;

/// Fig. 4's table: every configuration's mSDE@t of the objects within [`NEAR_M`] at t = 0, with
/// the pair-times behind each value, up to `horizon`.
pub fn fig4(names: &[String], study: &Study, horizon: Option<TimeKey>) -> Table {
    let mut rows = Vec::new();
    for (name, result) in names.iter().zip(&study.results) {
        for (t, &(sum, n)) in result.near.iter().filter(|(t, _)| Some(**t) <= horizon) {
            rows.push(vec![
                text(name),
                num(Some(t.seconds())),
                Cell::Count(n),
                num((n > 0).then(|| sum / n as f64)),
            ]);
        }
    }
    Table { name: "fig4", columns: vec!["configuration", "t", "pair_times", "msde"], rows }
}

/// The columns of a row of collision sums.
const SUMS_COLUMNS: [&str; 7] = ["pair_times", "tp", "fp", "fn", "cda", "miou", "msde"];

fn sums_cells(sums: &CollisionSums) -> [Cell; 7] {
    [
        Cell::Count(sums.pairs),
        Cell::Count(sums.tp),
        Cell::Count(sums.fp),
        Cell::Count(sums.fn_),
        num(sums.cda()),
        num(sums.miou()),
        num(sums.msde()),
    ]
}

/// A breakdown's table: one row per (group, time) up to `horizon`, the group named by `name`.
fn by_group<K: Copy>(
    table: &'static str,
    group: &'static str,
    sums: Option<&BTreeMap<(K, TimeKey), CollisionSums>>,
    name: impl Fn(K) -> String,
    horizon: Option<TimeKey>,
) -> Table {
    let rows = sums
        .into_iter()
        .flatten()
        .filter(|((_, t), _)| Some(*t) <= horizon)
        .map(|((k, t), s)| {
            let mut row = vec![Cell::Text(name(*k)), num(Some(t.seconds()))];
            row.extend(sums_cells(s));
            row
        })
        .collect();
    let mut columns = vec![group, "t"];
    columns.extend(SUMS_COLUMNS);
    Table { name: table, columns, rows }
}

/// The primary configuration's collision sums by encounter type and time.
pub fn encounters(study: &Study, horizon: Option<TimeKey>) -> Table {
    let sums = study.results[0].breakdown.as_ref().map(|b| &b.by_encounter);
    by_group("encounters", "encounter", sums, |e: Encounter| e.name().to_owned(), horizon)
}

/// How reports name a distance bucket at t = 0 (an index into `BUCKETS`; its length: beyond
/// the last).
pub fn distance_name(bucket: usize) -> String {
    match BUCKETS.get(bucket) {
        Some([lo, hi]) => format!("[{lo}, {hi}) m"),
        None => format!("{} m and beyond", BUCKETS[BUCKETS.len() - 1][1]),
    }
}

/// The primary configuration's collision sums by the object's distance at t = 0 and time.
pub fn distances(study: &Study, horizon: Option<TimeKey>) -> Table {
    let sums = study.results[0].breakdown.as_ref().map(|b| &b.by_distance);
    by_group("distances", "distance_t0", sums, distance_name, horizon)
}

/// The [`CONTRIBUTORS_LISTED`] road users with the most collision cases of the primary
/// configuration (all times, all episodes), most first, with the episodes they have cases in
/// and their share of all cases.
pub fn contributors(study: &Study) -> Table {
    let mut rows = Vec::new();
    if let Some(b) = &study.results[0].breakdown {
        let total = b.cases();
        for ((scenario, id), c) in b.ranked().into_iter().take(CONTRIBUTORS_LISTED) {
            rows.push(vec![
                text(scenario),
                text(id),
                Cell::Count(c.episodes),
                Cell::Count(c.cases),
                num(Some(c.cases as f64 / total as f64)),
            ]);
        }
    }
    Table {
        name: "contributors",
        columns: vec!["scenario", "object", "episodes", "collision_cases", "share"],
        rows,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use egolab_geom::{Box2, Pose2};
    use egolab_metrics::TimedPose;

    /// The ego at the origin heading +x at 10 m/s, poses at t = 0 and 1 s.
    fn ego() -> Ego {
        let at = |t: f64| TimedPose { t_s: t, pose: Pose2::new(10.0 * t, 0.0, 0.0) };
        Ego { length_m: 4.5, width_m: 1.8, poses: vec![at(0.0), at(1.0)] }
    }

    /// An object at (x, y) heading `theta` at t = 0, at (x1, y1) at t = 1 s.
    fn object((x, y, theta): (f64, f64, f64), (x1, y1): (f64, f64)) -> GroundTruth {
        let bbox = Box2::new(Vec2::new(x, y), 4.5, 1.8, theta).unwrap();
        let poses = vec![
            TimedPose { t_s: 0.0, pose: Pose2::new(x, y, theta) },
            TimedPose { t_s: 1.0, pose: Pose2::new(x1, y1, theta) },
        ];
        GroundTruth { id: "o".into(), class: None, bbox, boundary: None, poses }
    }

    #[test]
    fn each_encounter_is_told_from_the_poses() {
        use Encounter::*;
        let pi = std::f64::consts::PI;
        let cases = [
            // 20 m ahead in the lane at 8 m/s; standing there (0.3 m in 1 s: below 0.5 m/s).
            (object((20.0, 0.5, 0.0), (28.0, 0.5)), Lead),
            (object((20.0, -1.0, 0.0), (20.3, -1.0)), Queue),
            // Standing 3 m to the right (beyond the lane's half width 1.75 m).
            (object((20.0, -3.0, 0.0), (20.0, -3.0)), Parked),
            // 3.5 m to the left at t = 0; at t = 1 s at (27, 1.5), 1.5 m off the ego's line
            // (the ego has moved to x = 10 along it): it has entered the lane.
            (object((20.0, 3.5, 0.0), (27.0, 1.5)), CutIn),
            // The same way at 3.5 m, staying there.
            (object((20.0, 3.5, 0.0), (28.0, 3.5)), Adjacent),
            // Heading against the ego (170 degrees) and across it (90 degrees).
            (object((40.0, 3.5, 170f64.to_radians()), (30.0, 3.5)), Oncoming),
            (object((30.0, 10.0, -pi / 2.0), (30.0, 2.0)), Crossing),
            // 10 m behind in the lane.
            (object((-10.0, 0.0, 0.0), (0.0, 0.0)), Behind),
        ];
        for (gt, want) in cases {
            assert_eq!(Encounter::of(&ego(), &gt), want, "{:?}", gt.poses[0]);
        }
    }

    #[test]
    fn an_object_seen_at_t_0_only_stands() {
        let mut gt = object((20.0, 0.0, 0.0), (30.0, 0.0));
        gt.poses.clear();
        assert_eq!(Encounter::of(&ego(), &gt), Encounter::Queue);
    }

    #[test]
    fn a_change_of_cda_splits_into_mix_and_within() {
        // At t = 0: 8 parked cases, 6 TP (CDA 0.75), and 2 adjacent, 1 TP (0.5): pooled 7 / 10.
        // At t = 5 s: 2 parked, 1 TP (0.5), and 8 adjacent, 4 TP (0.5): pooled 5 / 10 = 0.5.
        // Within: 0.2 x (0.5 - 0.75) + 0.8 x (0.5 - 0.5) = -0.05; mix: -0.2 - (-0.05) = -0.15.
        let sums =
            |tp: u64, fp: u64| CollisionSums { pairs: tp + fp, tp, fp, ..Default::default() };
        let mut b = Breakdown::default();
        let (t0, t5) = (TimeKey::of(0.0), TimeKey::of(5.0));
        b.by_encounter.insert((Encounter::Parked, t0), sums(6, 2));
        b.by_encounter.insert((Encounter::Adjacent, t0), sums(1, 1));
        b.by_encounter.insert((Encounter::Parked, t5), sums(1, 1));
        b.by_encounter.insert((Encounter::Adjacent, t5), sums(4, 4));
        let s = b.split(t5, CollisionSums::cda).unwrap();
        assert!((s.from - 0.7).abs() < 1e-12 && (s.to - 0.5).abs() < 1e-12, "{s:?}");
        assert!((s.within + 0.05).abs() < 1e-12, "{s:?}");
        assert!((s.mix + 0.15).abs() < 1e-12, "{s:?}");
        let parked = s.shares.iter().find(|x| x.0 == Encounter::Parked).unwrap();
        assert!((parked.1 - 0.8).abs() < 1e-12 && (parked.2 - 0.2).abs() < 1e-12);
        assert!(b.split(TimeKey::of(9.0), CollisionSums::cda).is_none());
    }

    #[test]
    fn the_largest_contributor_and_its_share() {
        // Road users a, b, c with 6, 3 and 1 cases: a makes 60% of them; merging another
        // episode in which a has 4 more makes it 10 of 14, in 2 episodes.
        let mut b = Breakdown::default();
        for (id, n) in [("b", 3), ("a", 6), ("c", 1)] {
            b.contributors.insert(("s".into(), id.into()), Contribution { cases: n, episodes: 1 });
        }
        let (key, share) = b.largest_contributor().unwrap();
        assert_eq!(key.1, "a");
        assert!((share - 0.6).abs() < 1e-12);
        assert_eq!(b.cases(), 10);
        let mut later = Breakdown::default();
        later.contributors.insert(("s".into(), "a".into()), Contribution { cases: 4, episodes: 1 });
        b.merge(later);
        let (_, share) = b.largest_contributor().unwrap();
        assert!((share - 10.0 / 14.0).abs() < 1e-12);
        assert_eq!(b.contributors[&("s".into(), "a".into())].episodes, 2);
        assert!(Breakdown::default().largest_contributor().is_none());
    }
}
