//! The lidar: returns lie on the outlines, and never on a face another road user hides.

use egolab_geom::{Polygon, Vec2, distance_to_ring};
use egolab_scenario::{Draw, ScenarioFile, Source};
use egolab_sim::Episode;

/// A busy straight road, a noiseless lidar: the ego among seven others on three lanes, some
/// hiding others.
const SCENARIO: &str = r#"
timing = { duration = 2, eval_horizon = 2 }
lidar = { range_noise = 0.0, resolution = 0.002 }
[road]
lanes = [
  { id = "a", start = { x = 0, y = 0 }, segments = [{ line = 400 }] },
  { id = "b", start = { x = 0, y = 3.5 }, segments = [{ line = 400 }] },
  { id = "c", start = { x = 0, y = -3.5 }, segments = [{ line = 400 }] },
]
[ego]
vehicle = { type = "sedan" }
drive = { route = ["a"], s = 50, speed = 10 }
[[objects]]
id = "bus"
vehicle = { type = "bus" }
behaviour.follow = { route = ["a"], s = 68, speed = 10 }
[[objects]]
id = "behind-bus"
vehicle = { type = "sedan" }
behaviour.follow = { route = ["a"], s = 85, speed = 10 }
[[objects]]
id = "left"
vehicle = { type = "suv" }
behaviour.follow = { route = ["b"], s = 55, speed = 11 }
[[objects]]
id = "left-far"
vehicle = { type = "van" }
behaviour.follow = { route = ["b"], s = 75, speed = 9 }
[[objects]]
id = "right"
vehicle = { type = "truck" }
behaviour.follow = { route = ["c"], s = 40, speed = 12 }
[[objects]]
id = "walker"
vehicle = { type = "pedestrian" }
behaviour.trajectory.samples = [[0, 60, -7, 0], [4, 66, -7, 0]]
[[objects]]
id = "parked"
vehicle = { type = "pickup" }
behaviour.parked = { lane = "c", s = 70 }
"#;

fn episode() -> Episode {
    let file = ScenarioFile::from_source(Source::new("lidar.toml", SCENARIO)).unwrap();
    Episode::new(&file.resolve(Draw::Episode { seed: 0, episode: 0 }).unwrap(), 0, 0).unwrap()
}

fn world_outline(episode: &Episode, user: usize, pose: egolab_geom::Pose2) -> Vec<Vec2> {
    episode.actors[user].outline.polygon.vertices().iter().map(|v| pose.to_world(*v)).collect()
}

/// Whether the segments pq and ab cross (proper crossings; touching ends do not count).
fn crosses(p: Vec2, q: Vec2, a: Vec2, b: Vec2) -> bool {
    let side = |o: Vec2, d: Vec2, x: Vec2| d.cross(x - o);
    let (d1, d2) = (side(p, q - p, a), side(p, q - p, b));
    let (d3, d4) = (side(a, b - a, p), side(a, b - a, q));
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

#[test]
fn returns_lie_on_the_outline_of_the_user_they_name() {
    let episode = episode();
    let record = episode.run();
    let mut n_hits = 0;
    for scan in &record.scans {
        for hit in &scan.hits {
            let pose = record.poses[scan.step as usize][hit.user].unwrap();
            let ring = world_outline(&episode, hit.user, pose);
            let d = distance_to_ring(hit.point, &ring);
            // The exact crossing with the outline, to rounding.
            assert!(d < 1e-9, "scan {} user {} off its outline by {d}", scan.step, hit.user);
            n_hits += 1;
        }
    }
    assert!(n_hits > 10_000, "{n_hits}");
}

#[test]
fn no_return_lies_on_a_face_another_user_hides() {
    let episode = episode();
    let record = episode.run();
    for scan in record.scans.iter().step_by(5) {
        let poses = &record.poses[scan.step as usize];
        let rings: Vec<Option<Vec<Vec2>>> = poses
            .iter()
            .enumerate()
            .map(|(user, pose)| pose.map(|pose| world_outline(&episode, user, pose)))
            .collect();
        for hit in &scan.hits {
            let end = hit.point;
            for (user, ring) in rings.iter().enumerate().skip(1) {
                let Some(ring) = ring.as_ref().filter(|_| user != hit.user) else { continue };
                let blocked = (0..ring.len())
                    .any(|i| crosses(scan.origin, end, ring[i], ring[(i + 1) % ring.len()]));
                assert!(
                    !blocked,
                    "scan {}: a return on user {} passes through user {user}",
                    scan.step, hit.user
                );
            }
        }
    }
}

#[test]
fn the_car_behind_the_bus_is_never_hit_and_the_bus_always_is() {
    // From the ego's centre (s = 50) the bus's rear (about 12.5 m ahead, half-width about 1.6 m
    // with mirrors) covers +-7 degrees; the car 35 m ahead (half-width about 1.2 m) needs
    // +-2 degrees: it stays hidden while all three drive at 10 m/s.
    let episode = episode();
    let record = episode.run();
    let hits_on = |user: usize| {
        record
            .scans
            .iter()
            .map(|s| s.hits.iter().filter(|h| h.user == user).count())
            .collect::<Vec<_>>()
    };
    assert!(hits_on(2).iter().all(|&n| n == 0), "{:?}", hits_on(2));
    assert!(hits_on(1).iter().all(|&n| n > 0));
    // Sanity: the outline of the hidden car is a valid polygon.
    let pose = record.poses[0][2].unwrap();
    assert!(Polygon::new(&world_outline(&episode, 2, pose)).is_ok());
}

/// A sensor 2.1 m high whose lowest beam is 17.6 degrees down, a sedan abeam in the next lane
/// and another 20 m ahead of it, no noise.
const MOUNTED: &str = r#"
timing = { duration = 0.1, eval_horizon = 0 }
lidar = { range_noise = 0.0, resolution = 0.002, mount = { height = 2.1 } }
[road]
lanes = [
  { id = "a", start = { x = 0, y = 0 }, segments = [{ line = 400 }] },
  { id = "b", start = { x = 0, y = 3.5 }, segments = [{ line = 400 }] },
]
[ego]
vehicle = { type = "sedan" }
drive = { route = ["a"], s = 50, speed = 10 }
[[objects]]
id = "abeam"
vehicle = { type = "sedan", length = 4.6, width = 1.9, mirrors = false }
behaviour.follow = { route = ["b"], s = 50, speed = 10 }
[[objects]]
id = "ahead"
vehicle = { type = "sedan", length = 4.6, width = 1.9, mirrors = false }
behaviour.follow = { route = ["b"], s = 70, speed = 10 }
"#;

#[test]
fn a_mounted_sensor_sees_a_body_abeam_only_above_its_shoulder() {
    let file = ScenarioFile::from_source(Source::new("mounted.toml", MOUNTED)).unwrap();
    let scenario = file.resolve(Draw::Episode { seed: 0, episode: 0 }).unwrap();
    let episode = Episode::new(&scenario, 0, 0).unwrap();
    let record = episode.run();
    let scan = &record.scans[0];
    // Abeam, the ray straight left meets the right side (y = 3.5 - 0.95 = 2.55) 2.55 m out,
    // where the lowest beam is 2.1 - 2.55 tan(17.6 deg) = 1.2911 m up: 0.3411 m above the
    // sedan's shoulder (0.95 m) of its 0.5 m greenhouse, so the side is inset by
    // 0.22 * 0.3411 / 0.5 = 0.1501 m: the return lands at y = 2.55 + 0.1501 = 2.7001.
    // Rays that meet the side further along it travel further, so the beam is lower there
    // and the inset smaller: take the return nearest the perpendicular.
    let origin = scan.origin;
    let abeam = scan
        .hits
        .iter()
        .filter(|h| h.user == 1)
        .min_by(|a, b| (a.point.x - origin.x).abs().total_cmp(&(b.point.x - origin.x).abs()))
        .unwrap()
        .point;
    let lowest = 2.1 - 2.55 * 17.6_f64.to_radians().tan();
    let expected = 2.55 + 0.22 * (lowest - 0.95) / 0.5;
    assert!((abeam.y - expected).abs() < 1e-3, "abeam {abeam:?}, expected y = {expected}");
    assert!((expected - 2.7001).abs() < 1e-4);
    // 20 m ahead the beam is below the shoulder: returns lie on the outline itself.
    let pose = record.poses[0][2].unwrap();
    let ring = world_outline(&episode, 2, pose);
    let ahead: Vec<_> = scan.hits.iter().filter(|h| h.user == 2).collect();
    assert!(!ahead.is_empty());
    for hit in ahead {
        assert!(distance_to_ring(hit.point, &ring) < 1e-9, "{:?} from {origin:?}", hit.point);
    }
}
