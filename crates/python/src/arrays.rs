//! numpy arrays into validated frames: the `update` arguments' layout, and every problem a
//! `ValueError` that names the argument, the frame, the row and the field.

use egolab_geom::{Box2, Polygon, Pose2, Vec2};
use egolab_metrics::{Boundary, Detection, DetectionShape, Ego, Frame, GroundTruth, TimedPose};
use numpy::{AllowTypeChange, PyArrayLike1, PyArrayLike2, PyArrayLike3, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PySequence;

/// The columns of a box row, in order.
pub const BOX_FIELDS: [&str; 5] = ["x", "y", "length", "width", "heading"];
/// The columns of a pose row, in order.
pub const POSE_FIELDS: [&str; 3] = ["x", "y", "heading"];

/// A located problem with an argument.
pub fn bad(what: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(what.to_string())
}

/// A float array of any numeric dtype and layout, converted only when it is not already
/// `float64` (then viewed in place).
pub type Floats2<'py> = PyArrayLike2<'py, f64, AllowTypeChange>;

/// Rows of `[N, width]` floats, each checked finite (and the named columns >= 0).
pub fn rows<const W: usize>(
    array: &Floats2<'_>,
    name: &str,
    fields: [&str; W],
    non_negative: &[usize],
) -> PyResult<Vec<[f64; W]>> {
    let view = array.as_array();
    if view.ncols() != W {
        return Err(bad(format!(
            "{name}: expected shape [N, {W}] ({}), got {:?}",
            fields.join(", "),
            array.shape()
        )));
    }
    let mut out = Vec::with_capacity(view.nrows());
    for (r, row) in view.rows().into_iter().enumerate() {
        let mut values = [0.0; W];
        for (c, value) in row.iter().enumerate() {
            if !value.is_finite() {
                return Err(bad(format!(
                    "{name} row {r}: {} is {value} (expected a finite number)",
                    fields[c]
                )));
            }
            if non_negative.contains(&c) && *value < 0.0 {
                return Err(bad(format!(
                    "{name} row {r}: {} is {value} (expected a size >= 0)",
                    fields[c]
                )));
            }
            values[c] = *value;
        }
        out.push(values);
    }
    Ok(out)
}

/// Boxes from an `[N, 5]` array (x, y, length, width, heading).
pub fn boxes(array: &Floats2<'_>, name: &str) -> PyResult<Vec<Box2>> {
    rows(array, name, BOX_FIELDS, &[2, 3])?
        .into_iter()
        .enumerate()
        .map(|(r, [x, y, l, w, h])| {
            Box2::new(Vec2::new(x, y), l, w, h).map_err(|e| bad(format!("{name} row {r}: {e}")))
        })
        .collect()
}

/// A simple polygon from a `[K, 2]` array of vertices.
pub fn polygon(array: &Floats2<'_>, name: &str) -> PyResult<Polygon> {
    let vertices: Vec<Vec2> =
        rows(array, name, ["x", "y"], &[])?.into_iter().map(|[x, y]| Vec2::new(x, y)).collect();
    Polygon::new(&vertices).map_err(|e| bad(format!("{name}: {e}")))
}

/// Each item of a sequence, or `None` for Python's `None`.
fn items<'py>(value: &Bound<'py, PyAny>, name: &str) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let seq = value
        .cast::<PySequence>()
        .map_err(|_| bad(format!("{name}: expected a sequence (one item per frame)")))?;
    seq.try_iter()?.collect()
}

/// A per-frame argument: a sequence with one item per frame, or `None` (absent).
fn per_frame<'py>(
    value: Option<&Bound<'py, PyAny>>,
    name: &str,
    frames: usize,
) -> PyResult<Option<Vec<Bound<'py, PyAny>>>> {
    let Some(value) = value.filter(|v| !v.is_none()) else { return Ok(None) };
    let all = items(value, name)?;
    if all.len() != frames {
        return Err(bad(format!(
            "{name}: {} items for {frames} frames (expected one per frame)",
            all.len()
        )));
    }
    Ok(Some(all))
}

/// Optional strings, one per row: `None`, or a sequence of `rows` strings.
fn strings(
    value: Option<&Bound<'_, PyAny>>,
    name: &str,
    rows: usize,
) -> PyResult<Option<Vec<String>>> {
    let Some(value) = value.filter(|v| !v.is_none()) else { return Ok(None) };
    let all = items(value, name)?;
    if all.len() != rows {
        return Err(bad(format!("{name}: {} items for {rows} rows", all.len())));
    }
    all.iter()
        .enumerate()
        .map(|(r, s)| {
            s.extract::<String>().map_err(|_| bad(format!("{name} row {r}: expected a string")))
        })
        .map(|s| s.map(Some))
        .collect::<PyResult<Option<Vec<String>>>>()
}

/// Optional polygons, one per row: `None`, or a sequence of `rows` items each `None` or a
/// `[K, 2]` array.
fn polygons(
    value: Option<&Bound<'_, PyAny>>,
    name: &str,
    rows: usize,
) -> PyResult<Vec<Option<Polygon>>> {
    let Some(value) = value.filter(|v| !v.is_none()) else { return Ok(vec![None; rows]) };
    let all = items(value, name)?;
    if all.len() != rows {
        return Err(bad(format!("{name}: {} items for {rows} rows", all.len())));
    }
    all.iter()
        .enumerate()
        .map(|(r, item)| {
            if item.is_none() {
                return Ok(None);
            }
            let at = format!("{name} row {r}");
            let array: Floats2<'_> = item
                .extract()
                .map_err(|_| bad(format!("{at}: expected None or a [K, 2] array of vertices")))?;
            polygon(&array, &at).map(Some)
        })
        .collect()
}

fn floats2<'py>(value: &Bound<'py, PyAny>, name: &str, expected: &str) -> PyResult<Floats2<'py>> {
    value.extract().map_err(|_| bad(format!("{name}: expected {expected}")))
}

/// The arguments of `Evaluator.update` (all borrowed from Python).
pub struct Batch<'a, 'py> {
    pub frame_ids: &'a Bound<'py, PyAny>,
    pub ego_poses: &'a Bound<'py, PyAny>,
    pub gt_boxes: &'a Bound<'py, PyAny>,
    pub gt_ids: Option<&'a Bound<'py, PyAny>>,
    pub gt_classes: Option<&'a Bound<'py, PyAny>>,
    pub det_boxes: Option<&'a Bound<'py, PyAny>>,
    pub det_scores: Option<&'a Bound<'py, PyAny>>,
    pub det_classes: Option<&'a Bound<'py, PyAny>>,
    pub times: Option<&'a Bound<'py, PyAny>>,
    pub ego_sizes: Option<&'a Bound<'py, PyAny>>,
    pub gt_poses: Option<&'a Bound<'py, PyAny>>,
    pub gt_polygons: Option<&'a Bound<'py, PyAny>>,
    pub det_polygons: Option<&'a Bound<'py, PyAny>>,
    pub det_objects: Option<&'a Bound<'py, PyAny>>,
    pub gt_levels: Option<&'a Bound<'py, PyAny>>,
}

/// A batch's frames, and Waymo's difficulty levels when given.
pub struct Frames {
    pub frames: Vec<Frame>,
    pub levels: Option<Vec<Vec<u8>>>,
}

/// The ego poses: `[B, 3]` (t = 0 only) or `[B, T, 3]` at `times`.
fn ego_poses(value: &Bound<'_, PyAny>, times: &[f64], frames: usize) -> PyResult<Vec<Vec<Pose2>>> {
    let name = "ego_poses";
    if let Ok(two) = value.extract::<Floats2<'_>>() {
        if times.len() != 1 {
            return Err(bad(format!(
                "{name}: a [B, 3] array gives t = 0 only, but times has {} entries (expected [B, T, 3])",
                times.len()
            )));
        }
        let rows = rows(&two, name, POSE_FIELDS, &[])?;
        if rows.len() != frames {
            return Err(bad(format!("{name}: {} rows for {frames} frames", rows.len())));
        }
        return Ok(rows.into_iter().map(|[x, y, h]| vec![Pose2::new(x, y, h)]).collect());
    }
    let three: PyArrayLike3<'_, f64, AllowTypeChange> = value.extract().map_err(|_| {
        bad(format!("{name}: expected a [B, 3] array (x, y, heading), or [B, T, 3] with times"))
    })?;
    let view = three.as_array();
    let shape = view.shape();
    if shape != [frames, times.len(), 3] {
        return Err(bad(format!(
            "{name}: expected shape [{frames}, {}, 3] (frames, times, x/y/heading), got {shape:?}",
            times.len()
        )));
    }
    let mut out = Vec::with_capacity(frames);
    for b in 0..frames {
        let mut poses = Vec::with_capacity(times.len());
        for k in 0..times.len() {
            let p = [view[[b, k, 0]], view[[b, k, 1]], view[[b, k, 2]]];
            if let Some(c) = p.iter().position(|v| !v.is_finite()) {
                return Err(bad(format!(
                    "{name}[{b}] time {k}: {} is {} (expected a finite number)",
                    POSE_FIELDS[c], p[c]
                )));
            }
            poses.push(Pose2::new(p[0], p[1], p[2]));
        }
        out.push(poses);
    }
    Ok(out)
}

/// One frame's ground-truth poses: `[N, T, 3]`, each object's rows a prefix of finite poses
/// followed by NaN rows (the object's track ends).
fn gt_poses(
    value: &Bound<'_, PyAny>,
    name: &str,
    n: usize,
    times: &[f64],
) -> PyResult<Vec<Vec<TimedPose>>> {
    let array: PyArrayLike3<'_, f64, AllowTypeChange> = value.extract().map_err(|_| {
        bad(format!("{name}: expected a [N, T, 3] array (NaN rows after a track ends)"))
    })?;
    let view = array.as_array();
    if view.shape() != [n, times.len(), 3] {
        return Err(bad(format!(
            "{name}: expected shape [{n}, {}, 3], got {:?}",
            times.len(),
            view.shape()
        )));
    }
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut poses = Vec::new();
        let mut ended = false;
        for (k, &t_s) in times.iter().enumerate() {
            let p = [view[[i, k, 0]], view[[i, k, 1]], view[[i, k, 2]]];
            let all_nan = p.iter().all(|v| v.is_nan());
            if all_nan {
                ended = true;
                continue;
            }
            if let Some(c) = p.iter().position(|v| !v.is_finite()) {
                return Err(bad(format!(
                    "{name} row {i} time {k}: {} is {} (expected a finite number, or NaN in all three after the track ends)",
                    POSE_FIELDS[c], p[c]
                )));
            }
            if ended {
                return Err(bad(format!(
                    "{name} row {i} time {k}: a pose after the track ended (NaN rows end a track)"
                )));
            }
            poses.push(TimedPose { t_s, pose: Pose2::new(p[0], p[1], p[2]) });
        }
        out.push(poses);
    }
    Ok(out)
}

/// Frame `b`'s item of a per-frame argument.
fn at<'py>(v: &Option<Vec<Bound<'py, PyAny>>>, b: usize) -> Option<Bound<'py, PyAny>> {
    v.as_ref().map(|v| v[b].clone())
}

impl Batch<'_, '_> {
    /// The frames, validated.
    pub fn frames(&self) -> PyResult<Frames> {
        let ids: Vec<String> = items(self.frame_ids, "frame_ids")?
            .iter()
            .enumerate()
            .map(|(b, s)| {
                s.extract().map_err(|_| bad(format!("frame_ids[{b}]: expected a string")))
            })
            .collect::<PyResult<_>>()?;
        let n = ids.len();
        let times: Vec<f64> = match self.times.filter(|t| !t.is_none()) {
            None => vec![0.0],
            Some(t) => {
                let t: PyArrayLike1<'_, f64, AllowTypeChange> =
                    t.extract().map_err(|_| bad("times: expected a 1-D array of seconds"))?;
                t.as_array().to_vec()
            }
        };
        let ego = ego_poses(self.ego_poses, &times, n)?;
        let sizes: Vec<(f64, f64)> = match self.ego_sizes.filter(|s| !s.is_none()) {
            Some(s) => {
                if let Ok((l, w)) = s.extract::<(f64, f64)>() {
                    vec![(l, w); n]
                } else {
                    let array =
                        floats2(s, "ego_sizes", "a (length, width) pair or a [B, 2] array")?;
                    let rows = rows(&array, "ego_sizes", ["length", "width"], &[0, 1])?;
                    if rows.len() != n {
                        return Err(bad(format!("ego_sizes: {} rows for {n} frames", rows.len())));
                    }
                    rows.into_iter().map(|[l, w]| (l, w)).collect()
                }
            }
            None => {
                return Err(bad(
                    "the ego's size is unknown: pass ego_sizes=(length, width), or Evaluator(ego_size=(length, width))",
                ));
            }
        };
        let gt_boxes = per_frame(Some(self.gt_boxes), "gt_boxes", n)?.expect("given");
        let gt_ids = per_frame(self.gt_ids, "gt_ids", n)?;
        let gt_classes = per_frame(self.gt_classes, "gt_classes", n)?;
        let gt_poses_all = per_frame(self.gt_poses, "gt_poses", n)?;
        let gt_polygons = per_frame(self.gt_polygons, "gt_polygons", n)?;
        let det_boxes = per_frame(self.det_boxes, "det_boxes", n)?;
        let det_scores = per_frame(self.det_scores, "det_scores", n)?;
        let det_classes = per_frame(self.det_classes, "det_classes", n)?;
        let det_polygons = per_frame(self.det_polygons, "det_polygons", n)?;
        let det_objects = per_frame(self.det_objects, "det_objects", n)?;
        let gt_levels = per_frame(self.gt_levels, "gt_levels", n)?;
        let mut frames = Vec::with_capacity(n);
        let mut levels = gt_levels.as_ref().map(|_| Vec::with_capacity(n));
        for b in 0..n {
            let field = |name: &str| format!("{name}[{b}]");
            let boxes_b = boxes(
                &floats2(&gt_boxes[b], &field("gt_boxes"), "a [N, 5] array")?,
                &field("gt_boxes"),
            )?;
            let n_gt = boxes_b.len();
            let ids_b = strings(at(&gt_ids, b).as_ref(), &field("gt_ids"), n_gt)?
                .unwrap_or_else(|| (0..n_gt).map(|i| i.to_string()).collect());
            let classes_b = strings(at(&gt_classes, b).as_ref(), &field("gt_classes"), n_gt)?;
            let polys_b = polygons(at(&gt_polygons, b).as_ref(), &field("gt_polygons"), n_gt)?;
            let poses_b = match at(&gt_poses_all, b).filter(|p| !p.is_none()) {
                Some(p) => gt_poses(&p, &field("gt_poses"), n_gt, &times)?,
                None => vec![Vec::new(); n_gt],
            };
            let ground_truth: Vec<GroundTruth> = (0..n_gt)
                .map(|i| GroundTruth {
                    id: ids_b[i].clone(),
                    class: classes_b.as_ref().map(|c| c[i].clone()),
                    bbox: boxes_b[i],
                    boundary: polys_b[i].clone().map(Boundary::Polygon),
                    poses: poses_b[i].clone(),
                })
                .collect();
            // Detections: boxes, polygons or both, scores required.
            let det_boxes_b = match at(&det_boxes, b).filter(|d| !d.is_none()) {
                Some(d) => Some(boxes(
                    &floats2(&d, &field("det_boxes"), "a [M, 5] array")?,
                    &field("det_boxes"),
                )?),
                None => None,
            };
            let scores_b: Vec<f64> = match at(&det_scores, b).filter(|s| !s.is_none()) {
                Some(s) => {
                    let s: PyArrayLike1<'_, f64, AllowTypeChange> = s.extract().map_err(|_| {
                        bad(format!("{}: expected a 1-D array of scores", field("det_scores")))
                    })?;
                    s.as_array().to_vec()
                }
                None => Vec::new(),
            };
            let n_det = scores_b.len();
            for (r, s) in scores_b.iter().enumerate() {
                if !(0.0..=1.0).contains(s) {
                    return Err(bad(format!(
                        "{} row {r}: score is {s} (expected a number in [0, 1])",
                        field("det_scores")
                    )));
                }
            }
            let det_polys_b =
                polygons(at(&det_polygons, b).as_ref(), &field("det_polygons"), n_det)?;
            if let Some(d) = &det_boxes_b
                && d.len() != n_det
            {
                return Err(bad(format!(
                    "{}: {} rows but {} has {n_det} scores",
                    field("det_boxes"),
                    d.len(),
                    field("det_scores")
                )));
            }
            let det_classes_b =
                strings(at(&det_classes, b).as_ref(), &field("det_classes"), n_det)?;
            let objects_b: Option<Vec<i64>> = match at(&det_objects, b).filter(|o| !o.is_none()) {
                Some(o) => {
                    let o: PyArrayLike1<'_, i64, AllowTypeChange> = o.extract().map_err(|_| {
                        bad(format!(
                            "{}: expected a 1-D integer array (-1: none)",
                            field("det_objects")
                        ))
                    })?;
                    let o = o.as_array().to_vec();
                    if o.len() != n_det {
                        return Err(bad(format!(
                            "{}: {} items for {n_det} detections",
                            field("det_objects"),
                            o.len()
                        )));
                    }
                    Some(o)
                }
                None => None,
            };
            let mut detections = Vec::with_capacity(n_det);
            for r in 0..n_det {
                let bbox = det_boxes_b.as_ref().map(|d| d[r]);
                let shape = match (bbox, det_polys_b[r].clone()) {
                    (Some(bx), None) => DetectionShape::Box(bx),
                    (Some(bx), Some(p)) => DetectionShape::Both(bx, Boundary::Polygon(p)),
                    (None, Some(p)) => DetectionShape::Boundary(Boundary::Polygon(p)),
                    (None, None) => {
                        return Err(bad(format!(
                            "detection {r} of frame {b}: neither det_boxes nor det_polygons gives it a shape"
                        )));
                    }
                };
                let object = match objects_b.as_ref().map(|o| o[r]) {
                    None | Some(-1) => None,
                    Some(i) if i >= 0 => Some(i as usize),
                    Some(i) => {
                        return Err(bad(format!(
                            "{} row {r}: {i} (expected a ground-truth index, or -1)",
                            field("det_objects")
                        )));
                    }
                };
                detections.push(Detection {
                    score: scores_b[r],
                    shape,
                    object,
                    class: det_classes_b.as_ref().map(|c| c[r].clone()),
                });
            }
            let (length_m, width_m) = sizes[b];
            let poses =
                times.iter().zip(&ego[b]).map(|(&t_s, &pose)| TimedPose { t_s, pose }).collect();
            let frame = Frame::new(
                ids[b].clone(),
                Ego { length_m, width_m, poses },
                ground_truth,
                detections,
            )
            .map_err(|e| bad(format!("frame {b} ({:?}): {e}", ids[b])))?;
            if let (Some(levels), Some(given)) = (&mut levels, &gt_levels) {
                let l: PyArrayLike1<'_, u8, AllowTypeChange> =
                    given[b].extract().map_err(|_| {
                        bad(format!("{}: expected a 1-D array of 1 and 2", field("gt_levels")))
                    })?;
                let l = l.as_array().to_vec();
                if l.len() != n_gt || l.iter().any(|&v| v != 1 && v != 2) {
                    return Err(bad(format!(
                        "{}: expected {n_gt} levels, each 1 or 2",
                        field("gt_levels")
                    )));
                }
                levels.push(l);
            }
            frames.push(frame);
        }
        Ok(Frames { frames, levels })
    }
}
