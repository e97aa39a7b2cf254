//! Reading `egolab.frames/1`, streaming: frames are parsed, checked and handed over one at a
//! time, so a file of any size costs one frame's JSON tree plus what the caller keeps.

use crate::error::{FramesError, Problem};
use crate::fast;
use crate::json::{self, Json};
use crate::spec::{self, FORMAT, FRAME, Type};
use crate::split::{Item, Located, Splitter};
use egolab_geom::{Box2, GeomError, PointSet, Polygon, Pose2, Vec2};
use egolab_metrics::{
    Boundary, Detection, DetectionShape, Ego, Frame, GroundTruth, MetricsError, TimedPose,
};
use std::collections::{BTreeMap, HashSet};
use std::io::Read;
use std::sync::{Mutex, mpsc};

/// At most this many problems are kept; the rest are counted.
pub const MAX_PROBLEMS: usize = 200;

/// Frames waiting for a worker, per worker.
const QUEUE_PER_THREAD: usize = 16;

/// Reads a frames file from `input`, calling `on_frame` with each valid frame in file order.
/// See [`read_frames_with`]; this one works on the calling thread alone.
pub fn read_frames<R: Read>(
    input: R,
    mut on_frame: impl FnMut(Frame),
) -> Result<usize, FramesError> {
    let mut file = FileCheck::default();
    let mut splitter = Splitter::new(input);
    splitter.run(|item| {
        match item {
            Item::Frame(raw) => {
                let index = file.n_frames;
                file.n_frames += 1;
                let parsed = parse_frame(index, &raw)?;
                if let Some(frame) = file.accept(parsed) {
                    on_frame(frame);
                }
            }
            other => file.top_level(other),
        }
        Ok(())
    })?;
    file.finish()
}

/// Reads a frames file from `input` streaming, on `threads` threads: the file is cut into
/// frames on one, each frame is parsed, checked and passed through `map` on the others, and
/// `consume` receives the mapped frames in file order on the calling thread.
///
/// Frames are handed over until the first problem; the rest of the file is still checked, so
/// that every problem is reported, but no further frame reaches `consume`. With any problem
/// the result is [`FramesError::Invalid`] and what `consume` received must be discarded.
/// Memory holds the frames in flight (a few per thread) and what `consume` keeps.
pub fn read_frames_with<R, T>(
    input: R,
    threads: usize,
    map: impl Fn(Frame) -> T + Sync,
    mut consume: impl FnMut(T),
) -> Result<usize, FramesError>
where
    R: Read + Send,
    T: Send,
{
    if threads <= 1 {
        return read_frames(input, |frame| consume(map(frame)));
    }
    let (work_tx, work_rx) = mpsc::sync_channel::<(usize, Located)>(threads * QUEUE_PER_THREAD);
    let work_rx = Mutex::new(work_rx);
    let (done_tx, done_rx) =
        mpsc::sync_channel::<(usize, Result<Parsed<T>, FramesError>)>(threads * QUEUE_PER_THREAD);
    std::thread::scope(|scope| {
        let splitter = scope.spawn(move || {
            let mut top = Vec::new();
            let mut index = 0;
            let run = Splitter::new(input).run(|item| {
                match item {
                    Item::Frame(raw) => {
                        // A closed channel means the reader gave up; stop quietly.
                        let _ = work_tx.send((index, raw));
                        index += 1;
                    }
                    other => top.push(other),
                }
                Ok(())
            });
            (run, top)
        });
        for _ in 0..threads {
            let done_tx = done_tx.clone();
            let (work_rx, map) = (&work_rx, &map);
            scope.spawn(move || {
                loop {
                    let next = work_rx.lock().map(|rx| rx.recv());
                    let Ok(Ok((index, raw))) = next else { break };
                    let result = parse_frame(index, &raw).map(|p| p.map(map));
                    if done_tx.send((index, result)).is_err() {
                        break;
                    }
                }
            });
        }
        drop(done_tx);
        let mut file = FileCheck::default();
        let mut waiting: BTreeMap<usize, Result<Parsed<T>, FramesError>> = BTreeMap::new();
        let mut fatal: Option<FramesError> = None;
        for (index, result) in done_rx {
            waiting.insert(index, result);
            while let Some(result) = waiting.remove(&file.n_frames) {
                file.n_frames += 1;
                match result {
                    Ok(parsed) => {
                        if let Some(mapped) = file.accept(parsed) {
                            consume(mapped);
                        }
                    }
                    Err(e) => {
                        fatal.get_or_insert(e);
                    }
                }
            }
        }
        let (run, top) = splitter
            .join()
            .map_err(|_| FramesError::Io(std::io::Error::other("the frames splitter panicked")))?;
        // A broken frame lies before wherever the splitter stopped, so its error comes first,
        // as when reading on one thread.
        if let Some(e) = fatal {
            return Err(e);
        }
        run?;
        for item in top {
            file.top_level(item);
        }
        file.finish()
    })
}

/// A frame's problems: `(object, field, message)` each.
type FrameProblems = Vec<(Option<String>, String, String)>;

/// One frame, parsed and checked: the value, or its problems. `id` is the frame's id when it
/// has a usable one (for the file-wide duplicate check).
struct Parsed<T> {
    id: Option<String>,
    label: String,
    value: Result<T, FrameProblems>,
}

impl<T> Parsed<T> {
    fn map<U>(self, f: impl FnOnce(T) -> U) -> Parsed<U> {
        Parsed { id: self.id, label: self.label, value: self.value.map(f) }
    }
}

/// Parses and checks one frame on its own (anything file-wide is [`FileCheck`]'s).
fn parse_frame(index: usize, raw: &Located) -> Result<Parsed<Frame>, FramesError> {
    if let Some(frame) = fast::parse_frame(&raw.bytes) {
        let id = frame.id().to_owned();
        return Ok(Parsed { label: format!("frame {id:?}"), id: Some(id), value: Ok(frame) });
    }
    parse_frame_in_full(index, raw)
}

/// The general path: parse into a tree, check it against the declaration, convert it, and
/// locate every problem.
fn parse_frame_in_full(index: usize, raw: &Located) -> Result<Parsed<Frame>, FramesError> {
    let json = json::parse(&raw.bytes).map_err(|e| raw.syntax(e))?;
    let id = json.get("id").and_then(Json::as_str).map(str::to_owned);
    let label = match &id {
        Some(id) => format!("frame {id:?}"),
        None => format!("frame {index}"),
    };
    let mut mismatches = Vec::new();
    spec::check(&json, &Type::Object(&FRAME), "", &mut mismatches);
    let value = if mismatches.is_empty() { convert_frame(&json) } else { Err(mismatches) };
    let value = value.map_err(|found| {
        found
            .into_iter()
            .map(|(path, message)| {
                let (object, field) = locate(&json, &path);
                (object, field, message)
            })
            .collect()
    });
    Ok(Parsed { id, label, value })
}

/// The file-wide part of validation: the top-level keys, duplicate frame ids, the problem list.
#[derive(Default)]
struct FileCheck {
    problems: Vec<Problem>,
    total: usize,
    n_frames: usize,
    ids: HashSet<String>,
    keys: Vec<String>,
}

impl FileCheck {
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

    /// Records a frame's problems; gives the frame back while the file has none.
    fn accept<T>(&mut self, parsed: Parsed<T>) -> Option<T> {
        let duplicate = parsed.id.as_ref().is_some_and(|id| !self.ids.insert(id.clone()));
        if duplicate {
            self.problem(
                Some(parsed.label.clone()),
                None,
                "id".into(),
                "duplicate frame id".into(),
            );
        }
        match parsed.value {
            Ok(value) => (self.total == 0).then_some(value),
            Err(found) => {
                for (object, field, message) in found {
                    self.problem(Some(parsed.label.clone()), object, field, message);
                }
                None
            }
        }
    }

    fn top_level(&mut self, item: Item) {
        let key = match &item {
            Item::Entry { key, .. } => key.clone(),
            Item::FramesArray => "frames".to_owned(),
            Item::Frame(_) => return,
        };
        if self.keys.contains(&key) {
            self.problem(None, None, key, "duplicate key".into());
            return;
        }
        self.keys.push(key.clone());
        let Item::Entry { value, .. } = item else { return };
        let mut found = Vec::new();
        match (key.as_str(), json::parse(&value.bytes)) {
            (_, Err(e)) => {
                let (line, column) = value.position(e.offset);
                found.push((key.clone(), format!("line {line}, column {column}: {}", e.message)));
            }
            ("format", Ok(v)) => spec::check(&v, &Type::Const(FORMAT), "format", &mut found),
            ("frames", Ok(v)) => found.push((
                "frames".into(),
                format!("expected an array of frames, found {}", v.type_name()),
            )),
            (_, Ok(_)) => {
                found.push((key.clone(), "unknown field, expected one of: format, frames".into()))
            }
        }
        for (field, message) in found {
            self.problem(None, None, field, message);
        }
    }

    fn finish(mut self) -> Result<usize, FramesError> {
        for field in ["format", "frames"] {
            if !self.keys.iter().any(|k| k == field) {
                self.problem(None, None, field.into(), "missing required field".into());
            }
        }
        if self.total > 0 {
            return Err(FramesError::Invalid { problems: self.problems, total: self.total });
        }
        Ok(self.n_frames)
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
        .map(|a| a.iter().filter_map(|p| p.as_point().map(|(x, y)| Vec2::new(x, y))).collect())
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Both paths on one frame's text.
    fn both(text: &str) -> (Option<Frame>, Result<Frame, FrameProblems>) {
        let raw = Located { bytes: text.as_bytes().to_vec(), line: 1, column: 1 };
        (fast::parse_frame(text.as_bytes()), parse_frame_in_full(0, &raw).unwrap().value)
    }

    #[test]
    fn the_fast_path_builds_what_the_general_path_builds() {
        let example = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../examples/frames.json"
        ))
        .unwrap();
        let mut n = 0;
        Splitter::new(example.as_bytes())
            .run(|item| {
                if let Item::Frame(raw) = item {
                    let text = String::from_utf8(raw.bytes).unwrap();
                    let (fast, full) = both(&text);
                    assert_eq!(fast.as_ref(), Some(full.as_ref().unwrap()));
                    n += 1;
                }
                Ok(())
            })
            .unwrap();
        assert_eq!(n, 1);
        // Spacing, key order, integers, -0, exponents, optional fields left out.
        let text = r#" { "ego" : {"poses":[{"theta":-0,"t":0,"y":1e-3,"x":2E2}],"width":0,"length":4.5},
            "id":"f", "detections":[{"box":{"theta":0,"width":1,"length":2,"y":0,"x":1},"score":1}] } "#;
        let (fast, full) = both(text);
        assert_eq!(fast.as_ref(), Some(full.as_ref().unwrap()));
    }

    #[test]
    fn the_fast_path_leaves_anything_unusual_to_the_general_path() {
        let ego =
            r#""ego": {"length": 1, "width": 1, "poses": [{"t": 0, "x": 0, "y": 0, "theta": 0}]}"#;
        for text in [
            format!(r#"{{"id": "f", {ego}, "extra": 1}}"#),
            format!(r#"{{"id": "f", "id": "g", {ego}}}"#),
            format!(r#"{{"id": "f\u0041", {ego}}}"#),
            format!(r#"{{"id": 3, {ego}}}"#),
            format!(r#"{{{ego}}}"#),
            format!(
                r#"{{"id": "f", {ego}, "detections": [{{"score": 1.5, "box": {{"x": 0, "y": 0, "length": 1, "width": 1, "theta": 0}}}}]}}"#
            ),
            format!(r#"{{"id": "f", {ego}, "detections": [{{"score": 0.5}}]}}"#),
            format!(
                r#"{{"id": "f", {ego}, "ground_truth": [{{"id": "g", "box": {{"x": 0, "y": 0, "length": -1, "width": 1, "theta": 0}}}}]}}"#
            ),
            format!(
                r#"{{"id": "f", {ego}, "ground_truth": [{{"id": "g", "box": {{"x": 0, "y": 0, "length": 1, "width": 1, "theta": 0}}, "boundary": {{"polygon": [[0, 0], [1, 1], [1, 0], [0, 1]]}}}}]}}"#
            ),
        ] {
            assert!(fast::parse_frame(text.as_bytes()).is_none(), "{text}");
        }
    }
}

#[cfg(test)]
mod robustness {
    use super::*;

    /// Bytes of a valid file, mutated at random (deleted, duplicated, replaced by JSON's own
    /// punctuation or digits), must give a result or an error, never a panic, on one thread or
    /// several; and a file that still reads must read the same on both.
    #[test]
    fn mutated_files_never_panic() {
        let example =
            std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/frames.json"))
                .unwrap();
        let alphabet = b"{}[]\",:0123456789.-eE tfnul\\x";
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = |bound: usize| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state % bound as u64) as usize
        };
        let (mut ok, mut failed) = (0, 0);
        for _ in 0..2000 {
            let mut bytes = example.clone();
            for _ in 0..1 + next(4) {
                let at = next(bytes.len());
                match next(3) {
                    0 => {
                        bytes.remove(at);
                    }
                    1 => bytes.insert(at, bytes[at]),
                    _ => bytes[at] = alphabet[next(alphabet.len())],
                }
            }
            let one = read_frames(bytes.as_slice(), drop);
            let two = read_frames_with(bytes.as_slice(), 3, |f| f, drop);
            match (&one, &two) {
                (Ok(a), Ok(b)) => {
                    assert_eq!(a, b);
                    ok += 1;
                }
                (Err(a), Err(b)) => {
                    assert_eq!(a.to_string(), b.to_string());
                    failed += 1;
                }
                _ => panic!("one thread and three disagree: {one:?} vs {two:?}"),
            }
        }
        // Both outcomes must occur, or the mutations test nothing.
        assert!(ok > 30 && failed > 700, "{ok} read, {failed} rejected");
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_stack_overflow() {
        let deep = format!(
            r#"{{"format": "egolab.frames/1", "frames": [{}{}]}}"#,
            "[".repeat(100_000),
            "]".repeat(100_000)
        );
        assert!(matches!(read_frames(deep.as_bytes(), drop), Err(FramesError::Syntax { .. })));
    }
}
