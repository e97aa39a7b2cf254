//! `--format av2` against the `av2` package, on the av2-api's own fixtures
//! (shared/peer-data/av2, PROVENANCE.md): every box egolab writes equals the package's
//! reading (`av2.utils.io.read_feather`, yaw as its detection evaluation takes it) to 1e-9,
//! and SDE@t runs over the log's ego poses.

use crate::support::{egolab, python::datasets_python, root, scratch, text};
use serde_json::Value;
use std::collections::HashMap;
use std::path::Path;
use std::process::Command;

fn peer(name: &str) -> String {
    root().join("../shared/peer-data/av2").join(name).display().to_string()
}

/// The package's rows per file: `[log, timestamp_ns, track, x, y, length, width, yaw]`.
fn av2_rows(files: &[&str]) -> Value {
    let out = Command::new(datasets_python())
        .arg(root().join("tests/oracles/av2_boxes.py"))
        .args(files)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out).1);
    serde_json::from_slice(&out.stdout).unwrap()
}

fn convert(dir: &Path, annotations: &str, detections: &str) -> Value {
    let out = egolab(
        dir,
        &[
            "convert",
            "--format",
            "av2",
            "--annotations",
            annotations,
            "--detections",
            detections,
            "--out",
            "f.json",
        ],
    );
    assert!(out.status.success(), "{}", text(&out).1);
    serde_json::from_str(&std::fs::read_to_string(dir.join("f.json")).unwrap()).unwrap()
}

/// Every row's box against egolab's: ground truths by (frame, track), detections by their
/// order within the frame. Returns how many were compared.
fn compare(frames: &Value, rows: &Value, default_log: &str, detections: bool) -> usize {
    let by_id: HashMap<&str, &Value> = frames["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| (f["id"].as_str().unwrap(), f))
        .collect();
    let mut seen: HashMap<String, usize> = HashMap::new();
    let rows = rows.as_array().unwrap();
    for row in rows {
        let log = row[0].as_str().unwrap_or(default_log);
        let frame_id = format!("{log}/{}", row[1]);
        let frame = by_id.get(frame_id.as_str()).unwrap_or_else(|| panic!("no frame {frame_id}"));
        let b = if detections {
            let k = seen.entry(frame_id.clone()).or_default();
            *k += 1;
            &frame["detections"][*k - 1]["box"]
        } else {
            let gt = frame["ground_truth"].as_array().unwrap().iter().find(|g| g["id"] == row[2]);
            &gt.unwrap_or_else(|| panic!("{frame_id}: no ground truth {}", row[2]))["box"]
        };
        for (key, i) in [("x", 3), ("y", 4), ("length", 5), ("width", 6), ("theta", 7)] {
            let (mine, theirs) = (b[key].as_f64().unwrap(), row[i].as_f64().unwrap());
            assert!((mine - theirs).abs() <= 1e-9, "{frame_id} {key}: egolab {mine}, av2 {theirs}");
        }
    }
    rows.len()
}

#[test]
fn evaluation_fixtures_read_as_the_av2_package_reads_them() {
    let dir = scratch("av2-fixtures");
    let (labels, detections) = (peer("labels.feather"), peer("detections.feather"));
    let frames = convert(&dir, &labels, &detections);
    let rows = av2_rows(&[&labels, &detections]);
    // 6 labels and 6 detections over 3 logs; the last detection's rotation is a quarter turn
    // about y (gimbal lock: av2's yaw 0, and egolab's).
    assert_eq!(compare(&frames, &rows[&labels], "", false), 6);
    assert_eq!(compare(&frames, &rows[&detections], "", true), 6);
    assert_eq!(frames["frames"].as_array().unwrap().len(), 3);
}

/// The log's annotations (11,364 cuboids, 156 sweeps) with detections made from them here
/// (each box moved 0.1 m along x and given a score) and the log's 2,706 ego poses.
#[test]
fn a_logs_annotations_and_sde_at_t_over_its_poses() {
    let dir = scratch("av2-log");
    // The annotations and their poses file side by side in a log folder, as av2 lays them.
    let log = dir.join("log-a");
    std::fs::create_dir_all(&log).unwrap();
    for name in ["annotations.feather", "city_SE3_egovehicle.feather"] {
        std::os::unix::fs::symlink(peer(name), log.join(name)).unwrap();
    }
    let made = Command::new(datasets_python())
        .args([
            "-c",
            "import sys, pyarrow.feather as f, pyarrow.compute as pc, pyarrow as pa\n\
             t = f.read_table(sys.argv[1])\n\
             t = t.set_column(t.schema.get_field_index('tx_m'), 'tx_m', pc.add(t['tx_m'], 0.1))\n\
             t = t.append_column('score', pa.array([0.5 + (i % 50) / 100 for i in range(len(t))]))\n\
             f.write_feather(t, sys.argv[2], compression='lz4')",
        ])
        .arg(log.join("annotations.feather"))
        .arg(dir.join("dts.feather"))
        .output()
        .unwrap();
    assert!(made.status.success(), "{}", text(&made).1);
    let annotations = log.display().to_string();
    let detections = dir.join("dts.feather").display().to_string();
    let frames = convert(&dir, &annotations, &detections);
    let rows = av2_rows(&[&peer("annotations.feather"), &detections]);
    assert_eq!(compare(&frames, &rows[&peer("annotations.feather")], "log-a", false), 11_364);
    assert_eq!(compare(&frames, &rows[&detections], "log-a", true), 11_364);
    let all = frames["frames"].as_array().unwrap();
    assert_eq!(all.len(), 156);
    // The poses cover the sweeps: the first frame sees the ego's 10 s ahead, at 0.5 s steps.
    assert_eq!(all[0]["ego"]["poses"].as_array().unwrap().len(), 21);

    let out = egolab(&dir, &["eval", "f.json", "--json"]);
    assert!(out.status.success(), "{}", text(&out).1);
    let m: Value = serde_json::from_slice(&out.stdout).unwrap();
    let by_t = m["ap"]["by_t"].as_array().unwrap();
    assert_eq!(by_t.len(), 21);
    // Boxes 0.1 m off along x: the SDE of a box so moved is at most 0.1 m < delta 0.2 m, so
    // every detection is a TP at t = 0 (SDE-AP 1), and at t > 0 SDE-AP@t is defined.
    assert_eq!(m["ap"]["sde_ap"], 1.0);
    assert!(by_t.iter().all(|at| at["sde_ap"].is_number()), "{by_t:?}");
}
