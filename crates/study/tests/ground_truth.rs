//! Ground truth as a labelled data set has it: objects the lidar sees, and the paper's
//! aggregated-points shape.

use egolab_scenario::{Draw, ScenarioFile, Source};
use egolab_sim::Episode;

fn file(text: &str) -> ScenarioFile {
    ScenarioFile::from_source(Source::new("test.toml", text)).unwrap()
}

#[test]
fn an_object_hidden_behind_a_bus_is_not_ground_truth_until_it_shows() {
    // A bus 18 m ahead of the ego's centre hides a car 35 m ahead on the same lane (see the
    // sim's lidar tests for the angles). With min_points = 0 the same car is ground truth.
    let text = |min_points: u64| {
        format!(
            r#"
timing = {{ duration = 2, eval_horizon = 2 }}
ground_truth = {{ min_points = {min_points} }}
[road]
lanes = [{{ id = "a", start = {{ x = 0, y = 0 }}, segments = [{{ line = 400 }}] }}]
[ego]
vehicle = {{ type = "sedan" }}
drive = {{ route = ["a"], s = 50, speed = 10 }}
[[objects]]
id = "bus"
vehicle = {{ type = "bus" }}
behaviour.follow = {{ route = ["a"], s = 68, speed = 10 }}
[[objects]]
id = "hidden"
vehicle = {{ type = "sedan" }}
behaviour.follow = {{ route = ["a"], s = 85, speed = 10 }}
"#
        )
    };
    let ids = |min_points| {
        let out = egolab_study::run(&file(&text(min_points)), Default::default()).unwrap();
        out.frames
            .iter()
            .map(|f| f.ground_truth().iter().map(|g| g.id.clone()).collect::<Vec<_>>())
            .collect::<Vec<_>>()
    };
    let seen = ids(1);
    assert_eq!(seen.len(), 21);
    assert!(seen.iter().all(|gts| gts == &["bus".to_owned()]), "{seen:?}");
    assert!(ids(0).iter().all(|gts| gts == &["bus".to_owned(), "hidden".to_owned()]));
}

#[test]
fn aggregated_points_of_a_fully_circled_object_cover_its_outline() {
    // The ego drives round a circle of radius 12 m about a parked car, at 9 m/s: more than a
    // full turn (75.4 m) during the 10 s of perception frames, so a noiseless lidar sees
    // every side. Each vertex of the outline must have an aggregated point within
    // 10 cm (rays 0.2 degrees apart land about 4 cm apart at this range, cells are 5 cm).
    let text = r#"
timing = { duration = 10, eval_horizon = 10 }
lidar = { range_noise = 0.0 }
ground_truth = { boundary = "points" }
[road]
lanes = [
  { id = "ring", start = { x = 0, y = -12 }, segments = [{ arc = { radius = 12, angle = 18.84955592153876 } }] },
  { id = "pad", start = { x = -3, y = 0 }, segments = [{ line = 6 }] },
]
[ego]
vehicle = { type = "sedan", length = 4.6, width = 1.9 }
drive = { route = ["ring"], speed = 9 }
[[objects]]
id = "target"
vehicle = { type = "suv", length = 4.7, width = 1.9 }
behaviour.parked = { lane = "pad", s = 3 }
"#;
    let file = file(text);
    let scenario = file.resolve(Draw::Episode { seed: 0, episode: 0 }).unwrap();
    let episode = Episode::new(&scenario, 0, 0).unwrap();
    let record = episode.run();
    let labeller =
        egolab_study::frames::Labeller::new(&scenario.ground_truth, episode.noise_stream);
    let points =
        &egolab_study::frames::aggregate(&record, episode.actors.len(), 0.05, &labeller)[1];
    let outline = episode.actors[1].outline.polygon.vertices();
    for vertex in outline {
        let nearest = points.iter().map(|p| (*p - *vertex).length()).fold(f64::INFINITY, f64::min);
        assert!(
            nearest < 0.1,
            "vertex {vertex:?}: nearest point {nearest} m away ({} points)",
            points.len()
        );
    }
    // The frames carry them as the ground truth's `points` boundary.
    let out = egolab_study::run(&file, Default::default()).unwrap();
    let gt = &out.frames[0].ground_truth()[0];
    assert!(matches!(gt.boundary, Some(egolab_metrics::Boundary::Points(_))));
    assert_eq!(gt.boundary.as_ref().unwrap().points().len(), points.len());
}

#[test]
fn the_labelling_specification_decides_whether_a_box_spans_the_mirrors() {
    // A 4.6 x 1.9 m sedan, its mirrors standing out 0.12 m or more on each side (outline.rs
    // gives every sedan mirrors), boxed with no margin. Waymo's specification (the default)
    // spans the mirrors: width 1.9 + 2 x mirror. nuScenes' excludes them: width 1.9 exactly.
    let text = |mirrors: &str| {
        format!(
            r#"
timing = {{ duration = 0.5, eval_horizon = 0.5 }}
ground_truth = {{ box_margin = 0, min_points = 0{mirrors} }}
[road]
lanes = [{{ id = "a", start = {{ x = 0, y = 0 }}, segments = [{{ line = 100 }}] }}]
[ego]
vehicle = {{ type = "sedan" }}
drive = {{ route = ["a"], s = 10, speed = 5 }}
[[objects]]
id = "car"
vehicle = {{ type = "sedan", length = 4.6, width = 1.9 }}
behaviour.parked = {{ lane = "a", s = 30 }}
"#
        )
    };
    let size = |mirrors: &str| {
        let out = egolab_study::run(&file(&text(mirrors)), Default::default()).unwrap();
        let b = out.frames[0].ground_truth()[0].bbox;
        (b.length(), b.width())
    };
    let file_default = file(&text(""));
    let scenario = file_default.resolve(Draw::Episode { seed: 0, episode: 0 }).unwrap();
    let mirror = Episode::new(&scenario, 0, 0).unwrap().actors[1].outline.mirror;
    assert!(mirror >= 0.12, "{mirror}");
    assert_eq!(size(""), (4.6, 1.9 + 2.0 * mirror));
    assert_eq!(size(r#", mirrors = "include""#), (4.6, 1.9 + 2.0 * mirror));
    assert_eq!(size(r#", mirrors = "exclude""#), (4.6, 1.9));
}
