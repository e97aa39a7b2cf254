//! `egolab eval` and `egolab validate` end to end: results on the shipped example (worked out
//! by hand below), every kind of bad input of eval-format.md, exit codes and atomic output.

use crate::support::{egolab, root, scratch, text};
use serde_json::Value;

fn example() -> String {
    root().join("examples/frames.json").display().to_string()
}

#[test]
fn example_metrics_match_the_hand_computation() {
    let out = egolab(root(), &["eval", &example(), "--json"]);
    assert!(out.status.success(), "{}", text(&out).1);
    let m: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(m["format"], "egolab.metrics/1");
    // Detections by score: lead car (SDE ~0, TP), parked van (SDE_lat 2 - 1.7 = 0.3 >= 0.2,
    // FP), walker (SDE 0.15, TP), far car (no candidate, FP). 3 ground truths.
    // Curve (1/3, 1), (1/3, 1/2), (2/3, 2/3), (2/3, 1/2): SDE-AP = 1/3 + 1/3 * 2/3 = 5/9.
    let f = |v: &Value| v.as_f64().unwrap();
    assert!((f(&m["ap"]["sde_ap"]) - 5.0 / 9.0).abs() < 1e-12);
    // IoU matching: IoUs 0.912, 17/23 (van: overlap 5 x 1.7 over 11.5) and 0.36/0.49
    // (walker: GT box inside the detection's) are all >= 0.7: TP, TP, TP, FP -> 1.
    assert_eq!(f(&m["ap"]["iou_ap"]), 1.0);
    let pairs = m["pairs"].as_array().unwrap();
    assert_eq!(pairs.len(), 3);
    assert_eq!(pairs[1]["gt"], "parked-van");
    assert!((f(&pairs[1]["iou"]) - 17.0 / 23.0).abs() < 1e-12);
    assert!((f(&pairs[1]["by_t"][0]["sde_lat"]) - 0.3).abs() < 1e-12);
    // The walker has no poses: it exists at t = 0 only.
    assert_eq!(pairs[2]["by_t"].as_array().unwrap().len(), 1);
    // Ego 4.8 x 2.0 scaled by 1.8: y within +-1.8. The van's box (y 2..4) never meets it, its
    // detection (y 1.7..3.7) always does: one FP at each time, CDA 0.
    for at in m["collision"]["by_t"].as_array().unwrap() {
        assert_eq!(
            (at["tp"].as_u64(), at["fp"].as_u64(), at["fn"].as_u64()),
            (Some(0), Some(1), Some(0))
        );
        assert_eq!(f(&at["cda"]), 0.0);
    }
    assert_eq!(m["collision"]["table1"]["tp"]["sde_mean"], Value::Null);
    // Buckets: nothing within 5 m (undefined); [5, 10) holds the van and the walker (at 5.0 m
    // exactly) with their detections: FP then TP -> 1/2 * 1/2.
    assert_eq!(m["ap"]["buckets"][0]["sde_ap"], Value::Null);
    assert_eq!(f(&m["ap"]["buckets"][1]["sde_ap"]), 0.25);
    assert_eq!(m["ap"]["buckets"][1]["min"], 5.0);
    // At t = 0.5 the walker is gone: lead car TP, then three FPs over 2 GTs -> 1/2.
    assert_eq!(f(&m["ap"]["by_t"][1]["sde_ap"]), 0.5);
    assert_eq!(f(&m["ap"]["by_t"][0]["sde_apd"]), f(&m["ap"]["sde_apd"]));
    assert_eq!(f(&m["by_class"]["pedestrian"]["sde_ap"]), 1.0);
    assert!(m["config"].get("iou_region").is_none());
}

#[test]
fn overrides_reach_the_config_and_the_results() {
    let out = egolab(
        root(),
        &["eval", &example(), "--json", "--delta", "0.35", "--iou-region", "box", "--beta", "0"],
    );
    assert!(out.status.success(), "{}", text(&out).1);
    let m: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(m["config"]["delta"], 0.35);
    assert_eq!(m["config"]["iou_region"], "box");
    // With delta 0.35 the van becomes a TP: TP, TP, TP, FP -> SDE-AP 1; beta 0 makes APD = AP.
    assert_eq!(m["ap"]["sde_ap"], 1.0);
    assert_eq!(m["ap"]["sde_apd"], 1.0);
}

/// `--iou-thr` by class, on the example (IoUs: lead car 0.912, van 17/23 = 0.739, walker
/// 0.36/0.49 = 0.735; the far car has no candidate). A pair is judged by its ground truth's
/// class.
#[test]
fn iou_thresholds_by_class() {
    let ap = |thr: &str| {
        let out = egolab(root(), &["eval", &example(), "--json", "--iou-thr", thr]);
        assert!(out.status.success(), "{}", text(&out).1);
        serde_json::from_slice::<Value>(&out.stdout).unwrap()
    };
    // car 0.8: the van fails, the walker passes at the plain 0.7: TP, FP, TP, FP over 3
    // ground truths -> 1/3 x 1 + 1/3 x 2/3 = 5/9. Cars alone: TP, FP, FP over 2 -> 1/2.
    let m = ap("car=0.8");
    assert!((m["ap"]["iou_ap"].as_f64().unwrap() - 5.0 / 9.0).abs() < 1e-12);
    assert_eq!(m["by_class"]["car"]["iou_ap"], 0.5);
    assert_eq!(m["by_class"]["pedestrian"]["iou_ap"], 1.0);
    assert_eq!(m["config"]["iou_thr_by_class"]["car"], 0.8);
    assert_eq!(m["config"]["iou_thr"], 0.7);
    // pedestrian 0.8, cars at 0.7: TP, TP, FP, FP -> 2/3.
    let m = ap("pedestrian=0.8");
    assert!((m["ap"]["iou_ap"].as_f64().unwrap() - 2.0 / 3.0).abs() < 1e-12);
    // A plain number and a class: cars at 0.75 (the van fails), the walker at 0.7 -> 5/9.
    let m = ap("0.75,pedestrian=0.7");
    assert!((m["ap"]["iou_ap"].as_f64().unwrap() - 5.0 / 9.0).abs() < 1e-12);
    assert_eq!(m["config"]["iou_thr"], 0.75);
    // Without classes named, the output's config is as before.
    assert!(ap("0.7")["config"].get("iou_thr_by_class").is_none());
    for bad in ["car=1.5", "=0.5", "car=0.5,car=0.6", "x"] {
        let out = egolab(root(), &["eval", &example(), "--iou-thr", bad]);
        assert_eq!(out.status.code(), Some(2), "{bad}: {}", text(&out).1);
        assert!(text(&out).1.contains("--iou-thr"), "{bad}: {}", text(&out).1);
    }
}

/// `--metrics nuscenes` on the example's bird's-eye boxes, worked by hand. Cars: the 0.95 and
/// 0.8 detections take the two cars (0.05 and 0.3 m off), the 0.3 one is an FP: precision 1,
/// 1, 2/3 at recall 1/2, 1, 1, so the resampled curve is 1 but 2/3 at recall 1 (numpy's
/// interp takes a repeated point's last value): AP = (89 x 0.9 + 0.5667) / 90 / 0.9 =
/// 0.995885 at every threshold. The walker: AP 1. Translation error of the cars: running
/// means 0.05, 0.175 at confidences 0.95, 0.8; the confidence is 0.95 up to recall 1/2, then
/// 0.95 - 0.3 (r - 1/2), then 0.3 at recall 1: errors 0.05, then 0.05 + 0.25 (r - 1/2), then
/// 0.175, whose mean from recall 0.11 is (1.95 + 5.5625 + 0.175) / 90 = 0.085417; the
/// walker's 0. Frames have no velocities or attributes: those, and NDS, are null.
#[test]
fn nuscenes_metrics_of_a_frames_file() {
    let out = egolab(root(), &["eval", &example(), "--json", "--metrics", "nuscenes"]);
    assert!(out.status.success(), "{}", text(&out).1);
    let m: Value = serde_json::from_slice(&out.stdout).unwrap();
    let n = &m["nuscenes"];
    assert_eq!(n["config"]["classes"], serde_json::json!(["car", "pedestrian"]));
    let close = |v: &Value, want: f64| (v.as_f64().unwrap() - want).abs() < 1e-6;
    for th in ["0.5", "1.0", "2.0", "4.0"] {
        assert!(close(&n["label_aps"]["car"][th], 0.995885), "{}", n["label_aps"]);
        assert!(close(&n["label_aps"]["pedestrian"][th], 1.0), "{}", n["label_aps"]);
    }
    assert!(close(&n["mean_ap"], (0.995885 + 1.0) / 2.0));
    assert!(close(&n["label_tp_errors"]["car"]["trans_err"], 0.085417));
    assert!(close(&n["tp_errors"]["trans_err"], 0.085417 / 2.0));
    for key in ["vel_err", "attr_err"] {
        assert!(n["tp_errors"][key].is_null() && n["tp_scores"][key].is_null(), "{key}");
    }
    assert!(n["nd_score"].is_null());
    // The egocentric keys are there as always.
    assert!(m["ap"]["sde_apd"].is_number());
    let out = egolab(root(), &["eval", &example(), "--metrics", "nuscenes"]);
    let (stdout, _) = text(&out);
    assert!(stdout.contains("nuScenes detection metrics"), "{stdout}");
    assert!(stdout.contains("NDS undefined"), "{stdout}");
}

#[test]
fn summary_table_is_readable() {
    let out = egolab(root(), &["eval", &example()]);
    let (stdout, _) = text(&out);
    assert!(out.status.success());
    assert!(stdout.contains("SDE-AP         0.5556"), "{stdout}");
    assert!(stdout.contains("[0, 5)          undefined  undefined"), "{stdout}");
    assert!(stdout.contains("pedestrian"), "{stdout}");
}

#[test]
fn out_is_written_atomically_and_not_on_error() {
    let dir = scratch("out");
    let out = egolab(&dir, &["eval", &example(), "--json", "--out", "metrics.json"]);
    assert!(out.status.success(), "{}", text(&out).1);
    assert!(out.stdout.is_empty());
    let written: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(written["format"], "egolab.metrics/1");
    std::fs::write(dir.join("bad.json"), "{\"format\": \"egolab.frames/1\", \"frames\": [}")
        .unwrap();
    let out = egolab(&dir, &["eval", "bad.json", "--out", "fail.json"]);
    assert_eq!(out.status.code(), Some(2));
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(!names.iter().any(|n| n.contains("fail") || n.contains(".tmp")), "{names:?}");
}

/// A valid one-frame file with `ego`, `gt`, `dets` spliced in, so each case breaks one rule.
fn frames_file(ego: &str, gts: &str, dets: &str) -> String {
    format!(
        r#"{{"format": "egolab.frames/1", "frames": [{{"id": "f0", "ego": {ego}, "ground_truth": [{gts}], "detections": [{dets}]}}]}}"#
    )
}

const EGO: &str = r#"{"length": 4.8, "width": 2, "poses": [{"t": 0, "x": 0, "y": 0, "theta": 0}, {"t": 0.5, "x": 1, "y": 0, "theta": 0}]}"#;
const GT: &str = r#"{"id": "car", "box": {"x": 10, "y": 0, "length": 4, "width": 2, "theta": 0}}"#;
const DET: &str =
    r#"{"score": 0.5, "box": {"x": 10, "y": 0, "length": 4, "width": 2, "theta": 0}}"#;

fn expect_problem(file: &str, wanted: &[&str]) {
    let dir = scratch("bad");
    std::fs::write(dir.join("f.json"), file).unwrap();
    for command in ["eval", "validate"] {
        let out = egolab(&dir, &[command, "f.json"]);
        let (stdout, stderr) = text(&out);
        assert_eq!(out.status.code(), Some(2), "{command} on {file}\nstderr: {stderr}");
        assert!(stdout.is_empty(), "{stdout}");
        assert!(stderr.starts_with("egolab: error: "), "{stderr}");
        for w in wanted {
            assert!(stderr.contains(w), "{command}: expected {w:?} in\n{stderr}\nfor {file}");
        }
    }
}

#[test]
fn every_error_of_the_format_is_located() {
    let gt_with = |extra: &str| {
        format!(
            r#"{{"id": "car", "box": {{"x": 10, "y": 0, "length": 4, "width": 2, "theta": 0}}, {extra}}}"#
        )
    };
    let cases: Vec<(String, Vec<&str>)> = vec![
        (frames_file(EGO, GT, DET).replace("\"x\": 10, \"y\": 0, \"length\": 4", "\"x\": NaN, \"y\": 0, \"length\": 4"), vec!["line 1, column"]),
        (frames_file(EGO, &GT.replace("\"length\": 4", "\"length\": -1.2"), DET), vec!["frame \"f0\", ground truth \"car\", field box.length: negative value -1.2"]),
        (frames_file(EGO, &gt_with(r#""boundary": {"polygon": [[0, 0], [1, 0], [1, 0]]}"#), DET), vec!["ground truth \"car\", field boundary.polygon: polygon has 2 distinct vertices"]),
        (frames_file(EGO, &gt_with(r#""boundary": {"polygon": [[0, 0], [1, 1], [2, 2]]}"#), DET), vec!["field boundary.polygon: polygon vertices are all collinear"]),
        (frames_file(EGO, GT, r#"{"score": 0.5, "boundary": {"polygon": [[0, 0], [1, 1], [1, 0], [0, 1]]}}"#), vec!["frame \"f0\", detection 0, field boundary.polygon: polygon is not simple"]),
        (frames_file(EGO, &gt_with(r#""boundary": {"points": []}"#), DET), vec!["field boundary.points: point set is empty"]),
        (frames_file(EGO, &gt_with(r#""colour": "red""#), DET), vec!["ground truth \"car\", field colour: unknown field"]),
        (frames_file(EGO, r#"{"id": "car"}"#, DET), vec!["ground truth \"car\", field box: missing required field"]),
        (frames_file(EGO, GT, r#"{"score": "high", "box": {"x": 10, "y": 0, "length": 4, "width": 2, "theta": 0}}"#), vec!["detection 0, field score: expected a score in [0, 1], found a string"]),
        (frames_file(EGO, GT, DET).replace("egolab.frames/1", "egolab.frames/2"), vec!["field format: unsupported format \"egolab.frames/2\""]),
        (frames_file(&EGO.replace("\"t\": 0.5", "\"t\": 0"), GT, DET), vec!["frame \"f0\", field ego.poses[1].t: times are not increasing"]),
        (frames_file(&EGO.replace("\"t\": 0,", "\"t\": 0.1,"), GT, DET), vec!["field ego.poses[0].t: the first time must be 0, got 0.1"]),
        (frames_file(EGO, &gt_with(r#""poses": [{"t": 0, "x": 10, "y": 0, "theta": 0}, {"t": 1, "x": 11, "y": 0, "theta": 0}]"#), DET), vec!["ground truth \"car\", field poses[1].t: time 1 is not the ego's time 0.5"]),
        (frames_file(EGO, GT, &DET.replace("0.5", "1.5")), vec!["detection 0, field score: score 1.5 outside [0, 1]"]),
        (frames_file(EGO, GT, &DET.replace("\"score\": 0.5,", "\"score\": 0.5, \"score\": 0.6,")), vec!["detection 0, field score: duplicate key"]),
        (frames_file(EGO, &format!("{GT}, {GT}"), DET), vec!["ground truth \"car\", field id: duplicate id \"car\""]),
        (frames_file(EGO, GT, &DET.replace("\"score\": 0.5,", "\"score\": 0.5, \"object_id\": \"bus\",")), vec!["detection 0, field object_id: \"bus\" names no ground truth of this frame"]),
        (frames_file(EGO, GT, r#"{"score": 0.5}"#), vec!["frame \"f0\", detection 0: needs at least one of box or boundary, has neither"]),
        (
            r#"{"format": "egolab.frames/1", "frames": [{"id": "a", "ego": {"length": 1, "width": 1, "poses": [{"t": 0, "x": 0, "y": 0, "theta": 0}]}}, {"id": "a", "ego": {"length": 1, "width": 1, "poses": [{"t": 0, "x": 0, "y": 0, "theta": 0}]}}]}"#.to_string(),
            vec!["frame \"a\", field id: duplicate frame id"],
        ),
        (r#"{"frames": []}"#.to_string(), vec!["field format: missing required field"]),
    ];
    for (file, wanted) in cases {
        expect_problem(&file, &wanted);
    }
}

#[test]
fn all_problems_are_listed_not_only_the_first() {
    let file = frames_file(
        EGO,
        &GT.replace("\"length\": 4", "\"length\": -1"),
        r#"{"score": 2, "box": {"x": 1}}"#,
    );
    expect_problem(
        &file,
        &[
            "6 problems",
            "field box.length",
            "detection 0, field score",
            "detection 0, field box.y: missing required field",
        ],
    );
}

#[test]
fn validate_accepts_the_example_and_the_cli_rejects_bad_flags() {
    let out = egolab(root(), &["validate", &example()]);
    assert!(out.status.success());
    assert!(
        text(&out).0.contains("valid egolab.frames/1 (1 frames, 3 ground truths, 4 detections)")
    );
    // A usage error (clap's code 2) and a setting out of range (ours, 2).
    assert_eq!(egolab(root(), &["eval", &example(), "--no-such-flag"]).status.code(), Some(2));
    let out = egolab(root(), &["eval", &example(), "--dmin", "0"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out).1.contains("dmin = 0: expected a positive number of metres"),
        "{}",
        text(&out).1
    );
    let out = egolab(root(), &["eval", "no/such/file.json"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out).1.contains("opening frames file no/such/file.json"), "{}", text(&out).1);
}

/// A frames file of `n` frames with moving objects, boxes, outlines and classes, made from
/// closed formulas so that it needs no generator.
fn many_frames(n: usize) -> String {
    let mut frames = Vec::new();
    for f in 0..n {
        let a = f as f64 * 0.37;
        let poses = |x0: f64, y0: f64, v: f64| {
            (0..5).map(|k| serde_json::json!({"t": k as f64 * 0.5, "x": x0 + v * k as f64 * 0.5, "y": y0, "theta": 0.01 * k as f64})).collect::<Vec<_>>()
        };
        let gts: Vec<Value> = (0..6)
            .map(|g| {
                let (x, y) = (4.0 + 5.0 * g as f64 + a.sin(), (g as f64 - 2.5) * 2.2 + a.cos());
                serde_json::json!({"id": format!("o{g}"), "class": if g % 2 == 0 { "car" } else { "truck" },
                    "box": {"x": x, "y": y, "length": 4.5, "width": 1.9, "theta": 0.0},
                    "boundary": {"polygon": [[x - 2.2, y - 0.9], [x + 2.25, y - 0.95], [x + 2.2, y + 0.9], [x - 2.25, y + 0.95]]},
                    "poses": poses(x, y, 2.0 + g as f64)})
            })
            .collect();
        let dets: Vec<Value> = (0..6)
            .map(|g| {
                let (x, y) = (4.1 + 5.0 * g as f64 + a.sin(), (g as f64 - 2.5) * 2.2 + a.cos() - 0.1 * (a + g as f64).sin());
                serde_json::json!({"score": ((f * 7 + g * 3) % 10) as f64 / 10.0, "object_id": format!("o{g}"),
                    "class": if g % 2 == 0 { "car" } else { "truck" },
                    "box": {"x": x, "y": y, "length": 4.7, "width": 2.0, "theta": 0.02}})
            })
            .collect();
        let ego = serde_json::json!({"length": 4.8, "width": 2.0, "poses": poses(0.0, 0.0, 8.0)});
        frames.push(serde_json::json!({"id": format!("f{f}"), "ego": ego, "ground_truth": gts, "detections": dets}));
    }
    serde_json::to_string(&serde_json::json!({"format": "egolab.frames/1", "frames": frames}))
        .unwrap()
}

#[test]
fn output_is_byte_identical_for_any_thread_count() {
    let dir = scratch("jobs");
    std::fs::write(dir.join("many.json"), many_frames(300)).unwrap();
    let run = |jobs: &str| {
        let out = egolab(&dir, &["eval", "many.json", "--json", "--jobs", jobs]);
        assert!(out.status.success(), "{}", text(&out).1);
        out.stdout
    };
    let one = run("1");
    assert_eq!(one, run("2"));
    assert_eq!(one, run("7"));
    let m: Value = serde_json::from_slice(&one).unwrap();
    assert_eq!(m["pairs"].as_array().unwrap().len(), 1800);
    assert_eq!(m["ap"]["by_t"].as_array().unwrap().len(), 5);
    assert!(m["by_class"]["truck"]["sde_ap"].is_number());
}

#[test]
fn a_closed_stdout_is_not_an_error() {
    // `egolab eval --json big.json | head -c 1`: the pipe closes early; exit code 0.
    let dir = scratch("pipe");
    std::fs::write(dir.join("many.json"), many_frames(200)).unwrap();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_egolab"))
        .args(["eval", "many.json", "--json"])
        .current_dir(&dir)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.stderr.is_empty(), "{}", String::from_utf8_lossy(&out.stderr));
}
