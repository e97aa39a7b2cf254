//! Reading `egolab.frames/1`, streaming: frames are parsed, checked and handed over one at a
//! time, so a file of any size costs one frame's JSON tree plus what the caller keeps.

mod convert;
mod file;

use crate::error::FramesError;
use crate::fast;
use crate::json::{self, Json};
use crate::spec::{self, FRAME, Type};
use crate::split::{Item, Located, Splitter};
use convert::convert_frame;
use egolab_metrics::Frame;
use file::FileCheck;
use std::collections::BTreeMap;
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

/// Counts the frames of a frames file without parsing them (only the file's top level is
/// walked): what a shard of an evaluation needs to know its range. Syntax errors of the top
/// level are errors here too; a frame's own problems are not looked at.
pub fn count_frames<R: Read>(input: R) -> Result<usize, FramesError> {
    let mut n = 0;
    Splitter::new(input).run(|item| {
        if let Item::Frame(_) = item {
            n += 1;
        }
        Ok(())
    })?;
    Ok(n)
}

/// Reads a frames file from `input` streaming, on `threads` threads: the file is cut into
/// frames on one, each frame is parsed, checked and passed through `map` (with its index in
/// the file) on the others, and `consume` receives the mapped frames in file order on the
/// calling thread.
///
/// Frames are handed over until the first problem; the rest of the file is still checked, so
/// that every problem is reported, but no further frame reaches `consume`. With any problem
/// the result is [`FramesError::Invalid`] and what `consume` received must be discarded.
/// Memory holds the frames in flight (a few per thread) and what `consume` keeps.
pub fn read_frames_with<R, T>(
    input: R,
    threads: usize,
    map: impl Fn(usize, Frame) -> T + Sync,
    mut consume: impl FnMut(T),
) -> Result<usize, FramesError>
where
    R: Read + Send,
    T: Send,
{
    if threads <= 1 {
        let mut index = 0;
        return read_frames(input, |frame| {
            consume(map(index, frame));
            index += 1;
        });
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
                    let result = parse_frame(index, &raw).map(|p| p.map(|f| map(index, f)));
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

/// A problem of one frame, before the file's check names the frame.
#[derive(Debug)]
struct FrameProblem {
    /// The object it is in (`ground truth "car-3"`, `detection 2`), if any.
    object: Option<String>,
    /// The field inside that object (or the frame).
    field: String,
    /// What is wrong.
    message: String,
}

/// A frame's problems.
type FrameProblems = Vec<FrameProblem>;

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
                FrameProblem { object, field, message }
            })
            .collect()
    });
    Ok(Parsed { id, label, value })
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
            let two = read_frames_with(bytes.as_slice(), 3, |_, f| f, drop);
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
