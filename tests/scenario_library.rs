//! The scenario library under `scenarios/`: every file is valid, runs, and writes frames that
//! `egolab eval` accepts; the paper's Fig. 1 geometry holds.

use crate::support::{egolab, root, scratch, text};

/// The library the brief asks for (issue 4), besides any others.
const REQUIRED: [&str; 9] = [
    "car-following",
    "cut-in",
    "parked-street",
    "oncoming-curve",
    "crossing",
    "highway-merge",
    "dense-urban",
    "fig1",
    "paper-study",
];

fn scenarios() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(root().join("scenarios"))
        .unwrap()
        .filter_map(|e| e.unwrap().file_name().into_string().ok())
        .filter_map(|name| name.strip_suffix(".toml").map(str::to_owned))
        .collect();
    names.sort();
    names
}

#[test]
fn the_library_has_every_scenario_and_each_says_what_it_tests() {
    let names = scenarios();
    for required in REQUIRED {
        assert!(names.iter().any(|n| n == required), "scenarios/{required}.toml is missing");
    }
    for name in &names {
        let text = std::fs::read_to_string(root().join(format!("scenarios/{name}.toml"))).unwrap();
        assert!(
            text.starts_with("# "),
            "scenarios/{name}.toml must open with a comment saying what it tests"
        );
    }
}

#[test]
fn every_scenario_validates_and_runs_into_frames_that_eval_accepts() {
    let files: Vec<String> = scenarios().iter().map(|n| format!("scenarios/{n}.toml")).collect();
    let mut args = vec!["validate"];
    args.extend(files.iter().map(String::as_str));
    let out = egolab(root(), &args);
    assert!(out.status.success(), "{}", text(&out).1);
    let dir = scratch("library");
    for name in scenarios() {
        let out_dir = dir.join(&name);
        let scenario = root().join(format!("scenarios/{name}.toml"));
        // One episode each keeps CI short; multi-episode runs are tested in cli_run.rs.
        let out = egolab(
            &dir,
            &[
                "run",
                scenario.to_str().unwrap(),
                "--out",
                out_dir.to_str().unwrap(),
                "--episodes",
                "1",
            ],
        );
        assert!(out.status.success(), "{name}: {}", text(&out).1);
        let frames = out_dir.join("frames.json");
        let eval = egolab(&dir, &["eval", frames.to_str().unwrap()]);
        assert!(eval.status.success(), "{name}: {}", text(&eval).1);
    }
}

#[test]
fn in_fig1_the_box_protrudes_into_the_egos_path_and_the_outline_does_not() {
    let dir = scratch("fig1");
    let out = egolab(
        &dir,
        &["run", root().join("scenarios/fig1.toml").to_str().unwrap(), "--out", "out"],
    );
    assert!(out.status.success(), "{}", text(&out).1);
    let mut frames = Vec::new();
    egolab_frames::read_frames(std::fs::File::open(dir.join("out/frames.json")).unwrap(), |f| {
        frames.push(f)
    })
    .unwrap();
    // The ego drives along y = 0: the band its box sweeps is |y| <= width / 2.
    let frame = &frames[0];
    let half_width = frame.ego().width_m / 2.0;
    let gt = &frame.ground_truth()[0];
    let box_reach = gt.bbox.corners().iter().map(|c| c.y).fold(f64::NEG_INFINITY, f64::max);
    let outline_reach = gt
        .boundary
        .as_ref()
        .unwrap()
        .points()
        .iter()
        .map(|p| p.y)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(box_reach > -half_width + 0.2, "box reaches {box_reach}, band edge {}", -half_width);
    assert!(
        outline_reach < -half_width - 0.05,
        "outline reaches {outline_reach}, band edge {}",
        -half_width
    );
}
