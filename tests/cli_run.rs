//! `egolab run` and `egolab validate` on scenario files: outputs that `egolab eval` accepts,
//! byte-identical reruns, and every kind of bad scenario located by file, line, column and
//! field.

use crate::support::{egolab, root, scratch, text};
use std::path::Path;
use std::process::Command;

fn run_in(
    dir: &Path,
    scenario: &str,
    out: &str,
    threads: &str,
    extra: &[&str],
) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_egolab"))
        .args(["run", scenario, "--out", out])
        .args(extra)
        .env("RAYON_NUM_THREADS", threads)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn outputs(dir: &Path) -> Vec<Vec<u8>> {
    ["frames.json", "metrics.json", "summary.md"]
        .map(|f| std::fs::read(dir.join(f)).unwrap())
        .to_vec()
}

#[test]
fn run_cut_in_writes_frames_that_eval_accepts() {
    let dir = scratch("run-cut-in");
    let out = run_in(root(), "scenarios/cut-in.toml", dir.join("out").to_str().unwrap(), "2", &[]);
    let (_, stderr) = text(&out);
    assert!(out.status.success(), "{stderr}");
    // 4 episodes of frames at 0, 0.1, ..., 10 s.
    assert!(stderr.contains("4 episodes, 404 frames"), "{stderr}");
    let frames = dir.join("out/frames.json");
    let eval = egolab(&dir, &["eval", "--json", frames.to_str().unwrap()]);
    assert!(eval.status.success(), "{}", text(&eval).1);
    // eval of the written frames reproduces the run's own metrics, byte for byte.
    assert_eq!(eval.stdout, std::fs::read(dir.join("out/metrics.json")).unwrap());
    let summary = std::fs::read_to_string(dir.join("out/summary.md")).unwrap();
    assert!(summary.starts_with("# Run of `cut-in`"), "{summary}");
}

#[test]
fn same_seed_same_bytes_on_one_thread_and_two_and_another_seed_differs() {
    let dir = scratch("run-determinism");
    let scenario = root().join("scenarios/cut-in.toml");
    let scenario = scenario.to_str().unwrap();
    for (name, threads, seed) in
        [("one", "1", "7"), ("two", "2", "7"), ("again", "2", "7"), ("other", "2", "8")]
    {
        let out = run_in(&dir, scenario, name, threads, &["--seed", seed]);
        assert!(out.status.success(), "{}", text(&out).1);
    }
    let one = outputs(&dir.join("one"));
    assert!(one == outputs(&dir.join("two")), "1 and 2 threads differ");
    assert!(one == outputs(&dir.join("again")), "two runs differ");
    assert!(one[0] != outputs(&dir.join("other"))[0], "seeds 7 and 8 gave the same frames");
}

#[test]
fn a_generated_scenario_gives_the_same_bytes_on_one_thread_and_two() {
    // A generated scene (issue 19) is drawn from the file's seed and the episode's index alone,
    // so which thread runs an episode, and in what order, changes nothing.
    let dir = scratch("run-generated-determinism");
    let scenario = root().join("scenarios/urban-generated.toml");
    for (name, threads) in [("one", "1"), ("two", "2")] {
        let out = run_in(&dir, scenario.to_str().unwrap(), name, threads, &["--episodes", "4"]);
        assert!(out.status.success(), "{}", text(&out).1);
    }
    assert!(outputs(&dir.join("one")) == outputs(&dir.join("two")), "1 and 2 threads differ");
}

#[test]
fn the_shipped_scenarios_are_valid() {
    let out = egolab(
        root(),
        &[
            "validate",
            "scenarios/cut-in.toml",
            "scenarios/car-following.toml",
            "scenarios/crossing.toml",
        ],
    );
    let (stdout, stderr) = text(&out);
    assert!(out.status.success(), "{stderr}");
    assert_eq!(stdout.matches("valid scenario").count(), 3, "{stdout}");
}

/// A small valid scenario; each bad case below changes one thing in it.
const BASE: &str = r#"[road]
lanes = [
  { id = "a", start = { x = 0, y = 0 }, segments = [{ line = 100 }], successors = ["b"] },
  { id = "b", start = { x = 100, y = 0 }, segments = [{ line = 100 }] },
  { id = "c", start = { x = 0, y = 3.5 }, segments = [{ line = 200 }] },
]
[ego]
vehicle = { type = "sedan" }
drive = { route = ["a", "b"], speed = 5 }
[[objects]]
id = "o1"
vehicle = { type = "sedan" }
behaviour.follow = { route = ["c"], s = 30, speed = 5 }
"#;

/// Validates BASE with `from` replaced by `to` and checks exit code 2 and the first line of
/// the error: `egolab: error: bad.toml:LINE:COLUMN: FIELD: ...` containing `message`.
fn rejects(from: &str, to: &str, location: &str, message: &str) {
    assert!(BASE.contains(from), "{from}");
    let dir = scratch("bad-scenario");
    std::fs::write(dir.join("bad.toml"), BASE.replacen(from, to, 1)).unwrap();
    for command in [&["validate", "bad.toml"][..], &["run", "bad.toml", "--out", "out"]] {
        let out = egolab(&dir, command);
        let (_, stderr) = text(&out);
        assert_eq!(out.status.code(), Some(2), "{command:?}: {stderr}");
        let first = stderr.lines().next().unwrap_or_default();
        assert!(
            first.starts_with(&format!("egolab: error: bad.toml:{location}")),
            "{command:?}: {stderr}"
        );
        assert!(first.contains(message), "{command:?}: {stderr}");
    }
    // Nothing half-written is left behind.
    assert!(!dir.join("out").exists());
}

#[test]
fn the_base_scenario_is_valid() {
    let dir = scratch("base-scenario");
    std::fs::write(dir.join("base.toml"), BASE).unwrap();
    let out = egolab(&dir, &["validate", "base.toml"]);
    assert!(out.status.success(), "{}", text(&out).1);
}

#[test]
fn a_syntax_error_is_located() {
    // Line 9, `drive = { route = ["a", "b"], speed = 5 5 }`: the stray `5` at column 39.
    rejects("speed = 5 }", "speed = 5 5 }", "9:39: ", "invalid TOML");
}

#[test]
fn an_unknown_field_is_located_with_its_path() {
    rejects(
        "s = 30, speed",
        "s = 30, spede",
        "13:45: objects[0].behaviour.follow.spede: ",
        "unknown field `spede`",
    );
}

#[test]
fn a_wrong_type_is_located_with_its_path() {
    rejects(
        "s = 30, speed = 5",
        "s = 30, speed = \"fast\"",
        "13:53: objects[0].behaviour.follow.speed: ",
        "expected a number",
    );
}

#[test]
fn a_negative_size_is_located_with_its_path() {
    rejects(
        "id = \"o1\"\nvehicle = { type = \"sedan\" }",
        "id = \"o1\"\nvehicle = { type = \"sedan\", length = -4.5 }",
        "12:38: objects[0].vehicle.length: ",
        "must be positive, found -4.5",
    );
}

#[test]
fn a_route_through_unconnected_lanes_is_located() {
    rejects(
        "route = [\"a\", \"b\"]",
        "route = [\"a\", \"c\"]",
        "9:25: ego.drive.route[1]: ",
        "lane \"c\" does not follow \"a\"",
    );
}

#[test]
fn a_path_that_leaves_the_road_is_located() {
    rejects(
        "s = 30, speed = 5",
        "s = 30, offset = 3.0, speed = 5",
        "13:54: objects[0].behaviour.follow.offset: ",
        "leaves the road",
    );
}

#[test]
fn an_ego_that_runs_out_of_road_is_located() {
    // 200 m of route at 15 m/s from s = 0: the end is reached at about 13 s of the 20 s run.
    rejects(
        "speed = 5 }",
        "speed = 15 }",
        "9:19: ego.drive.route: ",
        "reaches the end of its route",
    );
}

#[test]
fn a_range_whose_min_exceeds_its_max_is_located() {
    rejects(
        "s = 30, speed = 5",
        "s = 30, speed = { min = 6, max = 4 }",
        "13:53: objects[0].behaviour.follow.speed: ",
        "range min 6 exceeds its max 4",
    );
}

#[test]
fn validate_checks_every_file_and_fails_if_one_is_bad() {
    let dir = scratch("validate-many");
    std::fs::write(dir.join("good.toml"), BASE).unwrap();
    std::fs::write(dir.join("bad.toml"), BASE.replacen("speed = 5 }", "speed = -5 }", 1)).unwrap();
    let out = egolab(&dir, &["validate", "good.toml", "bad.toml"]);
    let (stdout, stderr) = text(&out);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stdout.contains("good.toml: valid scenario"), "{stdout}");
    assert!(stderr.contains("bad.toml:9:39: ego.drive.speed: must not be negative"), "{stderr}");
    assert!(stderr.contains("1 of 2 files are invalid"), "{stderr}");
}

/// BASE with a detector; `preset` is written to `detectors/mine.toml` beside it.
fn with_detector(dir: &Path, shape: &str, preset: &str) {
    let scenario = format!(
        "[perception]\nmodel.detector = {{ preset = \"mine\", shape = \"{shape}\" }}\n{BASE}"
    );
    std::fs::write(dir.join("det.toml"), scenario).unwrap();
    std::fs::create_dir_all(dir.join("detectors")).unwrap();
    std::fs::write(dir.join("detectors/mine.toml"), preset).unwrap();
}

#[test]
fn every_shape_of_a_shipped_detector_runs_deterministically_into_valid_frames() {
    let preset =
        std::fs::read_to_string(root().join("scenarios/detectors/pvrcnn-like.toml")).unwrap();
    for shape in ["box", "cvc", "starpoly-oracle", "starpoly-fit", "starpoly-learned"] {
        let dir = scratch("detector-run");
        with_detector(&dir, shape, &preset);
        for (out, threads) in [("a", "1"), ("b", "2")] {
            let res = run_in(&dir, "det.toml", out, threads, &[]);
            assert!(res.status.success(), "{shape}: {}", text(&res).1);
        }
        assert!(
            outputs(&dir.join("a")) == outputs(&dir.join("b")),
            "{shape}: 1 and 2 threads differ"
        );
        let eval = egolab(&dir, &["eval", "a/frames.json"]);
        assert!(eval.status.success(), "{shape}: {}", text(&eval).1);
        let frames: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join("a/frames.json")).unwrap()).unwrap();
        let with_boundary = frames["frames"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|f| f["detections"].as_array().unwrap())
            .filter(|d| d.get("boundary").is_some())
            .count();
        // Box-only detections carry no boundary; the others report their shape.
        assert_eq!(with_boundary > 0, shape != "box", "{shape}: {with_boundary}");
    }
}

#[test]
fn a_bad_preset_parameter_is_located_in_the_preset_file() {
    let dir = scratch("bad-preset");
    with_detector(&dir, "box", "[box]\nrange_sd = -0.1\n");
    let out = egolab(&dir, &["validate", "det.toml"]);
    let (_, stderr) = text(&out);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("detectors/mine.toml:2:12: box.range_sd: must not be negative, found -0.1"),
        "{stderr}"
    );
}

#[test]
fn an_unknown_preset_field_and_a_missing_preset_are_located() {
    let dir = scratch("bad-preset-field");
    with_detector(&dir, "box", "[box]\nrange_sigma = 0.1\n");
    let (_, stderr) = text(&egolab(&dir, &["validate", "det.toml"]));
    assert!(
        stderr.contains("detectors/mine.toml:2:1: box.range_sigma: unknown field `range_sigma`"),
        "{stderr}"
    );
    std::fs::remove_file(dir.join("detectors/mine.toml")).unwrap();
    let out = egolab(&dir, &["validate", "det.toml"]);
    let (_, stderr) = text(&out);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("det.toml:2:29: perception.model.detector.preset: cannot read the preset"),
        "{stderr}"
    );
}

#[test]
fn a_reflectivity_outside_0_to_1_is_located() {
    rejects(
        "id = \"o1\"\nvehicle = { type = \"sedan\" }",
        "id = \"o1\"\nvehicle = { type = \"sedan\", reflectivity = 1.5 }",
        "12:44: objects[0].vehicle.reflectivity: ",
        "must be in (0, 1], found 1.5",
    );
}

/// The ego's drive in BASE, and a replayed one instead: 10 m to 60 m along lane "a" over the
/// run's 10 s.
const DRIVE: &str = "drive = { route = [\"a\", \"b\"], speed = 5 }";
const REPLAY: &str = "trajectory = { samples = [[0, 10, 0, 0], [10, 60, 0, 0]] }";

#[test]
fn a_replayed_ego_moves_along_its_samples() {
    let dir = scratch("replayed-ego");
    std::fs::write(dir.join("replay.toml"), BASE.replacen(DRIVE, REPLAY, 1)).unwrap();
    let out = egolab(&dir, &["run", "replay.toml", "--out", "out"]);
    assert!(out.status.success(), "{}", text(&out).1);
    let frames: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/frames.json")).unwrap())
            .unwrap();
    let frame = frames["frames"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["id"].as_str().unwrap().ends_with("/t5.00"))
        .unwrap();
    // Halfway through the samples: 10 + 50 / 2 = 35 m; 2 s later 45 m; the last pose at 10 s
    // (5 s ahead), where the replay ends.
    let poses = frame["ego"]["poses"].as_array().unwrap();
    let x = |k: usize| poses[k]["x"].as_f64().unwrap();
    assert!((x(0) - 35.0).abs() < 1e-9 && (x(4) - 45.0).abs() < 1e-9, "{poses:?}");
    assert_eq!(poses.last().unwrap()["t"], 5.0);
}

#[test]
fn a_replayed_ego_that_is_not_there_throughout_is_located() {
    rejects(
        DRIVE,
        "trajectory = { samples = [[0, 10, 0, 0], [6, 40, 0, 0]] }",
        "9:26: ego.trajectory.samples: ",
        "the ego must be in the world from t = 0 to timing.duration (10 s): its samples span 0 to 6 s",
    );
}

#[test]
fn a_replayed_ego_off_the_road_is_located() {
    rejects(
        DRIVE,
        "trajectory = { samples = [[0, 10, 0, 0], [10, 60, 30, 0]] }",
        "9:42: ego.trajectory.samples[1]: ",
        "leaves the road",
    );
}

/// Exactly one of `drive` and `trajectory` (checked as the `[ego]` table is read, so it is
/// located there), and a replayed ego cannot react in closed loop.
#[test]
fn an_ego_with_both_motions_or_none_or_replayed_in_closed_loop_is_located() {
    rejects(
        DRIVE,
        &format!("{DRIVE}\n{REPLAY}"),
        "7:1: ego: ",
        "the ego has a `drive` or a `trajectory`, not both",
    );
    // Neither: the `[ego]` table is where the motion is missing.
    rejects(
        &format!("{DRIVE}\n"),
        "",
        "7:1: ego: ",
        "the ego needs a `drive` (a route and speed plan) or a `trajectory`",
    );
    let head = &BASE[..BASE.find(DRIVE).unwrap() + DRIVE.len()];
    let closed = format!("mode = \"closed-loop\"\n{}", head.replacen(DRIVE, REPLAY, 1));
    rejects(head, &closed, "10:1: ego.trajectory: ", "closed loop needs an `ego.drive`");
}

/// Built-in presets (issue 17): a scenario in an empty folder outside the checkout that names
/// `pvrcnn-like` runs, with the same detections as beside the shipped presets; a file
/// `detectors/NAME.toml` beside it overrides the built-in one, and a run's summary and a
/// study's provenance say which was read; `egolab presets` lists the five shipped ones.
#[test]
fn built_in_presets_are_found_from_any_folder_and_a_file_beside_overrides_them() {
    let dir = std::env::temp_dir().join(format!("egolab-presets-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let scenario = format!(
        "[perception]\nmodel.detector = {{ preset = \"pvrcnn-like\", shape = \"box\" }}\n{BASE}"
    );
    std::fs::write(dir.join("s.toml"), &scenario).unwrap();
    let out = egolab(&dir, &["run", "s.toml", "--out", "built-in"]);
    assert!(out.status.success(), "{}", text(&out).1);
    // The same run beside the shipped presets (a copy of the folder's file) gives the same frames.
    with_detector(
        &dir,
        "box",
        &std::fs::read_to_string(root().join("scenarios/detectors/pvrcnn-like.toml")).unwrap(),
    );
    std::fs::rename(dir.join("detectors/mine.toml"), dir.join("detectors/pvrcnn-like.toml"))
        .unwrap();
    let out = egolab(&dir, &["run", "s.toml", "--out", "file"]);
    assert!(out.status.success(), "{}", text(&out).1);
    let frames = |run: &str| std::fs::read(dir.join(run).join("frames.json")).unwrap();
    assert_eq!(frames("built-in"), frames("file"));
    // Each run's summary says which preset it used.
    let summary = |run: &str| std::fs::read_to_string(dir.join(run).join("summary.md")).unwrap();
    assert!(summary("built-in").contains("Detector preset: built-in preset pvrcnn-like."));
    assert!(summary("file").contains("Detector preset: detectors/pvrcnn-like.toml."));
    // A different file of that name overrides it: no misses and no false positives change
    // the detections.
    std::fs::write(dir.join("detectors/pvrcnn-like.toml"), "description = \"mine\"\n").unwrap();
    let out = egolab(&dir, &["run", "s.toml", "--out", "override"]);
    assert!(out.status.success(), "{}", text(&out).1);
    assert_ne!(frames("built-in"), frames("override"));
    // So does a study's provenance.
    let out = egolab(
        &dir,
        &[
            "study",
            "s.toml",
            "--episodes",
            "1",
            "--presets",
            "pvrcnn-like,gt-box",
            "--shapes",
            "box",
            "--quiet",
            "--out",
            "study",
        ],
    );
    assert!(out.status.success(), "{}", text(&out).1);
    let results: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("study/results.json")).unwrap()).unwrap();
    assert_eq!(
        results["provenance"]["presets"],
        serde_json::json!([
            { "name": "pvrcnn-like", "from": "detectors/pvrcnn-like.toml" },
            { "name": "gt-box", "from": "built-in preset gt-box" },
        ])
    );
    let (stdout, _) = text(&egolab(&dir, &["presets"]));
    let names: Vec<&str> =
        stdout.lines().skip(1).filter_map(|l| l.split_whitespace().next()).collect();
    assert_eq!(
        names,
        ["gt-box", "mvf-5frame-like", "mvf-like", "pointpillars-like", "pvrcnn-like"]
    );
    let _ = std::fs::remove_dir_all(&dir);
}
