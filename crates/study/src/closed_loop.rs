//! Closed-loop episodes: the scenario's perception model shown to the ego's planner, frame by
//! frame, as the world steps.
//!
//! # Choices
//! - With the ground-truth perception model the planner sees every road user's true outline
//!   (perfect perception, the reference), not the annotated boxes the frames carry: a box is
//!   already a perception error where the outline is not one.
//! - With a detector, it sees each detection's shape (a CVC or StarPoly where the detector
//!   reports one, else the box), from the same frame and the same noise stream as the frames
//!   scored afterwards, so closed-loop metrics and outcomes describe the same detections.

use crate::error::RunError;
use crate::frames::{Labeller, Labels, perceive_frame};
use egolab_metrics::DetectionShape;
use egolab_perception::{Counts, Tracks};
use egolab_scenario::{Draw, Mode, PerceptionModel, Scenario, ScenarioFile, TrackerKind};
use egolab_sim::closed_loop::{Outcomes, Perceive, Perceived, TrueOutlines, outcomes};
use egolab_sim::{ClosedLoopRun, Episode, Record};
use rayon::prelude::*;

/// The scenario's detector, run on the record so far at each perception frame.
struct ModelPerception<'a> {
    scenario: &'a Scenario,
    episode: &'a Episode,
    labeller: Labeller,
    frame_steps: u64,
    tracks: Tracks,
    counts: Counts,
}

impl Perceive for ModelPerception<'_> {
    fn perceive(&mut self, step: u64, record: &Record) -> Vec<Perceived> {
        let frame_idx = (step / self.frame_steps) as usize;
        let outline = |user: usize| self.episode.actors[user].outline.polygon.vertices();
        let seen = perceive_frame(
            self.scenario,
            self.episode,
            record,
            &self.labeller,
            (step as usize, frame_idx),
            Labels { future: &|_| Vec::new(), boundary: &outline },
            (&mut self.tracks, &mut self.counts),
        );
        seen.detections
            .iter()
            .map(|d| Perceived {
                user: d.object.map(|idx| seen.users[idx]),
                shape: match &d.shape {
                    DetectionShape::Box(b) => b.corners().to_vec(),
                    DetectionShape::Boundary(b) | DetectionShape::Both(_, b) => b.points().to_vec(),
                },
            })
            .collect()
    }
}

/// Step `episode` of `scenario` in closed loop (`None` when it is open loop).
pub fn run_closed_loop(scenario: &Scenario, episode: &Episode) -> Option<ClosedLoopRun> {
    let config = episode.closed_loop.as_ref()?;
    match scenario.perception.model {
        PerceptionModel::GroundTruth => {
            let outlines = episode.actors.iter().map(|a| a.outline.polygon.vertices()).collect();
            episode.run_closed_loop(&mut TrueOutlines { outlines })
        }
        PerceptionModel::Detector(_) => episode.run_closed_loop(&mut ModelPerception {
            scenario,
            episode,
            labeller: Labeller::new(&scenario.ground_truth, episode.noise_stream),
            frame_steps: config.perception_every,
            tracks: Tracks::default(),
            counts: Counts::default(),
        }),
    }
}

/// The reference of a closed-loop study: every episode of `file` (its seed; `episodes`, or
/// its own count) in closed loop with perfect perception, whatever the file's mode and model,
/// through the file's tracker or, given `tracker`, that kind. Outcomes in episode order.
pub fn perfect_perception_outcomes(
    file: &ScenarioFile,
    episodes: Option<u64>,
    tracker: Option<TrackerKind>,
) -> Result<Vec<Outcomes>, RunError> {
    let seed = file.seed();
    (0..episodes.unwrap_or(file.episodes()))
        .into_par_iter()
        .map(|episode_idx| {
            let mut scenario = file.resolve(Draw::Episode { seed, episode: episode_idx })?;
            scenario.perception.model = PerceptionModel::GroundTruth;
            if let Some(kind) = tracker {
                scenario.ego.tracker.kind = kind;
            }
            closed_loop_outcomes(file, scenario, seed, episode_idx)
        })
        .collect()
}

/// `scenario` (episode `episode_idx` of `file`, its perception model as it is) planned and
/// run in closed loop, whatever its mode: its outcomes.
pub(crate) fn closed_loop_outcomes(
    file: &ScenarioFile,
    mut scenario: Scenario,
    seed: u64,
    episode_idx: u64,
) -> Result<Outcomes, RunError> {
    scenario.mode = Mode::ClosedLoop;
    let episode = crate::plan::episode_of(file, &scenario, seed, episode_idx)?;
    let run = run_closed_loop(&scenario, &episode).expect("the mode is closed loop");
    Ok(episode_outcomes(&episode, &run))
}

/// The outcomes of a closed-loop `run` of `episode`.
pub fn episode_outcomes(episode: &Episode, run: &ClosedLoopRun) -> Outcomes {
    let config = episode.closed_loop.as_ref().expect("a closed-loop run's episode is closed loop");
    outcomes(&episode.actors, &episode.road, config, run)
}
