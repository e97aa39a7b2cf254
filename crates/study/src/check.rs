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
    Against, Configuration, Curve, Interval, StudyOptions, SweepReports, bootstrap, bootstrap_seed,
    points, study,
};
use crate::error::RunError;
use egolab_metrics::Report;
use egolab_scenario::{
    Coefficient, CollisionMetric, CompositionMetric, Expectation, Fig3Metric, Measure, Part,
    PerceptionModel, Reading, ScenarioFile, Statistic, Subject, Table1Cases,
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
    let study = study(&[file.into()], options)?;
    let seed = bootstrap_seed(&study);
    let scored: Vec<Scored<'_>> = study
        .results
        .iter()
        .map(|r| Scored {
            report: r.evaluation.finish(),
            buckets: &r.buckets,
            sweeps: r.sweeps.as_ref().map(|s| s.finish()),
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
            let (mut value, mut cases) = of(&subject(e)).value(&e.reading);
            if let Some(than) = &e.than {
                let (other, other_cases) = of(&configuration(than)).value(&e.reading);
                value = value.zip(other).map(|(a, b)| a - b);
                cases = cases.min(other_cases);
            }
            Outcome {
                name: e.name.clone().unwrap_or_else(|| describe(e, &subject(e))),
                location: location(file, idx),
                value,
                bound: e.bounds.to_string(),
                cases,
                min_cases: e.min_cases,
                status: status(e, value, cases),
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

/// The verdict on `value` over `cases`: too few cases (or none, an undefined value) are never
/// a pass.
fn status(e: &Expectation, value: Option<f64>, cases: u64) -> Status {
    match value {
        _ if cases < e.min_cases => Status::InsufficientEvidence,
        None => Status::InsufficientEvidence,
        Some(v) if e.bounds.contains(v) => Status::Pass,
        Some(_) => Status::Fail,
    }
}

/// Where expectation `idx` of `file` is written: `file:line`.
fn location(file: &ScenarioFile, idx: usize) -> String {
    let problem = file.source().problem_at(&format!("expect[{idx}]"), "");
    problem
        .location
        .map_or_else(|| file.source().name().to_owned(), |l| format!("{}:{}", l.file, l.line))
}

/// `sde_apd@2s of pvrcnn-like box`, `sde_ap in [0, 5) m of a box minus b box`.
fn describe(e: &Expectation, subject: &Configuration) -> String {
    let mut s = format!("{} of {}", e.reading, subject.name());
    if let Some(than) = &e.than {
        s.push_str(&format!(" minus {}", configuration(than).name()));
    }
    s
}

/// One configuration's numbers: its aggregate report, Table 2's (sum, pairs) by bucket, the
/// sweeps' reports (delta, beta; box representations) and the per-episode collision curves
/// Fig. 3's correlations are bootstrapped from, with the bootstrap's seed.
struct Scored<'a> {
    report: Report,
    buckets: &'a [(f64, u64); 4],
    sweeps: Option<SweepReports>,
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

    /// The value `reading` names, and the cases behind it.
    fn value(&self, reading: &Reading) -> (Option<f64>, u64) {
        let r = &self.report;
        let count = |n: u64| Some(n as f64);
        match *reading {
            Reading::Ap { ap, at } => {
                let at_t = r.ap_by_t.iter().find(|a| same_time(a.t_s, at));
                let value = match (ap.measure, ap.weighted) {
                    (Measure::Sde, false) => at_t.and_then(|a| a.sde_ap),
                    (Measure::Sde, true) => at_t.and_then(|a| a.sde_apd),
                    (Measure::Iou, false) => r.iou_ap,
                    (Measure::Iou, true) => r.iou_apd,
                };
                (value, r.n_ground_truth)
            }
            Reading::ClassAp { ap, class } => {
                let of = r.by_class.as_ref().and_then(|classes| classes.get(class.name()));
                let value = of.and_then(|c| match (ap.measure, ap.weighted) {
                    (Measure::Sde, false) => c.sde_ap,
                    (Measure::Sde, true) => c.sde_apd,
                    (Measure::Iou, false) => c.iou_ap,
                    (Measure::Iou, true) => c.iou_apd,
                });
                (value, of.map_or(0, |c| c.n_ground_truth))
            }
            Reading::BucketAp { measure, bucket } => {
                let ap = r.buckets.iter().find(|x| [x.min_m, x.max_m] == *bucket.value());
                let value = ap.and_then(|x| match measure {
                    Measure::Sde => x.sde_ap,
                    Measure::Iou => x.iou_ap,
                });
                (value, self.buckets[bucket.index()].1)
            }
            Reading::MsdeBucket(bucket) => {
                let (sum, count) = self.buckets[bucket.index()];
                ((count > 0).then(|| sum / count as f64), count)
            }
            Reading::Delta(delta) => {
                let swept = self.sweeps.as_ref().and_then(|s| s.delta.get(delta.index()));
                (swept.and_then(|r| r.sde_apd), swept.map_or(0, |r| r.n_ground_truth))
            }
            Reading::Beta { measure, beta } => {
                let swept = self.sweeps.as_ref().and_then(|s| s.beta.get(beta.index()));
                let value = swept.and_then(|r| match measure {
                    Measure::Sde => r.sde_apd,
                    Measure::Iou => r.iou_apd,
                });
                (value, swept.map_or(0, |r| r.n_ground_truth))
            }
            Reading::Collision { metric, at } => {
                let c = r.collision_by_t.iter().find(|c| same_time(c.t_s, at)).map(|c| c.summary);
                let value = c.and_then(|c| match metric {
                    CollisionMetric::Cda => c.cda,
                    CollisionMetric::Miou => c.miou,
                    CollisionMetric::Msde => c.msde,
                    CollisionMetric::Tp => count(c.tp),
                    CollisionMetric::Fp => count(c.fp),
                    CollisionMetric::Fn => count(c.fn_),
                });
                (value, c.map_or(0, |c| c.tp + c.fp + c.fn_))
            }
            Reading::Table1(t) => {
                let (tp, fpfn) = r.collision_by_t.iter().fold((0, 0), |(tp, other), c| {
                    (tp + c.summary.tp, other + c.summary.fp + c.summary.fn_)
                });
                let (cases, n) = match t.cases {
                    Table1Cases::Tp => (&r.table1.tp, tp),
                    Table1Cases::FpFn => (&r.table1.fpfn, fpfn),
                };
                let value = match (t.measure, t.statistic) {
                    (Measure::Iou, Statistic::Mean) => cases.iou_mean,
                    (Measure::Iou, Statistic::Median) => cases.iou_median,
                    (Measure::Sde, Statistic::Mean) => cases.sde_mean,
                    (Measure::Sde, Statistic::Median) => cases.sde_median,
                };
                (value, n)
            }
            Reading::Composition(c) => {
                let s = &r.sde_summary;
                let pairs = s.n as u64;
                let value = match c {
                    CompositionMetric::Sde(Statistic::Mean) => s.sde_mean,
                    CompositionMetric::Sde(Statistic::Median) => s.sde_median,
                    CompositionMetric::Lat(Statistic::Mean) => s.lat_mean,
                    CompositionMetric::Lat(Statistic::Median) => s.lat_median,
                    CompositionMetric::Lon(Statistic::Mean) => s.lon_mean,
                    CompositionMetric::Lon(Statistic::Median) => s.lon_median,
                    CompositionMetric::LatMaxShare => {
                        (pairs > 0).then(|| s.lat_max as f64 / pairs as f64)
                    }
                };
                (value, pairs)
            }
            Reading::Fig3(f) => self.fig3(f),
        }
    }

    /// A Fig. 3 correlation, and the times it is over.
    fn fig3(&self, f: Fig3Metric) -> (Option<f64>, u64) {
        let (against, slot) = match f.against {
            Measure::Sde => (Against::Sde, 0),
            Measure::Iou => (Against::Iou, 1),
        };
        let (intervals, points) = self.fig3[slot].get_or_init(|| {
            let intervals = bootstrap(self.curves, against, self.seed, against.key());
            (intervals, points(self.curves, against) as u64)
        });
        let [pearson, spearman] = *intervals;
        let interval = match f.coefficient {
            Coefficient::Pearson => pearson,
            Coefficient::Spearman => spearman,
        };
        let value = match f.part {
            Part::Estimate => interval.estimate,
            Part::Low => interval.low,
            Part::High => interval.high,
        };
        (value, *points)
    }
}

/// Whether evaluation time `t` is `at`, within 1e-9 relative, as the reader checked `at`.
fn same_time(t: f64, at: f64) -> bool {
    (t - at).abs() <= 1e-9 * at.max(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use egolab_scenario::{BETAS, BUCKETS, Class, DELTAS, Metric, Row};

    /// Every metric, over each kind of slice it has values at (all distances, a bucket, a
    /// class, each sweep row).
    fn readings() -> Vec<Reading> {
        let bucket = |i: usize| Row::find(&BUCKETS, &BUCKETS[i]).expect("a bucket");
        let row = |values: &'static [f64], i: usize| Row::find(values, &values[i]).expect("a row");
        let mut out = Vec::new();
        for metric in Metric::ALL {
            match metric {
                Metric::Ap(ap) => {
                    out.push(Reading::Ap { ap, at: 0.0 });
                    out.push(Reading::ClassAp { ap, class: Class::Cyclist });
                    if !ap.weighted {
                        out.push(Reading::BucketAp { measure: ap.measure, bucket: bucket(3) });
                    } else {
                        out.extend(
                            (0..BETAS.len()).map(|i| Reading::Beta {
                                measure: ap.measure,
                                beta: row(&BETAS, i),
                            }),
                        );
                        if ap.measure == Measure::Sde {
                            out.extend((0..DELTAS.len()).map(|i| Reading::Delta(row(&DELTAS, i))));
                        }
                    }
                }
                Metric::Collision(metric) => out.push(Reading::Collision { metric, at: 0.0 }),
                Metric::Table1(t) => out.push(Reading::Table1(t)),
                Metric::Composition(c) => out.push(Reading::Composition(c)),
                Metric::MsdeBucket => out.push(Reading::MsdeBucket(bucket(0))),
                Metric::Fig3(f) => out.push(Reading::Fig3(f)),
            }
        }
        out
    }

    /// With nothing evaluated, every value is undefined over zero cases, so an expectation on
    /// it could never pass. (The slices of each metric: 4 AP x 2 + 2 buckets + 4 x 2 betas + 3
    /// deltas, 6 collision values, 8 Table 1 cells, 7 composition values, 1 Table 2, 12 Fig. 3.)
    #[test]
    fn every_value_is_undefined_over_no_cases_on_nothing() {
        let scored = Scored {
            report: empty(),
            buckets: &[(0.0, 0); 4],
            sweeps: Some(SweepReports {
                delta: vec![empty(); DELTAS.len()],
                beta: vec![empty(); BETAS.len()],
            }),
            curves: &[],
            seed: 0,
            fig3: Default::default(),
        };
        let readings = readings();
        assert_eq!(readings.len(), 8 + 2 + 8 + 3 + 6 + 8 + 7 + 1 + 12);
        for reading in readings {
            assert_eq!(scored.value(&reading), (None, 0), "{reading}");
        }
    }

    fn empty() -> Report {
        egolab_metrics::Evaluation::new(egolab_metrics::Config::default()).unwrap().finish()
    }
}
