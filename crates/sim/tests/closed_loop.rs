//! Closed-loop outcomes the simulator counts on its own: whether the ego reached its goal,
//! and the scores of a drive nothing disturbs, checked against positions worked out by hand.

use egolab_scenario::{Draw, ScenarioFile, Source};
use egolab_sim::Episode;
use egolab_sim::closed_loop::{Outcomes, TrueOutlines, outcomes};

/// A straight road along +x; the ego's centre starts at x = 10 and, alone on the road at its
/// top speed, drives at 10 m/s: x = 10 + 10 t.
const ROAD: &str = r#"
mode = "closed-loop"
timing = { duration = 10, eval_horizon = 10 }
[road]
lanes = [
  { id = "right", start = { x = 0, y = 0 }, segments = [{ line = 1000 }] },
  { id = "left", start = { x = 0, y = 3.5 }, segments = [{ line = 1000 }] },
]
[ego]
vehicle = { type = "sedan", length = 4.6, width = 1.9 }
drive = { route = ["right"], s = 10, speed = 10 }
"#;

fn drive(goal: &str) -> Outcomes {
    let text = format!("{ROAD}{goal}\n");
    let file = ScenarioFile::from_source(Source::new("test.toml", text)).unwrap();
    let scenario = file.resolve(Draw::Episode { seed: 0, episode: 0 }).unwrap();
    let episode = Episode::new(&scenario, 0, 0).unwrap();
    let outlines = episode.actors.iter().map(|a| a.outline.polygon.vertices()).collect();
    let run = episode.run_closed_loop(&mut TrueOutlines { outlines }).unwrap();
    outcomes(&episode.actors, &episode.road, episode.closed_loop.as_ref().unwrap(), &run)
}

#[test]
fn the_goal_is_reached_when_one_state_holds_in_full_at_some_step() {
    // The rectangle x 60..70 holds the ego's centre from t = 5 s to 6 s.
    let rectangle = "rectangles = [{ x = 65, y = 0, length = 10, width = 3 }]";
    let cases = [
        (format!("goal = {{ states = [{{ {rectangle}, time = [4, 6] }}] }}"), true),
        // Before 4 s its centre is short of x = 50.
        (format!("goal = {{ states = [{{ {rectangle}, time = [0, 4] }}] }}"), false),
        // Any one state: the second holds.
        (
            format!("goal = {{ states = [{{ {rectangle}, time = [0, 4] }}, {{ {rectangle} }}] }}"),
            true,
        ),
        ("goal = { states = [{ lanes = [\"left\"] }] }".to_owned(), false),
        ("goal = { states = [{ lanes = [\"right\"], speed = [9.5, 10.5] }] }".to_owned(), true),
        ("goal = { states = [{ lanes = [\"right\"], speed = [11, 12] }] }".to_owned(), false),
        // Heading along +x (0), in an interval given past a full turn.
        ("goal = { states = [{ heading = [6.0, 6.5] }] }".to_owned(), true),
        ("goal = { states = [{ heading = [1.0, 2.0] }] }".to_owned(), false),
    ];
    for (goal, reached) in cases {
        assert_eq!(drive(&goal).goal_reached, Some(reached), "{goal}");
    }
    assert_eq!(drive("").goal_reached, None);
}

#[test]
fn an_undisturbed_drive_at_the_scripted_speed_scores_one() {
    // Nothing on the road: it drives as the scripted ego does, within every bound.
    let o = drive("");
    let s = o.scores;
    assert!(o.collisions.is_empty());
    for (name, value) in [
        ("no_at_fault_collisions", s.no_at_fault_collisions),
        ("drivable_area", s.drivable_area),
        ("driving_direction", s.driving_direction),
        ("making_progress", s.making_progress),
        ("ttc_within_bound", s.ttc_within_bound),
        ("speed_limit", s.speed_limit),
        ("comfortable", s.comfortable),
    ] {
        assert_eq!(value, 1.0, "{name}: {s:?}");
    }
    assert!((s.progress_ratio - 1.0).abs() < 1e-9 && (s.score - 1.0).abs() < 1e-9, "{s:?}");
    // 20 s at 10 m/s.
    assert!((o.progress - 200.0).abs() < 1e-6, "{}", o.progress);
}

#[test]
fn running_into_a_parked_car_seen_too_late_is_the_egos_fault_and_zeroes_its_score() {
    // A car parked in the ego's lane at x = 100; the planner looks 3 m ahead only: at 10 m/s
    // even emergency braking (8 m/s^2) needs 6 m and more, so the ego hits it standing: nuPlan's
    // stopped-track collision, the ego's fault, and the score's multiplier is 0.
    let o = drive(
        r#"planner = { lookahead = 3 }
[[objects]]
id = "parked"
vehicle = { type = "sedan", length = 4.6, width = 1.9 }
behaviour.parked = { lane = "right", s = 100 }"#,
    );
    let hit = o.collisions.first().expect("it hits the parked car");
    assert_eq!(hit.kind, egolab_sim::closed_loop::CollisionKind::StoppedTrack, "{hit:?}");
    assert!(hit.kind.at_fault());
    assert_eq!((o.scores.no_at_fault_collisions, o.scores.score), (0.0, 0.0), "{:?}", o.scores);
}
