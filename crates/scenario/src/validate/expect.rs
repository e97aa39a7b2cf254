//! The expectations' checks, and what they become: a known metric, finite bounds that can
//! hold, a time, a bucket, a class or a sweep row the metric has values at, a detector to
//! score. Every list a message gives is read off the metric types.

use super::{Check, whole_multiple};
use crate::error::FieldProblem;
use crate::expect::{
    Ap, Bounds, Bucket, Buckets, Class, Expectation, ExpectationFields, Measure, Metric, Names,
    Reading, Row, Sweep,
};
use crate::perception::{PerceptionModel, ShapeKind};
use crate::scenario::Scenario;

/// The expectations of `scenario`'s file as typed values, or every problem found in them.
pub(crate) fn expectations(
    scenario: &Scenario,
    fields: &[ExpectationFields],
) -> Result<Vec<Expectation>, Vec<FieldProblem>> {
    let mut check = Check::default();
    let mut expectations = Vec::with_capacity(fields.len());
    for (idx, e) in fields.iter().enumerate() {
        let before = check.problems.len();
        let at = format!("expect[{idx}]");
        let Some(metric) = Metric::parse(&e.metric) else {
            check.fail(
                format!("{at}.metric"),
                format!(
                    "unknown metric {:?}: use one of {}",
                    e.metric,
                    Names { names: Metric::ALL.iter().map(|m| m.name()), last: ", " }
                ),
            );
            continue;
        };
        let bounds = bounds(&mut check, e, &at);
        time(&mut check, scenario, metric, e, &at);
        let bucket = bucket(&mut check, metric, e, &at);
        let class = class(&mut check, metric, e, &at);
        let sweep = sweep(&mut check, scenario, metric, e, &at);
        if e.detector.is_none()
            && !matches!(scenario.perception.model, PerceptionModel::Detector(_))
        {
            check.fail(
                format!("{at}.detector"),
                "name a `detector`: the scenario's perception model is the ground truth",
            );
        }
        let reading = reading(metric, e.at, bucket, class, sweep);
        if check.problems.len() > before {
            continue;
        }
        match (reading, bounds) {
            (Some(reading), Some(bounds)) => expectations.push(Expectation {
                name: e.name.clone(),
                reading,
                detector: e.detector.clone(),
                than: e.than.clone(),
                bounds,
                min_cases: e.min_cases,
            }),
            // Each field's check above names what is wrong with a combination `reading`
            // refuses; this is the net under them, so that no expectation is dropped unsaid.
            _ => check.fail(
                format!("{at}.metric"),
                format!("{} has no value with these fields", e.metric),
            ),
        }
    }
    if check.problems.is_empty() { Ok(expectations) } else { Err(check.problems) }
}

/// The metric and the one slice it is taken over, if the study has that value.
fn reading(
    metric: Metric,
    at: f64,
    bucket: Option<Bucket>,
    class: Option<Class>,
    sweep: Option<(Sweep, Row<f64>)>,
) -> Option<Reading> {
    Some(match (metric, bucket, class, sweep) {
        (Metric::Ap(ap), None, None, None) => Reading::Ap { ap, at },
        (Metric::Ap(Ap { measure, weighted: false }), Some(bucket), None, None) if at == 0.0 => {
            Reading::BucketAp { measure, bucket }
        }
        (Metric::Ap(ap), None, Some(class), None) if at == 0.0 => Reading::ClassAp { ap, class },
        (
            Metric::Ap(Ap { measure: Measure::Sde, weighted: true }),
            None,
            None,
            Some((Sweep::Delta, delta)),
        ) if at == 0.0 => Reading::Delta(delta),
        (Metric::Ap(Ap { measure, weighted: true }), None, None, Some((Sweep::Beta, beta)))
            if at == 0.0 =>
        {
            Reading::Beta { measure, beta }
        }
        (Metric::Collision(metric), None, None, None) => Reading::Collision { metric, at },
        (Metric::Table1(t), None, None, None) if at == 0.0 => Reading::Table1(t),
        (Metric::Composition(c), None, None, None) if at == 0.0 => Reading::Composition(c),
        (Metric::MsdeBucket, Some(bucket), None, None) if at == 0.0 => Reading::MsdeBucket(bucket),
        (Metric::Fig3(f), None, None, None) if at == 0.0 => Reading::Fig3(f),
        _ => return None,
    })
}

/// Finite bounds that can hold, tolerance included.
fn bounds(check: &mut Check, e: &ExpectationFields, at: &str) -> Option<Bounds> {
    for (field, value) in [("min", e.min), ("max", e.max), ("tolerance", Some(e.tolerance))] {
        if value.is_some_and(|v| !v.is_finite()) {
            check.fail(format!("{at}.{field}"), "must be a finite number");
        }
    }
    let (lo, hi) = (e.min.map(|m| m - e.tolerance), e.max.map(|m| m + e.tolerance));
    match (e.min, e.max) {
        (None, None) => {
            check
                .fail(format!("{at}.metric"), "an expectation needs a bound: `min`, `max` or both");
        }
        (Some(min), Some(max)) if min > max => {
            check.fail(format!("{at}.min"), format!("min {min} exceeds max {max}"));
        }
        _ => {}
    }
    check.non_negative(&format!("{at}.tolerance"), e.tolerance);
    match (lo, hi) {
        (Some(lo), Some(hi)) => Some(Bounds::Within(lo, hi)),
        (Some(lo), None) => Some(Bounds::AtLeast(lo)),
        (None, Some(hi)) => Some(Bounds::AtMost(hi)),
        (None, None) => None,
    }
}

/// A time the metric has a value at: 0, or for metrics by time a multiple of
/// `timing.eval_step` within `timing.eval_horizon`.
fn time(check: &mut Check, scenario: &Scenario, metric: Metric, e: &ExpectationFields, at: &str) {
    if e.at == 0.0 {
        return;
    }
    let timing = &scenario.timing;
    if !metric.by_time() {
        check.fail(format!("{at}.at"), format!("{metric} has a value at t = 0 only"));
    } else if e.bucket.is_some() {
        check.fail(format!("{at}.at"), "distance buckets are scored at t = 0 only");
    } else if !(e.at > 0.0 && e.at <= timing.eval_horizon * (1.0 + 1e-9))
        || whole_multiple(e.at, timing.eval_step).is_none()
    {
        check.fail(
            format!("{at}.at"),
            format!(
                "must be a multiple of timing.eval_step ({} s) within timing.eval_horizon ({} s), \
                 found {}",
                timing.eval_step, timing.eval_horizon, e.at
            ),
        );
    }
}

/// A bucket of [`BUCKETS`](crate::BUCKETS), where the metric has values by bucket.
fn bucket(check: &mut Check, metric: Metric, e: &ExpectationFields, at: &str) -> Option<Bucket> {
    match (metric.buckets(), e.bucket) {
        (Buckets::Required, None) => {
            check.fail(format!("{at}.metric"), format!("{metric} needs a `bucket`"));
            None
        }
        (Buckets::Unsupported, Some(_)) => {
            check.fail(format!("{at}.bucket"), format!("{metric} has no distance buckets"));
            None
        }
        (_, Some(bucket)) => {
            let found = Row::find(&crate::BUCKETS, &bucket);
            if found.is_none() {
                let listed = crate::BUCKETS.map(|[lo, hi]| format!("[{lo}, {hi}]")).join(", ");
                check.fail(
                    format!("{at}.bucket"),
                    format!(
                        "must be one of {listed} (the study's distance buckets), found [{}, {}]",
                        bucket[0], bucket[1]
                    ),
                );
            }
            found
        }
        (_, None) => None,
    }
}

/// A class, of a metric with per-class values, at t = 0 over all distances.
fn class(check: &mut Check, metric: Metric, e: &ExpectationFields, at: &str) -> Option<Class> {
    let name = e.class.as_ref()?;
    let path = format!("{at}.class");
    if !metric.by_class() {
        let with = Metric::ALL.into_iter().filter(|m| m.by_class()).map(|m| m.name());
        let with = Names { names: with, last: " and " };
        check.fail(path, format!("{metric} has no per-class values ({with} do)"));
    } else if e.at != 0.0 || e.bucket.is_some() {
        check.fail(path, "per-class values are at t = 0 over all distances");
    } else {
        let class = Class::parse(name);
        if class.is_none() {
            let names = Names { names: Class::ALL.iter().map(|c| c.name()), last: " or " };
            check.fail(path, format!("unknown class {name:?}: use {names}"));
        }
        return class;
    }
    None
}

/// A row of the study's sweep tables: `delta` (of [`DELTAS`](crate::DELTAS)) or `beta` (of
/// [`BETAS`](crate::BETAS)), not both, of a metric the table has, at t = 0 over all distances
/// and classes, of box representations (the study sweeps boxes only, as the supplement does).
fn sweep(
    check: &mut Check,
    scenario: &Scenario,
    metric: Metric,
    e: &ExpectationFields,
    at: &str,
) -> Option<(Sweep, Row<f64>)> {
    let (sweep, value) = match (e.delta, e.beta) {
        (None, None) => return None,
        (Some(_), Some(_)) => {
            check.fail(format!("{at}.beta"), "name a `delta` or a `beta`, not both");
            return None;
        }
        (Some(d), None) => (Sweep::Delta, d),
        (None, Some(b)) => (Sweep::Beta, b),
    };
    let (field, table) = (sweep.field(), sweep.table());
    let path = format!("{at}.{field}");
    let row = Row::find(sweep.values(), &value);
    if !metric.swept(sweep) {
        let with = Metric::ALL.into_iter().filter(|m| m.swept(sweep)).map(|m| m.name());
        let with = Names { names: with, last: " and " };
        check.fail(&path, format!("{metric} has no {field} sweep ({table} has {with})"));
    } else if row.is_none() {
        let listed: Vec<String> = sweep.values().iter().map(f64::to_string).collect();
        check.fail(
            &path,
            format!("must be one of {} ({table}'s rows), found {value}", listed.join(", ")),
        );
    } else if e.at != 0.0 || e.bucket.is_some() || e.class.is_some() {
        check.fail(&path, "the sweeps are at t = 0 over all distances and classes");
    }
    let own = match &scenario.perception.model {
        PerceptionModel::Detector(d) => Some(d.shape),
        PerceptionModel::GroundTruth => None,
    };
    for (role, shape) in [
        ("detector", e.detector.as_ref().map(|d| d.shape).or(own)),
        ("than", e.than.as_ref().map(|d| d.shape)),
    ] {
        if shape.is_some_and(|s| s != ShapeKind::Box) {
            check.fail(
                format!("{at}.{role}"),
                format!("the {field} sweep is of box representations: its shape must be box"),
            );
        }
    }
    row.map(|row| (sweep, row))
}
