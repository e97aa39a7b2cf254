//! Regression checks: a scenario's expectations on metric behaviour, evaluated on a study of
//! the detector configurations they name.
//!
//! # Choices
//! - An expectation's value comes from the same numbers as the study report: the
//!   configuration's `egolab.metrics/1` aggregate and the study's Table 2 buckets, over the
//!   file's episodes and seed.
//! - The cases behind a value: ground truths for SDE-AP, SDE-APD, IoU-AP and IoU-APD (of the
//!   class, with `class`); known
//!   pairs at t = 0 in the bucket for a bucketed AP and for Table 2; collision cases
//!   (TP + FP + FN) at t for CDA, mIoU, mSDE and the counts; the TP (or FP and FN) cases of
//!   all times for Table 1; known pairs at t = 0 for the SDE composition. With `than`, the
//!   fewer of the two configurations'.
//! - A value that is undefined (no cases) is insufficient evidence, never a pass; so is one
//!   over fewer than `min_cases` cases, whatever its value.
//! - Times are matched to the evaluation times within 1e-9 relative, as the reader checked
//!   them (`at` is a multiple of `timing.eval_step`).
//! - The sweep rows (`delta`, `beta`) are the study's `sweep_delta` and `sweep_beta` values of
//!   the configuration; their cases are its ground truths.
//! - Fig. 3's correlations are the configuration's own (the report shows the primary one's):
//!   the same default IoU regions, the same bootstrap seed (the file's) and streams, so the
//!   report's `fig3_correlations` row of a primary configuration is what a check reads. Their
//!   cases are the times correlated (CDA and the metric both defined): a correlation over
//!   fewer than 3 is not worth a bound, but `min_cases` is the user's to set.

use crate::correlation::{
    Against, Configuration, Curve, Interval, StudyOptions, bootstrap, bootstrap_seed, points, study,
};
use crate::run::RunError;
use egolab_metrics::Report;
use egolab_scenario::{
    BETAS, BUCKETS, DELTAS, Expectation, PerceptionModel, ScenarioFile, Subject,
};

/// What became of one expectation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// The value lies within the bounds.
    Pass,
    /// It does not.
    Fail,
    /// Too few cases behind the value (or none: undefined).
    InsufficientEvidence,
}

impl Status {
    /// How tables and files name it.
    pub fn label(self) -> &'static str {
        match self {
            Status::Pass => "pass",
            Status::Fail => "fail",
            Status::InsufficientEvidence => "insufficient evidence",
        }
    }
}

/// One expectation, evaluated.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// Its name (given, or built from its fields).
    pub name: String,
    /// Where it is written: `file:line`.
    pub location: String,
    /// The value (or difference); `None` when undefined.
    pub value: Option<f64>,
    /// The bounds as text, tolerance included: `>= 0.85`, `in [0.1, 0.2]`.
    pub bound: String,
    /// Cases behind the value.
    pub cases: u64,
    /// The fewest allowed.
    pub min_cases: u64,
    /// The verdict.
    pub status: Status,
}

/// A scenario's expectations, evaluated, and each configuration's headline metrics (what a
/// baseline comparison reads).
#[derive(Clone, Debug, PartialEq)]
pub struct FileCheck {
    /// The file as named.
    pub path: String,
    /// The scenario's name.
    pub name: String,
    /// In file order.
    pub outcomes: Vec<Outcome>,
    /// Per configuration, in the order first named.
    pub headline: Vec<Headline>,
}

/// One configuration's headline metrics (what a baseline comparison reads beyond the
/// expectations' own values).
#[derive(Clone, Debug, PartialEq)]
pub struct Headline {
    /// The configuration's name: "pvrcnn-like box".
    pub configuration: String,
    /// (metric, value) in a fixed order.
    pub metrics: Vec<(&'static str, Option<f64>)>,
}

fn configuration(subject: &Subject) -> Configuration {
    Configuration { preset: subject.preset.clone(), shape: subject.shape }
}

/// Evaluate `file`'s expectations (`None` when it has none) on a study of every configuration
/// they name, with the file's seed and its episodes (or `episodes`); `progress` is called once
/// per finished episode.
pub fn check_file(
    file: &ScenarioFile,
    episodes: Option<u64>,
    progress: Option<&(dyn Fn() + Sync)>,
) -> Result<Option<FileCheck>, RunError> {
    let expectations = file.expectations();
    if expectations.is_empty() {
        return Ok(None);
    }
    let own = match file.perception_model() {
        PerceptionModel::Detector(d) => {
            Some(Configuration { preset: d.preset.clone(), shape: d.shape })
        }
        PerceptionModel::GroundTruth => None,
    };
    let subject = |e: &Expectation| {
        e.detector.as_ref().map(configuration).or_else(|| own.clone()).expect(
            "the reader refuses an expectation without a detector when the model is the truth",
        )
    };
    let mut configurations: Vec<Configuration> = Vec::new();
    for e in expectations {
        for c in [Some(subject(e)), e.than.as_ref().map(configuration)].into_iter().flatten() {
            if !configurations.contains(&c) {
                configurations.push(c);
            }
        }
    }
    let options = StudyOptions {
        episodes,
        seed: None,
        configurations: &configurations,
        records: false,
        progress,
        closed_loop: false,
    };
    let study = study(&[(file, "")], options)?;
    let seed = bootstrap_seed(&study);
    let scored: Vec<Scored<'_>> = study
        .results
        .iter()
        .map(|r| Scored {
            report: r.evaluation.finish(),
            buckets: &r.buckets,
            sweeps: r.sweeps.as_ref().map(|s| {
                (
                    s.delta.iter().map(|e| e.finish()).collect(),
                    s.beta.iter().map(|e| e.finish()).collect(),
                )
            }),
            curves: &r.curves,
            seed,
            fig3: Default::default(),
        })
        .collect();
    let of =
        |c: &Configuration| &scored[configurations.iter().position(|x| x == c).expect("added")];
    let outcomes = expectations
        .iter()
        .enumerate()
        .map(|(idx, e)| {
            let (mut value, mut cases) = of(&subject(e)).value(e);
            if let Some(than) = &e.than {
                let (other, other_cases) = of(&configuration(than)).value(e);
                value = value.zip(other).map(|(a, b)| a - b);
                cases = cases.min(other_cases);
            }
            let (lo, hi) = (e.min.map(|m| m - e.tolerance), e.max.map(|m| m + e.tolerance));
            let status = match value {
                _ if cases < e.min_cases => Status::InsufficientEvidence,
                None => Status::InsufficientEvidence,
                Some(v) if lo.is_some_and(|lo| v < lo) || hi.is_some_and(|hi| v > hi) => {
                    Status::Fail
                }
                Some(_) => Status::Pass,
            };
            let problem = file.source().problem_at(&format!("expect[{idx}]"), "");
            let location = problem.location.map_or_else(
                || file.source().name().to_owned(),
                |l| format!("{}:{}", l.file, l.line),
            );
            Outcome {
                name: e.name.clone().unwrap_or_else(|| describe(e, &subject(e))),
                location,
                value,
                bound: match (lo, hi) {
                    (Some(lo), Some(hi)) => format!("in [{lo}, {hi}]"),
                    (Some(lo), None) => format!(">= {lo}"),
                    (None, Some(hi)) => format!("<= {hi}"),
                    (None, None) => {
                        unreachable!("the reader refuses an expectation without bounds")
                    }
                },
                cases,
                min_cases: e.min_cases,
                status,
            }
        })
        .collect();
    let headline = configurations
        .iter()
        .zip(&scored)
        .map(|(c, s)| Headline { configuration: c.name(), metrics: s.headline() })
        .collect();
    Ok(Some(FileCheck {
        path: file.source().name().to_owned(),
        name: file.name(),
        outcomes,
        headline,
    }))
}

/// `sde_apd@2s of pvrcnn-like box`, `sde_ap in [0, 5) m of a box minus b box`.
fn describe(e: &Expectation, subject: &Configuration) -> String {
    let mut s = e.metric.clone();
    if e.at != 0.0 {
        s.push_str(&format!("@{}s", e.at));
    }
    if let Some([lo, hi]) = e.bucket {
        s.push_str(&format!(" in [{lo}, {hi}) m"));
    }
    if let Some(delta) = e.delta {
        s.push_str(&format!(" at delta {delta} m"));
    }
    if let Some(beta) = e.beta {
        s.push_str(&format!(" at beta {beta}"));
    }
    if let Some(class) = &e.class {
        s.push_str(&format!(" of {class}s"));
    }
    s.push_str(&format!(" of {}", subject.name()));
    if let Some(than) = &e.than {
        s.push_str(&format!(" minus {}", configuration(than).name()));
    }
    s
}

/// The report of the sweep row `row` of `values` (the reader checked it is one).
fn sweep_row<'r>(reports: &'r [Report], values: &[f64], row: f64) -> Option<&'r Report> {
    reports.get(values.iter().position(|v| *v == row).expect("the reader checked it"))
}

/// One configuration's numbers: its aggregate report, Table 2's (sum, pairs) by bucket, the
/// sweeps' reports (delta, beta; box representations) and the per-episode collision curves
/// Fig. 3's correlations are bootstrapped from, with the bootstrap's seed.
struct Scored<'a> {
    report: Report,
    buckets: &'a [(f64, u64); 4],
    sweeps: Option<(Vec<Report>, Vec<Report>)>,
    curves: &'a [Curve],
    seed: u64,
    /// Fig. 3's [Pearson, Spearman] with their intervals and the times behind them, for
    /// mSDE@t and mIoU: bootstrapped once, however many expectations read them.
    fig3: [std::cell::OnceCell<([Interval; 2], u64)>; 2],
}

impl Scored<'_> {
    /// The headline metrics a baseline comparison reads.
    fn headline(&self) -> Vec<(&'static str, Option<f64>)> {
        let r = &self.report;
        let at_zero = r.collision_by_t.first().filter(|c| c.t_s == 0.0);
        vec![
            ("sde_ap", r.sde_ap),
            ("sde_apd", r.sde_apd),
            ("iou_ap", r.iou_ap),
            ("iou_apd", r.iou_apd),
            ("sde_mean", r.sde_summary.sde_mean),
            ("cda", at_zero.and_then(|c| c.summary.cda)),
        ]
    }

    /// The value of `e`'s metric, and the cases behind it.
    fn value(&self, e: &Expectation) -> (Option<f64>, u64) {
        let r = &self.report;
        let same_time = |t: f64| (t - e.at).abs() <= 1e-9 * e.at.max(1.0);
        let collision = r.collision_by_t.iter().find(|c| same_time(c.t_s)).map(|c| c.summary);
        let collision_cases = collision.map_or(0, |c| c.tp + c.fp + c.fn_);
        let collision_value = |f: fn(&egolab_metrics::CollisionSummary) -> Option<f64>| {
            collision.as_ref().and_then(f)
        };
        let (tp, fpfn) = r.collision_by_t.iter().fold((0, 0), |(tp, other), c| {
            (tp + c.summary.tp, other + c.summary.fp + c.summary.fn_)
        });
        let s = &r.sde_summary;
        let pairs = s.n as u64;
        if let Some(class) = &e.class {
            let of = r.by_class.as_ref().and_then(|classes| classes.get(class));
            let value = of.and_then(|c| match e.metric.as_str() {
                "sde_ap" => c.sde_ap,
                "sde_apd" => c.sde_apd,
                "iou_ap" => c.iou_ap,
                "iou_apd" => c.iou_apd,
                other => unreachable!("the reader refuses a class for {other}"),
            });
            return (value, of.map_or(0, |c| c.n_ground_truth));
        }
        if let Some(fig3) = e.metric.strip_prefix("fig3_") {
            return self.fig3(fig3);
        }
        let sweeps = self.sweeps.as_ref();
        let swept = match (e.delta, e.beta) {
            (Some(d), _) => Some(sweeps.and_then(|(delta, _)| sweep_row(delta, &DELTAS, d))),
            (None, Some(b)) => Some(sweeps.and_then(|(_, beta)| sweep_row(beta, &BETAS, b))),
            (None, None) => None,
        };
        if let Some(swept) = swept {
            let value = swept.and_then(|r| match e.metric.as_str() {
                "sde_apd" => r.sde_apd,
                "iou_apd" => r.iou_apd,
                other => unreachable!("the reader refuses a sweep of {other}"),
            });
            return (value, swept.map_or(0, |r| r.n_ground_truth));
        }
        if let Some(bucket) = e.bucket {
            let b = BUCKETS.iter().position(|x| *x == bucket).expect("the reader checked it");
            let (sum, count) = self.buckets[b];
            let ap = r.buckets.iter().find(|x| [x.min_m, x.max_m] == bucket);
            let value = match e.metric.as_str() {
                "sde_ap" => ap.and_then(|x| x.sde_ap),
                "iou_ap" => ap.and_then(|x| x.iou_ap),
                "msde_bucket" => (count > 0).then(|| sum / count as f64),
                other => unreachable!("the reader refuses a bucket for {other}"),
            };
            return (value, count);
        }
        let ap = r.ap_by_t.iter().find(|a| same_time(a.t_s));
        let count = |n: u64| Some(n as f64);
        match e.metric.as_str() {
            "sde_ap" => (ap.and_then(|a| a.sde_ap), r.n_ground_truth),
            "sde_apd" => (ap.and_then(|a| a.sde_apd), r.n_ground_truth),
            "iou_ap" => (r.iou_ap, r.n_ground_truth),
            "iou_apd" => (r.iou_apd, r.n_ground_truth),
            "cda" => (collision_value(|c| c.cda), collision_cases),
            "miou" => (collision_value(|c| c.miou), collision_cases),
            "msde" => (collision_value(|c| c.msde), collision_cases),
            "collision_tp" => (collision.and_then(|c| count(c.tp)), collision_cases),
            "collision_fp" => (collision.and_then(|c| count(c.fp)), collision_cases),
            "collision_fn" => (collision.and_then(|c| count(c.fn_)), collision_cases),
            "tp_iou_mean" => (r.table1.tp.iou_mean, tp),
            "tp_iou_median" => (r.table1.tp.iou_median, tp),
            "tp_sde_mean" => (r.table1.tp.sde_mean, tp),
            "tp_sde_median" => (r.table1.tp.sde_median, tp),
            "fpfn_iou_mean" => (r.table1.fpfn.iou_mean, fpfn),
            "fpfn_iou_median" => (r.table1.fpfn.iou_median, fpfn),
            "fpfn_sde_mean" => (r.table1.fpfn.sde_mean, fpfn),
            "fpfn_sde_median" => (r.table1.fpfn.sde_median, fpfn),
            "sde_mean" => (s.sde_mean, pairs),
            "sde_median" => (s.sde_median, pairs),
            "lat_mean" => (s.lat_mean, pairs),
            "lat_median" => (s.lat_median, pairs),
            "lon_mean" => (s.lon_mean, pairs),
            "lon_median" => (s.lon_median, pairs),
            "lat_max_share" => ((pairs > 0).then(|| s.lat_max as f64 / pairs as f64), pairs),
            other => unreachable!("the reader refuses the metric {other:?}"),
        }
    }

    /// A Fig. 3 correlation, `fig3_` stripped (`msde_pearson_low`), and the times it is over.
    fn fig3(&self, name: &str) -> (Option<f64>, u64) {
        let (against, rest) = if let Some(rest) = name.strip_prefix("msde_") {
            (Against::Sde, rest)
        } else if let Some(rest) = name.strip_prefix("miou_") {
            (Against::Iou, rest)
        } else {
            unreachable!("the reader refuses fig3_{name}")
        };
        let (method, part) = rest.split_once('_').unwrap_or((rest, "estimate"));
        let slot = match against {
            Against::Sde => 0,
            Against::Iou => 1,
        };
        let (intervals, points) = self.fig3[slot].get_or_init(|| {
            let intervals = bootstrap(self.curves, against, self.seed, against.key());
            (intervals, points(self.curves, against) as u64)
        });
        let [pearson, spearman] = *intervals;
        let interval = match method {
            "pearson" => pearson,
            "spearman" => spearman,
            other => unreachable!("the reader refuses fig3 correlation {other}"),
        };
        let value = match part {
            "estimate" => interval.estimate,
            "low" => interval.low,
            "high" => interval.high,
            other => unreachable!("the reader refuses fig3 part {other}"),
        };
        (value, *points)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use egolab_scenario::METRICS;

    fn expectation(metric: &str, bucket: Option<[f64; 2]>) -> Expectation {
        Expectation {
            name: None,
            metric: metric.to_owned(),
            at: 0.0,
            bucket,
            delta: None,
            beta: None,
            class: None,
            detector: None,
            than: None,
            min: Some(0.0),
            max: None,
            tolerance: 0.0,
            min_cases: 1,
        }
    }

    /// Every metric the reader accepts has a value here (with and without a bucket, as it
    /// allows): none reaches the `unreachable!` arms. With nothing evaluated, each is
    /// undefined over zero cases, so it could never pass.
    #[test]
    fn every_metric_the_reader_accepts_is_evaluated_and_undefined_on_nothing() {
        let report = empty();
        let scored = Scored {
            report,
            buckets: &[(0.0, 0); 4],
            sweeps: None,
            curves: &[],
            seed: 0,
            fig3: Default::default(),
        };
        for spec in &METRICS {
            let buckets: &[Option<[f64; 2]>] = match spec.buckets {
                egolab_scenario::Buckets::Required => &[Some(BUCKETS[0])],
                egolab_scenario::Buckets::Optional => &[None, Some(BUCKETS[3])],
                egolab_scenario::Buckets::Unsupported => &[None],
            };
            for &bucket in buckets {
                let (value, cases) = scored.value(&expectation(spec.name, bucket));
                assert_eq!(cases, 0, "{}", spec.name);
                assert_eq!(value, None, "{} {bucket:?}", spec.name);
            }
        }
        let swept = Scored { sweeps: Some((vec![empty(); 3], vec![empty(); 4])), ..scored };
        let sweep_rows = egolab_scenario::DELTA_METRICS
            .iter()
            .flat_map(|m| DELTAS.map(|d| (m, Some(d), None)))
            .chain(
                egolab_scenario::BETA_METRICS
                    .iter()
                    .flat_map(|m| BETAS.map(|b| (m, None, Some(b)))),
            );
        for (metric, delta, beta) in sweep_rows {
            let e = Expectation { delta, beta, ..expectation(metric, None) };
            assert_eq!(swept.value(&e), (None, 0), "{metric} {delta:?} {beta:?}");
        }
    }

    fn empty() -> Report {
        egolab_metrics::Evaluation::new(egolab_metrics::Config::default()).unwrap().finish()
    }
}
