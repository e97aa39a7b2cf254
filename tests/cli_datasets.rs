//! `egolab convert` and `egolab eval --format`: the converted file evaluates to the same
//! bytes as the data set's files; KITTI by a hand-worked case; each format's bad files exit
//! 2 with the problem located and nothing written; flags of another format are refused.

use crate::support::{egolab, python::datasets_python, root, scratch, text};
use serde_json::Value;
use std::path::Path;
use std::process::Command;

fn peer(path: &str) -> String {
    root().join("../shared/peer-data").join(path).display().to_string()
}

/// `eval --format ... --json` and `eval` of `convert`'s output give the same bytes, and so
/// do their text summaries but for the source line(s).
fn same_as_converted(dir: &Path, format_args: &[&str]) {
    let mut convert = vec!["convert"];
    convert.extend(format_args);
    convert.extend(["--out", "converted.json"]);
    let out = egolab(dir, &convert);
    assert!(out.status.success(), "{}", text(&out).1);
    let mut direct = vec!["eval"];
    direct.extend(format_args);
    direct.push("--json");
    let (a, b) = (egolab(dir, &direct), egolab(dir, &["eval", "converted.json", "--json"]));
    assert!(a.status.success() && b.status.success(), "{} {}", text(&a).1, text(&b).1);
    assert!(
        a.stdout == b.stdout,
        "eval --format and eval of the converted file differ: {format_args:?}"
    );
    let mut summary = vec!["eval"];
    summary.extend(format_args);
    let (a, b) = (egolab(dir, &summary), egolab(dir, &["eval", "converted.json"]));
    let tail = |o: &std::process::Output| {
        let s = text(o).0;
        s[s.find(" frames, ").unwrap()..].to_owned()
    };
    assert_eq!(tail(&a), tail(&b));
}

#[test]
fn convert_then_eval_is_eval_of_the_data_sets_files() {
    let dir = scratch("convert-same");
    let (gt, pred) = (peer("waymo/fake_ground_truths.bin"), peer("waymo/fake_predictions.bin"));
    same_as_converted(&dir, &["--format", "waymo", "--gt", &gt, "--pred", &pred]);
    same_as_converted(
        &dir,
        &["--format", "waymo", "--gt", &gt, "--pred", &pred, "--difficulty", "level-1"],
    );
    let (labels, detections) = (peer("av2/labels.feather"), peer("av2/detections.feather"));
    same_as_converted(
        &dir,
        &["--format", "av2", "--annotations", &labels, "--detections", &detections],
    );
    kitti_files(&dir);
    same_as_converted(&dir, &["--format", "kitti", "--labels", "label_2", "--results", "results"]);
}

/// Two KITTI frames: 000000 with a car and a DontCare region, its result a car; 000001 with a
/// pedestrian and no result file.
fn kitti_files(dir: &Path) {
    std::fs::create_dir_all(dir.join("label_2")).unwrap();
    std::fs::create_dir_all(dir.join("results")).unwrap();
    std::fs::write(
        dir.join("label_2/000000.txt"),
        "Car 0.00 0 1.85 387.63 181.54 423.81 203.12 1.67 1.87 3.69 -16.53 2.39 58.49 1.57\n\
         DontCare -1 -1 -10 503.89 169.71 590.61 190.13 -1 -1 -1 -1000 -1000 -1000 -10\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("results/000000.txt"),
        "Car -1 -1 1.85 387.63 181.54 423.81 203.12 1.67 1.87 3.69 -16.43 2.39 58.49 1.57 0.93\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("label_2/000001.txt"),
        "Pedestrian 0.00 0 -0.20 712.40 143.00 810.73 307.92 1.89 0.48 1.20 1.84 1.47 8.41 0.01\n",
    )
    .unwrap();
}

#[test]
fn kitti_labels_become_bird_eye_boxes() {
    let dir = scratch("kitti");
    kitti_files(&dir);
    let out = egolab(
        &dir,
        &[
            "convert",
            "--format",
            "kitti",
            "--labels",
            "label_2",
            "--results",
            "results",
            "--out",
            "-",
        ],
    );
    assert!(out.status.success(), "{}", text(&out).1);
    assert!(text(&out).1.contains("t = 0 only"), "single frames: the note says so");
    let f: Value = serde_json::from_slice(&out.stdout).unwrap();
    let frames = f["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 2);
    assert_eq!(frames[0]["id"], "000000");
    // Camera (x, y, z) = (-16.53, 2.39, 58.49), rotation_y 1.57: ego x = z = 58.49, y = -x =
    // 16.53 (16.53 m to the left), heading -1.57 - pi/2 = -3.140796 (facing the ego, the
    // length axis (cos 1.57, 0, -sin 1.57) ~ (0, 0, -1) pointing back at the camera).
    let car = &frames[0]["ground_truth"][0];
    assert_eq!(car["id"], "000000/1");
    assert_eq!(car["class"], "Car");
    let b = &car["box"];
    assert_eq!((b["x"].as_f64(), b["y"].as_f64()), (Some(58.49), Some(16.53)));
    assert_eq!((b["length"].as_f64(), b["width"].as_f64()), (Some(3.69), Some(1.87)));
    assert!((b["theta"].as_f64().unwrap() - (-1.57 - std::f64::consts::FRAC_PI_2)).abs() < 1e-15);
    assert_eq!(frames[0]["ground_truth"].as_array().unwrap().len(), 1, "DontCare skipped");
    let det = &frames[0]["detections"][0];
    assert_eq!(det["score"], 0.93);
    assert_eq!(det["box"]["y"], 16.43);
    // No result file for 000001: a frame without detections. The ego is at the camera, t = 0
    // only: one pose.
    assert_eq!(frames[1]["detections"].as_array().unwrap().len(), 0);
    assert_eq!(frames[1]["ego"]["poses"].as_array().unwrap().len(), 1);
    assert_eq!(frames[1]["ego"]["length"], 4.77);
}

/// Runs `args` with `--out out.json`: exit 2, `needles` in stderr, no out.json.
fn refused(dir: &Path, args: &[&str], needles: &[&str]) {
    for command in ["eval", "convert"] {
        let mut all = vec![command];
        all.extend(args);
        all.extend(["--out", "out.json"]);
        let out = egolab(dir, &all);
        let (_, stderr) = text(&out);
        assert_eq!(out.status.code(), Some(2), "{all:?}: {stderr}");
        for needle in needles {
            assert!(stderr.contains(needle), "{all:?}: {needle:?} not in\n{stderr}");
        }
        assert!(!dir.join("out.json").exists(), "{all:?} wrote its output");
    }
}

#[test]
fn bad_files_of_each_format_are_located_and_nothing_is_written() {
    let dir = scratch("bad-datasets");
    // Waymo: the ground truths cut short inside an object.
    let whole = std::fs::read(peer("waymo/fake_ground_truths.bin")).unwrap();
    std::fs::write(dir.join("cut.bin"), &whole[..whole.len() - 7]).unwrap();
    let pred = peer("waymo/fake_predictions.bin");
    refused(
        &dir,
        &["--format", "waymo", "--gt", "cut.bin", "--pred", &pred],
        &["cut.bin: byte ", "truncated"],
    );
    // Waymo: not a protobuf at all.
    std::fs::write(dir.join("text.bin"), "context,timestamp\n").unwrap();
    refused(
        &dir,
        &["--format", "waymo", "--gt", "text.bin", "--pred", &pred],
        &["text.bin: byte 0"],
    );

    // Argoverse 2: detections without their score column; a NaN centre.
    let script = "import sys, pyarrow.feather as f, pyarrow as pa\n\
                  t = f.read_table(sys.argv[1])\n\
                  f.write_feather(t.drop_columns(['score']), sys.argv[2], compression='lz4')\n\
                  x = t['tx_m'].to_pylist(); x[3] = float('nan')\n\
                  f.write_feather(t.set_column(t.schema.get_field_index('tx_m'), 'tx_m', pa.array(x)), sys.argv[3], compression='lz4')";
    let made = Command::new(datasets_python())
        .args(["-c", script])
        .arg(peer("av2/detections.feather"))
        .args([dir.join("no-score.feather"), dir.join("nan.feather")])
        .output()
        .unwrap();
    assert!(made.status.success(), "{}", text(&made).1);
    let labels = peer("av2/labels.feather");
    refused(
        &dir,
        &["--format", "av2", "--annotations", &labels, "--detections", "no-score.feather"],
        &["no-score.feather", "\"score\""],
    );
    refused(
        &dir,
        &["--format", "av2", "--annotations", &labels, "--detections", "nan.feather"],
        &["nan.feather: row 3, column \"tx_m\"", "NaN"],
    );

    // KITTI: a NaN in a label.
    std::fs::create_dir_all(dir.join("labels")).unwrap();
    std::fs::create_dir_all(dir.join("results")).unwrap();
    std::fs::write(
        dir.join("labels/000000.txt"),
        "Car 0 0 0 0 0 0 0 1.5 1.8 4.2 1.0 1.6 nan 0.0\n",
    )
    .unwrap();
    refused(
        &dir,
        &["--format", "kitti", "--labels", "labels", "--results", "results"],
        &["000000.txt: line 1, value 14 (z)", "\"nan\" is not a finite number"],
    );

    // Flags: of another format, or without --format.
    refused(
        &dir,
        &["--format", "kitti", "--labels", "labels", "--results", "results", "--gt", "x.bin"],
        &["--gt"],
    );
    let out = egolab(&dir, &["convert", "--gt", "x.bin", "--out", "out.json"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out).1);
}
