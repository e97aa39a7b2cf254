//! `egolab study`: the report folder a user gets, its provenance, and bad input.

use crate::support::{egolab, root, scratch, text};
use sha2::{Digest, Sha256};

const SMALL: [&str; 6] =
    ["--episodes", "2", "--presets", "gt-box,pvrcnn-like", "--shapes", "box,starpoly"];

#[test]
fn a_study_writes_the_whole_report_with_its_provenance() {
    let dir = scratch("study-report");
    let scenario = root().join("scenarios/cut-in.toml");
    let out_dir = dir.join("report");
    let mut args = vec![
        "study",
        scenario.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--records",
        "-q",
    ];
    args.extend(SMALL);
    let out = egolab(&dir, &args);
    let (_, stderr) = text(&out);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("2 episodes x 4 configurations"), "{stderr}");
    for file in [
        "report.md",
        "results.json",
        "run-info.json",
        "table1.csv",
        "table2.csv",
        "ap.csv",
        "fig3.png",
        "fig3.svg",
        "fig7_sde_apd_by_t.png",
        "records.csv",
    ] {
        assert!(out_dir.join(file).is_file(), "{file} missing");
    }
    let results: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out_dir.join("results.json")).unwrap()).unwrap();
    assert_eq!(results["format"], "egolab.study/1");
    let provenance = &results["provenance"];
    let sha: String = Sha256::digest(std::fs::read(&scenario).unwrap())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    assert_eq!(provenance["scenarios"][0]["sha256"], sha.as_str());
    assert_eq!(provenance["scenarios"][0]["episodes"], 2);
    assert_eq!(provenance["primary"], "gt-box box");
    assert_eq!(results["metrics"]["gt-box box"]["format"], "egolab.metrics/1");
    // Wall-clock figures live apart, so that results.json reproduces.
    let text_of = |f: &str| std::fs::read_to_string(out_dir.join(f)).unwrap();
    assert!(!text_of("results.json").contains("elapsed"));
    let info: serde_json::Value = serde_json::from_str(&text_of("run-info.json")).unwrap();
    assert!(info["elapsed_s"].as_f64().unwrap() > 0.0);
    // Every per-pair, per-time record, of every configuration.
    let records = text_of("records.csv");
    assert!(records.starts_with("configuration,frame,gt,detection,iou,t,sde,"), "{records}");
    for name in [
        "gt-box box,",
        "gt-box StarPoly oracle,",
        "pvrcnn-like box,",
        "pvrcnn-like StarPoly oracle,",
    ] {
        assert!(records.lines().any(|l| l.starts_with(name)), "no records of {name}");
    }
    // A rerun replaces the folder whole: no temporary folder is left beside it.
    let again = egolab(&dir, &args);
    assert!(again.status.success());
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    assert_eq!(
        text_of("results.json"),
        std::fs::read_to_string(out_dir.join("results.json")).unwrap()
    );
}

#[test]
fn bad_study_input_is_named_and_exits_2() {
    let dir = scratch("study-bad");
    std::fs::create_dir_all(dir.join("empty")).unwrap();
    let scenario = root().join("scenarios/cut-in.toml");
    let scenario = scenario.to_str().unwrap();
    for (args, expected) in [
        (vec!["study", "missing.toml"], "missing.toml"),
        (vec!["study", "empty"], "no scenario files"),
        (vec!["study", scenario, "--presets", "no-such-preset"], "no-such-preset"),
        (vec!["study", scenario, "--shapes", "triangle"], "not a shape"),
    ] {
        let out = egolab(&dir, &[&args[..], &["-q", "--out", "never"]].concat());
        let (_, stderr) = text(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
        assert!(!dir.join("never").exists(), "{args:?} left a report behind");
    }
}
