//! `--format waymo` against the Waymo Open Dataset's official metrics op, on the dataset
//! repository's own metric test files (shared/peer-data/waymo, PROVENANCE.md).
//!
//! IoU-AP per class at t = 0 with bird's-eye boxes, the op (`box_type: TYPE_2D`, Waymo's
//! thresholds 0.7 vehicle, 0.5 pedestrian and sign) beside egolab (`--iou-thr` the same per
//! class, `--iou-region box`). Measured on these files (docs/formats.md has the table):
//!
//! | class, level | official op | op, score-first, every score a cutoff | egolab |
//! |---|---|---|---|
//! | vehicle, LEVEL_2 | 0.2132 | 0.2143 | 0.2144 |
//! | pedestrian, LEVEL_2 | 0.1412 | 0.1421 | 0.1448 |
//! | sign, LEVEL_2 | 0.0837 | 0.0836 | 0.0812 |
//! | vehicle, LEVEL_1 | 0.2230 | 0.2242 | 0.2056 |
//! | pedestrian, LEVEL_1 | 0.1506 | 0.1516 | 0.1149 |
//! | sign, LEVEL_1 | 0.1287 | 0.1285 | 0.0367 |
//!
//! Why they differ. At LEVEL_2 (every ground truth counts) by at most 0.004: the op matches
//! by Hungarian assignment on IoU, egolab (metrics.md) greedily by score, each detection
//! taking the nearest unmatched centre within 3 m and testing its IoU; the op samples the PR
//! curve at 101 score cutoffs and fills recall gaps wider than 0.05 by interpolation,
//! egolab takes every detection's point (all-point AP); the op works in float32. Giving the
//! op egolab's score-first matching and a cutoff at every score moves it towards egolab for
//! vehicles and pedestrians (the remainder is nearest centre against best IoU). At LEVEL_1
//! egolab is lower for every class: Waymo treats a LEVEL_2 ground truth as "don't care" (a
//! prediction on it is neither TP nor FP), egolab's frames have no such flag, so
//! `--difficulty level-1` drops those ground truths and a prediction on one is an FP; signs,
//! most of whose labels are LEVEL_2 here, lose most.

use crate::support::{egolab, python::waymo_python, root, text};
use serde_json::Value;
use std::process::Command;

fn peer(name: &str) -> String {
    root().join("../shared/peer-data/waymo").join(name).display().to_string()
}

/// `egolab eval --format waymo` of a pair with more flags: its stdout.
fn eval_waymo(gt: &str, pred: &str, flags: &[&str]) -> Vec<u8> {
    let mut args = vec!["eval", "--format", "waymo", "--gt", gt, "--pred", pred];
    args.extend(flags);
    let out = egolab(root(), &args);
    assert!(out.status.success(), "{}", text(&out).1);
    out.stdout
}

/// egolab's IoU-AP per class at one threshold and level.
fn egolab_ap(thr: &str, level: &str) -> Value {
    let (gt, pred) = (peer("fake_ground_truths.bin"), peer("fake_predictions.bin"));
    let flags = ["--iou-thr", thr, "--iou-region", "box", "--difficulty", level, "--json"];
    let m: Value = serde_json::from_slice(&eval_waymo(&gt, &pred, &flags)).unwrap();
    m["by_class"].clone()
}

#[test]
fn iou_ap_per_class_is_the_official_ops_up_to_matching_and_sampling() {
    let out = Command::new(waymo_python())
        .arg(root().join("tests/oracles/waymo_ap.py"))
        .args([peer("fake_ground_truths.bin"), peer("fake_predictions.bin")])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out).1);
    let theirs: Value = serde_json::from_slice(&out.stdout).unwrap();
    // The files as PROVENANCE.md describes them, read by both.
    assert_eq!(theirs["objects"]["ground_truths"], 1010);
    assert_eq!(theirs["objects"]["predictions"], 2263);
    assert_eq!(theirs["objects"]["frames"], 20);
    assert_eq!(theirs["objects"]["predictions_in_nlz"], 0, "egolab does not read no-label zones");
    let (gt, pred) = (peer("fake_ground_truths.bin"), peer("fake_predictions.bin"));
    let stdout = String::from_utf8(eval_waymo(&gt, &pred, &[])).unwrap();
    assert!(stdout.contains("20 frames, 1010 ground truths, 2263 detections"), "{stdout}");
    assert!(stdout.contains("t = 0 only"), "no --poses: the summary says so\n{stdout}");

    let mut table = String::from("class level official score-first egolab\n");
    for (level, flag) in [("LEVEL_2", "level-2"), ("LEVEL_1", "level-1")] {
        let (at_07, at_05) = (egolab_ap("0.7", flag), egolab_ap("0.5", flag));
        for (class, ours) in [("vehicle", &at_07), ("pedestrian", &at_05), ("sign", &at_05)] {
            let official = theirs["official"][class][level]["ap"].as_f64().unwrap();
            let score_first = theirs["score_first"][class][level]["ap"].as_f64().unwrap();
            let mine = ours[class]["iou_ap"].as_f64().unwrap();
            table += &format!("{class} {level} {official:.4} {score_first:.4} {mine:.4}\n");
            if level == "LEVEL_2" {
                assert!(
                    (mine - official).abs() < 0.005,
                    "{class}: egolab {mine}, the op {official}\n{table}"
                );
            } else {
                assert!(
                    mine < official,
                    "{class} LEVEL_1: don't-care ground truths make egolab's FPs\n{table}"
                );
            }
        }
        // No cyclist in the files: the op says 0, egolab has no such class (undefined).
        assert_eq!(theirs["official"]["cyclist"][level]["ap"], 0.0);
        assert!(at_05.get("cyclist").is_none());
    }
    eprintln!("{table}");
}

/// `--metrics waymo`: Waymo's own AP and APH, and LET-AP, LET-APH and LET-APL (the LET
/// tool's settings), per type and per type and range, at both levels, equal to the op's (same
/// configurations: Hungarian matching, 101 cutoffs, TYPE_2D) within 1e-4, on its test files and on generated pairs (tests/oracles/waymo_ap.py
/// --generate: close objects, LEVEL_2 labels, flipped headings, duplicates, wrong types).
#[test]
fn waymo_ap_and_aph_equal_the_official_ops() {
    let dir = crate::support::scratch("waymo-metrics");
    let mut pairs = vec![(peer("fake_ground_truths.bin"), peer("fake_predictions.bin"))];
    for seed in [1, 2, 3] {
        let (gt, pred) = (dir.join(format!("gt{seed}.bin")), dir.join(format!("pred{seed}.bin")));
        let out = Command::new(waymo_python())
            .arg(root().join("tests/oracles/waymo_ap.py"))
            .args(["--generate", &seed.to_string()])
            .args([&gt, &pred])
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", text(&out).1);
        pairs.push((gt.display().to_string(), pred.display().to_string()));
    }
    let mut compared = 0;
    for (gt, pred) in &pairs {
        let out = Command::new(waymo_python())
            .arg(root().join("tests/oracles/waymo_ap.py"))
            .args([gt, pred])
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", text(&out).1);
        let theirs: Value = serde_json::from_slice(&out.stdout).unwrap();
        let m: Value =
            serde_json::from_slice(&eval_waymo(gt, pred, &["--metrics", "waymo", "--json"]))
                .unwrap();
        let close = |a: &Value, b: &Value, what: &str| {
            let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
            assert!((a - b).abs() <= 1e-4, "{gt} {what}: egolab {a}, the op {b}");
        };
        // AP and APH; LET-AP, LET-APH and LET-APL.
        for (op_key, key, metrics) in
            [("official", "waymo", &["ap", "aph"][..]), ("let", "waymo_let", &["ap", "aph", "apl"])]
        {
            let (theirs, mine) = (&theirs[op_key], &m[key]);
            for class in ["vehicle", "pedestrian", "sign", "cyclist"] {
                for level in ["LEVEL_1", "LEVEL_2"] {
                    for metric in metrics {
                        let what = format!("{key} {class} {level} {metric}");
                        close(
                            &mine["by_class"][class][level][metric],
                            &theirs[class][level][metric],
                            &what,
                        );
                        for range in ["[0, 30)", "[30, 50)", "[50, +inf)"] {
                            let (a, b) = (
                                &mine["by_range"][class][range][level],
                                &theirs["range"][class][range][level],
                            );
                            close(&a[metric], &b[metric], &format!("{what} {range}"));
                            compared += 1;
                        }
                    }
                }
            }
        }
    }
    assert_eq!(compared, 4 * 4 * 2 * (2 + 3) * 3);
    // The summary's own table, one row per type and per type and range, and the same
    // numbers at one thread and at two.
    let (gt, pred) = &pairs[0];
    let run = |jobs: &str| eval_waymo(gt, pred, &["--metrics", "all", "--jobs", jobs]);
    let (one, two) = (run("1"), run("2"));
    assert_eq!(one, two);
    let summary = String::from_utf8(one).unwrap();
    assert!(summary.contains("Waymo detection metrics"), "{summary}");
    assert!(summary.lines().any(|l| l.starts_with("vehicle [50, +inf)")), "{summary}");
}
