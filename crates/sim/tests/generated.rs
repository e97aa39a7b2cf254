//! Generated scenes (`[generate]`, issue 19) plan and run: 1,000 of them, none starting with
//! two bodies overlapping.

use egolab_scenario::{Draw, ScenarioFile, Source};
use egolab_sim::Episode;

#[test]
fn a_thousand_generated_scenes_plan_and_run_without_an_initial_overlap() {
    // The defaults' scenes over a short run (1 s of frames, 1 s ahead: 2 s of world) so that
    // 1,000 fit a debug test; the scene does not depend on the timing.
    let text =
        "seed = 11\nepisodes = 1000\n[timing]\nduration = 1.0\neval_horizon = 1.0\n[generate]\n";
    let file = ScenarioFile::from_source(Source::new("gen.toml", text)).unwrap();
    // Split over the machine's threads: each episode is planned and run on its own.
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get()) as u64;
    let bodies: usize = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads)
            .map(|first| {
                let file = &file;
                scope.spawn(move || {
                    let mut bodies = 0;
                    for episode in (first..1000).step_by(threads as usize) {
                        let scenario = file.resolve(Draw::Episode { seed: 11, episode }).unwrap();
                        bodies += scenario.objects.len() + 1;
                        let planned = Episode::new(&scenario, 11, episode)
                            .unwrap_or_else(|p| panic!("episode {episode}: {p:?}"));
                        let record = planned.run();
                        // A contact in the first two steps (0.1 s, too short for any body to
                        // close a gap of 2 m) is an overlap the scene started with.
                        let early: Vec<_> =
                            record.contacts.iter().filter(|(step, _)| *step <= 1).collect();
                        assert!(
                            early.is_empty(),
                            "episode {episode} starts overlapping: {early:?}"
                        );
                    }
                    bodies
                })
            })
            .collect();
        workers.into_iter().map(|w| w.join().unwrap()).sum()
    });
    assert!(bodies > 20_000, "the scenes are full: {bodies} bodies");
}

/// Runs `episodes` whole episodes of `text` (a scenario file) at `seed` in open loop on the
/// machine's threads, and asserts that no body touches another in any of them.
fn no_contact_in_whole_episodes(text: &str, seed: u64, episodes: u64) {
    let file = ScenarioFile::from_source(Source::new("gen.toml", text)).unwrap();
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get()) as u64;
    std::thread::scope(|scope| {
        for first in 0..threads {
            let file = &file;
            scope.spawn(move || {
                for episode in (first..episodes).step_by(threads as usize) {
                    let scenario = file.resolve(Draw::Episode { seed, episode }).unwrap();
                    let record = Episode::new(&scenario, seed, episode).unwrap().run();
                    assert!(
                        record.contacts.is_empty(),
                        "episode {episode}: bodies touch: {:?}",
                        record.contacts
                    );
                }
            });
        }
    });
}

#[test]
fn no_two_bodies_of_a_generated_scene_touch_in_a_whole_episode() {
    // 60 scenes over a whole episode (10 s of frames and 10 s ahead), in open loop: the
    // traffic around the ego shares speed plans, slowdowns pass down its lane a capped
    // reaction time apart, a queue's vehicles stand 2 m apart, pedestrians at a red light are
    // off the road before the queues start and wait at the corner otherwise, and crossing
    // traffic is across before the light changes, so no body touches another, the ego's or
    // anyone's. (Before the crosswalk and corner rules, 300 episodes of the default study had
    // 36 contacts between road users: vehicles and crosswalk pedestrians, sidewalk
    // pedestrians and crossing traffic, a cut-in and a double-parked van.) The ego changes
    // lanes wherever it may (at the default rate it would in under 1% of the scenes).
    no_contact_in_whole_episodes(
        "seed = 5\nepisodes = 60\n[generate]\nego_lane_changes_per_km = 10.0\n",
        5,
        60,
    );
}

#[test]
fn an_ego_turning_at_a_junction_touches_nothing() {
    // 80 junctions at the green light, the ego turning right in half of them and left in the
    // other half: its followers slow behind it, no cyclist is in the stretch of bike lane a
    // right turn crosses while it does, the oncoming traffic has a gap where a left turn
    // crosses it, no pedestrian waits within 3 m of its path and no car stands at the
    // crossing road's line where a left turn's arc swings over, so nothing touches. (Before
    // that last rule, one of these 80 had a left-turning ego touch a car standing there.)
    no_contact_in_whole_episodes(
        "seed = 8\nepisodes = 80\n[generate]\nlayouts = { straight = 0, curve = 0, junction = 1, t_junction = 0 }\nred = 0.0\nright_turn = 0.5\nleft_turn = 0.5\n",
        8,
        80,
    );
}

#[test]
fn a_t_junctions_side_road_turning_onto_the_egos_road_touches_nothing() {
    // 60 T junctions at the red light for the ego's road: the side road's traffic turns right
    // onto lane f0 ahead of the queues, every f0 vehicle past the line ahead of it, no
    // cyclist where and when it crosses the bike lane, no pedestrian walking off the corner
    // within 3 m of where it joins; the crosswalk's pedestrians cross on the other side.
    no_contact_in_whole_episodes(
        "seed = 12\nepisodes = 60\n[generate]\nlayouts = { straight = 0, curve = 0, junction = 0, t_junction = 1 }\nred = 1.0\n",
        12,
        60,
    );
}
