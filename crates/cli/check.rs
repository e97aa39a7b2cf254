//! `egolab check`: scenarios held to their expectations on metric behaviour; a table, JUnit
//! XML for CI, a results file, and a comparison with an earlier one.

use crate::args::CheckArgs;
use crate::{exit, output};
use anyhow::Context;
use egolab_scenario::ScenarioFile;
use egolab_study::check::{FileCheck, Outcome, Status, check_file};
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::Path;

/// The format of `--out` and `--baseline` files.
pub const CHECK_FORMAT: &str = "egolab.check/1";

pub fn check(args: &CheckArgs) -> anyhow::Result<u8> {
    let force = args.force;
    let results_out = args.out.as_deref().map(|path| output::Target {
        flag: "--out",
        path,
        kind: output::CHECK,
        force,
    });
    let junit_out = args.junit.as_deref().map(|path| output::Target {
        flag: "--junit",
        path,
        kind: output::JUNIT,
        force,
    });
    for target in results_out.iter().chain(&junit_out) {
        if target.is_stdout() {
            return Err(exit::BadInput {
                message: format!("{} -: standard output carries the check's table", target.flag),
                details: vec![],
                hint: Some(format!("name a file for {}", target.flag)),
            }
            .into());
        }
        target.check_file()?;
    }
    let paths = crate::paths::scenario_files(&args.paths)?;
    let import = crate::paths::Import::new(args.commonroad.with.as_deref(), args.commonroad.ego())?;
    // Every file (and the baseline) is read first, so that a malformed expectation anywhere
    // stops the run before anything is simulated.
    let files: Vec<ScenarioFile> =
        paths.iter().map(|p| import.load(p)).collect::<Result<_, _>>()?;
    let baseline = args.baseline.as_deref().map(read_baseline).transpose()?;
    let with: Vec<&ScenarioFile> = files.iter().filter(|f| !f.expectations().is_empty()).collect();
    if with.is_empty() {
        return Err(exit::BadInput {
            message: format!("none of the {} scenario files has an [[expect]] table", files.len()),
            details: paths.iter().map(|p| p.display().to_string()).collect(),
            hint: Some("docs/scenario-format.md (\"Expectations\") shows how to write one".into()),
        }
        .into());
    }
    let total: u64 = with.iter().map(|f| args.episodes.unwrap_or(f.episodes())).sum();
    let bar = crate::progress::episodes_bar(total, args.quiet);
    let tick = || bar.inc(1);
    let run = || -> anyhow::Result<Vec<FileCheck>> {
        let mut out = Vec::new();
        for file in &with {
            let checked = check_file(file, args.episodes, Some(&tick))
                .map_err(crate::run::unwrap_scenario)?
                .expect("a file with expectations");
            out.push(checked);
        }
        Ok(out)
    };
    let checks = match args.jobs {
        Some(jobs) => rayon::ThreadPoolBuilder::new()
            .num_threads(jobs as usize)
            .build()
            .context("starting the worker threads")?
            .install(run)?,
        None => run()?,
    };
    bar.finish_and_clear();
    let mut report = table(&checks);
    let results = results_json(&checks);
    if let Some(target) = results_out {
        let mut text = serde_json::to_string_pretty(&results)?;
        text.push('\n');
        target.write_file(|w| w.write_all(text.as_bytes()))?;
    }
    if let Some(target) = junit_out {
        let xml = junit(&checks);
        target.write_file(|w| w.write_all(xml.as_bytes()))?;
    }
    let moved = match (&args.baseline, &baseline) {
        (Some(path), Some(baseline)) => {
            let moved = compare(baseline, &results, args.baseline_tolerance);
            report.push_str(&moved_lines(&moved, path, args.baseline_tolerance));
            moved
        }
        _ => Vec::new(),
    };
    let outcomes: Vec<&Outcome> = checks.iter().flat_map(|c| &c.outcomes).collect();
    let passed = outcomes.iter().filter(|o| o.status == Status::Pass).count();
    report.push_str(&holding(passed, outcomes.len(), checks.len(), files.len()));
    crate::output::write_stdout(&report)?;
    Ok(if passed == outcomes.len() && moved.is_empty() {
        exit::OK
    } else {
        exit::EXPECTATIONS_FAILED
    })
}

/// What moved from the baseline at `path`, for the table.
fn moved_lines(moved: &[String], path: &Path, tolerance: f64) -> String {
    let mut s = String::new();
    if moved.is_empty() {
        let _ = writeln!(s, "\nNo metric moved by more than {tolerance} from {}.", path.display());
    } else {
        let _ = writeln!(s, "\nMoved by more than {tolerance} from {}:", path.display());
        for line in moved {
            let _ = writeln!(s, "  {line}");
        }
    }
    s
}

/// The table's last line: `passed` of `expectations` holding in `checked` scenarios of
/// `files` files.
fn holding(passed: usize, expectations: usize, checked: usize, files: usize) -> String {
    let count =
        |n: usize, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
    format!(
        "\nHolding: {passed} of {} in {}{}.\n",
        count(expectations, "expectation", "expectations"),
        count(checked, "scenario", "scenarios"),
        match files - checked {
            0 => String::new(),
            n => format!(" ({} without expectations)", count(n, "file", "files")),
        }
    )
}

/// An earlier `--out` file.
fn read_baseline(path: &Path) -> anyhow::Result<Value> {
    let text = egolab_scenario::read_text(path)?;
    let bad = |message: String| exit::BadInput { message, details: vec![], hint: None };
    let baseline: Value = serde_json::from_str(&text).map_err(|e| {
        bad(format!("{}:{}:{}: not JSON: {e}", path.display(), e.line(), e.column()))
    })?;
    if baseline["format"] != CHECK_FORMAT {
        return Err(bad(format!(
            "{}: format: expected {CHECK_FORMAT:?} (a file written by `egolab check --out`), found {}",
            path.display(),
            baseline["format"]
        ))
        .into());
    }
    Ok(baseline)
}

fn fmt_value(v: Option<f64>) -> String {
    v.map_or_else(|| "undefined".to_owned(), |v| format!("{v:.4}"))
}

/// The table, then a line for each expectation that does not hold: where it is written, what
/// it asked and what came out.
fn table(checks: &[FileCheck]) -> String {
    let header = ["scenario", "expectation", "value", "bound", "cases/min", "status"];
    let rows: Vec<[String; 6]> = checks
        .iter()
        .flat_map(|c| {
            c.outcomes.iter().map(move |o| {
                [
                    c.name.clone(),
                    o.name.clone(),
                    fmt_value(o.value),
                    o.bound.clone(),
                    format!("{}/{}", o.cases, o.min_cases),
                    o.status.label().to_owned(),
                ]
            })
        })
        .collect();
    let mut widths = header.map(str::len);
    for row in &rows {
        for (w, cell) in widths.iter_mut().zip(row) {
            *w = (*w).max(cell.chars().count());
        }
    }
    let mut s = String::new();
    let mut line = |cells: [&str; 6]| {
        let padded: Vec<String> =
            cells.iter().zip(widths).map(|(c, w)| format!("{c:<w$}")).collect();
        let _ = writeln!(s, "{}", padded.join("  ").trim_end());
    };
    line(header);
    for row in &rows {
        line(row.each_ref().map(String::as_str));
    }
    for c in checks {
        for o in c.outcomes.iter().filter(|o| o.status != Status::Pass) {
            let _ = writeln!(s, "{}: {}: {}", o.location, c.name, verdict(o));
        }
    }
    s
}

/// "sde_apd@2s of pvrcnn-like box fails: value 0.8123, bound >= 0.85 (40 of at least 1
/// cases)".
fn verdict(o: &Outcome) -> String {
    format!(
        "{} {}: value {}, bound {} ({} of at least {} cases)",
        o.name,
        match o.status {
            Status::Pass => "holds",
            Status::Fail => "fails",
            Status::InsufficientEvidence => "has insufficient evidence",
        },
        fmt_value(o.value),
        o.bound,
        o.cases,
        o.min_cases
    )
}

fn results_json(checks: &[FileCheck]) -> Value {
    json!({
        "format": CHECK_FORMAT,
        "egolab_version": env!("CARGO_PKG_VERSION"),
        "scenarios": checks.iter().map(|c| json!({
            "path": c.path,
            "name": c.name,
            "expectations": c.outcomes.iter().map(|o| json!({
                "name": o.name,
                "location": o.location,
                "value": o.value,
                "bound": o.bound,
                "cases": o.cases,
                "min_cases": o.min_cases,
                "status": o.status.label(),
            })).collect::<Vec<_>>(),
            "metrics": c.headline.iter().map(|h| (
                h.configuration.clone(),
                h.metrics.iter().map(|(m, v)| ((*m).to_owned(), json!(v))).collect(),
            )).collect::<serde_json::Map<String, Value>>(),
        })).collect::<Vec<_>>(),
    })
}

/// Every value of `now` that moved from `before` by more than `tolerance`, or appeared,
/// disappeared or became undefined, as lines.
fn compare(before: &Value, now: &Value, tolerance: f64) -> Vec<String> {
    let mut out = Vec::new();
    let list = |v: &Value, key: &str| v[key].as_array().cloned().unwrap_or_default();
    let old = list(before, "scenarios");
    for scenario in list(now, "scenarios") {
        let name = scenario["name"].as_str().unwrap_or_default().to_owned();
        let Some(prior) = old.iter().find(|s| s["name"] == scenario["name"]) else {
            out.push(format!("{name}: not in the baseline"));
            continue;
        };
        let mut pairs: Vec<(String, Value, Value)> = Vec::new();
        for e in list(&scenario, "expectations") {
            let before = list(prior, "expectations")
                .into_iter()
                .find(|x| x["name"] == e["name"])
                .map_or(Value::Null, |x| x["value"].clone());
            let what = format!("{} (expectation)", e["name"].as_str().unwrap_or_default());
            pairs.push((what, before, e["value"].clone()));
        }
        for (config, values) in scenario["metrics"].as_object().into_iter().flatten() {
            for (metric, v) in values.as_object().into_iter().flatten() {
                pairs.push((
                    format!("{config} {metric}"),
                    prior["metrics"][config][metric].clone(),
                    v.clone(),
                ));
            }
        }
        for (what, a, b) in pairs {
            match (a.as_f64(), b.as_f64()) {
                (Some(x), Some(y)) if (x - y).abs() <= tolerance => {}
                (Some(x), Some(y)) => out.push(format!("{name}: {what}: {x} -> {y} ({:+})", y - x)),
                _ if a == b => {}
                _ => out.push(format!("{name}: {what}: {a} -> {b}")),
            }
        }
    }
    out
}

/// Text escaped for an XML attribute.
fn xml_attr(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\n', "&#10;")
}

/// JUnit XML as Jenkins reads it (its xUnit plugin's junit-10.xsd): a suite per scenario, a
/// case per expectation, a `failure` for each that does not hold (its type "fail" or
/// "insufficient evidence").
fn junit(checks: &[FileCheck]) -> String {
    let not_holding =
        |c: &FileCheck| c.outcomes.iter().filter(|o| o.status != Status::Pass).count();
    let total: usize = checks.iter().map(|c| c.outcomes.len()).sum();
    let failures: usize = checks.iter().map(not_holding).sum();
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        s,
        "<testsuites name=\"egolab check\" tests=\"{total}\" failures=\"{failures}\" errors=\"0\">"
    );
    for c in checks {
        let _ = writeln!(
            s,
            "  <testsuite name=\"{}\" tests=\"{}\" failures=\"{}\" errors=\"0\" skipped=\"0\" file=\"{}\">",
            xml_attr(&c.name),
            c.outcomes.len(),
            not_holding(c),
            xml_attr(&c.path)
        );
        for o in &c.outcomes {
            let open = format!(
                "    <testcase name=\"{}\" classname=\"{}\"",
                xml_attr(&o.name),
                xml_attr(&c.name)
            );
            if o.status == Status::Pass {
                let _ = writeln!(s, "{open}/>");
            } else {
                let _ = writeln!(
                    s,
                    "{open}>\n      <failure type=\"{}\" message=\"{}\"/>\n    </testcase>",
                    o.status.label(),
                    xml_attr(&format!("{}: {}", o.location, verdict(o)))
                );
            }
        }
        let _ = writeln!(s, "  </testsuite>");
    }
    s.push_str("</testsuites>\n");
    s
}
