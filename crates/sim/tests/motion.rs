//! The motions users rely on, checked against numbers worked out by hand.

use egolab_geom::{Pose2, Region, Vec2, intersection_area};
use egolab_scenario::{Draw, ScenarioFile, Source};
use egolab_sim::{Episode, Record};

/// A straight two-lane road along +x: `right` on y = 0, `left` on y = 3.5, 1 km long.
const ROAD: &str = r#"
[road]
lanes = [
  { id = "right", start = { x = 0, y = 0 }, segments = [{ line = 1000 }] },
  { id = "left", start = { x = 0, y = 3.5 }, segments = [{ line = 1000 }] },
]
[ego]
vehicle = { type = "sedan", length = 4.6, width = 1.9 }
drive = { route = ["right"], s = 10, speed = 10 }
"#;

fn episode(extra: &str) -> Episode {
    let text = format!("timing = {{ duration = 10, eval_horizon = 10 }}\n{ROAD}\n{extra}");
    let file = ScenarioFile::from_source(Source::new("test.toml", text)).unwrap();
    let scenario = file.resolve(Draw::Episode { seed: 0, episode: 0 }).unwrap();
    Episode::new(&scenario, 0, 0).unwrap()
}

fn pose(record: &Record, step: usize, user: usize) -> Pose2 {
    record.poses[step][user].unwrap()
}

#[test]
fn an_object_told_to_stop_at_a_line_stops_there_within_a_centimetre_and_keeps_its_jerk_limit() {
    let episode = episode(
        r#"
[[objects]]
id = "stopper"
vehicle = { type = "sedan", length = 4.6, width = 1.9 }
[objects.behaviour.follow]
route = ["left"]
s = 20
speed = 12
limits = { deceleration = 3.0, jerk = 1.5 }
stops = [{ s = 120 }]
"#,
    );
    let motion = &episode.actors[1].motion;
    // On a straight road heading +x the front is the centre plus half the length.
    let front = |t: f64| motion.pose_at(t).unwrap().position.x + 2.3;
    assert!((front(20.0) - 120.0).abs() < 0.01, "front at {}", front(20.0));
    assert!(front(19.0) <= 120.0 + 1e-9 && front(19.0) > 119.9);
    // The third finite difference is a weighted mean of the jerk (a B-spline kernel), so its
    // magnitude never exceeds the limit; 1 ms steps resolve every phase of the profile.
    let h = 0.001;
    let mut max_jerk: f64 = 0.0;
    for k in 0..20_000 {
        let t = k as f64 * h;
        let x = [0.0, 1.0, 2.0, 3.0].map(|i| motion.pose_at(t + i * h).unwrap().position.x);
        max_jerk = max_jerk.max(((x[3] - 3.0 * x[2] + 3.0 * x[1] - x[0]) / h.powi(3)).abs());
    }
    assert!(max_jerk <= 1.5 + 1e-3, "max jerk {max_jerk}");
    // It did brake with jerk at the limit (a time-optimal stop uses it).
    assert!(max_jerk > 1.4, "max jerk {max_jerk}");
}

#[test]
fn a_cut_in_reaches_the_target_lane_at_the_scripted_time() {
    let episode = episode(
        r#"
[[objects]]
id = "cutter"
vehicle = { type = "sedan", length = 4.6, width = 1.9 }
[objects.behaviour.cut-in]
route = ["left"]
s = 30
speed = 12
lane_changes = [{ to = "right", at = 2.0, duration = 3.0 }]
"#,
    );
    let motion = &episode.actors[1].motion;
    let at = |t: f64| motion.pose_at(t).unwrap();
    // Before the change it is on the left lane's centre, heading along it.
    assert_eq!((at(2.0).position.y, at(2.0).theta), (3.5, 0.0));
    // Lateral offset 0 with zero rate at t = 5 s: on the right lane's centre, heading +x.
    assert!(at(5.0).position.y.abs() < 1e-6 && at(5.0).theta.abs() < 1e-9, "{:?}", at(5.0));
    // Not before: at 4.5 s the rear axle is 0.125 m from the end, moving at 0.75 m/s
    // sideways (Ruckig's profile, printed once and checked by hand: the last 0.5 s is the
    // jerk-down phase). The centre is 1.288 m ahead of the axle (2.3 - 0.22 * 4.6) along the
    // heading atan(-0.75 / 12): y = 0.125 - 1.288 sin(atan(0.75 / 12)) = 0.0446 m.
    assert!((at(4.5).position.y - 0.0446).abs() < 1e-3, "{:?}", at(4.5));
    // Mid-change the heading points right (towards the target) and the car is between lanes.
    assert!(at(3.5).theta < -0.01 && (0.5..3.0).contains(&at(3.5).position.y));
}

#[test]
fn a_timed_trajectory_is_followed_to_a_millimetre_at_its_samples() {
    let episode = episode(
        r#"
[[objects]]
id = "recorded"
vehicle = { type = "suv", length = 4.8, width = 1.9 }
behaviour.trajectory.samples = [
  [0.0, 40.0, 3.5, 0.0],
  [1.0, 52.0, 3.4, -0.05],
  [2.5, 70.0, 2.0, -0.2],
  [4.0, 88.0, 0.3, 0.0],
]
"#,
    );
    let record = episode.run();
    for (t, x, y, heading) in [
        (0.0, 40.0, 3.5, 0.0),
        (1.0, 52.0, 3.4, -0.05),
        (2.5, 70.0, 2.0, -0.2),
        (4.0, 88.0, 0.3, 0.0),
    ] {
        let step = (t / 0.05_f64).round() as usize;
        let p = pose(&record, step, 1);
        assert!(
            (p.position - Vec2::new(x, y)).length() < 1e-3 && (p.theta - heading).abs() < 1e-9,
            "{t}: {p:?}"
        );
    }
    // Halfway between the first two samples: the midpoint.
    let mid = pose(&record, 10, 1);
    assert!((mid.position - Vec2::new(46.0, 3.45)).length() < 1e-9, "{mid:?}");
    // After its last sample it has left the world.
    assert!(record.poses[81][1].is_none());
}

#[test]
fn a_scripted_crash_produces_a_rapier_collision_event_at_the_right_step() {
    // The ego (centre s = 10, 10 m/s) drives into a car parked at s = 50 on its lane. The
    // flat front of one meets the flat rear of the other when 10 + 10 t + 2.3 = 50 - 2.3, at
    // t = 3.54 s: first overlap at step 71 (t = 3.55 s), touching only before.
    let episode = episode(
        r#"
[[objects]]
id = "parked"
vehicle = { type = "sedan", length = 4.6, width = 1.9 }
behaviour.parked = { lane = "right", s = 50 }
"#,
    );
    let record = episode.run();
    let (step, contact) = record.contacts[0];
    assert_eq!((contact.a, contact.b), (0, 1));
    assert_eq!(step, 71);
    // Independently: the first step at which the outlines overlap by our exact clipping.
    let world = |user: usize, step: usize| {
        let pose = pose(&record, step, user);
        let outline = &episode.actors[user].outline.polygon;
        let moved: Vec<Vec2> = outline.vertices().iter().map(|v| pose.to_world(*v)).collect();
        egolab_geom::Polygon::new(&moved).unwrap()
    };
    let first = (0..record.poses.len()).find(|&k| {
        let (a, b) = (world(0, k), world(1, k));
        intersection_area(Region::Polygon(&a), Region::Polygon(&b)) > 0.0
    });
    assert_eq!(first, Some(71));
    // One event only: the pair stays in contact.
    assert_eq!(record.contacts.len(), 1);
}
