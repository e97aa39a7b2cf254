//! Data sets' own detection files read into egolab's frames (`egolab_metrics::Frame`), so
//! that `egolab eval` scores a real detector's output without a converter: Waymo Open
//! Dataset `Objects` protos ([`waymo`]), nuScenes tables and results ([`nuscenes`]),
//! Argoverse 2 feather files ([`av2`]) and KITTI label text ([`kitti`]).
//!
//! Each reader yields sequences of annotated instants, boxes in the ego frame of their
//! instant; [`timeline`] turns them into frames with the ego's and every object's future
//! poses at `k * dt`. docs/formats.md lays out, per format, what is read, every transform and
//! what egolab cannot know from the files.

mod arrow_columns;
pub mod av2;
mod error;
pub mod kitti;
pub mod nuscenes;
pub mod rotation;
pub mod timeline;
pub mod waymo;

pub use error::DatasetError;
pub use timeline::{EgoShape, Timing};

use egolab_metrics::Frame;

/// One data set's input.
#[derive(Clone, Debug, PartialEq)]
pub enum Input {
    /// Waymo Open Dataset v1 `Objects` files.
    Waymo(waymo::Input),
    /// nuScenes v1.0 tables and a results file.
    Nuscenes(nuscenes::Input),
    /// Argoverse 2 annotations and detections.
    Av2(av2::Input),
    /// KITTI label and result folders.
    Kitti(kitti::Input),
}

impl Input {
    /// The ego vehicle of the data set, as its documentation and the car's published
    /// dimensions give it (docs/formats.md):
    /// - Waymo: Chrysler Pacifica Hybrid, 5.18 x 2.03 m; the `Objects` files do not say where
    ///   the vehicle frame's origin sits on the car, so the box is centred on it;
    /// - nuScenes: Renault Zoe, 4.08 x 1.73 m, origin the rear axle's centre, so the box's
    ///   centre is half the 2.59 m wheelbase ahead (overhangs taken as equal);
    /// - Argoverse 2: Ford Fusion Hybrid, 4.87 x 1.85 m, origin the rear axle's centre, box
    ///   centre half the 2.85 m wheelbase ahead;
    /// - KITTI: Volkswagen Passat B6 Variant, 4.77 x 1.82 m, centred on the camera (single
    ///   frames: only the t = 0 collision test sees it).
    pub fn default_ego(&self) -> EgoShape {
        let (length_m, width_m, center_ahead_m) = match self {
            Input::Waymo(_) => (5.18, 2.03, 0.0),
            Input::Nuscenes(_) => (4.08, 1.73, 1.295),
            Input::Av2(_) => (4.87, 1.85, 1.425),
            Input::Kitti(_) => (4.77, 1.82, 0.0),
        };
        EgoShape { length_m, width_m, center_ahead_m }
    }
}

/// What was read: the frames, and what they cannot hold.
#[derive(Clone, Debug, PartialEq)]
pub struct Dataset {
    /// Every frame, sequence by sequence, each sequence's frames by time.
    pub frames: Vec<Frame>,
    /// `levels[i][j]`: the Waymo difficulty level (1 or 2) of frame `i`'s ground truth `j`;
    /// 1 throughout for the formats without one.
    pub levels: Vec<Vec<u8>>,
    /// nuScenes, when its `Input::samples` asks: how nuScenes' metrics evaluate this data, and
    /// each frame's boxes as its devkit's evaluation compares them, in the global frame with
    /// heights, velocities and attributes ([`nuscenes`], "nuScenes' own metrics").
    pub nuscenes: Option<(egolab_official::NuscenesConfig, Vec<egolab_official::nuscenes::Sample>)>,
}

/// Every frame of `input`, sequence by sequence, each sequence's frames by time.
pub fn read(input: &Input, timing: &Timing, ego: &EgoShape) -> Result<Dataset, DatasetError> {
    if !(timing.dt_s.is_finite()
        && timing.dt_s > 0.0
        && timing.horizon_s.is_finite()
        && timing.horizon_s >= 0.0)
    {
        return Err(DatasetError::Usage(format!(
            "evaluation times: dt must be > 0 and the horizon >= 0, got dt {} s, horizon {} s",
            timing.dt_s, timing.horizon_s
        )));
    }
    let (sequences, nuscenes) = match input {
        Input::Waymo(i) => (waymo::read(i)?, None),
        Input::Nuscenes(i) => {
            let read = nuscenes::read(i)?;
            (read.sequences, read.samples)
        }
        Input::Av2(i) => (av2::read(i)?, None),
        Input::Kitti(i) => (kitti::read(i)?, None),
    };
    let mut dataset = Dataset { frames: Vec::new(), levels: Vec::new(), nuscenes };
    for (path, sequence) in &sequences {
        dataset.frames.extend(timeline::frames(path, sequence, timing, ego)?);
        // One frame per instant, its ground truths in the instant's order.
        dataset.levels.extend(
            sequence.instants.iter().map(|i| i.ground_truth.iter().map(|g| g.level).collect()),
        );
    }
    debug_assert_eq!(dataset.frames.len(), dataset.levels.len());
    debug_assert!(dataset.nuscenes.as_ref().is_none_or(|n| n.1.len() == dataset.frames.len()));
    Ok(dataset)
}
