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
    // lanes wherever it may (at the default rate it would in under 1% of the scenes), and
    // turns right at every green junction.
    let text =
        "seed = 5\nepisodes = 60\n[generate]\nego_lane_changes_per_km = 10.0\nright_turn = 1.0\n";
    let file = ScenarioFile::from_source(Source::new("gen.toml", text)).unwrap();
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get()) as u64;
    std::thread::scope(|scope| {
        for first in 0..threads {
            let file = &file;
            scope.spawn(move || {
                for episode in (first..60).step_by(threads as usize) {
                    let scenario = file.resolve(Draw::Episode { seed: 5, episode }).unwrap();
                    let record = Episode::new(&scenario, 5, episode).unwrap().run();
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
