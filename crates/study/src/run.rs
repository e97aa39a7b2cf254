//! A run: every episode of a scenario simulated (in parallel, results in episode order),
//! turned into frames and scored.

use crate::frames::episode_frames;
use egolab_metrics::{Config, Evaluation, Frame, PairResult, Report};
use egolab_scenario::{Draw, Problem, Scenario, ScenarioError, ScenarioFile};
use egolab_sim::Episode;
use rayon::prelude::*;

/// Overrides of the file's own episode count and seed.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions {
    /// Episodes to run (default: the file's).
    pub episodes: Option<u64>,
    /// The seed (default: the file's).
    pub seed: Option<u64>,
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
}

/// Check `file` as far as can be without stepping a world: every episode resolved and planned
/// (routes built, stops and lane changes solved), with the file's seed and episode count.
pub fn check(file: &ScenarioFile) -> Result<(), ScenarioError> {
    (0..file.episodes())
        .into_par_iter()
        .try_for_each(|episode_idx| plan(file, file.seed(), episode_idx).map(|_| ()))
}

/// Episode `episode_idx` of `file`, resolved and planned.
fn plan(
    file: &ScenarioFile,
    seed: u64,
    episode_idx: u64,
) -> Result<(Scenario, Episode), ScenarioError> {
    let scenario = file.resolve(Draw::Episode { seed, episode: episode_idx })?;
    let episode = Episode::new(&scenario, seed, episode_idx).map_err(|problems| {
        let located: Vec<Problem> = problems
            .into_iter()
            .map(|p| {
                file.source().problem_at(&p.field, format!("episode {episode_idx}: {}", p.message))
            })
            .collect();
        ScenarioError::Invalid(located)
    })?;
    Ok((scenario, episode))
}

/// Run `file`. Problems only the simulator can see (a stop that cannot be made, a route that
/// runs out) are located in the file like the reader's own.
pub fn run(file: &ScenarioFile, options: RunOptions) -> Result<RunOutput, ScenarioError> {
    let seed = options.seed.unwrap_or(file.seed());
    let episodes = options.episodes.unwrap_or(file.episodes());
    let name = file.name();
    let simulated: Vec<_> = (0..episodes)
        .into_par_iter()
        .map(|episode_idx| -> Result<_, ScenarioError> {
            let (scenario, episode) = plan(file, seed, episode_idx)?;
            let record = episode.run();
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
            Ok((episode_frames(&scenario, &name, episode_idx, &episode, &record), collisions))
        })
        .collect::<Result<_, _>>()?;
    let config = Config::default();
    let mut evaluation =
        Evaluation::new(config.clone()).expect("the default configuration is valid");
    let (mut frames, mut collisions, mut pairs) = (Vec::new(), Vec::new(), Vec::new());
    for (episode_frames, episode_collisions) in simulated {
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
    })
}
