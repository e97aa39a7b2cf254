//! The calibration study (issue 5): mSDE per distance bucket of detector boxes, CVC and
//! StarPoly, and of the same shapes from annotated boxes, next to the paper's Table 2
//! (shared/spec/metrics.md, "Numbers the paper reports").
//!
//! mSDE is the mean SDE at t = 0 over known pairs (each detection with its source object),
//! bucketed by the ground truth's centre distance to the ego's centre; ground truth is the
//! aggregated lidar points, as in the paper (the scenario sets `boundary = "points"`).

use crate::correlation::{Configuration, StudyOptions, shape_name, study};
use crate::error::RunError;
use crate::paper::TABLE2;
use egolab_scenario::{BUCKETS, ScenarioFile, ShapeKind};
use std::fmt::Write;

/// How far a cell may be from the paper's value, relative (issue 5: 25%).
pub const TOLERANCE: f64 = 0.25;

/// One representation's row.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The preset.
    pub preset: &'static str,
    /// The shape.
    pub shape: ShapeKind,
    /// Ours per bucket (`None`: no pairs there) and the number of pairs.
    pub ours: [(Option<f64>, usize); 4],
    /// The paper's.
    pub paper: [f64; 4],
    /// CVC detections and how many fell back to the box.
    pub cvc: (u64, u64),
}

/// The study's result.
#[derive(Clone, Debug, PartialEq)]
pub struct Calibration {
    /// The six rows, in [`TABLE2`]'s order.
    pub rows: Vec<Row>,
    /// Each check, in the report's order.
    pub checks: Vec<Check>,
}

/// One of the calibration's checks.
#[derive(Clone, Debug, PartialEq)]
pub struct Check {
    /// What it checks: `pvrcnn-like box [0, 5) m: within 25% of 0.107`.
    pub what: String,
    /// Whether it holds.
    pub holds: bool,
}

/// Run `file` with each row of [`TABLE2`] (its preset and shape) as a configuration of the
/// correlation study, which simulates each episode once for all of them.
pub fn calibrate(file: &ScenarioFile, episodes: Option<u64>) -> Result<Calibration, RunError> {
    let configurations: Vec<Configuration> = TABLE2
        .iter()
        .map(|row| Configuration { preset: row.preset.to_owned(), shape: row.shape })
        .collect();
    let options = StudyOptions {
        episodes,
        seed: None,
        configurations: &configurations,
        records: false,
        progress: None,
        closed_loop: false,
    };
    let study = study(&[file.into()], options)?;
    let rows: Vec<Row> = TABLE2
        .iter()
        .zip(&study.results)
        .map(|(paper, result)| Row {
            preset: paper.preset,
            shape: paper.shape,
            ours: result.buckets.map(|(sum, n)| ((n > 0).then(|| sum / n as f64), n as usize)),
            paper: paper.msde,
            cvc: (result.counts.cvc, result.counts.cvc_fallbacks),
        })
        .collect();
    let checks = checks(&rows);
    Ok(Calibration { rows, checks })
}

fn checks(rows: &[Row]) -> Vec<Check> {
    let mut checks = Vec::new();
    for row in rows {
        for (bucket, ((ours, _), paper)) in row.ours.iter().zip(row.paper).enumerate() {
            checks.push(Check {
                what: format!(
                    "{} {} {}: within 25% of {paper}",
                    row.preset,
                    shape_name(row.shape),
                    bucket_name(bucket)
                ),
                holds: ours.is_some_and(|v| (v - paper).abs() <= TOLERANCE * paper),
            });
        }
    }
    let value = |preset: &str, shape: ShapeKind, bucket: usize| {
        rows.iter().find(|r| r.preset == preset && r.shape == shape).and_then(|r| r.ours[bucket].0)
    };
    for bucket in 0..4 {
        let (star, bbox, cvc) = (
            value("pvrcnn-like", ShapeKind::Starpoly, bucket),
            value("pvrcnn-like", ShapeKind::Box, bucket),
            value("pvrcnn-like", ShapeKind::Cvc, bucket),
        );
        let b = bucket_name(bucket);
        checks.push(Check {
            what: format!("StarPoly < box in {b}"),
            holds: matches!((star, bbox), (Some(s), Some(x)) if s < x),
        });
        let (want, ok) = if bucket < 2 {
            ("CVC < box", matches!((cvc, bbox), (Some(c), Some(x)) if c < x))
        } else {
            ("CVC > box", matches!((cvc, bbox), (Some(c), Some(x)) if c > x))
        };
        checks.push(Check { what: format!("{want} in {b}"), holds: ok });
    }
    checks
}

fn bucket_name(bucket: usize) -> String {
    let [lo, hi] = BUCKETS[bucket];
    format!("[{lo}, {hi}) m")
}

impl Calibration {
    /// Whether every check holds.
    pub fn passed(&self) -> bool {
        self.checks.iter().all(|c| c.holds)
    }

    /// The report, Markdown, fixed precision.
    pub fn render(&self, scenario: &str, episodes: u64) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "# Calibration of the perception models against the paper's Table 2\n");
        let _ = writeln!(
            s,
            "`egolab calibrate {scenario}` ({episodes} episodes per representation). mSDE (m) of known pairs at t = 0 by ground-truth distance; ground truth is the aggregated lidar points. Each cell: ours / paper (pairs).\n"
        );
        let _ = writeln!(
            s,
            "| representation | [0, 5) m | [5, 10) m | [10, 20) m | [20, 40) m | CVC fallbacks |"
        );
        let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|");
        for row in &self.rows {
            let cells: Vec<String> = row
                .ours
                .iter()
                .zip(row.paper)
                .map(|((ours, n), paper)| match ours {
                    Some(v) => format!("{v:.3} / {paper:.3} ({n})"),
                    None => format!("none / {paper:.3}"),
                })
                .collect();
            let fallbacks = if row.cvc.0 == 0 {
                "".to_owned()
            } else {
                format!("{} of {}", row.cvc.1, row.cvc.0)
            };
            let _ = writeln!(
                s,
                "| {} {} | {} | {fallbacks} |",
                row.preset,
                shape_name(row.shape),
                cells.join(" | ")
            );
        }
        let _ = writeln!(s, "\n## Checks\n");
        for check in &self.checks {
            let _ = writeln!(s, "- [{}] {}", if check.holds { "x" } else { " " }, check.what);
        }
        let _ = writeln!(
            s,
            "\n{} of {} checks hold.",
            self.checks.iter().filter(|c| c.holds).count(),
            self.checks.len()
        );
        s
    }
}
