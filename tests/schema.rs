//! The shipped JSON Schema of `egolab.frames/1` is the generated one, and a real validator
//! (Python jsonschema 4.25.1) accepts the example and rejects a broken file with it.

use crate::support::{egolab, python::python, root, scratch, text};
use std::process::Command;

#[test]
fn docs_schema_is_the_generated_one() {
    let out = egolab(root(), &["schema", "frames"]);
    assert!(out.status.success());
    let shipped = std::fs::read_to_string(root().join("docs/frames.schema.json")).unwrap();
    assert_eq!(
        text(&out).0,
        shipped,
        "docs/frames.schema.json is stale: run `cargo run -- schema frames > docs/frames.schema.json`"
    );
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
    let check = |file: &std::path::Path| {
        Command::new(python())
            .args(["-c", "import json, sys, jsonschema; jsonschema.validate(json.load(open(sys.argv[2])), json.load(open(sys.argv[1])))"])
            .arg(root().join("docs/frames.schema.json"))
            .arg(file)
            .output()
            .unwrap()
    };
    let good = check(&root().join("examples/frames.json"));
    assert!(good.status.success(), "{}", String::from_utf8_lossy(&good.stderr));
    let rejected = check(&dir.join("bad.json"));
    assert!(!rejected.status.success());
    assert!(String::from_utf8_lossy(&rejected.stderr).contains("colour"));
}

#[test]
fn docs_scenario_schema_is_the_generated_one() {
    let out = egolab(root(), &["schema", "scenario"]);
    assert!(out.status.success());
    let shipped = std::fs::read_to_string(root().join("docs/scenario.schema.json")).unwrap();
    assert_eq!(
        text(&out).0,
        shipped,
        "docs/scenario.schema.json is stale: run `cargo run -- schema scenario > docs/scenario.schema.json`"
    );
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
    let check = |file: &std::path::Path| {
        Command::new(python())
            .args(["-c", "import json, sys, tomllib, jsonschema; jsonschema.validate(tomllib.load(open(sys.argv[2], 'rb')), json.load(open(sys.argv[1])))"])
            .arg(root().join("docs/scenario.schema.json"))
            .arg(file)
            .output()
            .unwrap()
    };
    for name in ["cut-in", "car-following", "crossing"] {
        let good = check(&root().join(format!("scenarios/{name}.toml")));
        assert!(good.status.success(), "{name}: {}", String::from_utf8_lossy(&good.stderr));
    }
    let rejected = check(&dir.join("bad.toml"));
    assert!(!rejected.status.success());
    assert!(String::from_utf8_lossy(&rejected.stderr).contains("colour"));
}
