//! The exit-code contract (README "Exit codes"): one `match`, here.

use egolab_frames::FramesError;

/// Everything went well.
pub const OK: u8 = 0;
/// Expectations failed (`egolab calibrate`, later `egolab check`).
pub const EXPECTATIONS_FAILED: u8 = 1;
/// Bad input: usage (clap's own code), or invalid files and data.
pub const BAD_INPUT: u8 = 2;
/// A bug in egolab: please report it.
pub const INTERNAL: u8 = 3;

/// A failure that maps to an exit code other than the internal-error one.
#[derive(Debug, thiserror::Error)]
#[error("{message}")]
pub struct BadInput {
    /// What to print after `egolab: error: `.
    pub message: String,
    /// Extra lines (one problem each), printed indented.
    pub details: Vec<String>,
    /// A `(hint: ...)` line.
    pub hint: Option<String>,
}

/// The exit code for an error that reached `main`.
pub fn code(err: &anyhow::Error) -> u8 {
    if is_broken_pipe(err) {
        return OK;
    }
    for cause in err.chain() {
        if cause.downcast_ref::<BadInput>().is_some()
            || cause.downcast_ref::<FramesError>().is_some()
            || cause.downcast_ref::<egolab_scenario::ScenarioError>().is_some()
            || matches!(
                cause.downcast_ref::<egolab_scenario::TextError>(),
                Some(egolab_scenario::TextError::NotUtf8 { .. })
            )
            || matches!(
                cause.downcast_ref::<egolab_commonroad::CommonRoadError>(),
                Some(
                    egolab_commonroad::CommonRoadError::Invalid { .. }
                        | egolab_commonroad::CommonRoadError::Settings { .. }
                        | egolab_commonroad::CommonRoadError::Import { .. }
                )
            )
            || matches!(
                cause.downcast_ref::<egolab_datasets::DatasetError>(),
                Some(
                    egolab_datasets::DatasetError::Invalid { .. }
                        | egolab_datasets::DatasetError::Usage(_)
                )
            )
            || matches!(
                cause.downcast_ref::<egolab_study::RunError>(),
                Some(
                    egolab_study::RunError::NoSuchEpisode { .. }
                        | egolab_study::RunError::ClosedLoopStudy { .. }
                )
            )
        {
            return BAD_INPUT;
        }
        if let Some(io) = cause.downcast_ref::<std::io::Error>()
            && matches!(
                io.kind(),
                std::io::ErrorKind::NotFound
                    | std::io::ErrorKind::PermissionDenied
                    | std::io::ErrorKind::IsADirectory
            )
        {
            return BAD_INPUT;
        }
    }
    INTERNAL
}

/// Whether the error is a closed stdout (`egolab eval ... | head`), which is not a failure.
pub fn is_broken_pipe(err: &anyhow::Error) -> bool {
    err.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}
