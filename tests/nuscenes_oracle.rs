//! `--format nuscenes` against `nuscenes-devkit`: a small synthetic data set in the v1.0
//! table layout (tests/oracles/nuscenes_synth.py), loaded by the devkit, whose ego-frame
//! boxes egolab must give to 1e-9, whose evaluation filters egolab must apply as the devkit
//! does, and whose ego track must reach SDE@t; and a larger one with detections
//! (tests/oracles/nuscenes_eval.py), whose mAP, TP errors and NDS egolab must give as the
//! devkit's `DetectionEval` does, to 1e-6.

use crate::support::{egolab, python::datasets_python, scratch, text};
use serde_json::Value;
use std::collections::HashMap;
use std::path::Path;
use std::process::Command;

/// Makes the data set of `script` in `dir` and returns what the devkit says of it.
fn oracle(script: &str, dir: &Path, seed: u32) -> Value {
    let out = Command::new(datasets_python())
        .arg(crate::support::root().join("tests/oracles").join(script))
        .arg(dir)
        .arg(seed.to_string())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out).1);
    serde_json::from_slice(&out.stdout).unwrap()
}

fn convert(dir: &Path, filters: &[&str]) -> Value {
    let mut args =
        vec!["convert", "--format", "nuscenes", "--dataroot", ".", "--version", "v1.0-mini"];
    args.extend(["--results", "results.json", "--out", "f.json", "--force"]);
    args.extend(filters);
    let out = egolab(dir, &args);
    assert!(out.status.success(), "{}", text(&out).1);
    serde_json::from_str(&std::fs::read_to_string(dir.join("f.json")).unwrap()).unwrap()
}

fn frames_by_id(frames: &Value) -> HashMap<String, Value> {
    frames["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| (f["id"].as_str().unwrap().to_owned(), f.clone()))
        .collect()
}

fn close(b: &Value, row: &[Value], what: &str) {
    for (key, i) in [("x", 0), ("y", 1), ("length", 2), ("width", 3), ("theta", 4)] {
        let (mine, theirs) = (b[key].as_f64().unwrap(), row[i].as_f64().unwrap());
        assert!((mine - theirs).abs() <= 1e-9, "{what} {key}: egolab {mine}, devkit {theirs}");
    }
}

#[test]
fn ego_frame_boxes_and_filters_are_the_devkits() {
    for seed in [7, 8] {
        let dir = scratch("nuscenes");
        let devkit = oracle("nuscenes_synth.py", &dir, seed);
        // Unfiltered: every annotation and every result box, each in its sample's ego frame.
        let frames = frames_by_id(&convert(&dir, &["--filters", "none"]));
        assert_eq!(frames.len(), 8, "2 scenes of 4 key frames");
        let mut count = 0;
        for (sample, rows) in devkit["ground_truth"].as_object().unwrap() {
            let frame = &frames[sample];
            for row in rows.as_array().unwrap() {
                let row = row.as_array().unwrap();
                let gt = frame["ground_truth"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .find(|g| g["id"] == row[0])
                    .unwrap();
                close(&gt["box"], &row[1..], &format!("{sample} {}", row[0]));
                assert_eq!(gt["class"], row[6], "--filters none keeps the category");
                count += 1;
            }
            assert_eq!(
                frame["ground_truth"].as_array().unwrap().len(),
                rows.as_array().unwrap().len()
            );
        }
        assert_eq!(count, 62);
        for (sample, rows) in devkit["detections"].as_object().unwrap() {
            let detections = frames[sample]["detections"].as_array().unwrap();
            assert_eq!(detections.len(), rows.as_array().unwrap().len());
            for (d, row) in detections.iter().zip(rows.as_array().unwrap()) {
                let row = row.as_array().unwrap();
                close(&d["box"], row, sample);
                assert_eq!(d["class"], row[5]);
                assert_eq!(d["score"], row[6]);
            }
        }
        // The devkit's evaluation filters (classes, range, points): the same ground truths
        // with the same detection names, and as many detections per sample.
        let frames = frames_by_id(&convert(&dir, &[]));
        let kept = devkit["kept_ground_truth"].as_object().unwrap();
        for (sample, frame) in &frames {
            let mut mine: Vec<(String, String)> = frame["ground_truth"]
                .as_array()
                .unwrap()
                .iter()
                .map(|g| {
                    (g["id"].as_str().unwrap().to_owned(), g["class"].as_str().unwrap().to_owned())
                })
                .collect();
            let mut theirs: Vec<(String, String)> = kept
                .get(sample)
                .map(|rows| {
                    rows.as_array()
                        .unwrap()
                        .iter()
                        .map(|r| {
                            (r[0].as_str().unwrap().to_owned(), r[1].as_str().unwrap().to_owned())
                        })
                        .collect()
                })
                .unwrap_or_default();
            mine.sort();
            theirs.sort();
            assert_eq!(mine, theirs, "{sample}");
            let detections = frame["detections"].as_array().unwrap().len() as u64;
            assert_eq!(
                Some(detections),
                devkit["kept_detections"][sample].as_u64().or(Some(0)),
                "{sample}"
            );
        }
        // The ego's track: LIDAR_TOP sweeps at 20 Hz reach 0.5 s steps. The first key frame
        // of a scene sees the ego 8 m/s x 0.5 s ahead, its box centre 1.295 m ahead of the
        // rear axle: x ~ 1.295 + 4 m (the drive turns 0.04 rad in that time).
        let first = &frames[devkit["ground_truth"].as_object().unwrap().keys().min().unwrap()];
        let poses = first["ego"]["poses"].as_array().unwrap();
        assert_eq!(poses[0]["x"], 1.295);
        assert!(
            poses.len() > 1 && (poses[1]["x"].as_f64().unwrap() - 5.29).abs() < 0.01,
            "{poses:?}"
        );
    }
}

/// A results file naming a sample the tables do not have, and a NaN in an annotation (as
/// Python's json writes one): exit 2, located (the results key; the table's line and
/// column), nothing written.
#[test]
fn unknown_sample_tokens_and_nans_are_located() {
    let dir = scratch("nuscenes-bad");
    oracle("nuscenes_synth.py", &dir, 9);
    let results = std::fs::read_to_string(dir.join("results.json")).unwrap();
    let bad = results.replacen("\"results\": {", "\"results\": {\"no-such-sample\": [], ", 1);
    assert_ne!(bad, results);
    std::fs::write(dir.join("bad-results.json"), bad).unwrap();
    let run = |results: &str, needles: &[&str]| {
        for command in ["eval", "convert"] {
            let args = [
                command,
                "--format",
                "nuscenes",
                "--dataroot",
                ".",
                "--version",
                "v1.0-mini",
                "--results",
                results,
                "--out",
                "o.json",
            ];
            let out = egolab(&dir, &args);
            let (_, stderr) = text(&out);
            assert_eq!(out.status.code(), Some(2), "{stderr}");
            for needle in needles {
                assert!(stderr.contains(needle), "{needle:?} not in {stderr}");
            }
            assert!(!dir.join("o.json").exists());
        }
    };
    run("bad-results.json", &["bad-results.json: results[\"no-such-sample\"]: no such sample"]);
    // The first annotation's first coordinate made NaN.
    let table = dir.join("v1.0-mini/sample_annotation.json");
    let text_before = std::fs::read_to_string(&table).unwrap();
    let start = text_before.find("\"translation\": [").unwrap() + "\"translation\": [".len();
    let number =
        start + text_before[start..].find(|c: char| c == '-' || c.is_ascii_digit()).unwrap();
    let end = number + text_before[number..].find(',').unwrap();
    std::fs::write(&table, format!("{}NaN{}", &text_before[..number], &text_before[end..]))
        .unwrap();
    let line = text_before[..number].matches('\n').count() + 1;
    run(
        "results.json",
        &[&format!("sample_annotation.json: line {line}, column "), "expected value"],
    );
}

/// Every number of the devkit's summary equals egolab's within 1e-6, a NaN of the devkit's
/// (an error a class has not) being egolab's null; returns how many were compared.
fn same_numbers(devkit: &Value, mine: &Value, path: &str) -> usize {
    match devkit {
        Value::Object(fields) => {
            fields.iter().map(|(k, v)| same_numbers(v, &mine[k], &format!("{path}/{k}"))).sum()
        }
        Value::Null => {
            assert!(mine.is_null(), "{path}: devkit NaN, egolab {mine}");
            0
        }
        _ => {
            let (theirs, ours) = (devkit.as_f64().unwrap(), mine.as_f64());
            let ours = ours.unwrap_or_else(|| panic!("{path}: devkit {theirs}, egolab {mine}"));
            assert!((theirs - ours).abs() <= 1e-6, "{path}: devkit {theirs}, egolab {ours}");
            1
        }
    }
}

fn nuscenes_metrics(dir: &Path, filters: &[&str]) -> Value {
    let mut args = vec!["eval", "--format", "nuscenes", "--dataroot", ".", "--version"];
    args.extend(["v1.0-mini", "--results", "results.json", "--metrics", "nuscenes", "--json"]);
    args.extend(filters);
    let out = egolab(dir, &args);
    assert!(out.status.success(), "{}", text(&out).1);
    let metrics: Value = serde_json::from_slice(&out.stdout).unwrap();
    metrics["nuscenes"].clone()
}

/// mAP, per class and threshold AP, TP errors, TP scores and NDS: the devkit's
/// `DetectionEval` on two generated data sets (all ten classes; global-frame errors under a
/// pitched and rolled ego; unknown ground-truth velocities and attributes; a bicycle in a
/// rack). Without the rack filter the bicycles' AP is not the devkit's: the case is there.
/// Without the class mapping the classes are the categories.
#[test]
fn metrics_equal_the_devkits_detection_eval() {
    for seed in [1, 2] {
        let dir = scratch("nuscenes-eval");
        let devkit = oracle("nuscenes_eval.py", &dir, seed);
        let mine = nuscenes_metrics(&dir, &[]);
        // 10 classes x (4 APs + 1 mean + 5 errors, 3 of the cones' and 2 of the barriers'
        // undefined) + mAP + 5 errors + 5 scores + NDS.
        assert_eq!(same_numbers(&devkit, &mine, ""), 10 * 10 - 5 + 1 + 5 + 5 + 1);
        let nds = mine["nd_score"].as_f64().unwrap();
        assert!(nds > 0.3 && nds < 0.7, "a detector neither perfect nor useless: {nds}");
        let without_racks = nuscenes_metrics(&dir, &["--filters", "classes,range,points"]);
        assert_ne!(without_racks["mean_dist_aps"]["bicycle"], devkit["mean_dist_aps"]["bicycle"]);
        // Categories not mapped: their own names are the classes (those of the ground truths).
        let classes = nuscenes_metrics(&dir, &["--filters", "none"])["config"]["classes"].clone();
        let classes: Vec<&str> =
            classes.as_array().unwrap().iter().map(|c| c.as_str().unwrap()).collect();
        assert!(classes.contains(&"vehicle.car") && classes.contains(&"animal"), "{classes:?}");
    }
}
