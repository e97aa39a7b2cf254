//! `egolab run --record`: an MCAP file that the Python `mcap` package (the reference reader,
//! pinned in the test venv) reads with CRC checks, with Foxglove schema names, the expected
//! topics and message counts, and time stamps that never go back.

use crate::support::{python::python, root, scratch};
use std::process::Command;

/// Reads an MCAP file, checks the first message of each topic against the JSON Schema its
/// channel declares, and prints, as JSON: per topic its schema name, encodings, message
/// count and whether log times never decrease; the whole file's time order; the entity ids
/// of the first `/scene` message; and the point count of the first `/lidar` message.
pub const READER: &str = r#"
import base64, json, sys
import jsonschema
from mcap.reader import make_reader
topics, times, first_scene, first_cloud = {}, [], None, None
with open(sys.argv[1], "rb") as f:
    reader = make_reader(f, validate_crcs=True)
    for schema, channel, message in reader.iter_messages(log_time_order=False):
        t = topics.setdefault(channel.topic, {"schema": schema.name, "schema_encoding": schema.encoding,
            "message_encoding": channel.message_encoding, "count": 0, "monotonic": True, "last": -1})
        t["count"] += 1
        t["monotonic"] &= message.log_time >= t["last"]
        t["last"] = message.log_time
        times.append(message.log_time)
        body = json.loads(message.data)
        if t["count"] == 1:
            jsonschema.validate(body, json.loads(schema.data))
        if channel.topic == "/scene" and first_scene is None:
            first_scene = sorted(e["id"] for e in body["entities"])
        if channel.topic == "/lidar" and first_cloud is None:
            first_cloud = len(base64.b64decode(body["data"])) // body["point_stride"]
print(json.dumps({"topics": topics, "file_monotonic": times == sorted(times), "first_scene": first_scene, "first_cloud": first_cloud}))
"#;

#[test]
fn a_recording_reads_back_with_the_mcap_package_and_is_byte_identical_on_rerun() {
    let dir = scratch("recording");
    let scenario = root().join("scenarios/cut-in.toml");
    for (name, threads) in [("a", "1"), ("b", "2")] {
        let out = Command::new(env!("CARGO_BIN_EXE_egolab"))
            .arg("run")
            .arg(&scenario)
            .args(["--out", name, "--record", &format!("{name}/run.mcap")])
            .env("RAYON_NUM_THREADS", threads)
            .current_dir(&dir)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
    let a = std::fs::read(dir.join("a/run.mcap")).unwrap();
    assert!(a == std::fs::read(dir.join("b/run.mcap")).unwrap(), "reruns differ");

    let out =
        Command::new(python()).args(["-c", READER]).arg(dir.join("a/run.mcap")).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let topic = |name: &str| &report["topics"][name];
    // Episode 0 of cut-in: frames and scans every 0.1 s from 0 to 10 s (101 each), the road
    // once.
    for (name, schema, count) in [
        ("/road", "foxglove.SceneUpdate", 1),
        ("/scene", "foxglove.SceneUpdate", 101),
        ("/lidar", "foxglove.PointCloud", 101),
        ("/stats", "egolab.FrameStats", 101),
    ] {
        assert_eq!(topic(name)["schema"], schema, "{name}: {report}");
        assert_eq!(topic(name)["count"], count, "{name}: {report}");
        assert_eq!(topic(name)["schema_encoding"], "jsonschema");
        assert_eq!(topic(name)["message_encoding"], "json");
        assert_eq!(topic(name)["monotonic"], true, "{name}");
    }
    assert_eq!(report["topics"].as_object().unwrap().len(), 4);
    assert_eq!(report["file_monotonic"], true);
    // The first frame shows every user's outline and the scaled ego collision box.
    let ids: Vec<&str> =
        report["first_scene"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    for id in [
        "ego/collision-box",
        "outline/ego",
        "outline/cutter",
        "outline/lead",
        "outline/truck",
        "outline/van",
    ] {
        assert!(ids.contains(&id), "{id} missing from {ids:?}");
    }
    assert!(
        ids.iter().any(|id| id.starts_with("ground-truth/"))
            && ids.iter().any(|id| id.starts_with("detection/"))
    );
    assert!(report["first_cloud"].as_u64().unwrap() > 100, "{report}");
}

#[test]
fn a_closed_loop_recording_shows_the_planners_intent() {
    let dir = scratch("recording-closed");
    let scenario = root().join("scenarios/closed-loop-fig1.toml");
    let out = Command::new(env!("CARGO_BIN_EXE_egolab"))
        .arg("run")
        .arg(&scenario)
        .args(["--out", "o", "--record", "o/run.mcap"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let out =
        Command::new(python()).args(["-c", READER]).arg(dir.join("o/run.mcap")).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // A decision every 0.1 s to the run's end (10 s of frames plus the 10 s evaluation
    // horizon: the ego drives on), 201; the scored frames stop at 10 s, 101.
    let planner = &report["topics"]["/planner"];
    assert_eq!(planner["schema"], "egolab.PlannerIntent", "{report}");
    assert_eq!(planner["count"], 201, "{report}");
    assert_eq!(report["topics"]["/scene"]["count"], 101, "{report}");
    assert_eq!(planner["monotonic"], true);
    let ids: Vec<&str> =
        report["first_scene"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    assert!(ids.contains(&"ego/intent"), "{ids:?}");
    // outcomes.json beside it names the phantom braking, and scores the drive: braking at
    // 8 m/s^2 is beyond nuPlan's comfort bound.
    let outcomes: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("o/outcomes.json")).unwrap()).unwrap();
    assert_eq!(outcomes["format"], "egolab.outcomes/1");
    let episode = &outcomes["episodes"][0];
    assert_eq!(episode["hard_braking"][0]["phantom"], true, "{outcomes}");
    assert_eq!(episode["scores"]["comfortable"], 0.0, "{outcomes}");
    assert!(episode["tracking"]["mota"].as_f64().is_some(), "{outcomes}");
}
