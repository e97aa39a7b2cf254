//! Reading `egolab.frames/1`, streaming: frames are parsed, checked and handed over one at a
//! time, so a file of any size costs one frame's JSON tree plus what the caller keeps.

use crate::error::{FramesError, Problem};
use crate::json::Json;
use crate::spec::{self, FORMAT, FRAME, Type};
use egolab_geom::{Box2, GeomError, PointSet, Polygon, Pose2, Vec2};
use egolab_metrics::{
    Boundary, Detection, DetectionShape, Ego, Frame, GroundTruth, MetricsError, TimedPose,
};
use serde::de::{DeserializeSeed, Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor};
use std::collections::HashSet;
use std::fmt;
use std::io::Read;

/// At most this many problems are kept; the rest are counted.
pub const MAX_PROBLEMS: usize = 200;

/// Reads a frames file from `reader`, calling `on_frame` with each valid frame in file order
/// until the first problem; then the rest of the file is still checked, so that every
/// problem is reported, but no further frame is handed over.
///
/// Returns the number of frames. With any problem the result is [`FramesError::Invalid`] and
/// what `on_frame` received must be discarded.
pub fn read_frames<R: Read>(input: R, on_frame: impl FnMut(Frame)) -> Result<usize, FramesError> {
    let mut reader =
        Reader { on_frame, problems: Vec::new(), total: 0, n_frames: 0, ids: HashSet::new() };
    let mut de =
        serde_json::Deserializer::from_reader(std::io::BufReader::with_capacity(1 << 20, input));
    let seen = de.deserialize_map(FileVisitor { reader: &mut reader }).map_err(syntax)?;
    de.end().map_err(syntax)?;
    for (field, present) in [("format", seen.0), ("frames", seen.1)] {
        if !present {
            reader.problem(None, None, field.to_owned(), "missing required field".to_owned());
        }
    }
    if reader.total > 0 {
        return Err(FramesError::Invalid { problems: reader.problems, total: reader.total });
    }
    Ok(reader.n_frames)
}

fn syntax(err: serde_json::Error) -> FramesError {
    if err.is_io() {
        return FramesError::Io(std::io::Error::other(err));
    }
    let full = err.to_string();
    let suffix = format!(" at line {} column {}", err.line(), err.column());
    let message = full.strip_suffix(&suffix).unwrap_or(&full).to_owned();
    FramesError::Syntax { line: err.line(), column: err.column(), message }
}

struct Reader<F> {
    on_frame: F,
    problems: Vec<Problem>,
    total: usize,
    n_frames: usize,
    ids: HashSet<String>,
}

impl<F: FnMut(Frame)> Reader<F> {
    fn problem(
        &mut self,
        frame: Option<String>,
        object: Option<String>,
        field: String,
        message: String,
    ) {
        self.total += 1;
        if self.problems.len() < MAX_PROBLEMS {
            self.problems.push(Problem { frame, object, field, message });
        }
    }

    fn frame(&mut self, index: usize, json: &Json) {
        self.n_frames += 1;
        let label = match json.get("id").and_then(Json::as_str) {
            Some(id) => format!("frame {id:?}"),
            None => format!("frame {index}"),
        };
        let mut mismatches = Vec::new();
        spec::check(json, &Type::Object(&FRAME), "", &mut mismatches);
        if let Some(id) = json.get("id").and_then(Json::as_str)
            && !self.ids.insert(id.to_owned())
        {
            mismatches.push(("id".to_owned(), "duplicate frame id".to_owned()));
        }
        if mismatches.is_empty() {
            match convert_frame(json) {
                Ok(frame) => {
                    if self.total == 0 {
                        (self.on_frame)(frame);
                    }
                    return;
                }
                Err(found) => mismatches = found,
            }
        }
        for (path, message) in mismatches {
            let (object, field) = locate(json, &path);
            self.problem(Some(label.clone()), object, field, message);
        }
    }
}

/// Splits a path inside a frame into the object it names (`ground truth "car-3"`,
/// `detection 2`) and the field inside that object.
fn locate(frame: &Json, path: &str) -> (Option<String>, String) {
    for (list, what) in [("ground_truth", "ground truth"), ("detections", "detection")] {
        let Some(rest) = path.strip_prefix(list).and_then(|r| r.strip_prefix('[')) else {
            continue;
        };
        let Some((index, field)) = rest.split_once(']') else { continue };
        let Ok(i) = index.parse::<usize>() else { continue };
        let field = field.strip_prefix('.').unwrap_or(field).to_owned();
        let id = frame
            .get(list)
            .and_then(Json::as_array)
            .and_then(|a| a.get(i))
            .and_then(|o| o.get("id"))
            .and_then(Json::as_str);
        let object = match (what, id) {
            ("ground truth", Some(id)) => format!("ground truth {id:?}"),
            _ => format!("{what} {i}"),
        };
        return (Some(object), field);
    }
    (None, path.to_owned())
}

/// `(found format, found frames)`.
struct FileVisitor<'r, F> {
    reader: &'r mut Reader<F>,
}

impl<'de, F: FnMut(Frame)> Visitor<'de> for FileVisitor<'_, F> {
    type Value = (bool, bool);

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "an object with \"format\": {FORMAT:?} and \"frames\"")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<(bool, bool), A::Error> {
        let (mut format, mut frames) = (false, false);
        while let Some(key) = map.next_key::<String>()? {
            match key.as_str() {
                "format" | "frames"
                    if (key == "format" && format) || (key == "frames" && frames) =>
                {
                    self.reader.problem(None, None, key.clone(), "duplicate key".to_owned());
                    map.next_value::<IgnoredAny>()?;
                }
                "format" => {
                    format = true;
                    let value: Json = map.next_value()?;
                    let mut found = Vec::new();
                    spec::check(&value, &Type::Const(FORMAT), "format", &mut found);
                    for (field, message) in found {
                        self.reader.problem(None, None, field, message);
                    }
                }
                "frames" => {
                    frames = true;
                    map.next_value_seed(FramesSeed { reader: &mut *self.reader })?;
                }
                _ => {
                    self.reader.problem(
                        None,
                        None,
                        key,
                        "unknown field, expected one of: format, frames".to_owned(),
                    );
                    map.next_value::<IgnoredAny>()?;
                }
            }
        }
        Ok((format, frames))
    }
}

struct FramesSeed<'r, F> {
    reader: &'r mut Reader<F>,
}

impl<'de, F: FnMut(Frame)> DeserializeSeed<'de> for FramesSeed<'_, F> {
    type Value = ();

    fn deserialize<D: Deserializer<'de>>(self, deserializer: D) -> Result<(), D::Error> {
        deserializer.deserialize_seq(self)
    }
}

impl<'de, F: FnMut(Frame)> Visitor<'de> for FramesSeed<'_, F> {
    type Value = ();

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("an array of frames")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        let mut index = 0;
        while let Some(frame) = seq.next_element::<Json>()? {
            self.reader.frame(index, &frame);
            index += 1;
        }
        Ok(())
    }
}

// The conversion below runs only on frames that passed the type check, so the `?`s on types
// never fire; they keep it total all the same.

type Found = Vec<(String, String)>;

fn num(json: &Json, key: &str) -> f64 {
    json.get(key).and_then(Json::as_f64).unwrap_or(0.0)
}

fn pose(json: &Json) -> TimedPose {
    TimedPose {
        t_s: num(json, "t"),
        pose: Pose2::new(num(json, "x"), num(json, "y"), num(json, "theta")),
    }
}

fn poses(json: Option<&Json>) -> Vec<TimedPose> {
    json.and_then(Json::as_array).map(|a| a.iter().map(pose).collect()).unwrap_or_default()
}

fn bbox(json: &Json, path: &str, found: &mut Found) -> Option<Box2> {
    let b = json.get("box")?;
    match Box2::new(
        Vec2::new(num(b, "x"), num(b, "y")),
        num(b, "length"),
        num(b, "width"),
        num(b, "theta"),
    ) {
        Ok(b) => Some(b),
        Err(e) => {
            found.push((format!("{path}box"), e.to_string()));
            None
        }
    }
}

fn points(json: &Json) -> Vec<Vec2> {
    json.as_array()
        .map(|a| {
            a.iter()
                .filter_map(|p| match p.as_array() {
                    Some([x, y]) => Some(Vec2::new(x.as_f64()?, y.as_f64()?)),
                    _ => None,
                })
                .collect()
        })
        .unwrap_or_default()
}

fn boundary(json: &Json, path: &str, found: &mut Found) -> Option<Boundary> {
    let b = json.get("boundary")?;
    let (key, result): (&str, Result<Boundary, GeomError>) = if let Some(p) = b.get("polygon") {
        ("polygon", Polygon::new(&points(p)).map(Boundary::Polygon))
    } else {
        ("points", PointSet::new(points(b.get("points")?)).map(Boundary::Points))
    };
    match result {
        Ok(b) => Some(b),
        Err(e) => {
            found.push((format!("{path}boundary.{key}"), e.to_string()));
            None
        }
    }
}

fn text(json: &Json, key: &str) -> Option<String> {
    json.get(key).and_then(Json::as_str).map(str::to_owned)
}

fn convert_frame(json: &Json) -> Result<Frame, Found> {
    let mut found = Found::new();
    let ego_json = json.get("ego").ok_or_else(Found::new)?;
    let ego = Ego {
        length_m: num(ego_json, "length"),
        width_m: num(ego_json, "width"),
        poses: poses(ego_json.get("poses")),
    };
    let empty = Vec::new();
    let list = |key: &str| json.get(key).and_then(Json::as_array).unwrap_or(&empty);
    let mut ground_truth = Vec::new();
    for (i, g) in list("ground_truth").iter().enumerate() {
        let path = format!("ground_truth[{i}].");
        let bbox = bbox(g, &path, &mut found);
        let boundary = boundary(g, &path, &mut found);
        if let Some(bbox) = bbox {
            let gt_poses = poses(g.get("poses"));
            if let Some(message) = gt_times_problem(&gt_poses, &ego.poses) {
                found.push((format!("{path}{}", message.0), message.1));
            }
            ground_truth.push(GroundTruth {
                id: text(g, "id").unwrap_or_default(),
                class: text(g, "class"),
                bbox,
                boundary,
                poses: gt_poses,
            });
        }
    }
    let mut detections = Vec::new();
    for (i, d) in list("detections").iter().enumerate() {
        let path = format!("detections[{i}].");
        let shape = match (bbox(d, &path, &mut found), boundary(d, &path, &mut found)) {
            (Some(b), Some(p)) => DetectionShape::Both(b, p),
            (Some(b), None) => DetectionShape::Box(b),
            (None, Some(p)) => DetectionShape::Boundary(p),
            (None, None) => continue,
        };
        let object = match d.get("object_id").and_then(Json::as_str) {
            None => None,
            Some(id) => match ground_truth.iter().position(|g| g.id == id) {
                Some(index) => Some(index),
                None => {
                    found.push((
                        format!("{path}object_id"),
                        format!("{id:?} names no ground truth of this frame"),
                    ));
                    None
                }
            },
        };
        detections.push(Detection {
            score: num(d, "score"),
            shape,
            object,
            class: text(d, "class"),
        });
    }
    if !found.is_empty() {
        return Err(found);
    }
    Frame::new(text(json, "id").unwrap_or_default(), ego, ground_truth, detections)
        .map_err(|errors| errors.into_iter().map(|e| locate_metrics_error(&e)).collect())
}

/// The first way a ground truth's times fail to be the first times of the ego's list.
fn gt_times_problem(gt: &[TimedPose], ego: &[TimedPose]) -> Option<(String, String)> {
    if gt.len() > ego.len() {
        return Some((
            "poses".to_owned(),
            format!("has {} poses, more than the ego's {}", gt.len(), ego.len()),
        ));
    }
    gt.iter().zip(ego).enumerate().find(|(_, (g, e))| g.t_s != e.t_s).map(|(i, (g, e))| {
        (
            format!("poses[{i}].t"),
            format!("time {} is not the ego's time {} at this index", g.t_s, e.t_s),
        )
    })
}

fn locate_metrics_error(error: &MetricsError) -> (String, String) {
    let field = match error {
        MetricsError::EgoSize { field, .. } => format!("ego.{field}"),
        MetricsError::NoEgoPose => "ego.poses".to_owned(),
        MetricsError::FirstTimeNotZero { .. } => "ego.poses[0].t".to_owned(),
        MetricsError::TimesNotIncreasing { index, .. } => format!("ego.poses[{index}].t"),
        MetricsError::DuplicateGroundTruthId { gt_idx, .. } => format!("ground_truth[{gt_idx}].id"),
        MetricsError::GroundTruthTimes { gt_idx } => format!("ground_truth[{gt_idx}].poses"),
        MetricsError::ScoreOutOfRange { det_idx, .. } => format!("detections[{det_idx}].score"),
        MetricsError::UnknownObject { det_idx, .. } => format!("detections[{det_idx}].object_id"),
        _ => String::new(),
    };
    // The field carries the location; drop the index prefix the message repeats.
    let message = error.to_string();
    let message = match message.split_once(": ") {
        Some((head, rest)) if head.starts_with("ground truth") || head.starts_with("detection") => {
            rest.to_owned()
        }
        _ => message,
    };
    (field, message)
}
