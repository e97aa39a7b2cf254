//! The shipped JSON Schemas (of `egolab.frames/1` and of scenario files) are the generated
//! ones, and a real validator (Python jsonschema 4.25.1) accepts the shipped files and rejects
//! broken ones with them.

use crate::support::{egolab, python::python, root, scratch, text};
use std::process::Command;

/// `egolab schema FORMAT` prints exactly `docs/FORMAT.schema.json`.
fn assert_shipped_schema_is_generated(format: &str) {
    let out = egolab(root(), &["schema", format]);
    assert!(out.status.success());
    let shipped =
        std::fs::read_to_string(root().join(format!("docs/{format}.schema.json"))).unwrap();
    // Not assert_eq: the two documents are long; the command to regenerate says it all.
    assert!(
        text(&out).0 == shipped,
        "docs/{format}.schema.json is stale: run `cargo run -- schema {format} > docs/{format}.schema.json`"
    );
}

/// Python jsonschema's verdict on `file` (read by `load`, a Python expression of `f`) against
/// `docs/{format}.schema.json`.
fn jsonschema(format: &str, load: &str, file: &std::path::Path) -> std::process::Output {
    let script = format!(
        "import json, sys, tomllib, jsonschema\nf = open(sys.argv[2], 'rb')\njsonschema.validate({load}, json.load(open(sys.argv[1])))"
    );
    Command::new(python())
        .args(["-c", &script])
        .arg(root().join(format!("docs/{format}.schema.json")))
        .arg(file)
        .output()
        .unwrap()
}

#[test]
fn docs_schema_is_the_generated_one() {
    assert_shipped_schema_is_generated("frames");
}

/// jsonschema accepts every file of `good` and rejects a copy of `good[0]` whose first `from`
/// is replaced by `to` (which adds a field `colour`), naming the field.
fn assert_accepts_and_rejects(
    format: &str,
    load: &str,
    good: &[std::path::PathBuf],
    (from, to): (&str, &str),
) {
    for file in good {
        let out = jsonschema(format, load, file);
        assert!(
            out.status.success(),
            "{}: {}",
            file.display(),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let dir = scratch("schema");
    let bad = dir.join(good[0].file_name().unwrap());
    std::fs::write(&bad, std::fs::read_to_string(&good[0]).unwrap().replacen(from, to, 1)).unwrap();
    let rejected = jsonschema(format, load, &bad);
    assert!(!rejected.status.success());
    assert!(String::from_utf8_lossy(&rejected.stderr).contains("colour"));
}

#[test]
fn jsonschema_accepts_the_example_and_rejects_unknown_fields() {
    let good = [root().join("examples/frames.json")];
    assert_accepts_and_rejects(
        "frames",
        "json.load(f)",
        &good,
        ("\"score\"", "\"colour\": 1, \"score\""),
    );
}

#[test]
fn docs_scenario_schema_is_the_generated_one() {
    assert_shipped_schema_is_generated("scenario");
}

#[test]
fn jsonschema_accepts_the_shipped_scenarios_and_rejects_an_unknown_field() {
    // Python's own TOML reader (tomllib) turns each file into the JSON value editors check.
    let mut good: Vec<std::path::PathBuf> = std::fs::read_dir(root().join("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    good.sort();
    let cut_in = good.iter().position(|p| p.ends_with("cut-in.toml")).unwrap();
    good.swap(0, cut_in);
    assert_accepts_and_rejects(
        "scenario",
        "tomllib.load(f)",
        &good,
        ("seed = 7", "seed = 7\ncolour = 1"),
    );
}
