//! Waymo Open Dataset v1 `Objects` files (`metrics.proto`, `label.proto`): the ground truth
//! and predictions that the official metrics tool (`compute_detection_metrics_main`) reads.
//!
//! Only the fields egolab uses are declared (prost derives, so no protoc at build time);
//! protobuf skips the others. The file is one `Objects` message, whose field 1 repeats
//! `Object`: it is read one object at a time, so memory holds the compact boxes, not the
//! file's messages.
//!
//! Boxes are in the vehicle frame of their frame already (x forward, y left, z up; `heading`
//! counter-clockwise from +x): the bird's-eye box is `(center_x, center_y, length, width,
//! heading)`. A frame is a `(context_name, frame_timestamp_micros)` pair; a context's frames
//! form a sequence, the labels' `id` follows an object across it. The ego's poses are not in
//! these files: with `--poses` (a CSV, [`read_poses`]) SDE@t is computed, without it t = 0
//! only.
//!
//! # Difficulty
//! Waymo's detection metrics count a ground truth of `detection_difficulty_level` above the
//! breakdown's level as neither a miss nor, when matched, a false positive's cause: "don't
//! care". egolab's frames have no such flag, so [`Difficulty::Level1`] drops the LEVEL_2
//! ground truths (a detection of one then counts as a false positive), and
//! [`Difficulty::Level2`] (the default, Waymo's headline breakdown) keeps all. A label's
//! level is its `detection_difficulty_level` (UNKNOWN counts as LEVEL_1), raised to LEVEL_2
//! when it has at most five lidar points (`num_lidar_points_in_box`, when set), Waymo's
//! published definition.

use crate::DatasetError;
use crate::timeline::{Cuboid, Detected, Instant, Labelled, Sequence};
use egolab_geom::Pose2;
use prost::Message;
use std::collections::{BTreeMap, HashMap};
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};

/// `waymo.open_dataset.Object`, the fields egolab reads.
#[derive(Clone, PartialEq, Message)]
pub struct Object {
    /// The label: box, type, id, difficulty.
    #[prost(message, optional, tag = "1")]
    pub object: Option<Label>,
    /// The confidence; 1 for ground truths (the proto's default).
    #[prost(float, optional, tag = "2")]
    pub score: Option<f32>,
    /// `Context.name`.
    #[prost(string, optional, tag = "4")]
    pub context_name: Option<String>,
    /// `Frame.timestamp_micros`.
    #[prost(int64, optional, tag = "5")]
    pub frame_timestamp_micros: Option<i64>,
}

/// `waymo.open_dataset.Label`, the fields egolab reads.
#[derive(Clone, PartialEq, Message)]
pub struct Label {
    /// The upright 3-D box.
    #[prost(message, optional, tag = "1")]
    pub r#box: Option<LabelBox>,
    /// `Label.Type`: 0 unknown, 1 vehicle, 2 pedestrian, 3 sign, 4 cyclist.
    #[prost(int32, optional, tag = "3")]
    pub r#type: Option<i32>,
    /// The object's id, stable across a context's frames.
    #[prost(string, optional, tag = "4")]
    pub id: Option<String>,
    /// `Label.DifficultyLevel` for detection: 0 unknown, 1, 2.
    #[prost(int32, optional, tag = "5")]
    pub detection_difficulty_level: Option<i32>,
    /// Lidar points in the box.
    #[prost(int32, optional, tag = "7")]
    pub num_lidar_points_in_box: Option<i32>,
}

/// `waymo.open_dataset.Label.Box`.
#[derive(Clone, PartialEq, Message)]
pub struct LabelBox {
    /// Centre, vehicle frame, metres.
    #[prost(double, optional, tag = "1")]
    pub center_x: Option<f64>,
    /// Centre, vehicle frame, metres.
    #[prost(double, optional, tag = "2")]
    pub center_y: Option<f64>,
    /// Centre height, metres (not used: egolab is bird's-eye).
    #[prost(double, optional, tag = "3")]
    pub center_z: Option<f64>,
    /// Extent along y of the box frame, metres.
    #[prost(double, optional, tag = "4")]
    pub width: Option<f64>,
    /// Extent along x of the box frame, metres.
    #[prost(double, optional, tag = "5")]
    pub length: Option<f64>,
    /// Extent along z, metres (not used).
    #[prost(double, optional, tag = "6")]
    pub height: Option<f64>,
    /// Radians, counter-clockwise from +x, in [-pi, pi).
    #[prost(double, optional, tag = "7")]
    pub heading: Option<f64>,
}

/// `Objects` itself, for writing test files (a repeated field 1).
#[derive(Clone, PartialEq, Message)]
pub struct Objects {
    /// The objects.
    #[prost(message, repeated, tag = "1")]
    pub objects: Vec<Object>,
}

/// Which ground truths a Waymo evaluation keeps (module docs, "Difficulty").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Difficulty {
    /// LEVEL_1 ground truths only.
    Level1,
    /// Every ground truth.
    #[default]
    Level2,
}

/// The class name of a `Label.Type`.
pub fn class_name(label_type: i32) -> Option<&'static str> {
    match label_type {
        0 => Some("unknown"),
        1 => Some("vehicle"),
        2 => Some("pedestrian"),
        3 => Some("sign"),
        4 => Some("cyclist"),
        _ => None,
    }
}

/// One object, as egolab keeps it.
struct Read1 {
    micros: i64,
    id: Option<String>,
    class: &'static str,
    level: u8,
    score: f64,
    cuboid: Cuboid,
}

/// Reads the varint at the reader's position; `Ok(None)` at a clean end of file.
fn read_varint(reader: &mut impl Read, offset: &mut u64) -> std::io::Result<Option<u64>> {
    let mut value = 0u64;
    for shift in (0..64).step_by(7) {
        let mut byte = [0u8];
        if reader.read(&mut byte)? == 0 {
            return if shift == 0 {
                Ok(None)
            } else {
                Err(std::io::Error::new(
                    std::io::ErrorKind::UnexpectedEof,
                    "the file ends inside a varint",
                ))
            };
        }
        *offset += 1;
        value |= u64::from(byte[0] & 0x7f) << shift;
        if byte[0] & 0x80 == 0 {
            return Ok(Some(value));
        }
    }
    Err(std::io::Error::new(std::io::ErrorKind::InvalidData, "a varint longer than 10 bytes"))
}

/// Calls `each` with every `Object` of the `Objects` file at `path`, in file order, with its
/// index. Other top-level fields (the no-label zones) are skipped.
fn for_each_object(
    path: &Path,
    mut each: impl FnMut(usize, u64, Object) -> Result<(), DatasetError>,
) -> Result<(), DatasetError> {
    let file = std::fs::File::open(path).map_err(|e| DatasetError::io(path, e))?;
    let mut reader = BufReader::with_capacity(1 << 20, file);
    let mut offset = 0u64;
    let mut index = 0usize;
    let mut buf = Vec::new();
    let bad = |at: u64, problem: String| DatasetError::invalid(path, format!("byte {at}"), problem);
    loop {
        let at = offset;
        let key = match read_varint(&mut reader, &mut offset) {
            Ok(Some(key)) => key,
            Ok(None) => return Ok(()),
            Err(e) => return Err(bad(at, format!("not a protobuf Objects message: {e}"))),
        };
        let (field, wire) = (key >> 3, key & 7);
        let len = match wire {
            2 => read_varint(&mut reader, &mut offset)
                .map_err(|e| bad(at, format!("truncated length: {e}")))?
                .ok_or_else(|| bad(at, "the file ends after a field key".into()))?,
            0 => {
                read_varint(&mut reader, &mut offset)
                    .map_err(|e| bad(at, format!("truncated varint: {e}")))?
                    .ok_or_else(|| bad(at, "the file ends after a field key".into()))?;
                continue;
            }
            1 => 8,
            5 => 4,
            _ => {
                return Err(bad(
                    at,
                    format!("field {field} has wire type {wire}: not an Objects message"),
                ));
            }
        };
        let len = usize::try_from(len).map_err(|_| bad(at, format!("length {len} too large")))?;
        buf.resize(len, 0);
        reader.read_exact(&mut buf).map_err(|_| {
            bad(at, format!("truncated: field {field} declares {len} bytes, the file ends first"))
        })?;
        offset += len as u64;
        if field == 1 && wire == 2 {
            let object = Object::decode(buf.as_slice()).map_err(|e| {
                bad(at, format!("object {index}: not a waymo.open_dataset.Object: {e}"))
            })?;
            each(index, at, object)?;
            index += 1;
        }
    }
}

fn read_objects(
    path: &Path,
    is_ground_truth: bool,
    contexts: &mut Vec<String>,
    context_index: &mut HashMap<String, usize>,
    out: &mut Vec<(usize, Read1)>,
) -> Result<(), DatasetError> {
    for_each_object(path, |index, at, object| {
        let place = |field: &str| format!("object {index} (byte {at}): {field}");
        let bad = |field: &str, problem: String| DatasetError::invalid(path, place(field), problem);
        let context = object.context_name.ok_or_else(|| bad("context_name", "missing".into()))?;
        let micros = object
            .frame_timestamp_micros
            .ok_or_else(|| bad("frame_timestamp_micros", "missing".into()))?;
        let label = object
            .object
            .ok_or_else(|| bad("object", "missing (the label with the box)".into()))?;
        let b = label.r#box.ok_or_else(|| bad("object.box", "missing".into()))?;
        let get = |value: Option<f64>, field: &str| -> Result<f64, DatasetError> {
            let field = format!("object.box.{field}");
            let v = value.ok_or_else(|| bad(&field, "missing".into()))?;
            if !v.is_finite() {
                return Err(bad(&field, format!("{v} is not a finite number")));
            }
            Ok(v)
        };
        let cuboid = Cuboid {
            x: get(b.center_x, "center_x")?,
            y: get(b.center_y, "center_y")?,
            length: get(b.length, "length")?,
            width: get(b.width, "width")?,
            heading: get(b.heading, "heading")?,
        };
        for (field, v) in [("length", cuboid.length), ("width", cuboid.width)] {
            if v < 0.0 {
                return Err(bad(&format!("object.box.{field}"), format!("{v} is negative")));
            }
        }
        let label_type = label.r#type.unwrap_or(0);
        let class = class_name(label_type)
            .ok_or_else(|| bad("object.type", format!("{label_type} is not a Label.Type (0-4)")))?;
        let score = f64::from(object.score.unwrap_or(1.0));
        if !is_ground_truth && !(0.0..=1.0).contains(&score) {
            return Err(bad("score", format!("{score} is outside [0, 1]")));
        }
        let mut level = match label.detection_difficulty_level.unwrap_or(0) {
            0 | 1 => 1,
            2 => 2,
            other => {
                return Err(bad(
                    "object.detection_difficulty_level",
                    format!("{other} is not 0, 1 or 2"),
                ));
            }
        };
        if label.num_lidar_points_in_box.is_some_and(|n| n <= 5) {
            level = 2;
        }
        let next = contexts.len();
        let ctx = *context_index.entry(context).or_insert_with_key(|context| {
            contexts.push(context.clone());
            next
        });
        out.push((ctx, Read1 { micros, id: label.id, class, level, score, cuboid }));
        Ok(())
    })
}

/// The ego poses of `--poses`: a CSV with the header
/// `context_name,frame_timestamp_micros,x,y,heading` (the vehicle frame's origin and heading
/// in the context's world frame, metres and radians; from the v2 `vehicle_pose` table's
/// `world_from_vehicle` transform, `x = t[3]`, `y = t[7]`, `heading = atan2(t[4], t[0])`). Rows in
/// any order. Keyed by context.
pub fn read_poses(path: &Path) -> Result<HashMap<String, Vec<(i64, Pose2)>>, DatasetError> {
    let text = std::fs::read_to_string(path).map_err(|e| DatasetError::io(path, e))?;
    let mut lines = text.lines().enumerate();
    const HEADER: &str = "context_name,frame_timestamp_micros,x,y,heading";
    match lines.next() {
        Some((_, header)) if header.trim() == HEADER => {}
        _ => {
            return Err(DatasetError::invalid(
                path,
                "line 1",
                format!("expected the header {HEADER:?}"),
            ));
        }
    }
    let mut poses: HashMap<String, Vec<(i64, Pose2)>> = HashMap::new();
    for (n, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let at = |column: &str| format!("line {}, column {column}", n + 1);
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != 5 {
            return Err(DatasetError::invalid(
                path,
                format!("line {}", n + 1),
                format!("{} cells, expected 5", cells.len()),
            ));
        }
        let micros: i64 = cells[1].parse().map_err(|_| {
            DatasetError::invalid(
                path,
                at("frame_timestamp_micros"),
                format!("{:?} is not an integer", cells[1]),
            )
        })?;
        let number = |i: usize, name: &str| -> Result<f64, DatasetError> {
            match cells[i].parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(DatasetError::invalid(
                    path,
                    at(name),
                    format!("{:?} is not a finite number", cells[i]),
                )),
            }
        };
        let pose = Pose2::new(number(2, "x")?, number(3, "y")?, number(4, "heading")?);
        poses.entry(cells[0].to_owned()).or_default().push((micros * 1000, pose));
    }
    for (context, list) in &mut poses {
        list.sort_by_key(|p| p.0);
        if let Some(w) = list.windows(2).find(|w| w[0].0 == w[1].0) {
            return Err(DatasetError::invalid(
                path,
                format!("context {context:?}"),
                format!("two poses at {} us", w[0].0 / 1000),
            ));
        }
    }
    Ok(poses)
}

/// What `--format waymo` reads.
#[derive(Clone, Debug, PartialEq)]
pub struct Input {
    /// The ground-truth `Objects` file.
    pub ground_truth: PathBuf,
    /// The prediction files (their objects are pooled).
    pub predictions: Vec<PathBuf>,
    /// The ego poses CSV.
    pub poses: Option<PathBuf>,
    /// Which ground truths count.
    pub difficulty: Difficulty,
}

/// The sequences of `input`, one per context in order of first appearance, frames by time;
/// frame ids are `CONTEXT/TIMESTAMP_MICROS`. A prediction in a frame without ground truth
/// makes a frame of its own. The path returned with them locates later problems.
pub fn read(input: &Input) -> Result<Vec<(PathBuf, Sequence)>, DatasetError> {
    let mut contexts = Vec::new();
    let mut context_index = HashMap::new();
    let mut gts = Vec::new();
    read_objects(&input.ground_truth, true, &mut contexts, &mut context_index, &mut gts)?;
    let mut preds = Vec::new();
    for path in &input.predictions {
        read_objects(path, false, &mut contexts, &mut context_index, &mut preds)?;
    }
    let poses = input.poses.as_deref().map(read_poses).transpose()?;
    // (context, micros) -> instant
    let mut instants: Vec<BTreeMap<i64, Instant>> =
        (0..contexts.len()).map(|_| BTreeMap::new()).collect();
    fn instant<'a>(
        instants: &'a mut [BTreeMap<i64, Instant>],
        contexts: &[String],
        ctx: usize,
        o: &Read1,
    ) -> &'a mut Instant {
        instants[ctx].entry(o.micros).or_insert_with(|| Instant {
            id: format!("{}/{}", contexts[ctx], o.micros),
            time_ns: o.micros * 1000,
            ground_truth: Vec::new(),
            detections: Vec::new(),
        })
    }
    for (ctx, o) in &gts {
        let keep = o.level == 1 || input.difficulty == Difficulty::Level2;
        let frame = instant(&mut instants, &contexts, *ctx, o);
        if keep {
            let id = o.id.clone().unwrap_or_else(|| format!("#{}", frame.ground_truth.len()));
            frame.ground_truth.push(Labelled {
                id,
                class: Some(o.class.to_owned()),
                cuboid: o.cuboid,
                level: o.level,
            });
        }
    }
    for (ctx, o) in &preds {
        instant(&mut instants, &contexts, *ctx, o).detections.push(Detected {
            score: o.score,
            class: Some(o.class.to_owned()),
            cuboid: o.cuboid,
        });
    }
    let mut sequences = Vec::with_capacity(contexts.len());
    for (ctx, frames) in instants.into_iter().enumerate() {
        let ego_track = match &poses {
            Some(poses) => Some(poses.get(&contexts[ctx]).cloned().ok_or_else(|| {
                DatasetError::invalid(
                    input.poses.clone().unwrap_or_default(),
                    format!("context {:?}", contexts[ctx]),
                    "no poses for this context, which the ground truth or predictions name"
                        .to_owned(),
                )
            })?),
            None => None,
        };
        sequences.push((
            input.ground_truth.clone(),
            Sequence { instants: frames.into_values().collect(), ego_track },
        ));
    }
    Ok(sequences)
}
