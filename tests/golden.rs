//! Golden results: a small fixed-seed study whose `results.json` is committed
//! (`tests/golden/cut-in-study.json`) and must come out again to 1e-12, so that no change to
//! the simulator, the perception models or the metrics moves a number unnoticed.
//!
//! When a change is meant to move numbers, regenerate the file with
//! `EGOLAB_BLESS=1 cargo test --test integration golden`, read the diff, and say in the
//! commit why each number moved.

use crate::support::{egolab, root, scratch, text};
use serde_json::Value;

/// One episode of the cut-in, two presets in three shapes: about two seconds in a debug build.
const ARGS: [&str; 8] = [
    "--episodes",
    "1",
    "--presets",
    "pvrcnn-like,pointpillars-like",
    "--shapes",
    "box,cvc,starpoly",
    "--jobs",
    "2",
];

const GOLDEN: &str = "tests/golden/cut-in-study.json";

/// Every difference between `want` and `got` beyond `tol` (relative to the larger magnitude,
/// at least 1), as `path: want != got`; strings, booleans, nulls and shapes must be equal.
fn differences(path: &str, want: &Value, got: &Value, tol: f64, out: &mut Vec<String>) {
    match (want, got) {
        (Value::Number(a), Value::Number(b)) => {
            let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
            if (a - b).abs() > tol * a.abs().max(b.abs()).max(1.0) {
                out.push(format!("{path}: {a} != {b}"));
            }
        }
        (Value::Object(a), Value::Object(b)) => {
            let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
            for key in keys {
                match (a.get(key), b.get(key)) {
                    (Some(x), Some(y)) => differences(&format!("{path}.{key}"), x, y, tol, out),
                    (x, y) => out.push(format!("{path}.{key}: {x:?} != {y:?}")),
                }
            }
        }
        (Value::Array(a), Value::Array(b)) if a.len() == b.len() => {
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                differences(&format!("{path}[{i}]"), x, y, tol, out);
            }
        }
        (a, b) if a == b => {}
        (a, b) => out.push(format!("{path}: {a} != {b}")),
    }
}

#[test]
fn a_small_study_reproduces_its_committed_results() {
    let dir = scratch("golden");
    let report = dir.join("report");
    let mut args = vec!["study", "scenarios/cut-in.toml", "--out", report.to_str().unwrap(), "-q"];
    args.extend(ARGS);
    let out = egolab(root(), &args);
    assert!(out.status.success(), "{:?}", text(&out));
    let bytes = std::fs::read(report.join("results.json")).unwrap();
    let mut got: Value = serde_json::from_slice(&bytes).unwrap();
    // The scenario file's hash changes with its comments and expectations, which move no
    // number; the rest of the provenance (seed, episodes, configurations) is compared.
    got["provenance"]["scenarios"][0]["sha256"] = Value::Null;
    let golden = root().join(GOLDEN);
    if std::env::var_os("EGOLAB_BLESS").is_some() {
        let mut text = serde_json::to_string_pretty(&got).unwrap();
        text.push('\n');
        std::fs::write(&golden, text).unwrap();
    }
    let want: Value = serde_json::from_slice(&std::fs::read(&golden).unwrap()).unwrap();
    let mut diffs = Vec::new();
    differences("", &want, &got, 1e-12, &mut diffs);
    assert!(
        diffs.is_empty(),
        "{} values differ from {GOLDEN} (first 20):\n{}",
        diffs.len(),
        diffs.iter().take(20).cloned().collect::<Vec<_>>().join("\n")
    );
}

/// The comparison itself: within 1e-12 passes, beyond fails, a changed shape fails.
#[test]
fn golden_comparison_has_teeth() {
    let want: Value = serde_json::json!({"a": [1.0, 0.5], "b": "x"});
    let mut diffs = Vec::new();
    differences(
        "",
        &want,
        &serde_json::json!({"a": [1.0 + 5e-13, 0.5], "b": "x"}),
        1e-12,
        &mut diffs,
    );
    assert!(diffs.is_empty(), "{diffs:?}");
    differences(
        "",
        &want,
        &serde_json::json!({"a": [1.0 + 3e-12, 0.5], "b": "x"}),
        1e-12,
        &mut diffs,
    );
    assert_eq!(diffs.len(), 1, "{diffs:?}");
    diffs.clear();
    differences("", &want, &serde_json::json!({"a": [1.0], "b": "y", "c": 1}), 1e-12, &mut diffs);
    assert_eq!(diffs.len(), 3, "{diffs:?}");
}
