//! The closed-loop part of the study (`egolab study --closed-loop`): every configuration, and
//! perfect perception as the reference, drives every episode in closed loop; per
//! configuration its outcomes, and how well each open-loop metric ranks the configurations by
//! them.
//!
//! # Choices
//! - Rates are over episodes: the share of episodes with at least one collision, phantom
//!   braking or hard braking; the excess collision rate counts only episodes that perfect
//!   perception drives without a collision (scripted traffic can hit even a perfect driver);
//!   each episode's least time to collision is summarised by its median and its nearest-rank
//!   10th percentile over episodes (episodes never closing on anything left out); progress
//!   by the mean.
//! - "Agreement" of a metric with an outcome is its rank correlation across the detector
//!   configurations, signed so that positive means "the better metric goes with the better
//!   outcome" (negated for collision, phantom-braking and hard-braking rates).
//! - The bootstrap resamples episodes (with replacement, the same resample for every
//!   configuration) and recomputes the outcomes; the open-loop metrics stay at their values on
//!   all episodes, which rest on many more cases (every frame) than the outcomes (one per
//!   episode). "SDE-APD ranks better than IoU-AP" is claimed for an outcome only where the
//!   95% interval of the difference of their agreements excludes 0, and the outcome can be
//!   ranked by (varies across configurations) in at least 95% of the resamples.

use super::Study;
use super::stats::{Interval, RESAMPLES};
use super::tables::{Cell, ClosedLoopTables, Table};
use crate::closed_loop::closed_loop_outcomes;
use crate::error::RunError;
use crate::plan::with_detector;
use egolab_metrics::Report;
use egolab_metrics::stats::{kendall, spearman};
use egolab_scenario::{
    Detector, PerceptionModel, Preset, Scenario, ScenarioFile, TrackerKind, draw,
};
use egolab_sim::closed_loop::Outcomes;
use egolab_sim::closed_loop::track::TrackingQuality;

/// Every episode's closed-loop outcomes (all scenarios, in order).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ClosedLoopOutcomes {
    /// With perfect perception, through the scenario's tracker.
    pub reference: Vec<Outcomes>,
    /// With perfect perception and no tracker (`ego.tracker.kind = "none"`): beside the
    /// reference, what the tracker itself changes.
    pub untracked_reference: Vec<Outcomes>,
    /// Per configuration of the study, in its order.
    pub per_configuration: Vec<Vec<Outcomes>>,
}

/// One episode's closed-loop outcomes.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub(crate) struct EpisodeOutcomes {
    pub reference: Outcomes,
    pub untracked_reference: Outcomes,
    pub per_configuration: Vec<Outcomes>,
}

/// Episode `episode_idx` of `file` (`scenario` resolved for it) driven in closed loop with
/// perfect perception and with each of `presets`.
pub(crate) fn episode(
    file: &ScenarioFile,
    scenario: &Scenario,
    presets: &[(Detector, Preset)],
    seed: u64,
    episode_idx: u64,
) -> Result<EpisodeOutcomes, RunError> {
    let mut perfect = scenario.clone();
    perfect.perception.model = PerceptionModel::GroundTruth;
    let mut untracked = perfect.clone();
    untracked.ego.tracker.kind = TrackerKind::None;
    let reference = closed_loop_outcomes(file, perfect, seed, episode_idx)?;
    let untracked_reference = closed_loop_outcomes(file, untracked, seed, episode_idx)?;
    let per_configuration = presets
        .iter()
        .map(|(detector, preset)| {
            let perceived = with_detector(scenario, detector, preset, seed, episode_idx)?;
            closed_loop_outcomes(file, perceived, seed, episode_idx)
        })
        .collect::<Result<_, _>>()?;
    Ok(EpisodeOutcomes { reference, untracked_reference, per_configuration })
}

/// An outcome measure over episodes (a configuration's and perfect perception's, each
/// counted `weights` times) and whether more of it is better.
struct Measure {
    name: &'static str,
    higher_is_better: bool,
    of: OutcomeOf,
}

/// A measure of a configuration's episodes, given perfect perception's and each episode's
/// weight.
type OutcomeOf = fn(&[Outcomes], &[Outcomes], &[u64]) -> Option<f64>;

/// An open-loop metric of a configuration's report.
type MetricOf = fn(&Report) -> Option<f64>;

/// The weighted share of episodes where `has(configuration's, reference's)`.
fn share(
    episodes: &[Outcomes],
    reference: &[Outcomes],
    weights: &[u64],
    has: fn(&Outcomes, &Outcomes) -> bool,
) -> Option<f64> {
    let total: u64 = weights.iter().sum();
    let with: u64 = episodes
        .iter()
        .zip(reference)
        .zip(weights)
        .filter(|((o, r), _)| has(o, r))
        .map(|(_, w)| w)
        .sum();
    (total > 0).then(|| with as f64 / total as f64)
}

/// Each episode's least time to collision, counted `weights` times (episodes that never close
/// on anything left out), sorted.
fn min_ttcs(episodes: &[Outcomes], weights: &[u64]) -> Vec<f64> {
    let mut values: Vec<f64> = episodes
        .iter()
        .zip(weights)
        .flat_map(|(o, &w)| {
            o.min_ttc.into_iter().flat_map(move |t| std::iter::repeat_n(t, w as usize))
        })
        .collect();
    values.sort_by(f64::total_cmp);
    values
}

const MEASURES: [Measure; 9] = [
    Measure {
        name: "collision_rate",
        higher_is_better: false,
        of: |o, r, w| share(o, r, w, |o, _| !o.collisions.is_empty()),
    },
    Measure {
        // nuPlan's classification: standing ego, rear-ends and in-lane side swipes excluded.
        name: "at_fault_collision_rate",
        higher_is_better: false,
        of: |o, r, w| share(o, r, w, |o, _| o.collisions.iter().any(|c| c.kind.at_fault())),
    },
    Measure {
        // What perception caused: a collision in an episode perfect perception drives clean.
        name: "excess_collision_rate",
        higher_is_better: false,
        of: |o, r, w| share(o, r, w, |o, r| !o.collisions.is_empty() && r.collisions.is_empty()),
    },
    Measure {
        name: "phantom_braking_rate",
        higher_is_better: false,
        of: |o, r, w| share(o, r, w, |o, _| o.phantom_braking() > 0),
    },
    Measure {
        name: "hard_braking_rate",
        higher_is_better: false,
        of: |o, r, w| share(o, r, w, |o, _| !o.hard_braking.is_empty()),
    },
    Measure {
        name: "min_ttc_median",
        higher_is_better: true,
        of: |o, _, w| egolab_metrics::stats::median(&min_ttcs(o, w)),
    },
    Measure {
        // The tail that matters: the nearest-rank 10th percentile.
        name: "min_ttc_p10",
        higher_is_better: true,
        of: |o, _, w| {
            let values = min_ttcs(o, w);
            let rank = (0.1 * values.len() as f64).ceil() as usize;
            values.get(rank.max(1) - 1).copied()
        },
    },
    Measure {
        name: "progress_mean",
        higher_is_better: true,
        of: |o, _, w| mean(o, w, |o| o.progress),
    },
    Measure {
        // nuPlan's closed-loop score, per episode (scores.rs), averaged.
        name: "score_mean",
        higher_is_better: true,
        of: |o, _, w| mean(o, w, |o| o.scores.score),
    },
];

/// The weighted mean of `of` over episodes.
fn mean(episodes: &[Outcomes], weights: &[u64], of: fn(&Outcomes) -> f64) -> Option<f64> {
    let total: u64 = weights.iter().sum();
    (total > 0).then(|| {
        episodes.iter().zip(weights).map(|(o, &w)| of(o) * w as f64).sum::<f64>() / total as f64
    })
}

/// The tracker's own quality over a configuration's episodes: CLEAR MOT's MOTA and MOTP,
/// the share of confirmed tracks on no road user, and identity switches per 1,000 matched
/// frames (all empty without a tracker).
const TRACKING: [(&str, QualityOf); 4] = [
    ("mota", TrackingQuality::mota),
    ("motp", TrackingQuality::motp),
    ("false_track_rate", TrackingQuality::false_track_rate),
    ("id_switches_per_1000", |q| {
        (q.matches > 0).then(|| 1000.0 * q.id_switches as f64 / q.matches as f64)
    }),
];

/// The share of the episodes with a goal (a CommonRoad planning problem's) that reached it
/// (`None`: none has one). Not ranked against the metrics: few studies have goals.
fn goal_reached_rate(episodes: &[Outcomes]) -> Option<f64> {
    let goals: Vec<bool> = episodes.iter().filter_map(|o| o.goal_reached).collect();
    (!goals.is_empty()).then(|| goals.iter().filter(|&&r| r).count() as f64 / goals.len() as f64)
}

/// A figure of the tracker's quality.
type QualityOf = fn(&TrackingQuality) -> Option<f64>;

/// The tracking counts summed over `episodes` (`None` when none ran a tracker).
fn tracking(episodes: &[Outcomes]) -> Option<TrackingQuality> {
    episodes.iter().filter_map(|o| o.tracking).reduce(|mut sum, q| {
        sum.add(&q);
        sum
    })
}

/// The open-loop metrics ranked against the outcomes: name and value from a report.
fn metrics() -> [(&'static str, MetricOf); 4] {
    [
        ("sde_apd", |r| r.sde_apd),
        ("sde_apd_2s", |r| r.ap_by_t.iter().find(|a| a.t_s == 2.0).and_then(|a| a.sde_apd)),
        ("iou_ap", |r| r.iou_ap),
        ("iou_apd", |r| r.iou_apd),
    ]
}

/// Each correlation's value on all episodes and over the resamples.
struct Correlations {
    /// [metric][measure] -> [kendall, spearman] agreements on all episodes.
    all: Vec<Vec<[Option<f64>; 2]>>,
    /// The same per resample.
    resampled: Vec<Vec<Vec<[Option<f64>; 2]>>>,
}

fn agreements(
    metric_values: &[Option<f64>],
    outcomes: &ClosedLoopOutcomes,
    weights: &[u64],
) -> Vec<[Option<f64>; 2]> {
    MEASURES
        .iter()
        .map(|m| {
            let (mut x, mut y) = (Vec::new(), Vec::new());
            for (metric, episodes) in metric_values.iter().zip(&outcomes.per_configuration) {
                let outcome = (m.of)(episodes, &outcomes.reference, weights);
                if let (Some(metric), Some(outcome)) = (metric, outcome) {
                    x.push(*metric);
                    y.push(if m.higher_is_better { outcome } else { -outcome });
                }
            }
            [kendall(&x, &y), spearman(&x, &y)]
        })
        .collect()
}

fn correlations(reports: &[Report], outcomes: &ClosedLoopOutcomes, seed: u64) -> Correlations {
    let n = outcomes.reference.len();
    let values: Vec<Vec<Option<f64>>> =
        metrics().iter().map(|(_, f)| reports.iter().map(f).collect()).collect();
    let ones = vec![1; n];
    let all = values.iter().map(|v| agreements(v, outcomes, &ones)).collect();
    let mut rng = draw::stream(seed, 0, "closed-loop");
    let mut resampled = Vec::new();
    if n > 0 {
        for _ in 0..RESAMPLES {
            let mut weights = vec![0u64; n];
            for _ in 0..n {
                weights[((draw::unit(&mut rng) * n as f64) as usize).min(n - 1)] += 1;
            }
            resampled.push(values.iter().map(|v| agreements(v, outcomes, &weights)).collect());
        }
    }
    Correlations { all, resampled }
}

fn interval(estimate: Option<f64>, values: impl Iterator<Item = Option<f64>>) -> Interval {
    super::stats::interval(estimate, values.flatten().collect())
}

/// The closed-loop tables: outcomes by configuration, rank agreements, SDE-APD against IoU-AP.
pub(crate) fn tables(
    study: &Study,
    reports: &[Report],
    outcomes: &ClosedLoopOutcomes,
    seed: u64,
) -> ClosedLoopTables {
    let metric_fns = metrics();
    let row = |name: String, episodes: &[Outcomes], report: Option<&Report>| {
        let ones = vec![1; episodes.len()];
        let mut cells = vec![Cell::Text(name), Cell::Count(episodes.len() as u64)];
        let measure = |m: &Measure| (m.of)(episodes, &outcomes.reference, &ones);
        cells.extend(MEASURES.iter().map(|m| Cell::Number(measure(m))));
        let quality = tracking(episodes);
        cells.extend(TRACKING.iter().map(|(_, f)| Cell::Number(quality.as_ref().and_then(f))));
        cells.push(Cell::Number(goal_reached_rate(episodes)));
        cells.extend(metric_fns.iter().map(|(_, f)| Cell::Number(report.and_then(f))));
        cells
    };
    let mut columns = vec!["configuration", "episodes"];
    columns.extend(MEASURES.iter().map(|m| m.name));
    columns.extend(TRACKING.iter().map(|(n, _)| *n));
    columns.push("goal_reached_rate");
    columns.extend(metric_fns.iter().map(|(n, _)| *n));
    let mut rows = vec![
        row("perfect perception".into(), &outcomes.reference, None),
        row("perfect perception, no tracker".into(), &outcomes.untracked_reference, None),
    ];
    for ((c, episodes), report) in
        study.configurations.iter().zip(&outcomes.per_configuration).zip(reports)
    {
        rows.push(row(c.name(), episodes, Some(report)));
    }
    let by_configuration = Table { name: "closed_loop", columns, rows };

    let corr = correlations(reports, outcomes, seed);
    let mut rank_rows = Vec::new();
    for (mi, (metric, _)) in metric_fns.iter().enumerate() {
        for (oi, m) in MEASURES.iter().enumerate() {
            let mut cells = vec![Cell::Text((*metric).into()), Cell::Text(m.name.into())];
            for k in 0..2 {
                let iv = interval(corr.all[mi][oi][k], corr.resampled.iter().map(|r| r[mi][oi][k]));
                cells.extend([
                    Cell::Number(iv.estimate),
                    Cell::Number(iv.low),
                    Cell::Number(iv.high),
                ]);
            }
            rank_rows.push(cells);
        }
    }
    let ranks = Table {
        name: "closed_loop_ranks",
        columns: vec![
            "metric",
            "outcome",
            "kendall",
            "kendall_low",
            "kendall_high",
            "spearman",
            "spearman_low",
            "spearman_high",
        ],
        rows: rank_rows,
    };

    // SDE-APD (index 0) against IoU-AP (index 2).
    let difference =
        |a: [Option<f64>; 2], b: [Option<f64>; 2], k: usize| a[k].zip(b[k]).map(|(a, b)| a - b);
    let mut versus_rows = Vec::new();
    for (oi, m) in MEASURES.iter().enumerate() {
        for (k, measure) in ["kendall", "spearman"].iter().enumerate() {
            let estimate = difference(corr.all[0][oi], corr.all[2][oi], k);
            let resampled: Vec<Option<f64>> =
                corr.resampled.iter().map(|r| difference(r[0][oi], r[2][oi], k)).collect();
            let undefined = resampled.iter().filter(|d| d.is_none()).count();
            let iv = interval(estimate, resampled.into_iter());
            // An outcome too rare to rank by in more than 5% of the resamples supports no claim.
            let verdict = match (iv.low, iv.high) {
                _ if undefined * 20 > RESAMPLES => "no claim (too few events)",
                (Some(low), _) if low > 0.0 => "SDE-APD ranks better",
                (_, Some(high)) if high < 0.0 => "IoU-AP ranks better",
                _ => "no claim (the interval includes 0)",
            };
            versus_rows.push(vec![
                Cell::Text(m.name.into()),
                Cell::Text((*measure).into()),
                Cell::Number(iv.estimate),
                Cell::Number(iv.low),
                Cell::Number(iv.high),
                Cell::Text(verdict.into()),
            ]);
        }
    }
    let versus = Table {
        name: "closed_loop_sde_vs_iou",
        columns: vec!["outcome", "correlation", "difference", "low", "high", "verdict"],
        rows: versus_rows,
    };
    ClosedLoopTables { by_configuration, ranks, sde_vs_iou: versus }
}

#[cfg(test)]
mod tests {
    use super::*;
    use egolab_sim::closed_loop::{Collision, CollisionKind, Scores};

    fn episode(ttc: Option<f64>, collided: bool) -> Outcomes {
        Outcomes {
            collisions: if collided {
                vec![Collision {
                    t: 1.0,
                    other: 1,
                    relative_speed: 2.0,
                    kind: CollisionKind::StoppedTrack,
                }]
            } else {
                Vec::new()
            },
            hard_braking: Vec::new(),
            min_ttc: ttc,
            min_distance: None,
            progress: 10.0,
            max_jerk: 0.0,
            tracking: None,
            scores: Scores {
                no_at_fault_collisions: if collided { 0.0 } else { 1.0 },
                drivable_area: 1.0,
                driving_direction: 1.0,
                making_progress: 1.0,
                progress_ratio: 1.0,
                ttc_within_bound: 1.0,
                speed_limit: 1.0,
                comfortable: 1.0,
                score: if collided { 0.0 } else { 1.0 },
            },
            goal_reached: None,
        }
    }

    fn measure(name: &str) -> &'static Measure {
        MEASURES.iter().find(|m| m.name == name).unwrap()
    }

    #[test]
    fn measures_count_episodes_and_summarise_the_least_times_to_collision() {
        // Ten episodes with least TTCs 1..=10 s; the configuration collides in episodes 0 and
        // 1, perfect perception in episode 1 only.
        let config: Vec<Outcomes> = (1..=10).map(|k| episode(Some(k as f64), k <= 2)).collect();
        let reference: Vec<Outcomes> = (1..=10).map(|k| episode(None, k == 2)).collect();
        let ones = vec![1; 10];
        let of = |name: &str, w: &[u64]| (measure(name).of)(&config, &reference, w);
        assert_eq!(of("collision_rate", &ones), Some(0.2));
        assert_eq!(of("excess_collision_rate", &ones), Some(0.1));
        assert_eq!(of("min_ttc_median", &ones), Some(5.5));
        // Nearest rank: ceil(0.1 * 10) = 1st of the sorted values.
        assert_eq!(of("min_ttc_p10", &ones), Some(1.0));
        // Weights count episodes that many times: episode 9 (TTC 10 s) three times, the rest
        // none: every measure is that episode's.
        let mut w = vec![0; 10];
        w[9] = 3;
        assert_eq!(of("collision_rate", &w), Some(0.0));
        assert_eq!(of("min_ttc_p10", &w), Some(10.0));
        assert_eq!(of("progress_mean", &w), Some(10.0));
        // Episodes 0 and 1 collide (at fault) and score 0, the other eight 1.
        assert_eq!(of("at_fault_collision_rate", &ones), Some(0.2));
        assert_eq!(of("score_mean", &ones), Some(0.8));
    }
}
