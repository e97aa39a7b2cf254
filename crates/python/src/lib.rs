//! egolab's Python module, `egolab._egolab` (the package `egolab` re-exports it, see
//! `python/egolab/`): the egocentric metrics on numpy arrays ([`evaluator`]), their
//! geometry row by row ([`geometry`]), frames from files and data sets ([`frames`]), the
//! simulator and the study ([`simulate`]).
//!
//! Arrays are read in place where they are already `float64` (any other dtype or layout is
//! converted once); every computation runs with the interpreter released. A bad argument is
//! a `ValueError` naming the argument, frame, row and field; a bad file an `InputError` (a
//! `ValueError`) with the message `egolab` prints, located by file, line and field.

mod arrays;
mod evaluator;
mod frames;
mod geometry;
mod simulate;

use pyo3::prelude::*;

pyo3::create_exception!(
    _egolab,
    InputError,
    pyo3::exceptions::PyValueError,
    "A bad input file or scenario: the message names the file, where in it, and what was expected."
);

/// Scores a frames file, a `Frames` or an `egolab.frames/1` document (bytes): the
/// `egolab.metrics/1` dict `egolab eval --json` writes.
#[pyfunction]
#[pyo3(signature = (source, config=None, *, metrics=None, pairs=true))]
fn evaluate<'py>(
    py: Python<'py>,
    source: &Bound<'py, PyAny>,
    config: Option<&Bound<'py, pyo3::types::PyDict>>,
    metrics: Option<&Bound<'py, PyAny>>,
    pairs: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let evaluator = Bound::new(py, evaluator::PyEvaluator::new(config, metrics, pairs, None)?)?;
    if let Ok(frames) = source.cast::<frames::PyFrames>() {
        evaluator.borrow_mut().update_frames(py, frames.borrow());
    } else {
        let frames = Bound::new(py, load_frames(py, source)?)?;
        evaluator.borrow_mut().update_frames(py, frames.borrow());
    }
    evaluator.borrow().compute(py)
}

/// Reads an `egolab.frames/1` file (a path) or document (bytes) into `Frames`.
#[pyfunction]
fn load_frames(py: Python<'_>, source: &Bound<'_, PyAny>) -> PyResult<frames::PyFrames> {
    let source = if let Ok(bytes) = source.extract::<Vec<u8>>()
        && source.is_instance_of::<pyo3::types::PyBytes>()
    {
        frames::Source::Bytes(bytes)
    } else {
        let path: std::path::PathBuf = source.extract().map_err(|_| {
            arrays::bad("source: expected a path, bytes of an egolab.frames/1 document, or Frames")
        })?;
        frames::Source::Path(path)
    };
    frames::read_frames_file(py, source)
}

#[pymodule]
fn _egolab(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("InputError", m.py().get_type::<InputError>())?;
    m.add_class::<evaluator::PyEvaluator>()?;
    m.add_class::<frames::PyFrames>()?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(load_frames, m)?)?;
    m.add_function(wrap_pyfunction!(evaluator::frames_from_arrays, m)?)?;
    m.add_function(wrap_pyfunction!(geometry::iou, m)?)?;
    m.add_function(wrap_pyfunction!(geometry::sde, m)?)?;
    m.add_function(wrap_pyfunction!(geometry::collides, m)?)?;
    m.add_function(wrap_pyfunction!(frames::load_waymo, m)?)?;
    m.add_function(wrap_pyfunction!(frames::load_nuscenes, m)?)?;
    m.add_function(wrap_pyfunction!(frames::load_av2, m)?)?;
    m.add_function(wrap_pyfunction!(frames::load_kitti, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::run_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::study, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::study_shard, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::merge_study, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
