//! Closed loop: perfect perception drives the shipped scenarios marked `closed_loop_safe`
//! without collisions or phantom braking; on the paper's Fig. 1 geometry a protruding box
//! makes the ego brake for nothing and stand; closed loop is deterministic for any thread
//! count.

use egolab_scenario::{Mode, ScenarioFile, TrackerKind};
use egolab_study::closed_loop::perfect_perception_outcomes;
use egolab_study::{RunOptions, RunOutput, run};
use std::path::{Path, PathBuf};

fn scenarios() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

fn shipped() -> Vec<ScenarioFile> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(scenarios())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    paths.iter().map(|p| ScenarioFile::load(p).unwrap()).collect()
}

#[test]
fn perfect_perception_drives_every_safe_scenario_without_collision_or_phantom_braking() {
    let safe: Vec<ScenarioFile> = shipped().into_iter().filter(|f| f.closed_loop_safe()).collect();
    assert!(safe.len() >= 5, "the library marks at least five scenarios safe");
    // Episodes with hard braking, through the tracker and without one (issue 20: through the
    // tracker at most 5 points more).
    let (mut episodes, mut tracked, mut untracked) = (0, 0, 0);
    for file in &safe {
        let outcomes = perfect_perception_outcomes(file, None, None).unwrap();
        assert_eq!(outcomes.len() as u64, file.episodes());
        for (episode, o) in outcomes.iter().enumerate() {
            let name = file.name();
            assert!(o.collisions.is_empty(), "{name} episode {episode}: {:?}", o.collisions);
            assert_eq!(o.phantom_braking(), 0, "{name} episode {episode}: {:?}", o.hard_braking);
            assert!(o.progress > 0.0, "{name} episode {episode} went nowhere");
            // Perfect perception's tracks are the users': no identity switch; false tracks
            // only while a track coasts on after its user left the world (an object whose
            // route ends is taken out of it), at most `coast` (5 frames) each.
            let q = o.tracking.expect("the default tracker runs");
            assert_eq!(q.id_switches, 0, "{name} episode {episode}: {q:?}");
            assert!(q.false_track_rate().unwrap_or(0.0) < 0.02, "{name} episode {episode}: {q:?}");
        }
        let none = perfect_perception_outcomes(file, None, Some(TrackerKind::None)).unwrap();
        assert!(none.iter().all(|o| o.tracking.is_none()));
        episodes += outcomes.len();
        tracked += outcomes.iter().filter(|o| !o.hard_braking.is_empty()).count();
        untracked += none.iter().filter(|o| !o.hard_braking.is_empty()).count();
    }
    let rise = (tracked as f64 - untracked as f64) / episodes as f64;
    assert!(rise <= 0.05, "{tracked} against {untracked} of {episodes} episodes brake hard");
}

fn fig1() -> ScenarioFile {
    let file = ScenarioFile::load(&scenarios().join("closed-loop-fig1.toml")).unwrap();
    assert_eq!(file.mode(), Mode::ClosedLoop);
    file
}

#[test]
fn a_protruding_box_brakes_for_nothing_and_stands_short_of_the_parked_car() {
    let out = run(&fig1(), RunOptions::default()).unwrap();
    let o = &out.outcomes[0];
    // The annotated box reaches into the ego's path further than the lane leaves room to
    // nudge, the true outline does not: every hard braking is for nothing, and the ego stops
    // before its centre passes the parked car's front end (70 m ahead of the ego's start,
    // s = 110 against 40, plus half the car's 4.6 m).
    assert!(!o.hard_braking.is_empty(), "{o:?}");
    assert_eq!(o.phantom_braking(), o.hard_braking.len(), "{o:?}");
    assert!(o.hard_braking[0].peak > 4.0, "{o:?}");
    assert!(o.progress < 72.3, "{o:?}");
    // The follower reacts 1.5 s late and stops behind the standing ego; nobody is hit.
    assert!(o.collisions.is_empty(), "{:?}", o.collisions);
    // It made 72 m or less of the scripted ego's 240 m (ratio about 0.3, still progress)
    // and braked beyond the comfort bound (-4.05 m/s^2), so its score is
    // (5 x ratio + 5 x ttc + 4 x 1 + 2 x 0) / 16.
    let scores = o.scores;
    assert_eq!((scores.no_at_fault_collisions, scores.comfortable), (1.0, 0.0), "{scores:?}");
    assert!((scores.progress_ratio - o.progress / 240.0).abs() < 1e-9, "{scores:?}");
    let weighted = (5.0 * scores.progress_ratio + 5.0 * scores.ttc_within_bound + 4.0) / 16.0;
    assert!((scores.score - weighted).abs() < 1e-12, "{scores:?}");
    assert!(o.collisions.iter().all(|c| out.actor_ids[0][c.other] != "angled"), "{o:?}");
    // Perfect perception: the true outline clears the ego's path, so it never brakes and
    // nobody is hit; it keeps 12 m/s for the whole run (duration 10 s plus the default
    // evaluation horizon of 10 s: 240 m).
    let perfect = &perfect_perception_outcomes(&fig1(), None, None).unwrap()[0];
    assert!(perfect.hard_braking.is_empty() && perfect.collisions.is_empty(), "{perfect:?}");
    assert!((perfect.progress - 240.0).abs() < 1e-6, "{perfect:?}");
    assert!(perfect.min_distance.is_some_and(|d| d > 0.0), "{perfect:?}");
    // It drives as the scripted ego does, within every bound: the full score.
    assert!((perfect.scores.score - 1.0).abs() < 1e-9, "{:?}", perfect.scores);
}

fn run_on(threads: usize) -> RunOutput {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let options = RunOptions { episodes: Some(3), ..RunOptions::default() };
    pool.install(|| run(&fig1(), options)).unwrap()
}

#[test]
fn closed_loop_is_deterministic_for_any_thread_count() {
    let (one, two) = (run_on(1), run_on(2));
    assert_eq!(one.outcomes, two.outcomes);
    assert_eq!(one.frames, two.frames);
    assert_eq!(one.outcomes.len(), 3);
}

mod study {
    use super::fig1;
    use egolab_scenario::ShapeKind;
    use egolab_study::closed_loop::perfect_perception_outcomes;
    use egolab_study::correlation::{Configuration, StudyOptions, Tables, render, study};
    use egolab_study::{RunError, RunOptions, run};

    fn configurations() -> Vec<Configuration> {
        [("gt-box", ShapeKind::Box), ("pvrcnn-like", ShapeKind::StarpolyOracle)]
            .map(|(preset, shape)| Configuration { preset: preset.into(), shape })
            .to_vec()
    }

    fn options(configurations: &[Configuration], closed_loop: bool) -> StudyOptions<'_> {
        StudyOptions {
            episodes: Some(2),
            seed: None,
            configurations,
            records: false,
            progress: None,
            closed_loop,
        }
    }

    #[test]
    fn the_closed_loop_study_drives_each_configuration_as_a_closed_loop_run_does() {
        let file = fig1();
        let configurations = configurations();
        let done = study(&[(&file).into()], options(&configurations, true)).unwrap();
        let closed = done.closed_loop.as_ref().unwrap();
        // The file's own model is gt-box boxes: the study's first configuration, run in
        // closed loop, is `egolab run` of the file; the reference is perfect perception.
        let own = run(&file, RunOptions { episodes: Some(2), ..RunOptions::default() }).unwrap();
        assert_eq!(closed.per_configuration[0], own.outcomes);
        assert_eq!(closed.reference, perfect_perception_outcomes(&file, Some(2), None).unwrap());
        assert_eq!(closed.per_configuration[1].len(), 2);
        // Its tables: a row per configuration and the two references (through the tracker
        // and without one); 4 metrics x 9 outcomes; 9 outcomes x 2 correlations.
        let tables = Tables::of(&done);
        let rows =
            |name: &str| tables.tables.all().iter().find(|t| t.name == name).unwrap().rows.len();
        assert_eq!(rows("closed_loop"), 4);
        assert_eq!(rows("closed_loop_ranks"), 36);
        assert_eq!(rows("closed_loop_sde_vs_iou"), 18);
        let report = render(&done, &tables).unwrap();
        let md = report.iter().find(|f| f.name == "report.md").unwrap();
        assert!(String::from_utf8_lossy(&md.bytes).contains("## Closed loop"));
    }

    #[test]
    fn an_open_loop_study_refuses_a_closed_loop_file() {
        let configurations = configurations();
        let refused = study(&[(&fig1()).into()], options(&configurations, false));
        assert!(matches!(refused, Err(RunError::ClosedLoopStudy { .. })), "{refused:?}");
    }

    #[test]
    fn the_closed_loop_report_is_the_same_on_one_thread_and_two() {
        let configurations = configurations();
        let bytes = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                let done = study(&[(&fig1()).into()], options(&configurations, true)).unwrap();
                let files = render(&done, &Tables::of(&done)).unwrap();
                files.into_iter().find(|f| f.name == "results.json").unwrap().bytes
            })
        };
        assert_eq!(bytes(1), bytes(2));
    }
}

/// A van parked with its side 0.75 m into the ego's 3.5 m lane: the ego passes by nudging left.
/// Perceived as a StarPoly 0.25 m inside its outline all round (an under-segmenting network:
/// preset `shrunk`), the van seems to leave more room than it does.
const SIDE_CLIP: &str = r#"# A van parked into the street, perceived too small.
name = "side-clip"
seed = 3
mode = "closed-loop"
timing = { duration = 10.0 }
[road]
lanes = [
  { id = "street", start = { x = 0, y = 0 }, width = 3.5, segments = [{ line = 400 }] },
  { id = "parking", start = { x = 0, y = -2.95 }, width = 2.4, segments = [{ line = 400 }] },
]
[ego]
vehicle = { type = "sedan", length = 4.7, width = 1.9 }
drive = { route = ["street"], s = 20.0, speed = 8.0 }
planner = { path_margin = 0.1 }
[perception]
model.detector = { preset = "shrunk", shape = "starpoly-oracle" }
[[objects]]
id = "van"
vehicle = { type = "van", length = 5.2, width = 2.0 }
behaviour.parked = { lane = "parking", s = 70.0, offset = 1.0 }
"#;

#[test]
fn an_under_sized_contour_clips_a_parked_car_that_perfect_perception_passes() {
    let dir =
        Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("side-clip-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("detectors")).unwrap();
    std::fs::write(
        dir.join("detectors/shrunk.toml"),
        "description = \"A StarPoly 0.25 m inside the outline\"\n[starpoly]\nbias = -0.25\n",
    )
    .unwrap();
    std::fs::write(dir.join("side-clip.toml"), SIDE_CLIP).unwrap();
    let file = ScenarioFile::load(&dir.join("side-clip.toml")).unwrap();
    let out = run(&file, RunOptions::default()).unwrap();
    let shrunk = &out.outcomes[0];
    let van = out.actor_ids[0].iter().position(|id| id == "van").unwrap();
    // It nudges too little and scrapes the van's side as it passes.
    assert!(shrunk.collisions.iter().any(|c| c.other == van), "{shrunk:?}");
    // With the true outline it nudges far enough: 0.1 m margin plus the 5 cm beyond the band
    // (0.15 m), never braking.
    let perfect = &perfect_perception_outcomes(&file, None, None).unwrap()[0];
    assert!(perfect.collisions.is_empty() && perfect.hard_braking.is_empty(), "{perfect:?}");
    assert!(perfect.min_distance.is_some_and(|d| (d - 0.15).abs() < 0.01), "{perfect:?}");
}
