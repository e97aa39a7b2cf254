//! A run: every episode of a scenario simulated (in parallel, results in episode order),
//! turned into frames and scored.

use crate::frames::{episode_frames, frame_steps};
use egolab_metrics::{Config, Evaluation, Frame, PairResult, Report};
use egolab_perception::Counts;
use egolab_record::{RecordError, Recording};
use egolab_scenario::{
    Detector, Draw, FieldProblem, PerceptionModel, Preset, Scenario, ScenarioError, ScenarioFile,
};
use egolab_sim::Episode;
use egolab_sim::closed_loop::Outcomes;
use rayon::prelude::*;

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// The scenario is invalid (located in the file).
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The recording could not be written.
    #[error("recording the episode")]
    Record(#[source] RecordError),
    /// A study was asked of a closed-loop scenario: a study perceives each simulated episode
    /// with every configuration, which only open loop allows.
    #[error(
        "{scenario}: the study runs scenarios open loop (one simulation perceived by every \
         configuration); this one is `mode = \"closed-loop\"`: run it with `egolab run`"
    )]
    ClosedLoopStudy {
        /// The scenario file.
        scenario: String,
    },
    /// `--record-episode` names an episode the run does not have.
    #[error("cannot record episode {wanted}: the run has {episodes} (numbered from 0)")]
    NoSuchEpisode {
        /// The episode asked for.
        wanted: u64,
        /// How many there are.
        episodes: u64,
    },
}

/// Overrides of the file's own episode count and seed.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions<'a> {
    /// Episodes to run (default: the file's).
    pub episodes: Option<u64>,
    /// The seed (default: the file's).
    pub seed: Option<u64>,
    /// Record this episode as MCAP ([`RunOutput::recording`]).
    pub record: Option<u64>,
    /// A detector to use instead of the file's perception model (the calibration's).
    pub detector: Option<&'a Detector>,
}

/// A collision rapier reported.
#[derive(Clone, Debug, PartialEq)]
pub struct Collision {
    /// The episode.
    pub episode: u64,
    /// When the outlines began to overlap, seconds.
    pub t_s: f64,
    /// The two road users (`ego` or object ids), in file order.
    pub between: (String, String),
}

/// Everything a run produced.
#[derive(Debug)]
pub struct RunOutput {
    /// The scenario's name.
    pub name: String,
    /// The seed used.
    pub seed: u64,
    /// How many episodes ran.
    pub episodes: u64,
    /// Every episode's frames, in episode order.
    pub frames: Vec<Frame>,
    /// Every collision, in episode and time order.
    pub collisions: Vec<Collision>,
    /// The metrics of all frames (default configuration).
    pub report: Report,
    /// The per-pair results with their frame and ground-truth ids.
    pub pairs: Vec<(String, String, PairResult)>,
    /// The metric configuration used.
    pub config: Config,
    /// The MCAP bytes of the episode `RunOptions::record` named.
    pub recording: Option<Vec<u8>>,
    /// What perception counted over all episodes (CVC fallbacks).
    pub perception: Counts,
    /// In closed loop, each episode's outcomes, in episode order (empty in open loop).
    pub outcomes: Vec<Outcomes>,
    /// The road users' ids, ego first (what an outcome's user index names).
    pub actor_ids: Vec<String>,
}

/// Check `file` as far as can be without stepping a world: every episode resolved and planned
/// (routes built, stops and lane changes solved), with the file's seed and episode count.
pub fn check(file: &ScenarioFile) -> Result<(), ScenarioError> {
    (0..file.episodes())
        .into_par_iter()
        .try_for_each(|episode_idx| plan(file, file.seed(), episode_idx).map(|_| ()))
}

/// Episode `episode_idx` of `file`, resolved and planned.
pub(crate) fn plan(
    file: &ScenarioFile,
    seed: u64,
    episode_idx: u64,
) -> Result<(Scenario, Episode), ScenarioError> {
    let scenario = file.resolve(Draw::Episode { seed, episode: episode_idx })?;
    let episode = episode_of(file, &scenario, seed, episode_idx)?;
    Ok((scenario, episode))
}

/// Episode `episode_idx` of `scenario` (resolved from `file`) planned, problems located in
/// `file`.
pub(crate) fn episode_of(
    file: &ScenarioFile,
    scenario: &Scenario,
    seed: u64,
    episode_idx: u64,
) -> Result<Episode, ScenarioError> {
    Episode::new(scenario, seed, episode_idx).map_err(|problems| {
        ScenarioError::Invalid(
            file.source().problems_at(
                problems
                    .into_iter()
                    .map(|p| FieldProblem {
                        message: format!("episode {episode_idx}: {}", p.message),
                        ..p
                    })
                    .collect(),
            ),
        )
    })
}

/// `scenario` (episode `episode_idx`) perceived by `detector` instead of its own model, the
/// preset's sweeps drawn for that episode. Perception is not part of the simulated world, so
/// one planned episode serves every detector.
pub(crate) fn with_detector(
    scenario: &Scenario,
    detector: &Detector,
    preset: &Preset,
    seed: u64,
    episode_idx: u64,
) -> Result<Scenario, ScenarioError> {
    let mut scenario = scenario.clone();
    scenario.detector_params = Some(preset.params(Draw::Episode { seed, episode: episode_idx })?);
    scenario.perception.model = PerceptionModel::Detector(detector.clone());
    Ok(scenario)
}

/// Run `file`. Problems only the simulator can see (a stop that cannot be made, a route that
/// runs out) are located in the file like the reader's own.
pub fn run(file: &ScenarioFile, options: RunOptions<'_>) -> Result<RunOutput, RunError> {
    let seed = options.seed.unwrap_or(file.seed());
    let episodes = options.episodes.unwrap_or(file.episodes());
    let name = file.name();
    if let Some(wanted) = options.record.filter(|e| *e >= episodes) {
        return Err(RunError::NoSuchEpisode { wanted, episodes });
    }
    // An overriding detector's preset is read once, here, not per episode.
    let preset = options.detector.map(|d| file.read_preset(&d.preset)).transpose()?;
    let simulated: Vec<_> = (0..episodes)
        .into_par_iter()
        .map(|episode_idx| -> Result<_, RunError> {
            let (scenario, episode) = plan(file, seed, episode_idx)?;
            let scenario = match options.detector.zip(preset.as_ref()) {
                Some((detector, preset)) => {
                    with_detector(&scenario, detector, preset, seed, episode_idx)?
                }
                None => scenario,
            };
            let (record, outcome, intents) =
                match crate::closed_loop::run_closed_loop(&scenario, &episode) {
                    Some(run) => {
                        let found = crate::closed_loop::episode_outcomes(&scenario, &episode, &run);
                        (run.record, Some(found), run.intents)
                    }
                    None => (episode.run(), None, Vec::new()),
                };
            let (frames, counts) = episode_frames(&scenario, &name, episode_idx, &episode, &record);
            let config = Config::default();
            let recording = (options.record == Some(episode_idx))
                .then(|| {
                    egolab_record::write_mcap(&Recording {
                        episode: &episode,
                        record: &record,
                        frames: &frames,
                        frame_steps: frame_steps(&scenario),
                        ego_scale: config.ego_scale,
                        intents: &intents,
                    })
                })
                .transpose()
                .map_err(RunError::Record)?;
            let collisions: Vec<Collision> = record
                .contacts
                .iter()
                .map(|(step, contact)| Collision {
                    episode: episode_idx,
                    t_s: *step as f64 * record.dt,
                    between: (
                        episode.actors[contact.a].id.clone(),
                        episode.actors[contact.b].id.clone(),
                    ),
                })
                .collect();
            Ok((frames, collisions, recording, counts, outcome))
        })
        .collect::<Result<_, _>>()?;
    let config = Config::default();
    let mut evaluation =
        Evaluation::new(config.clone()).expect("the default configuration is valid");
    let (mut frames, mut collisions, mut pairs) = (Vec::new(), Vec::new(), Vec::new());
    let mut recording = None;
    let mut perception = Counts::default();
    let mut all_outcomes = Vec::new();
    let actor_ids = match plan(file, seed, 0) {
        Ok((_, episode)) => episode.actors.iter().map(|a| a.id.clone()).collect(),
        Err(_) => Vec::new(),
    };
    for (episode_frames, episode_collisions, episode_recording, counts, outcome) in simulated {
        perception += counts;
        all_outcomes.extend(outcome);
        recording = recording.or(episode_recording);
        for frame in &episode_frames {
            for result in evaluation.add_frame(frame) {
                pairs.push((
                    frame.id().to_owned(),
                    frame.ground_truth()[result.gt_idx].id.clone(),
                    result,
                ));
            }
        }
        frames.extend(episode_frames);
        collisions.extend(episode_collisions);
    }
    Ok(RunOutput {
        name,
        seed,
        episodes,
        frames,
        collisions,
        report: evaluation.finish(),
        pairs,
        config,
        recording,
        perception,
        outcomes: all_outcomes,
        actor_ids,
    })
}
