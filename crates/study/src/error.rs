//! Why a run, a study, a check or a calibration fails.

use egolab_record::RecordError;
use egolab_scenario::ScenarioError;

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
