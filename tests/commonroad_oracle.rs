//! The CommonRoad reader against the official `commonroad-io` package (pinned in the test
//! venv) on every recorded file of `../shared/real-scenarios`: the same time step, lanelets
//! (ids, bound vertices, links), obstacles (ids, rectangles, every state's time step,
//! position and orientation to 1e-9) and planning problems (ids and goals).

use crate::support::{python::python, real_scenarios, root};
use egolab_commonroad::{Obstacle, read};
use serde_json::Value;
use std::process::Command;

fn close(a: f64, b: &Value, what: &str) {
    let b = b.as_f64().unwrap();
    assert!((a - b).abs() <= 1e-9, "{what}: {a} != {b}");
}

fn same_obstacles(ours: &[Obstacle], theirs: &Value, what: &str) {
    let theirs = theirs.as_array().unwrap();
    assert_eq!(ours.len(), theirs.len(), "{what}: obstacle count");
    for (o, t) in ours.iter().zip(theirs) {
        let at = format!("{what} obstacle {}", o.id);
        assert_eq!(o.id, t["id"].as_i64().unwrap(), "{at}");
        close(o.length, &t["length"], &format!("{at} length"));
        close(o.width, &t["width"], &format!("{at} width"));
        let states: Vec<_> = std::iter::once(&o.initial_state).chain(&o.trajectory).collect();
        let expected = t["states"].as_array().unwrap();
        assert_eq!(states.len(), expected.len(), "{at}: states");
        for (s, e) in states.iter().zip(expected) {
            assert_eq!(s.time_step, e[0].as_i64().unwrap(), "{at}");
            let at = format!("{at} step {}", s.time_step);
            close(s.position.x, &e[1], &format!("{at} x"));
            close(s.position.y, &e[2], &format!("{at} y"));
            close(s.orientation, &e[3], &format!("{at} orientation"));
        }
    }
}

/// Goal states: time steps, velocity and orientation intervals, and the area (lanelet ids,
/// or rectangles' centre, length, width and orientation), all to 1e-9.
fn same_goals(ours: &[egolab_commonroad::Goal], theirs: &Value, what: &str) {
    let theirs = theirs.as_array().unwrap();
    assert_eq!(ours.len(), theirs.len(), "{what}: goals");
    let interval = |ours: Option<[f64; 2]>, theirs: &Value, part: &str| match ours {
        None => assert!(theirs.is_null(), "{what} {part}: {theirs}"),
        Some([a, b]) => {
            close(a, &theirs[0], &format!("{what} {part} start"));
            close(b, &theirs[1], &format!("{what} {part} end"));
        }
    };
    for (g, t) in ours.iter().zip(theirs) {
        interval(g.time.map(|[a, b]| [a as f64, b as f64]), &t["time"], "time");
        interval(g.velocity, &t["velocity"], "velocity");
        interval(g.orientation, &t["orientation"], "orientation");
        match &g.area {
            Some(egolab_commonroad::GoalArea::Lanelets(ids)) => {
                let mut ids = ids.clone();
                ids.sort_unstable();
                assert_eq!(serde_json::json!(ids), t["lanelets"], "{what}");
            }
            Some(egolab_commonroad::GoalArea::Rectangles(rects)) => {
                let expected = t["rectangles"].as_array().unwrap();
                assert_eq!(rects.len(), expected.len(), "{what}: rectangles");
                for (r, e) in rects.iter().zip(expected) {
                    let values = [r.centre.x, r.centre.y, r.length, r.width, r.orientation];
                    for (k, v) in values.into_iter().enumerate() {
                        close(v, &e[k], &format!("{what} rectangle [{k}]"));
                    }
                }
            }
            None => assert!(t["lanelets"].is_null() && t["rectangles"].is_null(), "{what}"),
        }
    }
}

#[test]
fn the_reader_agrees_with_commonroad_io_on_every_recorded_file() {
    let Some(files) = real_scenarios() else { return };
    let out = Command::new(python())
        .arg(root().join("tests/oracles/commonroad_reference.py"))
        .args(&files)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let reference: Value = serde_json::from_slice(&out.stdout).unwrap();
    let mut versions = Vec::new();
    for file in &files {
        let theirs = &reference[file.to_str().unwrap()];
        let ours = read(file).unwrap();
        let name = file.file_name().unwrap().to_string_lossy();
        versions.push(ours.version);
        close(ours.time_step_size, &theirs["dt"], &format!("{name} dt"));
        let lanelets = theirs["lanelets"].as_array().unwrap();
        assert_eq!(ours.lanelets.len(), lanelets.len(), "{name}: lanelets");
        for l in &ours.lanelets {
            let t = lanelets
                .iter()
                .find(|t| t["id"] == l.id)
                .unwrap_or_else(|| panic!("{name}: lanelet {}", l.id));
            for (side, bound) in [("left", &l.left_bound), ("right", &l.right_bound)] {
                let expected = t[side].as_array().unwrap();
                assert_eq!(bound.len(), expected.len(), "{name} lanelet {} {side}", l.id);
                for (p, e) in bound.iter().zip(expected) {
                    close(p.x, &e[0], &format!("{name} lanelet {} {side} x", l.id));
                    close(p.y, &e[1], &format!("{name} lanelet {} {side} y", l.id));
                }
            }
            let sorted = |v: &[i64]| {
                let mut v = v.to_vec();
                v.sort_unstable();
                serde_json::json!(v)
            };
            assert_eq!(sorted(&l.predecessors), t["predecessors"], "{name} lanelet {}", l.id);
            assert_eq!(sorted(&l.successors), t["successors"], "{name} lanelet {}", l.id);
        }
        same_obstacles(&ours.dynamic_obstacles, &theirs["dynamic"], &name);
        same_obstacles(&ours.static_obstacles, &theirs["static"], &name);
        let problems: Vec<i64> = ours.planning_problems.iter().map(|p| p.id).collect();
        assert_eq!(serde_json::json!(problems), theirs["planning_problems"], "{name}");
        for (p, goals) in ours.planning_problems.iter().zip(theirs["goals"].as_array().unwrap()) {
            same_goals(&p.goals, goals, &format!("{name} planning problem {}", p.id));
        }
    }
    // Both formats are among them.
    assert!(versions.contains(&egolab_commonroad::Version::V2018b));
    assert!(versions.contains(&egolab_commonroad::Version::V2020a));
}

#[test]
fn malformed_files_are_errors_naming_the_line_and_element() {
    let good = "<?xml version=\"1.0\"?>\n<commonRoad commonRoadVersion=\"2020a\" timeStepSize=\"0.1\" benchmarkID=\"t\">\n  <lanelet id=\"1\">\n    <leftBound><point><x>0</x><y>1</y></point><point><x>10</x><y>1</y></point></leftBound>\n    <rightBound><point><x>0</x><y>-1</y></point><point><x>10</x><y>-1</y></point></rightBound>\n  </lanelet>\n</commonRoad>\n";
    let parsed = egolab_commonroad::parse("t.xml", good).unwrap();
    assert_eq!(parsed.lanelets.len(), 1);
    let cases = [
        (good.replace("2020a", "2019z"), "t.xml:2:1: <commonRoad>: commonRoadVersion: expected 2020a or 2018b, found \"2019z\""),
        (good.replace("<y>1</y></point><point>", "<y>one</y></point><point>"), "t.xml:4:31: <y>: expected a finite number, found \"one\""),
        (good.replace("    <rightBound><point><x>0</x><y>-1</y></point><point><x>10</x><y>-1</y></point></rightBound>\n", ""), "t.xml:3:3: <lanelet>: missing <rightBound>"),
        (good.replace("</lanelet>", "</lanelt>"), "t.xml:6:3: <xml>: invalid XML: expected 'lanelet' tag, not 'lanelt'"),
    ];
    for (text, message) in cases {
        let err = egolab_commonroad::parse("t.xml", &text).unwrap_err().to_string();
        assert!(err.starts_with(message), "{err}\nexpected {message}");
    }
}

#[test]
fn validate_reads_commonroad_files_and_names_the_bad_line() {
    let Some(files) = real_scenarios() else { return };
    let dir = crate::support::scratch("commonroad-validate");
    let out = crate::support::egolab(&dir, &["validate", files[0].to_str().unwrap()]);
    let (stdout, stderr) = crate::support::text(&out);
    assert!(out.status.success(), "{stderr}");
    assert!(stdout.contains("valid CommonRoad"), "{stdout}");
    let text = std::fs::read_to_string(&files[0]).unwrap();
    let bad = dir.join("bad.xml");
    std::fs::write(&bad, text.replacen("commonRoadVersion=\"20", "commonRoadVersion=\"19", 1))
        .unwrap();
    let out = crate::support::egolab(&dir, &["validate", bad.to_str().unwrap()]);
    let (_, stderr) = crate::support::text(&out);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    let line = text.lines().position(|l| l.contains("<commonRoad ")).unwrap() + 1;
    assert!(
        stderr.contains(&format!(
            "bad.xml:{line}:1: <commonRoad>: commonRoadVersion: expected 2020a or 2018b"
        )),
        "{stderr}"
    );
}
