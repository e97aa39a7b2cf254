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

#[test]
fn jsonschema_accepts_the_example_and_rejects_unknown_fields() {
    let dir = scratch("schema");
    let bad = std::fs::read_to_string(root().join("examples/frames.json")).unwrap().replacen(
        "\"score\"",
        "\"colour\": 1, \"score\"",
        1,
    );
    std::fs::write(dir.join("bad.json"), bad).unwrap();
    let check = |file: &std::path::Path| jsonschema("frames", "json.load(f)", file);
    let good = check(&root().join("examples/frames.json"));
    assert!(good.status.success(), "{}", String::from_utf8_lossy(&good.stderr));
    let rejected = check(&dir.join("bad.json"));
    assert!(!rejected.status.success());
    assert!(String::from_utf8_lossy(&rejected.stderr).contains("colour"));
}

#[test]
fn docs_scenario_schema_is_the_generated_one() {
    assert_shipped_schema_is_generated("scenario");
}

#[test]
fn jsonschema_accepts_the_shipped_scenarios_and_rejects_an_unknown_field() {
    // Python's own TOML reader (tomllib) turns each file into the JSON value editors check.
    let dir = scratch("scenario-schema");
    let bad = std::fs::read_to_string(root().join("scenarios/cut-in.toml")).unwrap().replacen(
        "seed = 7",
        "seed = 7\ncolour = 1",
        1,
    );
    std::fs::write(dir.join("bad.toml"), bad).unwrap();
    let check = |file: &std::path::Path| jsonschema("scenario", "tomllib.load(f)", file);
    for name in ["cut-in", "car-following", "crossing"] {
        let good = check(&root().join(format!("scenarios/{name}.toml")));
        assert!(good.status.success(), "{name}: {}", String::from_utf8_lossy(&good.stderr));
    }
    let rejected = check(&dir.join("bad.toml"));
    assert!(!rejected.status.success());
    assert!(String::from_utf8_lossy(&rejected.stderr).contains("colour"));
}
