//! `egolab.Frames`: frames held in Rust (read from a frames file, a data set's own files or
//! arrays), to evaluate or write without a round trip through Python objects.

use crate::InputError;
use crate::arrays::bad;
use egolab_datasets::{Dataset, Input, Timing, av2, kitti, nuscenes, waymo};
use egolab_metrics::Frame;
use egolab_official::nuscenes::Sample;
use pyo3::prelude::*;
use std::path::PathBuf;

/// Frames, with what a data set's reader knows beyond them.
#[pyclass(module = "egolab._egolab", name = "Frames", frozen)]
pub struct PyFrames {
    pub frames: Vec<Frame>,
    /// Waymo's difficulty levels of each frame's ground truths.
    pub levels: Option<Vec<Vec<u8>>>,
    /// nuScenes' own boxes of each frame (its reader's), for nuScenes' metrics.
    pub samples: Option<Vec<Sample>>,
}

impl PyFrames {
    pub fn of(frames: Vec<Frame>) -> PyFrames {
        PyFrames { frames, levels: None, samples: None }
    }
}

#[pymethods]
impl PyFrames {
    fn __len__(&self) -> usize {
        self.frames.len()
    }

    fn __repr__(&self) -> String {
        format!("<egolab.Frames: {} frames>", self.frames.len())
    }

    /// The frames' ids, in order.
    fn ids(&self) -> Vec<String> {
        self.frames.iter().map(|f| f.id().to_owned()).collect()
    }

    /// The frames as an `egolab.frames/1` document (JSON text).
    fn to_json(&self, py: Python<'_>) -> PyResult<String> {
        let bytes = py.detach(|| {
            let mut bytes = Vec::new();
            egolab_frames::write_frames_json(&mut bytes, &self.frames).map(|_| bytes)
        })?;
        Ok(String::from_utf8(bytes).expect("serde_json writes UTF-8"))
    }
}

/// Reads an `egolab.frames/1` file (or its text, as bytes) into frames.
pub fn read_frames_file(py: Python<'_>, source: Source) -> PyResult<PyFrames> {
    let result = py.detach(|| {
        let mut frames = Vec::new();
        let mut read = |input: Box<dyn std::io::Read + Send>| {
            egolab_frames::read_frames_with(
                input,
                rayon::current_num_threads(),
                |_, f| f,
                |f| frames.push(f),
            )
        };
        match &source {
            Source::Path(path) => std::fs::File::open(path)
                .map_err(|e| format!("opening frames file {}: {e}", path.display()))
                .and_then(|f| {
                    read(Box::new(f))
                        .map_err(|e| format!("reading frames file {}: {e}", path.display()))
                }),
            Source::Bytes(bytes) => read(Box::new(std::io::Cursor::new(bytes.clone())))
                .map_err(|e| format!("reading frames: {e}")),
        }
        .map(|_| frames)
    });
    result.map(PyFrames::of).map_err(InputError::new_err)
}

/// Where frames come from.
pub enum Source {
    Path(PathBuf),
    Bytes(Vec<u8>),
}

/// Times and the ego of a data set's frames, from the readers' keyword arguments.
fn read_dataset(
    py: Python<'_>,
    input: Input,
    (dt, horizon): (Option<f64>, Option<f64>),
    (length, width, ahead): (Option<f64>, Option<f64>, Option<f64>),
) -> PyResult<PyFrames> {
    let defaults = Timing::default();
    let timing = Timing {
        dt_s: dt.unwrap_or(defaults.dt_s),
        horizon_s: horizon.unwrap_or(defaults.horizon_s),
    };
    let mut ego = input.default_ego();
    ego.length_m = length.unwrap_or(ego.length_m);
    ego.width_m = width.unwrap_or(ego.width_m);
    ego.center_ahead_m = ahead.unwrap_or(ego.center_ahead_m);
    let read: Dataset = py
        .detach(|| egolab_datasets::read(&input, &timing, &ego))
        .map_err(|e| InputError::new_err(e.to_string()))?;
    Ok(PyFrames {
        frames: read.frames,
        levels: Some(read.levels),
        samples: read.nuscenes.map(|(_, samples)| samples),
    })
}

/// Waymo Open Dataset v1 `Objects` files (docs/formats.md, "Waymo").
#[pyfunction]
#[pyo3(signature = (gt, pred, *, poses=None, difficulty="LEVEL_2", dt=None, horizon=None, ego_length=None, ego_width=None, ego_ahead=None))]
#[allow(clippy::too_many_arguments)]
pub fn load_waymo(
    py: Python<'_>,
    gt: PathBuf,
    pred: Vec<PathBuf>,
    poses: Option<PathBuf>,
    difficulty: &str,
    dt: Option<f64>,
    horizon: Option<f64>,
    ego_length: Option<f64>,
    ego_width: Option<f64>,
    ego_ahead: Option<f64>,
) -> PyResult<PyFrames> {
    let difficulty = match difficulty {
        "LEVEL_1" => waymo::Difficulty::Level1,
        "LEVEL_2" => waymo::Difficulty::Level2,
        other => return Err(bad(format!("difficulty: {other:?} (expected LEVEL_1 or LEVEL_2)"))),
    };
    let input =
        Input::Waymo(waymo::Input { ground_truth: gt, predictions: pred, poses, difficulty });
    read_dataset(py, input, (dt, horizon), (ego_length, ego_width, ego_ahead))
}

/// nuScenes v1.0 tables and a results file (docs/formats.md, "nuScenes"); the frames carry
/// the devkit's own boxes for `metrics="nuscenes"`.
#[pyfunction]
#[pyo3(signature = (dataroot, results, *, version="v1.0-trainval", split="results", filters=None, dt=None, horizon=None, ego_length=None, ego_width=None, ego_ahead=None))]
#[allow(clippy::too_many_arguments)]
pub fn load_nuscenes(
    py: Python<'_>,
    dataroot: PathBuf,
    results: PathBuf,
    version: &str,
    split: &str,
    filters: Option<&str>,
    dt: Option<f64>,
    horizon: Option<f64>,
    ego_length: Option<f64>,
    ego_width: Option<f64>,
    ego_ahead: Option<f64>,
) -> PyResult<PyFrames> {
    let split = match split {
        "results" => nuscenes::Split::Results,
        "all" => nuscenes::Split::All,
        file => nuscenes::Split::Scenes(file.into()),
    };
    let filters = match filters {
        Some(text) => text.parse().map_err(|e| bad(format!("filters: {e}")))?,
        None => nuscenes::Filters::default(),
    };
    let input = Input::Nuscenes(nuscenes::Input {
        dataroot,
        version: version.to_owned(),
        split,
        results,
        filters,
        samples: true,
    });
    read_dataset(py, input, (dt, horizon), (ego_length, ego_width, ego_ahead))
}

/// Argoverse 2 annotations and detections, feather files (docs/formats.md, "Argoverse 2").
#[pyfunction]
#[pyo3(signature = (annotations, detections, *, dt=None, horizon=None, ego_length=None, ego_width=None, ego_ahead=None))]
#[allow(clippy::too_many_arguments)]
pub fn load_av2(
    py: Python<'_>,
    annotations: PathBuf,
    detections: PathBuf,
    dt: Option<f64>,
    horizon: Option<f64>,
    ego_length: Option<f64>,
    ego_width: Option<f64>,
    ego_ahead: Option<f64>,
) -> PyResult<PyFrames> {
    let input = Input::Av2(av2::Input { annotations, detections });
    read_dataset(py, input, (dt, horizon), (ego_length, ego_width, ego_ahead))
}

/// KITTI label and result folders (docs/formats.md, "KITTI").
#[pyfunction]
#[pyo3(signature = (labels, results, *, ego_length=None, ego_width=None, ego_ahead=None))]
pub fn load_kitti(
    py: Python<'_>,
    labels: PathBuf,
    results: PathBuf,
    ego_length: Option<f64>,
    ego_width: Option<f64>,
    ego_ahead: Option<f64>,
) -> PyResult<PyFrames> {
    let input = Input::Kitti(kitti::Input { labels, results });
    read_dataset(py, input, (None, None), (ego_length, ego_width, ego_ahead))
}
