//! `egolab eval --json` against an independent, deliberately naive implementation of
//! shared/spec/metrics.md in Python (`tests/oracles/metrics_reference.py`, shapely for areas and
//! intersections), on seeded random frames: boxes, polygons and point sets on both sides, moving
//! objects, objects that exist at t = 0 only, score ties, duplicate pairs, classes, false
//! positives. Every number of the output must agree to 1e-9 (the spec's own tolerance).

use crate::support::splitmix::SplitMix;
use crate::support::{egolab, python::python, root, scratch};
use serde_json::{Value, json};
use std::f64::consts::TAU;
use std::process::Command;

fn star_points(rng: &mut SplitMix, cx: f64, cy: f64, size: f64, n: usize) -> Vec<[f64; 2]> {
    let phase = rng.range(0.0, TAU);
    (0..n)
        .map(|i| {
            let a = phase + TAU * i as f64 / n as f64;
            let r = size * rng.range(0.6, 1.0);
            [cx + r * a.cos(), cy + r * a.sin()]
        })
        .collect()
}

fn frames_file(seed: u64, n_frames: usize) -> Value {
    let mut rng = SplitMix(seed);
    let times = [0.0, 0.5, 1.0, 1.5, 2.0];
    let mut frames = Vec::new();
    for f in 0..n_frames {
        let n_t = 1 + (rng.next() * 5.0) as usize;
        let (speed, turn) = (rng.range(0.0, 12.0), rng.range(-0.2, 0.2));
        let ego_poses: Vec<Value> = times[..n_t]
            .iter()
            .map(|&t| json!({"t": t, "x": speed * t, "y": 0.5 * turn * speed * t * t, "theta": turn * t}))
            .collect();
        let mut gts = Vec::new();
        let mut dets = Vec::new();
        let classed = f % 3 != 0;
        for g in 0..(rng.next() * 9.0) as usize {
            let (x, y) = if rng.next() < 0.4 {
                (rng.range(-6.0, 8.0), rng.range(-3.0, 3.0))
            } else {
                (rng.range(-30.0, 30.0), rng.range(-20.0, 20.0))
            };
            let (l, w, th) = (rng.range(0.5, 5.5), rng.range(0.5, 2.2), rng.range(-3.2, 3.2));
            let mut gt = json!({"id": format!("g{g}"), "box": {"x": x, "y": y, "length": l, "width": w, "theta": th}});
            let kind = rng.next();
            if kind < 0.4 {
                let n = 8 + (rng.next() * 32.0) as usize;
                gt["boundary"] = json!({"polygon": star_points(&mut rng, x, y, 0.5 * l.max(w), n)});
            } else if kind < 0.6 {
                let n = 1 + (rng.next() * 12.0) as usize;
                gt["boundary"] = json!({"points": star_points(&mut rng, x, y, 0.5 * l.max(w), n)});
            }
            if rng.next() < 0.6 {
                let alive = 1 + (rng.next() * n_t as f64) as usize;
                let (vx, vy, om) =
                    (rng.range(-10.0, 10.0), rng.range(-3.0, 3.0), rng.range(-0.5, 0.5));
                gt["poses"] = json!(times[..alive.min(n_t)]
                    .iter()
                    .map(|&t| json!({"t": t, "x": x + vx * t, "y": y + vy * t, "theta": th + om * t}))
                    .collect::<Vec<_>>());
            }
            let class = if rng.next() < 0.5 { "car" } else { "pedestrian" };
            if classed && rng.next() < 0.9 {
                gt["class"] = json!(class);
            }
            gts.push(gt);
            for _ in 0..(if rng.next() < 0.15 { 2 } else { usize::from(rng.next() < 0.8) }) {
                let noise = if rng.next() < 0.5 { 0.02 } else { 0.6 };
                let (dx, dy) = (rng.range(-noise, noise), rng.range(-noise, noise));
                let score = (rng.next() * 10.0).round() / 10.0;
                let grow = noise / 2.0;
                let bx = json!({"x": x + dx, "y": y + dy, "length": l * rng.range(1.0 - grow, 1.0 + grow), "width": w * rng.range(1.0 - grow, 1.0 + grow), "theta": th + rng.range(-grow, grow)});
                let mut det = json!({"score": score});
                let shape = rng.next();
                if !(0.5..0.95).contains(&shape) {
                    det["box"] = bx.clone();
                }
                if (0.5..0.85).contains(&shape) {
                    // A good detection of an outlined object reports its outline, shifted.
                    let outline = gts
                        .last()
                        .and_then(|g: &Value| g["boundary"]["polygon"].as_array().cloned());
                    let polygon = match outline {
                        Some(points) if noise < 0.1 => points
                            .iter()
                            .map(|p| [p[0].as_f64().unwrap() + dx, p[1].as_f64().unwrap() + dy])
                            .collect(),
                        _ => {
                            let n = 6 + (rng.next() * 60.0) as usize;
                            star_points(&mut rng, x + dx, y + dy, 0.5 * l.max(w), n)
                        }
                    };
                    det["boundary"] = json!({"polygon": polygon});
                    if shape < 0.7 {
                        det["box"] = bx;
                    }
                } else if shape >= 0.85 {
                    det["boundary"] =
                        json!({"points": star_points(&mut rng, x + dx, y + dy, 0.5 * l.max(w), 5)});
                }
                if rng.next() < 0.75 {
                    det["object_id"] = json!(format!("g{g}"));
                }
                if classed && rng.next() < 0.9 {
                    det["class"] = json!(class);
                }
                dets.push(det);
            }
        }
        for _ in 0..(rng.next() * 3.0) as usize {
            let (x, y) = (rng.range(-25.0, 25.0), rng.range(-15.0, 15.0));
            dets.push(json!({"score": (rng.next() * 10.0).round() / 10.0,
                "box": {"x": x, "y": y, "length": 4.0, "width": 1.8, "theta": rng.range(-3.0, 3.0)}}));
        }
        let ego = json!({"length": rng.range(4.2, 5.2), "width": rng.range(1.7, 2.1), "poses": ego_poses});
        frames.push(
            json!({"id": format!("f{f}"), "ego": ego, "ground_truth": gts, "detections": dets}),
        );
    }
    json!({"format": "egolab.frames/1", "frames": frames})
}

/// Compares two JSON values: numbers to 1e-9, everything else exactly.
fn compare(path: &str, ours: &Value, theirs: &Value, failures: &mut Vec<String>) {
    match (ours, theirs) {
        (Value::Number(a), Value::Number(b)) => {
            let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
            if (a - b).abs() > 1e-9 {
                failures.push(format!("{path}: egolab {a}, reference {b}"));
            }
        }
        (Value::Array(a), Value::Array(b)) => {
            if a.len() != b.len() {
                failures.push(format!("{path}: {} items against {}", a.len(), b.len()));
                return;
            }
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                compare(&format!("{path}[{i}]"), x, y, failures);
            }
        }
        (Value::Object(a), Value::Object(b)) => {
            let keys_a: Vec<&String> = a.keys().collect();
            let keys_b: Vec<&String> = b.keys().collect();
            if keys_a != keys_b {
                failures.push(format!("{path}: keys {keys_a:?} against {keys_b:?}"));
                return;
            }
            for (k, x) in a {
                compare(&format!("{path}.{k}"), x, &b[k], failures);
            }
        }
        (a, b) if a == b => {}
        (a, b) => failures.push(format!("{path}: egolab {a}, reference {b}")),
    }
}

/// Runs both implementations on `seeds` with the settings given as flags to egolab and as
/// JSON to the reference; returns how many pairs were compared.
fn agree(
    name: &str,
    seeds: std::ops::RangeInclusive<u64>,
    flags: &[&str],
    settings: &Value,
) -> usize {
    let dir = scratch(name);
    let script = root().join("tests/oracles/metrics_reference.py");
    let mut checked = 0;
    for seed in seeds {
        let file = dir.join(format!("frames-{seed}.json"));
        std::fs::write(&file, serde_json::to_string(&frames_file(seed, 40)).unwrap()).unwrap();
        let mut args = vec!["eval", file.to_str().unwrap(), "--json"];
        args.extend_from_slice(flags);
        let ours = egolab(&dir, &args);
        assert!(ours.status.success(), "{}", String::from_utf8_lossy(&ours.stderr));
        let theirs = Command::new(python())
            .arg(&script)
            .arg(&file)
            .arg(settings.to_string())
            .output()
            .unwrap();
        assert!(
            theirs.status.success(),
            "reference failed: {}",
            String::from_utf8_lossy(&theirs.stderr)
        );
        let ours: Value = serde_json::from_slice(&ours.stdout).unwrap();
        let theirs: Value = serde_json::from_slice(&theirs.stdout).unwrap();
        let mut failures = Vec::new();
        compare("", &ours, &theirs, &mut failures);
        assert!(
            failures.is_empty(),
            "{name}, seed {seed}: {} differences, first: {:#?}",
            failures.len(),
            &failures[..failures.len().min(10)]
        );
        checked += ours["pairs"].as_array().unwrap().len();
    }
    checked
}

#[test]
fn eval_agrees_with_an_independent_implementation() {
    let checked = agree("oracle", 1..=10, &[], &json!({}));
    assert!(checked > 500, "only {checked} pairs compared");
}

#[test]
fn eval_agrees_with_an_independent_implementation_under_other_settings() {
    let flags = [
        "--delta",
        "0.35",
        "--beta",
        "2",
        "--gate",
        "2.5",
        "--dmin",
        "2",
        "--iou-thr",
        "0.5",
        "--ego-scale",
        "0.3",
    ];
    let settings = json!({"delta": 0.35, "beta": 2.0, "gate": 2.5, "dmin": 2.0, "iou_thr": 0.5, "ego_scale": 0.3});
    agree("oracle-settings", 11..=14, &flags, &settings);
    agree(
        "oracle-box",
        15..=17,
        &["--iou-region", "box", "--interp", "101"],
        &json!({"iou_region": "box", "interp": "101"}),
    );
    let checked = agree(
        "oracle-collision-box",
        18..=21,
        &["--collision-truth", "box"],
        &json!({"collision_truth": "box"}),
    );
    assert!(checked > 200, "only {checked} pairs compared");
    // The option must change something on these files, or the agreement above proves nothing.
    let dir = scratch("oracle-collision-box-differs");
    let file = dir.join("frames.json");
    std::fs::write(&file, serde_json::to_string(&frames_file(18, 40)).unwrap()).unwrap();
    let truths = |flags: &[&str]| -> Vec<bool> {
        let mut args = vec!["eval", file.to_str().unwrap(), "--json"];
        args.extend_from_slice(flags);
        let out: Value = serde_json::from_slice(&egolab(&dir, &args).stdout).unwrap();
        let pairs = out["pairs"].as_array().unwrap().iter();
        pairs
            .flat_map(|p| p["by_t"].as_array().unwrap().iter())
            .map(|c| c["gt_collision"].as_bool().unwrap())
            .collect()
    };
    let (boundary, boxes) = (truths(&[]), truths(&["--collision-truth", "box"]));
    let differ = boundary.iter().zip(&boxes).filter(|(a, b)| a != b).count();
    assert!(differ > 0, "box and boundary truth agree on all {} cases", boxes.len());
}
