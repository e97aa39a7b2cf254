//! A run: every episode of a scenario simulated (in parallel, results in episode order),
//! turned into frames and scored.

use crate::error::RunError;
use crate::frames::{episode_frames, frame_steps};
use crate::plan::{plan, with_detector};
use egolab_frames::NamedPair;
use egolab_metrics::{Config, Evaluation, Frame, Report};
use egolab_perception::Counts;
use egolab_record::Recording;
use egolab_scenario::{Detector, Preset, ScenarioFile};
use egolab_sim::closed_loop::Outcomes;
use rayon::prelude::*;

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
    pub pairs: Vec<NamedPair>,
    /// The metric configuration used.
    pub config: Config,
    /// The MCAP bytes of the episode `RunOptions::record` named.
    pub recording: Option<Vec<u8>>,
    /// What perception counted over all episodes (CVC fallbacks).
    pub perception: Counts,
    /// In closed loop, each episode's outcomes, in episode order (empty in open loop).
    pub outcomes: Vec<Outcomes>,
    /// Each episode's road users' ids, ego first (what an outcome's user index names; a
    /// generated scene's are its own), in episode order.
    pub actor_ids: Vec<Vec<String>>,
    /// Where the detector preset was read ([`egolab_scenario::Preset::origin`]: its file, or `built-in preset
    /// NAME`); `None` when perception is the ground truth.
    pub preset: Option<String>,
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
        .map(|episode_idx| one_episode(file, &name, seed, episode_idx, options, preset.as_ref()))
        .collect::<Result<_, _>>()?;
    let config = Config::default();
    let mut evaluation =
        Evaluation::new(config.clone()).expect("the default configuration is valid");
    let (mut frames, mut collisions, mut pairs) = (Vec::new(), Vec::new(), Vec::new());
    let mut recording = None;
    let mut perception = Counts::default();
    let mut all_outcomes = Vec::new();
    let mut actor_ids = Vec::with_capacity(simulated.len());
    for run in simulated {
        actor_ids.push(run.actor_ids);
        perception += run.counts;
        all_outcomes.extend(run.outcome);
        recording = recording.or(run.recording);
        for frame in &run.frames {
            for result in evaluation.add_frame(frame) {
                pairs.push(NamedPair {
                    frame: frame.id().to_owned(),
                    gt: frame.ground_truth()[result.gt_idx].id.clone(),
                    result,
                });
            }
        }
        frames.extend(run.frames);
        collisions.extend(run.collisions);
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
        preset: preset.as_ref().or(file.preset()).map(|p| p.origin().to_owned()),
    })
}

/// What one episode of a run produced.
struct EpisodeRun {
    frames: Vec<Frame>,
    collisions: Vec<Collision>,
    recording: Option<Vec<u8>>,
    counts: Counts,
    outcome: Option<Outcomes>,
    actor_ids: Vec<String>,
}

/// Episode `episode_idx` of `file` (named `name`) planned, stepped (in closed loop, driven on
/// what it perceives), turned into frames, and recorded if `options.record` names it;
/// perceived by `options.detector` (whose preset is `preset`) instead of the file's model
/// when there is one.
fn one_episode(
    file: &ScenarioFile,
    name: &str,
    seed: u64,
    episode_idx: u64,
    options: RunOptions<'_>,
    preset: Option<&Preset>,
) -> Result<EpisodeRun, RunError> {
    let (scenario, episode) = plan(file, seed, episode_idx)?;
    let scenario = match options.detector.zip(preset) {
        Some((detector, preset)) => with_detector(&scenario, detector, preset, seed, episode_idx)?,
        None => scenario,
    };
    let (record, outcome, intents) = match crate::closed_loop::run_closed_loop(&scenario, &episode)
    {
        Some(run) => {
            let found = crate::closed_loop::episode_outcomes(&episode, &run);
            (run.record, Some(found), run.intents)
        }
        None => (episode.run(), None, Vec::new()),
    };
    let (frames, counts) = episode_frames(&scenario, name, episode_idx, &episode, &record);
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
            between: (episode.actors[contact.a].id.clone(), episode.actors[contact.b].id.clone()),
        })
        .collect();
    let actor_ids = episode.actors.iter().map(|a| a.id.clone()).collect();
    Ok(EpisodeRun { frames, collisions, recording, counts, outcome, actor_ids })
}
