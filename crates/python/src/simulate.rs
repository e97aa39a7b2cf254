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
    for path in &scenarios {
        let bytes = std::fs::read(path)
            .map_err(|e| InputError::new_err(format!("reading {}: {e}", path.display())))?;
        files.push((load(path)?, correlation::sha256_hex(&bytes)));
    }
    let configurations = Configuration::all(&presets, &shapes);
    let inputs: Vec<correlation::StudyInput<'_>> = files
        .iter()
        .map(|(file, sha)| correlation::StudyInput { file, sha256: Some(sha.as_str()) })
        .collect();
    let options = correlation::StudyOptions {
        episodes,
        seed,
        configurations: &configurations,
        records: false,
        progress: None,
        closed_loop,
    };
    let report = py.detach(|| {
        let study = correlation::study(&inputs, options).map_err(run_error)?;
        let tables = correlation::Tables::of(&study);
        correlation::render(&study, &tables).map_err(|e| InputError::new_err(e.to_string()))
    })?;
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
