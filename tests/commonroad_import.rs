//! CommonRoad files as scenarios: `egolab run FILE.xml` replays the recorded traffic (checked
//! pose by pose against `commonroad-io`), `egolab import` writes the scenario `run` reads,
//! `--with` settings, the planning problem's vehicle under the planner, the recording, the
//! study of a folder of recordings, and located errors.

use crate::support::{egolab, python::python, real_scenarios, root, scratch, text};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

/// `commonroad-io`'s view of `files` (tests/oracles/commonroad_reference.py).
fn reference(files: &[PathBuf]) -> Value {
    let out = Command::new(python())
        .arg(root().join("tests/oracles/commonroad_reference.py"))
        .args(files)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

fn file_named(files: &[PathBuf], stem: &str) -> PathBuf {
    files.iter().find(|f| f.file_stem().unwrap() == stem).expect("a recorded file").clone()
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// An obstacle's state at `step`, from the oracle: [step, x, y, orientation].
fn state_at(obstacle: &Value, step: i64) -> Option<&Value> {
    obstacle["states"].as_array().unwrap().iter().find(|s| s[0] == step)
}

/// The vehicles a recording can be replayed along, as the importer documents them, worked
/// out from the oracle's states: the dynamic obstacles with a trajectory from the earliest
/// first step to the latest last step any of those reach.
fn replayable(theirs: &Value) -> Vec<&Value> {
    let moving: Vec<&Value> = theirs["dynamic"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|o| o["states"].as_array().unwrap().len() > 1)
        .collect();
    let first = |o: &Value| o["states"][0][0].as_i64().unwrap();
    let last = |o: &Value| o["states"].as_array().unwrap().last().unwrap()[0].as_i64().unwrap();
    let earliest = moving.iter().map(|o| first(o)).min().unwrap();
    let from_start: Vec<&Value> = moving.into_iter().filter(|o| first(o) == earliest).collect();
    let longest = from_start.iter().map(|o| last(o)).max().unwrap();
    from_start.into_iter().filter(|o| last(o) == longest).collect()
}

/// The default ego: of the replayable vehicles, the nearest to the planning problem's start.
fn expected_ego(theirs: &Value) -> i64 {
    let start = &theirs["planning_starts"][0];
    let (sx, sy) = (start[0].as_f64().unwrap(), start[1].as_f64().unwrap());
    let distance = |o: &Value| {
        let s = &o["states"][0];
        (s[1].as_f64().unwrap() - sx).hypot(s[2].as_f64().unwrap() - sy)
    };
    replayable(theirs)
        .into_iter()
        .min_by(|a, b| distance(a).total_cmp(&distance(b)))
        .map(|o| o["id"].as_i64().unwrap())
        .unwrap()
}

fn close(a: &Value, b: &Value, what: &str) {
    let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
    assert!((a - b).abs() <= 1e-9, "{what}: {a} != {b}");
}

/// On a 2018b and a 2020a file: the ego is the vehicle the rule picks, and every frame's ego
/// and ground-truth poses, at every evaluation time, are the recorded states (1e-9) of the
/// ego and of exactly the obstacles recorded at that step within the lidar's 80 m.
#[test]
fn a_run_of_a_recording_replays_every_recorded_pose() {
    let Some(files) = real_scenarios() else { return };
    let chosen = [file_named(&files, "USA_US101-3_3_T-1"), file_named(&files, "USA_US101-4_1_T-1")];
    let reference = reference(&chosen);
    for file in &chosen {
        let theirs = &reference[file.to_str().unwrap()];
        let dt = theirs["dt"].as_f64().unwrap();
        let dir = scratch("commonroad-replay");
        // Every object in the lidar's range is labelled, seen or not.
        std::fs::create_dir_all(dir.join("detectors")).unwrap();
        std::fs::copy(
            root().join("scenarios/detectors/pvrcnn-like.toml"),
            dir.join("detectors/pvrcnn-like.toml"),
        )
        .unwrap();
        std::fs::write(dir.join("settings.toml"), "[ground_truth]\nmin_points = 0\n").unwrap();
        let with = ["--with", "settings.toml"];
        let scenario = dir.join("s.toml");
        let args = ["import", file.to_str().unwrap(), "--out", scenario.to_str().unwrap()];
        let out = egolab(&dir, &[&args[..], &with].concat());
        assert!(out.status.success(), "{:?}", text(&out));
        let ego = expected_ego(theirs);
        let header = std::fs::read_to_string(&scenario).unwrap();
        assert!(header.lines().next().unwrap().contains(&format!("obstacle {ego}, replayed")));

        let args = ["run", file.to_str().unwrap(), "--episodes", "1", "--out", "o"];
        let out = egolab(&dir, &[&args[..], &with].concat());
        assert!(out.status.success(), "{:?}", text(&out));
        let frames = json(&dir.join("o/frames.json"));
        let obstacles = theirs["dynamic"].as_array().unwrap();
        let of = |id: i64| obstacles.iter().find(|o| o["id"] == id).unwrap();
        let ego_states = of(ego);
        let last_step =
            ego_states["states"].as_array().unwrap().last().unwrap()[0].as_i64().unwrap();
        let frames = frames["frames"].as_array().unwrap();
        // A frame every 0.1 s while the ego is recorded.
        assert_eq!(frames.len() as i64, last_step + 1, "{}", file.display());
        let mut checked = 0;
        for frame in frames {
            let id = frame["id"].as_str().unwrap();
            let time: f64 = id.rsplit("/t").next().unwrap().parse().unwrap();
            let step = (time / dt).round() as i64;
            let same = |pose: &Value, obstacle: &Value, what: &str| {
                let t = pose["t"].as_f64().unwrap();
                let s = state_at(obstacle, step + (t / dt).round() as i64)
                    .unwrap_or_else(|| panic!("{what}: no recorded state {t} s after {id}"));
                close(&pose["x"], &s[1], what);
                close(&pose["y"], &s[2], what);
                close(&pose["theta"], &s[3], what);
            };
            let ego_poses = frame["ego"]["poses"].as_array().unwrap();
            for pose in ego_poses {
                same(pose, ego_states, &format!("{id} ego"));
            }
            // The ego's future stops where its recording does.
            let horizon = ((last_step - step) as f64 * dt).min(10.0);
            let reach = ego_poses.last().unwrap()["t"].as_f64().unwrap();
            assert!((horizon - reach).abs() < 0.5, "{id}: poses to {reach} s, recorded {horizon}");
            let ego_at = state_at(ego_states, step).unwrap();
            let mut expected: Vec<String> = obstacles
                .iter()
                .filter(|o| o["id"] != ego)
                .filter(|o| {
                    state_at(o, step).is_some_and(|s| {
                        let dx = s[1].as_f64().unwrap() - ego_at[1].as_f64().unwrap();
                        let dy = s[2].as_f64().unwrap() - ego_at[2].as_f64().unwrap();
                        dx.hypot(dy) <= 80.0
                    })
                })
                .map(|o| o["id"].to_string())
                .collect();
            expected.sort();
            let mut seen: Vec<String> = Vec::new();
            for gt in frame["ground_truth"].as_array().unwrap() {
                let gt_id = gt["id"].as_str().unwrap();
                seen.push(gt_id.to_owned());
                for pose in gt["poses"].as_array().unwrap() {
                    same(pose, of(gt_id.parse().unwrap()), &format!("{id} object {gt_id}"));
                    checked += 1;
                }
            }
            seen.sort();
            assert_eq!(seen, expected, "{id}: the objects recorded within range");
        }
        assert!(checked > 1000, "{}: {checked} object poses", file.display());
    }
}

/// `egolab import --with` writes the scenario that `egolab run FILE.xml --with` runs: both
/// give the same frames and metrics, byte for byte; the settings took effect (one episode,
/// gt-box's detector preset read beside the settings file, a replayed ego named by id).
#[test]
fn import_writes_the_scenario_that_run_reads() {
    let Some(files) = real_scenarios() else { return };
    let file = file_named(&files, "USA_US101-3_3_T-1");
    let dir = scratch("commonroad-import");
    std::fs::create_dir_all(dir.join("detectors")).unwrap();
    std::fs::copy(
        root().join("scenarios/detectors/gt-box.toml"),
        dir.join("detectors/gt-box.toml"),
    )
    .unwrap();
    let settings = dir.join("settings.toml");
    std::fs::write(
        &settings,
        "episodes = 1\n\n[perception.model.detector]\npreset = \"gt-box\"\n\n[commonroad]\nego = 388\n",
    )
    .unwrap();
    let xml = file.to_str().unwrap();
    let with = ["--with", settings.to_str().unwrap()];
    let out = egolab(&dir, &[&["import", xml, "--out", "s.toml"][..], &with].concat());
    assert!(out.status.success(), "{:?}", text(&out));
    let scenario = std::fs::read_to_string(dir.join("s.toml")).unwrap();
    assert!(scenario.contains("preset = \"gt-box\""), "{scenario}");
    assert!(scenario.lines().next().unwrap().contains("obstacle 388, replayed"));
    let out = egolab(&dir, &["run", "s.toml", "--out", "a"]);
    assert!(out.status.success(), "{:?}", text(&out));
    let out = egolab(&dir, &[&["run", xml, "--out", "b"][..], &with].concat());
    assert!(out.status.success(), "{:?}", text(&out));
    for name in ["frames.json", "metrics.json"] {
        let a = std::fs::read(dir.join("a").join(name)).unwrap();
        assert!(a == std::fs::read(dir.join("b").join(name)).unwrap(), "{name} differs");
    }
    let frames = json(&dir.join("a/frames.json"));
    let ids: Vec<&str> =
        frames["frames"].as_array().unwrap().iter().map(|f| f["id"].as_str().unwrap()).collect();
    assert!(ids.iter().all(|id| id.contains("/ep0/")), "one episode");
    // gt-box reports the annotated boxes themselves: every detection's box is a ground
    // truth's, so SDE-AP at t = 0 counts every known ground truth.
    let metrics = json(&dir.join("a/metrics.json"));
    assert!(metrics["ap"]["iou_ap"].as_f64().unwrap() > 0.95, "{}", metrics["ap"]);
}

/// Bad settings or choices exit 2 naming the file, line and field (or what exists).
#[test]
fn bad_settings_and_choices_are_located_errors() {
    let Some(files) = real_scenarios() else { return };
    let xml = file_named(&files, "USA_US101-3_3_T-1");
    let xml = xml.to_str().unwrap();
    let dir = scratch("commonroad-errors");
    // Located as the scenario reader locates its own fields: a table at its key, a value at
    // the value.
    let cases: [(&str, &str); 5] = [
        (
            "episodes = 1\n[road]\nlanes = []\n",
            "settings.toml:2:2: road: `road` comes from the CommonRoad file",
        ),
        (
            "[commonroad]\nego = 2.5\n",
            "settings.toml:2:7: commonroad.ego: expected \"auto\", \"every\", \"planning-problem\" or an obstacle id, found 2.5",
        ),
        ("[commonroad]\negg = 1\n", "settings.toml:2:7: commonroad.egg: unknown field"),
        ("seed = \n", "settings.toml:1:8: settings:"),
        ("[lidar]\nrange = -5.0\n", "lidar.range: must be positive"),
    ];
    for (settings, message) in cases {
        std::fs::write(dir.join("settings.toml"), settings).unwrap();
        let out = egolab(&dir, &["run", xml, "--with", "settings.toml", "--out", "o"]);
        let (_, stderr) = text(&out);
        assert_eq!(out.status.code(), Some(2), "{settings}: {stderr}");
        assert!(stderr.contains(message), "{settings}: no `{message}` in {stderr}");
    }
    // A problem of the scenario made from the file says how to see its lines.
    let (_, stderr) = text(&egolab(&dir, &["run", xml, "--with", "settings.toml", "--out", "o"]));
    assert!(stderr.contains("egolab import"), "{stderr}");
    let out = egolab(&dir, &["run", xml, "--ego-obstacle", "7", "--out", "o"]);
    let (_, stderr) = text(&out);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("no dynamic obstacle has id 7 (ids: "), "{stderr}");
    assert!(!dir.join("o").exists(), "nothing written");
}

/// `egolab run ../shared/real-scenarios/USA_US101-4_1_T-1.xml --out DIR --record DIR/run.mcap`
/// (the issue's command): the recording, read back by the `mcap` package, shows every
/// recorded vehicle in range at t = 0 and a frame every 0.1 s of the ego's 10 s.
#[test]
fn a_recording_of_recorded_traffic_shows_it() {
    let Some(files) = real_scenarios() else { return };
    let file = file_named(&files, "USA_US101-4_1_T-1");
    let theirs = &reference(std::slice::from_ref(&file))[file.to_str().unwrap()];
    let dir = scratch("commonroad-record");
    let out = egolab(
        &dir,
        &["run", file.to_str().unwrap(), "--episodes", "1", "--out", "d", "--record", "d/run.mcap"],
    );
    assert!(out.status.success(), "{:?}", text(&out));
    let out = Command::new(python())
        .args(["-c", crate::recording::READER])
        .arg(dir.join("d/run.mcap"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["topics"]["/scene"]["count"], 101, "{report}");
    assert_eq!(report["topics"]["/road"]["count"], 1, "{report}");
    let ids: Vec<&str> =
        report["first_scene"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    let ego = expected_ego(theirs);
    assert!(ids.contains(&"outline/ego"), "{ids:?}");
    let at_start: Vec<i64> = theirs["dynamic"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|o| o["states"][0][0] == 0 && o["id"] != ego)
        .map(|o| o["id"].as_i64().unwrap())
        .collect();
    assert!(at_start.len() > 10, "{at_start:?}");
    for id in at_start {
        assert!(ids.contains(&format!("outline/{id}").as_str()), "outline/{id} not in {ids:?}");
    }
}

/// `--planning-problem`: the planning problem's vehicle, under the egolab planner in closed
/// loop, starts on its lane where the problem puts it, and the run reports its outcomes.
#[test]
fn the_planning_problems_vehicle_drives_in_closed_loop() {
    let Some(files) = real_scenarios() else { return };
    let file = file_named(&files, "USA_US101-4_1_T-1");
    let theirs = &reference(std::slice::from_ref(&file))[file.to_str().unwrap()];
    let dir = scratch("commonroad-planner");
    let args = ["run", file.to_str().unwrap(), "--planning-problem", "--episodes", "1"];
    let out = egolab(&dir, &[&args[..], &["--out", "d"]].concat());
    assert!(out.status.success(), "{:?}", text(&out));
    let outcomes = json(&dir.join("d/outcomes.json"));
    assert_eq!(outcomes["format"], "egolab.outcomes/1", "{outcomes}");
    let frames = json(&dir.join("d/frames.json"));
    let first = &frames["frames"][0]["ego"]["poses"][0];
    let start = &theirs["planning_starts"][0];
    let (dx, dy) = (
        first["x"].as_f64().unwrap() - start[0].as_f64().unwrap(),
        first["y"].as_f64().unwrap() - start[1].as_f64().unwrap(),
    );
    // On its lane's centre line, beside the problem's start: within half a lane.
    assert!(dx.hypot(dy) < 1.9, "{dx} {dy}");
    let turn = first["theta"].as_f64().unwrap() - start[2].as_f64().unwrap();
    assert!(turn.abs() < 0.2, "heading off by {turn}");
}

/// Peachtree 4_8's planning problem: with the recording replayed, vehicle 605 drives into the
/// planned ego from behind (a rear-end, not the ego's fault by nuPlan's classes); with
/// `[commonroad] traffic = "reactive"` it brakes for the ego and nobody runs into it. The
/// planning problem starts at 0.012 m/s: it drives up to the recorded traffic's
/// 85th-percentile speed (it used to stand for the whole run) and carries the problem's goal.
#[test]
fn on_peachtree_reactive_traffic_does_not_run_into_the_planned_ego() {
    let Some(files) = real_scenarios() else { return };
    let file = file_named(&files, "USA_Peach-4_8_T-1");
    let dir = scratch("commonroad-reactive");
    let run = |traffic: &str| {
        let settings = dir.join(format!("{traffic}.toml"));
        std::fs::write(&settings, format!("episodes = 2\n[commonroad]\ntraffic = \"{traffic}\"\n"))
            .unwrap();
        let args = ["run", file.to_str().unwrap(), "--planning-problem", "--with"];
        let out =
            egolab(&dir, &[&args[..], &[settings.to_str().unwrap(), "--out", traffic]].concat());
        assert!(out.status.success(), "{:?}", text(&out));
        json(&dir.join(format!("{traffic}/outcomes.json")))
    };
    let replay = run("replay");
    for episode in replay["episodes"].as_array().unwrap() {
        let hit = &episode["collisions"][0];
        assert_eq!(hit["with"], "605", "{episode}");
        assert_eq!(hit["at_fault"], false, "{episode}");
    }
    let reactive = run("reactive");
    for episode in reactive["episodes"].as_array().unwrap() {
        assert_eq!(episode["collisions"].as_array().unwrap().len(), 0, "{episode}");
        assert!(episode["progress"].as_f64().unwrap() > 20.0, "{episode}");
        assert!(episode["goal_reached"].is_boolean(), "{episode}");
    }
}

/// `egolab study FOLDER` takes a folder of recordings and replays every vehicle recorded
/// throughout each of them as the ego in turn: a scenario each, named `FILE-egoID`, with the
/// file's SHA-256 (as `sha256sum` gives it) and two episodes; Fig. 3's curve has no case
/// beyond the longest recording. (A folder of links to two of the files, to keep it short.)
#[test]
fn a_study_of_a_folder_replays_every_recorded_vehicle() {
    let Some(files) = real_scenarios() else { return };
    let chosen = [file_named(&files, "USA_Peach-4_8_T-1"), file_named(&files, "USA_US101-3_3_T-1")];
    let dir = scratch("commonroad-study");
    let folder = dir.join("recordings");
    std::fs::create_dir_all(&folder).unwrap();
    for file in &chosen {
        std::os::unix::fs::symlink(file, folder.join(file.file_name().unwrap())).unwrap();
    }
    let args = ["study", "recordings", "--out", "r", "-q", "--presets", "pvrcnn-like"];
    let out = egolab(&dir, &[&args[..], &["--shapes", "box"]].concat());
    assert!(out.status.success(), "{:?}", text(&out));
    let results = json(&dir.join("r/results.json"));
    let provenance = results["provenance"]["scenarios"].as_array().unwrap();
    let reference = reference(&chosen);
    let mut expected = Vec::new();
    let mut longest: f64 = 0.0;
    for file in &chosen {
        let theirs = &reference[file.to_str().unwrap()];
        let stem = file.file_stem().unwrap().to_str().unwrap();
        let sum = Command::new("sha256sum").arg(file).output().unwrap();
        let sum =
            String::from_utf8_lossy(&sum.stdout).split_whitespace().next().unwrap().to_owned();
        let mut ids: Vec<i64> =
            replayable(theirs).iter().map(|o| o["id"].as_i64().unwrap()).collect();
        ids.sort_unstable();
        assert!(ids.len() > 1, "{stem}: {ids:?}");
        let path = format!("recordings/{}", file.file_name().unwrap().to_str().unwrap());
        expected
            .extend(ids.iter().map(|id| (path.clone(), format!("{stem}-ego{id}"), sum.clone())));
        let o = replayable(theirs)[0];
        let last = o["states"].as_array().unwrap().last().unwrap()[0].as_f64().unwrap();
        longest = longest.max(last * theirs["dt"].as_f64().unwrap());
    }
    let got: Vec<(String, String, String)> = provenance
        .iter()
        .map(|p| {
            assert_eq!(p["episodes"], 2, "{p}");
            let s = |k: &str| p[k].as_str().unwrap().to_owned();
            (s("path"), s("name"), s("sha256"))
        })
        .collect();
    assert_eq!(got, expected);
    let curve = results["tables"]["fig3_curves"].as_array().unwrap();
    // The per-file table: one row a file, its egos and episodes, its horizon (the last time
    // with a scored pair is its recording's length), and the pooled curve split among them.
    let per_file = results["tables"]["scenario_files"].as_array().unwrap();
    assert_eq!(per_file.len(), chosen.len());
    for (row, file) in per_file.iter().zip(&chosen) {
        let theirs = &reference[file.to_str().unwrap()];
        let egos = replayable(theirs).len() as u64;
        assert_eq!(row["scenarios"], egos, "{row}");
        assert_eq!(row["episodes"], 2 * egos, "{row}");
        let o = replayable(theirs)[0];
        let steps = o["states"].as_array().unwrap().last().unwrap()[0].as_f64().unwrap();
        let horizon = (steps * theirs["dt"].as_f64().unwrap()).min(10.0);
        let scored = row["last_t_scored"].as_f64().unwrap();
        assert!(scored <= horizon + 1e-9 && scored > horizon - 0.5, "{row}: {horizon} s");
    }
    let total = |key: &str| per_file.iter().map(|r| r[key].as_u64().unwrap()).sum::<u64>();
    assert_eq!(total("pairs_t0"), curve[0]["pair_times"].as_u64().unwrap());
    let cases: u64 = curve
        .iter()
        .map(|r| ["tp", "fp", "fn"].iter().map(|k| r[*k].as_u64().unwrap()).sum::<u64>())
        .sum();
    assert!(curve.iter().any(|r| r["tp"].as_u64().unwrap() > 0), "collision cases exist");
    // The pooled curve stops at the shortest file's horizon (docs/study.md, "Where the curves
    // stop"): beyond it fewer files would carry each time. Its cases are the files' up to
    // there, so no more than all of theirs, and all of them when every file ends there.
    let shortest =
        per_file.iter().filter_map(|r| r["last_t_scored"].as_f64()).fold(f64::INFINITY, f64::min);
    let last_t = curve.last().unwrap()["t"].as_f64().unwrap();
    assert_eq!(last_t, shortest, "the curve ends at the shortest horizon");
    assert!(shortest <= longest + 1e-9);
    assert!(cases <= total("collision_cases"));
    if per_file.iter().all(|r| r["last_t_scored"].as_f64() == Some(shortest)) {
        assert_eq!(total("collision_cases"), cases);
    }
}

/// `ego = "every"` is for studies: a command that runs one scenario says so.
#[test]
fn every_vehicle_is_for_studies() {
    let Some(files) = real_scenarios() else { return };
    let dir = scratch("commonroad-every");
    std::fs::write(dir.join("settings.toml"), "[commonroad]\nego = \"every\"\n").unwrap();
    let xml = file_named(&files, "USA_US101-3_3_T-1");
    let args = ["run", xml.to_str().unwrap(), "--with", "settings.toml", "--out", "o"];
    let out = egolab(&dir, &args);
    let (_, stderr) = text(&out);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("ego = \"every\" makes 12 scenarios"), "{stderr}");
}

/// A replayed ego recorded for less time than its neighbours (US101-4_1's obstacle 389: steps
/// 0 to 60, while others run to 100): a frame every 0.1 s of its 6 s, and every ground truth's
/// poses end where the ego's do (they are the first of the ego's times, as
/// `egolab.frames/1` requires).
#[test]
fn neighbours_that_outlive_a_replayed_ego_are_cut_at_its_end() {
    let Some(files) = real_scenarios() else { return };
    let file = file_named(&files, "USA_US101-4_1_T-1");
    let dir = scratch("commonroad-short-ego");
    let args = ["run", file.to_str().unwrap(), "--ego-obstacle", "389", "--episodes", "1"];
    let out = egolab(&dir, &[&args[..], &["--out", "d"]].concat());
    assert!(out.status.success(), "{:?}", text(&out));
    let frames = json(&dir.join("d/frames.json"));
    let frames = frames["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 61);
    let mut cut = 0;
    for frame in frames {
        let ego = frame["ego"]["poses"].as_array().unwrap().len();
        for gt in frame["ground_truth"].as_array().unwrap() {
            let n = gt["poses"].as_array().unwrap().len();
            assert!(n <= ego, "{}: {} has {n} poses, the ego {ego}", frame["id"], gt["id"]);
            cut += usize::from(n == ego);
        }
    }
    assert!(cut > 100, "objects alive to the ego's end: {cut}");
}
