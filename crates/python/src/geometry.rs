//! The metrics' geometry on arrays, row by row: `iou`, `sde`, `collides` (metrics.md's
//! definitions, through the same functions the evaluation calls).

use crate::arrays::{Floats2, POSE_FIELDS, bad, boxes, polygon, rows};
use egolab_geom::{Box2, Polygon, Pose2, Region, SolidBox, Vec2, ring_intersects_box};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PySequence;

/// A column of shapes: an `[N, 5]` box array, or a sequence of `[K, 2]` polygons.
enum Shapes {
    Boxes(Vec<Box2>),
    Polygons(Vec<Polygon>),
}

impl Shapes {
    fn read(value: &Bound<'_, PyAny>, name: &str) -> PyResult<Shapes> {
        if let Ok(array) = value.extract::<Floats2<'_>>() {
            return Ok(Shapes::Boxes(boxes(&array, name)?));
        }
        let seq = value.cast::<PySequence>().map_err(|_| {
            bad(format!("{name}: expected an [N, 5] box array or a sequence of [K, 2] polygons"))
        })?;
        let polygons = seq
            .try_iter()?
            .enumerate()
            .map(|(r, item)| {
                let at = format!("{name} row {r}");
                let array: Floats2<'_> = item?
                    .extract()
                    .map_err(|_| bad(format!("{at}: expected a [K, 2] array of vertices")))?;
                polygon(&array, &at)
            })
            .collect::<PyResult<_>>()?;
        Ok(Shapes::Polygons(polygons))
    }

    fn len(&self) -> usize {
        match self {
            Shapes::Boxes(b) => b.len(),
            Shapes::Polygons(p) => p.len(),
        }
    }

    fn region(&self, i: usize) -> Region<'_> {
        match self {
            Shapes::Boxes(b) => Region::Box(&b[i]),
            Shapes::Polygons(p) => Region::Polygon(&p[i]),
        }
    }

    /// The points SDE and the collision test see: a polygon's vertices, a box's corners.
    fn points(&self, i: usize) -> std::borrow::Cow<'_, [Vec2]> {
        match self {
            Shapes::Boxes(b) => std::borrow::Cow::Owned(b[i].corners().to_vec()),
            Shapes::Polygons(p) => std::borrow::Cow::Borrowed(p[i].vertices()),
        }
    }
}

fn same_length(a: &Shapes, b: &Shapes, names: (&str, &str)) -> PyResult<usize> {
    if a.len() != b.len() {
        return Err(bad(format!(
            "{} has {} rows, {} has {} (expected one pair per row)",
            names.0,
            a.len(),
            names.1,
            b.len()
        )));
    }
    Ok(a.len())
}

/// Poses from `None` (the origin for every row), one `(x, y, heading)` or an `[N, 3]` array.
fn poses(value: Option<&Bound<'_, PyAny>>, n: usize) -> PyResult<Vec<Pose2>> {
    let Some(value) = value.filter(|v| !v.is_none()) else { return Ok(vec![Pose2::ORIGIN; n]) };
    if let Ok((x, y, h)) = value.extract::<(f64, f64, f64)>()
        && [x, y, h].iter().all(|v| v.is_finite())
    {
        return Ok(vec![Pose2::new(x, y, h); n]);
    }
    let array: Floats2<'_> = value
        .extract()
        .map_err(|_| bad("ego_pose: expected (x, y, heading) or an [N, 3] array"))?;
    let rows = rows(&array, "ego_pose", POSE_FIELDS, &[])?;
    if rows.len() != n {
        return Err(bad(format!("ego_pose: {} rows for {n} pairs", rows.len())));
    }
    Ok(rows.into_iter().map(|[x, y, h]| Pose2::new(x, y, h)).collect())
}

/// IoU of each row's two shapes; NaN where their union has no area (metrics.md, exact
/// rule 2: undefined).
#[pyfunction]
pub fn iou<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (a, b) = (Shapes::read(a, "a")?, Shapes::read(b, "b")?);
    let n = same_length(&a, &b, ("a", "b"))?;
    let out: Vec<f64> = py.detach(|| {
        (0..n).map(|i| egolab_geom::iou(a.region(i), b.region(i)).unwrap_or(f64::NAN)).collect()
    });
    Ok(out.into_pyarray(py))
}

/// SDE of each row's detection against its ground truth, seen from the ego pose: `[N, 3]`
/// columns SDE, SDE_lat, SDE_lon (metrics.md "Support distance error").
#[pyfunction]
#[pyo3(signature = (gt, det, ego_pose=None))]
pub fn sde<'py>(
    py: Python<'py>,
    gt: &Bound<'py, PyAny>,
    det: &Bound<'py, PyAny>,
    ego_pose: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (gt, det) = (Shapes::read(gt, "gt")?, Shapes::read(det, "det")?);
    let n = same_length(&gt, &det, ("gt", "det"))?;
    let ego = poses(ego_pose, n)?;
    let out: Vec<f64> = py.detach(|| {
        (0..n)
            .flat_map(|i| {
                let s = egolab_metrics::sde(&gt.points(i), &det.points(i), ego[i]);
                [s.value(), s.lat, s.lon]
            })
            .collect()
    });
    let array = numpy::ndarray::Array2::from_shape_vec((n, 3), out).expect("n rows of 3");
    Ok(array.into_pyarray(py))
}

/// Whether each row's shape overlaps its ego box (closed sets: touching collides), as the
/// collision test sees them (metrics.md "Collision"); the ego boxes as given (scale them by
/// `1 + ego_scale` for the paper's test).
#[pyfunction]
pub fn collides<'py>(
    py: Python<'py>,
    ego_boxes: &Bound<'py, PyAny>,
    shapes: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<bool>>> {
    let ego = Shapes::read(ego_boxes, "ego_boxes")?;
    let Shapes::Boxes(ego) = ego else {
        return Err(bad("ego_boxes: expected an [N, 5] box array"));
    };
    let shapes = Shapes::read(shapes, "shapes")?;
    let n = shapes.len();
    if ego.len() != n {
        return Err(bad(format!(
            "ego_boxes has {} rows, shapes has {n} (expected one pair per row)",
            ego.len()
        )));
    }
    let out: Vec<bool> = py.detach(|| {
        (0..n).map(|i| ring_intersects_box(&shapes.points(i), &SolidBox::new(&ego[i]))).collect()
    });
    Ok(out.into_pyarray(py))
}
