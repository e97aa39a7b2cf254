//! Episodes resolved and planned, their problems located in the scenario file, and a planned
//! episode perceived by another detector: what runs, studies and the closed loop share.

use egolab_scenario::{
    Detector, Draw, FieldProblem, PerceptionModel, Preset, Scenario, ScenarioError, ScenarioFile,
};
use egolab_sim::Episode;
use rayon::prelude::*;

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
