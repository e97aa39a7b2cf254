//! `egolab.run_scenario` and `egolab.study`: the simulator and the collision correlation
//! study, their results as dicts (what `egolab run` and `egolab study` write, in memory).

use crate::InputError;
use crate::arrays::bad;
use crate::frames::PyFrames;
use egolab_scenario::{ScenarioFile, ShapeKind};
use egolab_study::correlation::{self, Configuration, PRESETS, SHAPES};
use egolab_study::{RunError, RunOptions};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use std::path::{Path, PathBuf};

/// A scenario or run problem as the located message the CLI prints.
fn run_error(err: RunError) -> PyErr {
    InputError::new_err(err.to_string())
}

fn load(path: &Path) -> PyResult<ScenarioFile> {
    ScenarioFile::load(path).map_err(|e| InputError::new_err(e.to_string()))
}

/// Runs a scenario file's episodes: `{"name", "seed", "episodes", "frames": Frames,
/// "metrics": egolab.metrics/1 dict, "collisions": [{"episode", "t", "between"}]}`.
#[pyfunction]
#[pyo3(signature = (path, *, episodes=None, seed=None))]
pub fn run_scenario<'py>(
    py: Python<'py>,
    path: PathBuf,
    episodes: Option<u64>,
    seed: Option<u64>,
) -> PyResult<Bound<'py, PyDict>> {
    let file = load(&path)?;
    let options = RunOptions { episodes, seed, record: None, detector: None };
    let out = py.detach(|| egolab_study::run(&file, options)).map_err(run_error)?;
    let mut metrics = Vec::new();
    egolab_frames::write_metrics_json(&mut metrics, &out.config, &out.report, &out.pairs)?;
    let json = py.import("json")?;
    let dict = PyDict::new(py);
    dict.set_item("name", &out.name)?;
    dict.set_item("seed", out.seed)?;
    dict.set_item("episodes", out.episodes)?;
    dict.set_item("metrics", json.call_method1("loads", (PyBytes::new(py, &metrics),))?)?;
    let collisions: Vec<Bound<'py, PyDict>> = out
        .collisions
        .iter()
        .map(|c| {
            let d = PyDict::new(py);
            d.set_item("episode", c.episode)?;
            d.set_item("t", c.t_s)?;
            d.set_item("between", (&c.between.0, &c.between.1))?;
            Ok(d)
        })
        .collect::<PyResult<_>>()?;
    dict.set_item("collisions", collisions)?;
    dict.set_item("frames", Py::new(py, PyFrames::of(out.frames))?)?;
    Ok(dict)
}

/// A study's scenario files (read, with their hashes) and configurations, from the Python
/// arguments.
type StudyInputs = (Vec<(ScenarioFile, String)>, Vec<Configuration>);

fn study_inputs(
    scenarios: &[PathBuf],
    presets: Option<Vec<String>>,
    shapes: Option<Vec<String>>,
) -> PyResult<StudyInputs> {
    if scenarios.is_empty() {
        return Err(bad("scenarios: expected at least one scenario file"));
    }
    let presets = presets.unwrap_or_else(|| PRESETS.iter().map(|p| p.to_string()).collect());
    let shapes: Vec<ShapeKind> = match shapes {
        None => SHAPES.to_vec(),
        Some(names) => names
            .iter()
            .map(|n| n.parse().map_err(|e| bad(format!("shapes: {e}"))))
            .collect::<PyResult<_>>()?,
    };
    let mut files = Vec::new();
    for path in scenarios {
        let bytes = std::fs::read(path)
            .map_err(|e| InputError::new_err(format!("reading {}: {e}", path.display())))?;
        files.push((load(path)?, correlation::sha256_hex(&bytes)));
    }
    Ok((files, Configuration::all(&presets, &shapes)))
}

/// Runs `run` on the study of `inputs` with the options given.
fn with_study<T: Send>(
    py: Python<'_>,
    (files, configurations): &StudyInputs,
    (episodes, seed, closed_loop): (Option<u64>, Option<u64>, bool),
    run: impl FnOnce(
        &[correlation::StudyInput<'_>],
        correlation::StudyOptions<'_>,
    ) -> Result<T, RunError>
    + Send,
) -> PyResult<T> {
    let inputs: Vec<correlation::StudyInput<'_>> = files
        .iter()
        .map(|(file, sha)| correlation::StudyInput { file, sha256: Some(sha.as_str()) })
        .collect();
    let options = correlation::StudyOptions {
        episodes,
        seed,
        configurations,
        records: false,
        progress: None,
        closed_loop,
    };
    py.detach(|| run(&inputs, options)).map_err(run_error)
}

/// `results.json` as a dict and every report file by name.
fn report<'py>(py: Python<'py>, study: &correlation::Study) -> PyResult<Bound<'py, PyDict>> {
    let tables = correlation::Tables::of(study);
    let report = py
        .detach(|| correlation::render(study, &tables))
        .map_err(|e| InputError::new_err(e.to_string()))?;
    let json = py.import("json")?;
    let dict = PyDict::new(py);
    let all = PyDict::new(py);
    for file in &report {
        if file.name == "results.json" {
            dict.set_item(
                "results",
                json.call_method1("loads", (PyBytes::new(py, &file.bytes),))?,
            )?;
        }
        all.set_item(&file.name, PyBytes::new(py, &file.bytes))?;
    }
    dict.set_item("files", all)?;
    Ok(dict)
}

/// The collision correlation study of scenario files: `results.json` as a dict, and every
/// file of the report folder by name under `"files"` (bytes).
#[pyfunction]
#[pyo3(signature = (scenarios, *, episodes=None, seed=None, presets=None, shapes=None, closed_loop=false))]
pub fn study<'py>(
    py: Python<'py>,
    scenarios: Vec<PathBuf>,
    episodes: Option<u64>,
    seed: Option<u64>,
    presets: Option<Vec<String>>,
    shapes: Option<Vec<String>>,
    closed_loop: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let inputs = study_inputs(&scenarios, presets, shapes)?;
    let study = with_study(py, &inputs, (episodes, seed, closed_loop), correlation::study)?;
    report(py, &study)
}

/// Shard `shard = (K, N)` of the study: the partial `egolab study --shard K/N` writes, as
/// bytes (for `merge_study`, on any machine).
#[pyfunction]
#[pyo3(signature = (scenarios, shard, *, episodes=None, seed=None, presets=None, shapes=None, closed_loop=false))]
#[allow(clippy::too_many_arguments)]
pub fn study_shard<'py>(
    py: Python<'py>,
    scenarios: Vec<PathBuf>,
    shard: (u32, u32),
    episodes: Option<u64>,
    seed: Option<u64>,
    presets: Option<Vec<String>>,
    shapes: Option<Vec<String>>,
    closed_loop: bool,
) -> PyResult<Bound<'py, PyBytes>> {
    let (index, count) = shard;
    if count == 0 || index >= count {
        return Err(bad(format!("shard: ({index}, {count}) (expected (K, N), 0 <= K < N)")));
    }
    let shard = correlation::Shard { index, count };
    let inputs = study_inputs(&scenarios, presets, shapes)?;
    let partial = with_study(py, &inputs, (episodes, seed, closed_loop), |i, o| {
        correlation::study_shard(i, o, shard)
    })?;
    Ok(PyBytes::new(py, &partial.to_bytes()))
}

/// Partials of one study (from `study_shard` or files `egolab study --shard` wrote), in any
/// order: the study's `results` and `files`, as `study` gives them.
#[pyfunction]
pub fn merge_study<'py>(py: Python<'py>, partials: Vec<Vec<u8>>) -> PyResult<Bound<'py, PyDict>> {
    let mut merged: Option<correlation::Partial> = None;
    for (i, bytes) in partials.iter().enumerate() {
        let partial = correlation::Partial::from_bytes(bytes)
            .map_err(|e| InputError::new_err(format!("partials[{i}]: {e}")))?;
        merged = Some(match merged {
            None => partial,
            Some(all) => all
                .merge(partial)
                .map_err(|e| InputError::new_err(format!("partials[{i}]: {e}")))?,
        });
    }
    let merged = merged.ok_or_else(|| bad("partials: expected at least one"))?;
    let study = merged.finish().map_err(|e| InputError::new_err(e.to_string()))?;
    report(py, &study)
}
