//! The calibration study (issue 5): mSDE per distance bucket of detector boxes, CVC and
//! StarPoly, and of the same shapes from annotated boxes, next to the paper's Table 2
//! (shared/spec/metrics.md, "Numbers the paper reports").
//!
//! mSDE is the mean SDE at t = 0 over known pairs (each detection with its source object),
//! bucketed by the ground truth's centre distance to the ego's centre; ground truth is the
//! aggregated lidar points, as in the paper (the scenario sets `boundary = "points"`).

use crate::correlation::{Configuration, StudyOptions, shape_name, study};
use crate::run::RunError;
use egolab_scenario::{BUCKETS, ScenarioFile, ShapeKind};
use std::fmt::Write;

/// Table 2 of the paper: (preset, shape, mSDE per bucket in metres).
pub const PAPER: [(&str, ShapeKind, [f64; 4]); 6] = [
    ("pvrcnn-like", ShapeKind::Box, [0.107, 0.108, 0.140, 0.207]),
    ("pvrcnn-like", ShapeKind::Cvc, [0.090, 0.087, 0.155, 0.266]),
    ("pvrcnn-like", ShapeKind::Starpoly, [0.063, 0.064, 0.086, 0.152]),
    ("gt-box", ShapeKind::Box, [0.059, 0.070, 0.094, 0.132]),
    ("gt-box", ShapeKind::Cvc, [0.083, 0.076, 0.142, 0.235]),
    ("gt-box", ShapeKind::Starpoly, [0.046, 0.053, 0.068, 0.105]),
];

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
    /// The six rows, in [`PAPER`]'s order.
    pub rows: Vec<Row>,
    /// Each check with whether it holds.
    pub checks: Vec<(String, bool)>,
}

/// Run `file` with each row of [`PAPER`] (its preset and shape) as a configuration of the
/// correlation study, which simulates each episode once for all of them.
pub fn calibrate(file: &ScenarioFile, episodes: Option<u64>) -> Result<Calibration, RunError> {
    let configurations: Vec<Configuration> = PAPER
        .iter()
        .map(|(preset, shape, _)| Configuration { preset: (*preset).to_owned(), shape: *shape })
        .collect();
    let options = StudyOptions {
        episodes,
        seed: None,
        configurations: &configurations,
        records: false,
        progress: None,
        closed_loop: false,
    };
    let study = study(&[(file, "")], options)?;
    let rows: Vec<Row> = PAPER
        .iter()
        .zip(&study.results)
        .map(|((preset, shape, paper), result)| Row {
            preset,
            shape: *shape,
            ours: result.buckets.map(|(sum, n)| ((n > 0).then(|| sum / n as f64), n as usize)),
            paper: *paper,
            cvc: (result.counts.cvc, result.counts.cvc_fallbacks),
        })
        .collect();
    let checks = checks(&rows);
    Ok(Calibration { rows, checks })
}

fn checks(rows: &[Row]) -> Vec<(String, bool)> {
    let mut checks = Vec::new();
    for row in rows {
        for (bucket, ((ours, _), paper)) in row.ours.iter().zip(row.paper).enumerate() {
            let ok = ours.is_some_and(|v| (v - paper).abs() <= TOLERANCE * paper);
            checks.push((
                format!(
                    "{} {} {}: within 25% of {paper}",
                    row.preset,
                    shape_name(row.shape),
                    bucket_name(bucket)
                ),
                ok,
            ));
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
        checks.push((
            format!("StarPoly < box in {b}"),
            matches!((star, bbox), (Some(s), Some(x)) if s < x),
        ));
        let (want, ok) = if bucket < 2 {
            ("CVC < box", matches!((cvc, bbox), (Some(c), Some(x)) if c < x))
        } else {
            ("CVC > box", matches!((cvc, bbox), (Some(c), Some(x)) if c > x))
        };
        checks.push((format!("{want} in {b}"), ok));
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
        self.checks.iter().all(|(_, ok)| *ok)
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
        for (check, ok) in &self.checks {
            let _ = writeln!(s, "- [{}] {check}", if *ok { "x" } else { " " });
        }
        let _ = writeln!(
            s,
            "\n{} of {} checks hold.",
            self.checks.iter().filter(|c| c.1).count(),
            self.checks.len()
        );
        s
    }
}
