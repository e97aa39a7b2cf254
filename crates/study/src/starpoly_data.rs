//! Training and evaluation data for the learned StarPoly, from the simulator (issue 21): per
//! object a detector reports, the frame's crop around its box and the object's aggregated
//! points over the episode.

use crate::error::RunError;
use crate::frames::{Labeller, Labels, aggregate, perceive_frame, perception_frames};
use crate::plan::{plan, with_detector};
use egolab_geom::Vec2;
use egolab_perception::{Counts, Tracks};
use egolab_scenario::{Detector, ScenarioFile, ShapeKind};
use egolab_starnet::{NetConfig, Sample};
use rayon::prelude::*;

/// Where the samples come from.
#[derive(Clone)]
pub struct DataOptions<'a> {
    /// The detector preset whose boxes are cropped (the paper trains on one detector's boxes
    /// and applies the model to others').
    pub preset: &'a str,
    /// The episodes of each file (held-out data: a later range).
    pub episodes: std::ops::Range<u64>,
    /// Seed instead of each file's.
    pub seed: Option<u64>,
    /// Called once per finished episode, from any thread.
    pub progress: Option<&'a (dyn Fn() + Sync)>,
}

/// The samples of `files`' episodes, in file, episode, frame and detection order (whatever
/// the thread count), for a network of `config`'s sizes.
///
/// # Choices
/// Every detection of a real object is a sample (false positives have no shape to learn).
/// The coverage target is the object's returns over every scan of its episode, in its own
/// frame as the labeller places it, thinned on the ground truth's `points_cell` grid (the
/// calibration's ground truth, so the training target is the shape the metrics score),
/// placed at its true pose in the frame; the accuracy target is this frame's returns on it.
pub fn samples(
    files: &[&ScenarioFile],
    config: &NetConfig,
    options: &DataOptions<'_>,
) -> Result<Vec<Sample>, RunError> {
    let mut all = Vec::new();
    for file in files {
        let preset = file.read_preset(options.preset)?;
        let detector =
            Detector { preset: options.preset.to_owned(), shape: ShapeKind::Box, cvc_padding: 0.0 };
        let seed = options.seed.unwrap_or(file.seed());
        let per_episode: Vec<Vec<Sample>> = options
            .episodes
            .clone()
            .into_par_iter()
            .map(|episode_idx| -> Result<Vec<Sample>, RunError> {
                let (scenario, episode) = plan(file, seed, episode_idx)?;
                let scenario = with_detector(&scenario, &detector, &preset, seed, episode_idx)?;
                let record = episode.run();
                let labeller = Labeller::new(&scenario.ground_truth, episode.noise_stream);
                let n_users = episode.actors.len();
                let cell = scenario.ground_truth.points_cell;
                let aggregated = aggregate(&record, n_users, cell, &labeller);
                let mut tracks = Tracks::default();
                let mut counts = Counts::default();
                let mut out = Vec::new();
                for (frame_idx, step) in perception_frames(&scenario) {
                    let Some(scan) = record.latest_scan(step) else { continue };
                    let seen = perceive_frame(
                        &scenario,
                        &episode,
                        &record,
                        &labeller,
                        (step, frame_idx),
                        Labels { future: &|_| Vec::new(), boundary: &|user| &aggregated[user] },
                        (&mut tracks, &mut counts),
                    );
                    let mut all_returns: Vec<Vec2> = scan.hits.iter().map(|h| h.point).collect();
                    all_returns.extend_from_slice(&scan.clutter);
                    for detection in &seen.detections {
                        let (Some(object), Some(bbox)) = (detection.object, detection.bbox())
                        else {
                            continue;
                        };
                        let user = seen.users[object];
                        let Some(pose) = record.poses[step][user] else { continue };
                        let placed: Vec<Vec2> =
                            aggregated[user].iter().map(|p| pose.to_world(*p)).collect();
                        let visible: Vec<Vec2> =
                            scan.hits.iter().filter(|h| h.user == user).map(|h| h.point).collect();
                        out.push(Sample::new(
                            bbox,
                            (&all_returns, scan.origin),
                            (&placed, &visible),
                            (config.points, config.directions),
                        ));
                    }
                }
                if let Some(progress) = options.progress {
                    progress();
                }
                Ok(out)
            })
            .collect::<Result<_, _>>()?;
        all.extend(per_episode.into_iter().flatten());
    }
    Ok(all)
}
