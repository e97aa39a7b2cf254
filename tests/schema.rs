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
