//! `egolab.Evaluator`: `update` per batch, `merge`, `compute`, as torchmetrics' metrics work,
//! over the same accumulators as `egolab eval` ([`egolab_frames::Evaluator`]).

use crate::arrays::{Batch, bad};
use crate::frames::PyFrames;
use egolab_frames::{Evaluator, Families};
use egolab_metrics::{CollisionTruth, Config, DistanceBucket, Frame, Interp, IouRegion};
use egolab_official::NuscenesConfig;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyString, PyTuple};
use rayon::prelude::*;

/// The metric settings from a dict with the keys of the output's `config` (metrics-output.md),
/// any subset; an unknown key or a bad value is a `ValueError` naming it.
fn config(given: Option<&Bound<'_, PyDict>>) -> PyResult<Config> {
    let mut config = Config::default();
    let Some(given) = given else { return Ok(config) };
    for (key, value) in given.iter() {
        let key: String = key.extract().map_err(|_| bad("config: keys must be strings"))?;
        let float = |v: &Bound<'_, PyAny>| {
            v.extract::<f64>().map_err(|_| bad(format!("config[{key:?}]: expected a number")))
        };
        let choice = |v: &Bound<'_, PyAny>, choices: &[&str]| -> PyResult<String> {
            v.extract::<String>().ok().filter(|s| choices.contains(&s.as_str())).ok_or_else(|| {
                bad(format!("config[{key:?}]: expected one of {}", choices.join(", ")))
            })
        };
        match key.as_str() {
            "delta" => config.delta_m = float(&value)?,
            "beta" => config.beta = float(&value)?,
            "gate" => config.gate_m = float(&value)?,
            "dmin" => config.d_min_m = float(&value)?,
            "iou_thr" => config.iou_thr = float(&value)?,
            "ego_scale" => config.ego_scale = float(&value)?,
            "iou_thr_by_class" => {
                config.iou_thr_by_class = value.extract().map_err(|_| {
                    bad("config[\"iou_thr_by_class\"]: expected a dict of class name to number")
                })?
            }
            "iou_region" => {
                config.iou_region = match choice(&value, &["boundary", "box"])?.as_str() {
                    "box" => IouRegion::Box,
                    _ => IouRegion::Boundary,
                }
            }
            "collision_truth" => {
                config.collision_truth = match choice(&value, &["boundary", "box"])?.as_str() {
                    "box" => CollisionTruth::Box,
                    _ => CollisionTruth::Boundary,
                }
            }
            "interp" => {
                config.interp = match choice(&value, &["all-point", "101"])?.as_str() {
                    "101" => Interp::Point101,
                    _ => Interp::AllPoint,
                }
            }
            "buckets" => {
                let pairs: Vec<[f64; 2]> = value.extract().map_err(|_| {
                    bad("config[\"buckets\"]: expected a list of [min, max] pairs, metres")
                })?;
                config.buckets = pairs
                    .into_iter()
                    .map(|[min_m, max_m]| DistanceBucket { min_m, max_m })
                    .collect();
            }
            other => {
                return Err(bad(format!(
                    "config: unknown key {other:?} (expected delta, beta, gate, dmin, iou_thr, iou_thr_by_class, ego_scale, iou_region, collision_truth, interp, buckets)"
                )));
            }
        }
    }
    config.validate().map_err(|e| bad(format!("config: {e}")))?;
    Ok(config)
}

/// The families from `metrics`: a name or a list of `egocentric`, `waymo`, `nuscenes`, `all`.
fn families(metrics: Option<&Bound<'_, PyAny>>, config: &Config) -> PyResult<Families> {
    let names: Vec<String> = match metrics {
        None => vec![],
        Some(m) if m.is_instance_of::<PyString>() => vec![m.extract()?],
        Some(m) => m.extract().map_err(|_| bad("metrics: expected a name or a list of names"))?,
    };
    let mut families = Families::default();
    for name in &names {
        match name.as_str() {
            "egocentric" => {}
            "waymo" => families.waymo = Some(Families::waymo_for(config)),
            "nuscenes" => families.nuscenes = Some(NuscenesConfig::frames()),
            "all" => {
                families.waymo = Some(Families::waymo_for(config));
                families.nuscenes = Some(NuscenesConfig::frames());
            }
            other => {
                return Err(bad(format!(
                    "metrics: {other:?} is not a metric family (expected egocentric, waymo, nuscenes or all)"
                )));
            }
        }
    }
    Ok(families)
}

/// Frames evaluated in parallel, one evaluation each, merged in order: the result equals one
/// evaluation of them in order, bit for bit (what `egolab eval` does).
pub fn add_all(
    into: &mut Evaluator,
    frames: &[Frame],
    levels: Option<&[Vec<u8>]>,
    samples: Option<&[egolab_official::nuscenes::Sample]>,
) {
    let ones: Vec<Evaluator> = (0..frames.len())
        .into_par_iter()
        .map(|i| {
            let mut one = into.empty();
            one.add_frame(&frames[i], levels.map(|l| l[i].as_slice()), samples.map(|s| &s[i]));
            one
        })
        .collect();
    for one in &ones {
        into.merge(one).expect("same settings");
    }
}

/// The `egolab.metrics/1` document of an evaluation, as a dict (through Python's `json`, which
/// reads the shortest round-trip floats back to the same doubles).
pub fn document<'py>(py: Python<'py>, evaluator: &Evaluator) -> PyResult<Bound<'py, PyAny>> {
    let bytes = py.detach(|| {
        let mut bytes = Vec::new();
        evaluator.results().write_json(&mut bytes).map(|_| bytes)
    })?;
    let text = String::from_utf8(bytes).expect("serde_json writes UTF-8");
    py.import("json")?.call_method1("loads", (text,))
}

/// Frames from arrays: one item per frame in each per-frame argument (python/egolab/_egolab.pyi
/// documents the layout).
#[pyfunction]
#[pyo3(signature = (frame_ids, ego_poses, gt_boxes, gt_ids=None, gt_classes=None, det_boxes=None, det_scores=None, det_classes=None, *, times=None, ego_sizes=None, gt_poses=None, gt_polygons=None, det_polygons=None, det_objects=None, gt_levels=None))]
#[allow(clippy::too_many_arguments)]
pub fn frames_from_arrays(
    frame_ids: &Bound<'_, PyAny>,
    ego_poses: &Bound<'_, PyAny>,
    gt_boxes: &Bound<'_, PyAny>,
    gt_ids: Option<&Bound<'_, PyAny>>,
    gt_classes: Option<&Bound<'_, PyAny>>,
    det_boxes: Option<&Bound<'_, PyAny>>,
    det_scores: Option<&Bound<'_, PyAny>>,
    det_classes: Option<&Bound<'_, PyAny>>,
    times: Option<&Bound<'_, PyAny>>,
    ego_sizes: Option<&Bound<'_, PyAny>>,
    gt_poses: Option<&Bound<'_, PyAny>>,
    gt_polygons: Option<&Bound<'_, PyAny>>,
    det_polygons: Option<&Bound<'_, PyAny>>,
    det_objects: Option<&Bound<'_, PyAny>>,
    gt_levels: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyFrames> {
    let batch = Batch {
        frame_ids,
        ego_poses,
        gt_boxes,
        gt_ids,
        gt_classes,
        det_boxes,
        det_scores,
        det_classes,
        times,
        ego_sizes,
        gt_poses,
        gt_polygons,
        det_polygons,
        det_objects,
        gt_levels,
    };
    let frames = batch.frames()?;
    Ok(PyFrames { frames: frames.frames, levels: frames.levels, samples: None })
}

/// Scores detections against ground truth frame by frame.
#[pyclass(module = "egolab._egolab", name = "Evaluator")]
pub struct PyEvaluator {
    inner: Evaluator,
    ego_size: Option<(f64, f64)>,
}

#[pymethods]
impl PyEvaluator {
    #[new]
    #[pyo3(signature = (config=None, *, metrics=None, pairs=true, ego_size=None))]
    pub fn new(
        config: Option<&Bound<'_, PyDict>>,
        metrics: Option<&Bound<'_, PyAny>>,
        pairs: bool,
        ego_size: Option<(f64, f64)>,
    ) -> PyResult<PyEvaluator> {
        let config = self::config(config)?;
        let families = families(metrics, &config)?;
        if let Some((l, w)) = ego_size
            && !(l.is_finite() && w.is_finite() && l >= 0.0 && w >= 0.0)
        {
            return Err(bad(format!("ego_size: ({l}, {w}) (expected finite sizes >= 0)")));
        }
        let inner =
            Evaluator::new(config, families, pairs).map_err(|e| bad(format!("config: {e}")))?;
        Ok(PyEvaluator { inner, ego_size })
    }

    /// Adds a batch of frames: the arguments of `frames_from_arrays` (the Evaluator's
    /// `ego_size` where `ego_sizes` is not given).
    #[pyo3(signature = (*args, **kwargs))]
    fn update(
        &mut self,
        py: Python<'_>,
        args: &Bound<'_, PyTuple>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<()> {
        let kwargs = match kwargs {
            Some(k) => k.copy()?,
            None => PyDict::new(py),
        };
        if let Some(size) = self.ego_size
            && !kwargs.contains("ego_sizes")?
        {
            kwargs.set_item("ego_sizes", size)?;
        }
        let frames = wrap_pyfunction!(frames_from_arrays, py)?.call(args, Some(&kwargs))?;
        self.update_frames(py, frames.cast::<PyFrames>()?.borrow());
        Ok(())
    }

    /// Adds frames read by `egolab.io` or `egolab.load_frames`.
    pub fn update_frames(&mut self, py: Python<'_>, frames: PyRef<'_, PyFrames>) {
        let inner = &mut self.inner;
        let frames = &*frames;
        py.detach(|| {
            add_all(inner, &frames.frames, frames.levels.as_deref(), frames.samples.as_deref())
        });
    }

    /// Appends `other`'s frames after this one's (exact).
    fn merge(&mut self, other: &Bound<'_, PyEvaluator>) -> PyResult<()> {
        let other =
            other.try_borrow().map_err(|_| bad("merge: an Evaluator cannot merge itself"))?;
        self.inner.merge(&other.inner).map_err(|e| bad(format!("merge: {e}")))
    }

    /// The metrics of every frame so far, in the `egolab.metrics/1` layout.
    pub fn compute<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        document(py, &self.inner)
    }

    /// The state for pickle: the accumulators, exactly (postcard: floats stored whole), so
    /// that evaluators sent between processes (torch.distributed's `all_gather_object`, Ray)
    /// merge as they would in one.
    fn __getstate__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let bytes = postcard::to_stdvec(&(env!("CARGO_PKG_VERSION"), &self.inner, self.ego_size))
            .map_err(|e| bad(format!("pickling the Evaluator: {e}")))?;
        Ok(PyBytes::new(py, &bytes))
    }

    fn __setstate__(&mut self, state: &[u8]) -> PyResult<()> {
        let (version, inner, ego_size): (String, Evaluator, Option<(f64, f64)>) =
            postcard::from_bytes(state)
                .map_err(|e| bad(format!("unpickling an Evaluator: {e} (of another egolab?)")))?;
        if version != env!("CARGO_PKG_VERSION") {
            return Err(bad(format!(
                "unpickling an Evaluator of egolab {version} in egolab {}",
                env!("CARGO_PKG_VERSION")
            )));
        }
        (self.inner, self.ego_size) = (inner, ego_size);
        Ok(())
    }

    /// Forgets every frame (the settings stay).
    fn reset(&mut self) {
        self.inner = self.inner.empty();
    }

    fn __len__(&self) -> usize {
        self.inner.frames() as usize
    }

    fn __repr__(&self) -> String {
        format!("<egolab.Evaluator: {} frames>", self.inner.frames())
    }
}
