//! nuScenes: ground truth from the v1.0 tables (`DATAROOT/VERSION/*.json`) and a detection
//! results file (`{"meta": .., "results": {SAMPLE_TOKEN: [box, ..]}}`), as the devkit's
//! detection evaluation reads them.
//!
//! Every box of both is in the global frame. egolab moves each into the ego frame of its
//! sample, the `ego_pose` of the sample's `LIDAR_TOP` key frame, the way the devkit moves a
//! box (`Box.translate(-ego.translation)`, then `Box.rotate(ego.rotation.inverse)`): the
//! centre `R^T (c - t)`, the rotation `q_ego^-1 q_box`, whose yaw
//! ([`crate::rotation::Quat::yaw`]) is the bird's-eye heading. `size` is `[width, length,
//! height]`. A frame is a key-frame sample (id: its token), a scene its sequence;
//! `instance_token` follows an object across the scene's samples, and the ego's track is
//! the `ego_pose` of every `LIDAR_TOP` sweep of the scene (20 Hz, key frames or not).
//!
//! # The devkit's filters ([`Filters`], each optional)
//! - classes: an annotation's category becomes one of the ten detection classes
//!   (`vehicle.car` -> `car`, the four adult, child, police and construction-worker
//!   pedestrians -> `pedestrian`, ...), and one with none (animals, debris, strollers,
//!   wheelchairs, bicycle racks, emergency and other vehicles...) is dropped;
//! - range: a box (either side) at or beyond its class's range from the ego (the
//!   `detection_cvpr_2019` configuration: 50 m for cars, trucks, buses, trailers and
//!   construction vehicles, 40 m for pedestrians, motorcycles and bicycles, 30 m for
//!   traffic cones and barriers), measured in the global x-y plane from the ego pose's
//!   translation as the devkit does, is dropped;
//! - points: a ground truth with no lidar or radar point is dropped.
//!
//! - racks: a bicycle or motorcycle (either side) whose centre lies in the 3-D box of one of
//!   its sample's `static_object.bicycle_rack` annotations (faces included) is dropped.
//!
//! # nuScenes' own metrics
//! Beside the frames, when [`Input::samples`] asks, [`read`] gives each sample's boxes as the
//! devkit's evaluation compares them ([`egolab_official::nuscenes::Sample`]): in the global frame (centre x-y, the
//! rotation's yaw), `size` as it is, the results' `velocity` and `attribute_name`, and for a
//! ground truth the devkit's `box_velocity` (the centred difference of its neighbouring
//! annotations' translations over their samples' times, one-sided at a track's ends, unknown
//! alone or beyond 1.5 s, 3 s centred) and its one attribute (none: unknown; two: an error,
//! as in the devkit).
//!
//! # Split
//! The devkit's scene lists per split (`nuscenes.utils.splits`) are not copied into egolab:
//! [`Split::Results`] (the default) evaluates the scenes whose samples the results name,
//! [`Split::All`] every scene of the version, [`Split::Scenes`] the scene names of a file
//! (`python -c "from nuscenes.utils.splits import val; print('\n'.join(val))" > val.txt`).

use crate::DatasetError;
use crate::rotation::{Pose3, Quat};
use crate::timeline::{Cuboid, Detected, Instant, Labelled, Sequence};
use egolab_official::nuscenes::{Classes, EvalBox, NuscenesConfig, Sample};
use serde::Deserialize;
use serde::de::{DeserializeOwned, SeqAccess, Visitor};
use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::{Path, PathBuf};

/// Which of the devkit's filters apply (module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Filters {
    /// Map categories to the ten detection classes, dropping the rest.
    pub classes: bool,
    /// Drop boxes beyond their class's range.
    pub range: bool,
    /// Drop ground truths without points.
    pub points: bool,
    /// Drop bicycles and motorcycles in bicycle racks.
    pub racks: bool,
}

impl Default for Filters {
    /// All four, as the devkit's evaluation applies them.
    fn default() -> Self {
        Filters { classes: true, range: true, points: true, racks: true }
    }
}

impl std::str::FromStr for Filters {
    type Err = String;

    /// A comma-separated list of `classes`, `range`, `points` and `racks`, or `none`; the
    /// error names the item that is not a filter.
    fn from_str(text: &str) -> Result<Filters, String> {
        let mut filters = Filters { classes: false, range: false, points: false, racks: false };
        if text.trim() == "none" {
            return Ok(filters);
        }
        for item in text.split(',').map(str::trim) {
            match item {
                "classes" => filters.classes = true,
                "range" => filters.range = true,
                "points" => filters.points = true,
                "racks" => filters.racks = true,
                other => return Err(format!("{other:?} is not a filter")),
            }
        }
        Ok(filters)
    }
}

/// Which scenes are evaluated (module docs, "Split").
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub enum Split {
    /// The scenes of the samples the results name.
    #[default]
    Results,
    /// Every scene of the version.
    All,
    /// The scenes named in a file, one per line.
    Scenes(PathBuf),
}

/// What `--format nuscenes` reads.
#[derive(Clone, Debug, PartialEq)]
pub struct Input {
    /// The data root (holding `VERSION/`).
    pub dataroot: PathBuf,
    /// `v1.0-trainval`, `v1.0-mini`, ...
    pub version: String,
    /// The scenes.
    pub split: Split,
    /// The results file.
    pub results: PathBuf,
    /// The devkit's filters.
    pub filters: Filters,
    /// Whether to give each sample's boxes for nuScenes' metrics ([`Read::samples`]); without
    /// them a reader of the full data set holds no copy of every prediction.
    pub samples: bool,
}

/// The detection class of a nuScenes category, as the devkit's
/// `category_to_detection_name` maps it.
pub fn detection_class(category: &str) -> Option<&'static str> {
    Some(match category {
        "movable_object.barrier" => "barrier",
        "vehicle.bicycle" => "bicycle",
        "vehicle.bus.bendy" | "vehicle.bus.rigid" => "bus",
        "vehicle.car" => "car",
        "vehicle.construction" => "construction_vehicle",
        "vehicle.motorcycle" => "motorcycle",
        "human.pedestrian.adult"
        | "human.pedestrian.child"
        | "human.pedestrian.construction_worker"
        | "human.pedestrian.police_officer" => "pedestrian",
        "movable_object.trafficcone" => "traffic_cone",
        "vehicle.trailer" => "trailer",
        "vehicle.truck" => "truck",
        _ => return None,
    })
}

/// A detection class's evaluation range, metres (`detection_cvpr_2019`).
pub fn class_range(class: &str) -> Option<f64> {
    Some(match class {
        "car" | "truck" | "bus" | "trailer" | "construction_vehicle" => 50.0,
        "pedestrian" | "motorcycle" | "bicycle" => 40.0,
        "traffic_cone" | "barrier" => 30.0,
        _ => return None,
    })
}

/// Streams the JSON array at `path` into `each`, one record at a time (tables of the full
/// data set run to gigabytes; only what `each` keeps stays in memory).
fn stream_table<T: DeserializeOwned>(
    path: &Path,
    each: impl FnMut(T) -> Result<(), String>,
) -> Result<(), DatasetError> {
    struct Records<F, T>(F, std::marker::PhantomData<T>);
    impl<'de, T: DeserializeOwned, F: FnMut(T) -> Result<(), String>> Visitor<'de> for Records<F, T> {
        type Value = ();
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("an array of records")
        }
        fn visit_seq<A: SeqAccess<'de>>(mut self, mut seq: A) -> Result<(), A::Error> {
            while let Some(record) = seq.next_element::<T>()? {
                (self.0)(record).map_err(serde::de::Error::custom)?;
            }
            Ok(())
        }
    }
    let file = std::fs::File::open(path).map_err(|e| DatasetError::io(path, e))?;
    let mut de =
        serde_json::Deserializer::from_reader(std::io::BufReader::with_capacity(1 << 20, file));
    serde::Deserializer::deserialize_seq(&mut de, Records(each, std::marker::PhantomData))
        .and_then(|()| de.end())
        .map_err(|e| json_error(path, &e))
}

fn json_error(path: &Path, e: &serde_json::Error) -> DatasetError {
    let message = e.to_string();
    // serde_json appends " at line L column C"; the location goes first, the rest after it.
    let problem = message.rsplit_once(" at line ").map_or(message.as_str(), |(p, _)| p).to_owned();
    DatasetError::invalid(path, format!("line {}, column {}", e.line(), e.column()), problem)
}

#[derive(Deserialize)]
struct SceneRow {
    token: String,
    name: String,
}

#[derive(Deserialize)]
struct SampleRow {
    token: String,
    scene_token: String,
    timestamp: i64,
}

#[derive(Deserialize)]
struct SampleDataRow {
    sample_token: String,
    ego_pose_token: String,
    calibrated_sensor_token: String,
    timestamp: i64,
    is_key_frame: bool,
}

#[derive(Deserialize)]
struct TokenLink {
    token: String,
    #[serde(alias = "sensor_token", alias = "category_token")]
    link: String,
}

#[derive(Deserialize)]
struct SensorRow {
    token: String,
    channel: String,
}

/// A `category` or `attribute` row.
#[derive(Deserialize)]
struct NamedRow {
    token: String,
    name: String,
}

#[derive(Deserialize)]
struct EgoPoseRow {
    token: String,
    translation: [f64; 3],
    rotation: [f64; 4],
}

#[derive(Deserialize)]
struct AnnotationRow {
    token: String,
    sample_token: String,
    instance_token: String,
    translation: [f64; 3],
    size: [f64; 3],
    rotation: [f64; 4],
    num_lidar_pts: i64,
    num_radar_pts: i64,
    prev: String,
    next: String,
    #[serde(default)]
    attribute_tokens: Vec<String>,
}

#[derive(Deserialize)]
struct ResultsFile {
    results: BTreeMap<String, Vec<ResultBox>>,
}

#[derive(Deserialize)]
struct ResultBox {
    sample_token: String,
    translation: [f64; 3],
    size: [f64; 3],
    rotation: [f64; 4],
    detection_name: String,
    detection_score: f64,
    velocity: Option<[f64; 2]>,
    attribute_name: Option<String>,
}

fn table(input: &Input, name: &str) -> PathBuf {
    input.dataroot.join(&input.version).join(format!("{name}.json"))
}

fn read_all<T: DeserializeOwned>(path: &Path) -> Result<Vec<T>, DatasetError> {
    let mut rows = Vec::new();
    stream_table(path, |row| {
        rows.push(row);
        Ok(())
    })?;
    Ok(rows)
}

fn finite(values: &[f64], what: &str) -> Result<(), String> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(v) => Err(format!("{what} has {v}, not a finite number")),
        None => Ok(()),
    }
}

/// A global box in the ego frame of `ego`: the centre and the bird's-eye heading.
pub fn to_ego(ego: &Pose3, translation: [f64; 3], size: [f64; 3], rotation: Quat) -> Cuboid {
    let c = ego.to_local(translation);
    Cuboid {
        x: c[0],
        y: c[1],
        length: size[1],
        width: size[0],
        heading: ego.q.inverse().then_after(rotation).yaw(),
    }
}

/// The sequences of `input` and their samples' boxes for nuScenes' metrics.
pub fn read(input: &Input) -> Result<Read, DatasetError> {
    let version_dir = input.dataroot.join(&input.version);
    if !version_dir.is_dir() {
        return Err(DatasetError::Usage(format!(
            "{}: no such folder (--dataroot holds one folder per version, e.g. v1.0-trainval)",
            version_dir.display()
        )));
    }
    let results_path = &input.results;
    let results: ResultsFile = {
        let file =
            std::fs::File::open(results_path).map_err(|e| DatasetError::io(results_path, e))?;
        serde_json::from_reader(std::io::BufReader::with_capacity(1 << 20, file))
            .map_err(|e| json_error(results_path, &e))?
    };
    let scenes: Vec<SceneRow> = read_all(&table(input, "scene"))?;
    let samples: Vec<SampleRow> = read_all(&table(input, "sample"))?;
    let sample_scene: HashMap<&str, &str> =
        samples.iter().map(|s| (s.token.as_str(), s.scene_token.as_str())).collect();
    // Every sample the results name must exist, in a kept scene.
    for (key, boxes) in &results.results {
        if !sample_scene.contains_key(key.as_str()) {
            return Err(DatasetError::invalid(
                results_path,
                format!("results[{key:?}]"),
                format!("no such sample in {}", table(input, "sample").display()),
            ));
        }
        if let Some((i, b)) = boxes.iter().enumerate().find(|(_, b)| &b.sample_token != key) {
            return Err(DatasetError::invalid(
                results_path,
                format!("results[{key:?}][{i}].sample_token"),
                format!("{:?} differs from the key it is listed under", b.sample_token),
            ));
        }
    }
    let kept_scenes: HashSet<&str> = match &input.split {
        Split::All => scenes.iter().map(|s| s.token.as_str()).collect(),
        Split::Results => results.results.keys().map(|k| sample_scene[k.as_str()]).collect(),
        Split::Scenes(file) => {
            let text = std::fs::read_to_string(file).map_err(|e| DatasetError::io(file, e))?;
            let by_name: HashMap<&str, &str> =
                scenes.iter().map(|s| (s.name.as_str(), s.token.as_str())).collect();
            let mut kept = HashSet::new();
            for (n, name) in text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
                let token = by_name.get(name.trim()).ok_or_else(|| {
                    DatasetError::invalid(
                        file,
                        format!("line {}", n + 1),
                        format!("{:?} is not a scene of {}", name.trim(), input.version),
                    )
                })?;
                kept.insert(*token);
            }
            kept
        }
    };
    for key in results.results.keys() {
        if !kept_scenes.contains(sample_scene[key.as_str()]) {
            return Err(DatasetError::invalid(
                results_path,
                format!("results[{key:?}]"),
                "the sample is not in the split".to_owned(),
            ));
        }
    }

    // The LIDAR_TOP sweeps of the kept scenes.
    let sensors: Vec<SensorRow> = read_all(&table(input, "sensor"))?;
    let lidar: HashSet<&str> =
        sensors.iter().filter(|s| s.channel == "LIDAR_TOP").map(|s| s.token.as_str()).collect();
    let calibrated: Vec<TokenLink> = read_all(&table(input, "calibrated_sensor"))?;
    let lidar_calibrations: HashSet<&str> = calibrated
        .iter()
        .filter(|c| lidar.contains(c.link.as_str()))
        .map(|c| c.token.as_str())
        .collect();
    let mut sweeps: Vec<SampleDataRow> = Vec::new();
    stream_table(&table(input, "sample_data"), |row: SampleDataRow| {
        if lidar_calibrations.contains(row.calibrated_sensor_token.as_str()) {
            let scene = sample_scene.get(row.sample_token.as_str()).ok_or_else(|| {
                format!("sample_data names the unknown sample {:?}", row.sample_token)
            })?;
            if kept_scenes.contains(scene) {
                sweeps.push(row);
            }
        }
        Ok(())
    })?;
    let wanted_poses: HashSet<&str> = sweeps.iter().map(|s| s.ego_pose_token.as_str()).collect();
    let mut ego_poses: HashMap<String, Pose3> = HashMap::new();
    let ego_path = table(input, "ego_pose");
    stream_table(&ego_path, |row: EgoPoseRow| {
        if wanted_poses.contains(row.token.as_str()) {
            finite(&row.translation, "translation")
                .and_then(|()| finite(&row.rotation, "rotation"))
                .map_err(|e| format!("ego_pose {:?}: {e}", row.token))?;
            let [w, x, y, z] = row.rotation;
            let q = Quat::new(w, x, y, z)
                .ok_or_else(|| format!("ego_pose {:?}: a zero rotation", row.token))?;
            ego_poses.insert(row.token, Pose3 { t: row.translation, q });
        }
        Ok(())
    })?;
    let pose_of = |sweep: &SampleDataRow| -> Result<Pose3, DatasetError> {
        ego_poses.get(&sweep.ego_pose_token).copied().ok_or_else(|| {
            DatasetError::invalid(
                &ego_path,
                format!("token {:?}", sweep.ego_pose_token),
                "missing: a LIDAR_TOP sample_data names it".to_owned(),
            )
        })
    };
    // Per kept sample: its key-frame sweep's time and ego pose.
    let mut key_frames: HashMap<&str, (i64, Pose3)> = HashMap::new();
    let mut tracks: HashMap<&str, Vec<(i64, egolab_geom::Pose2)>> = HashMap::new();
    for sweep in &sweeps {
        let pose = pose_of(sweep)?;
        if sweep.is_key_frame {
            key_frames.insert(sweep.sample_token.as_str(), (sweep.timestamp * 1000, pose));
        }
        tracks
            .entry(sample_scene[sweep.sample_token.as_str()])
            .or_default()
            .push((sweep.timestamp * 1000, pose.pose2()));
    }

    let names = |name: &str| -> Result<HashMap<String, String>, DatasetError> {
        Ok(read_all::<NamedRow>(&table(input, name))?
            .into_iter()
            .map(|c| (c.token, c.name))
            .collect())
    };
    let categories = names("category")?;
    let attribute_names = names("attribute")?;
    let instance_class: HashMap<String, String> = read_all::<TokenLink>(&table(input, "instance"))?
        .into_iter()
        .filter_map(|i| categories.get(&i.link).map(|name| (i.token, name.clone())))
        .collect();
    let sample_time: HashMap<&str, i64> =
        samples.iter().map(|s| (s.token.as_str(), s.timestamp)).collect();

    // Instants by scene, then time; each sample's boxes for nuScenes' metrics.
    let mut by_scene: HashMap<&str, BTreeMap<i64, Instant>> = HashMap::new();
    let mut native: HashMap<&str, Sample> = HashMap::new();
    for (sample, (time_ns, _)) in &key_frames {
        native.insert(sample, Sample::default());
        by_scene.entry(sample_scene[sample]).or_default().insert(
            *time_ns,
            Instant {
                id: (*sample).to_owned(),
                time_ns: *time_ns,
                ground_truth: Vec::new(),
                detections: Vec::new(),
            },
        );
    }
    let missing_key_frame = |path: &Path, at: String, sample: &str| {
        DatasetError::invalid(
            path,
            at,
            format!("sample {sample:?} has no LIDAR_TOP key frame in sample_data"),
        )
    };
    let in_range = |class: &str, ego: &Pose3, t: [f64; 3]| -> bool {
        let d = (t[0] - ego.t[0]).hypot(t[1] - ego.t[1]);
        !input.filters.range || class_range(class).is_none_or(|r| d < r)
    };
    // The devkit's bicycle-rack filter: a rack's box as a pose and its half extents.
    let mut racks: HashMap<String, Vec<(Pose3, [f64; 3])>> = HashMap::new();
    let in_rack = |racks: &HashMap<String, Vec<(Pose3, [f64; 3])>>,
                   sample: &str,
                   class: &str,
                   t: [f64; 3]| {
        input.filters.racks
            && matches!(class, "bicycle" | "motorcycle")
            && racks.get(sample).is_some_and(|boxes| {
                boxes.iter().any(|(pose, half)| {
                    pose.to_local(t).iter().zip(half).all(|(c, h)| c.abs() <= *h)
                })
            })
    };
    let global_box = |class: &str, translation: [f64; 3], size: [f64; 3], q: Quat| EvalBox {
        class: class.to_owned(),
        centre: [translation[0], translation[1]],
        size,
        yaw: q.yaw(),
        velocity: None,
        attribute: None,
        score: 0.0,
    };
    // Every annotation of the kept scenes (filtered or not: box_velocity reads the
    // neighbours as they are): translation, its sample's time, prev, next.
    let mut track_points: HashMap<String, ([f64; 3], i64, String, String)> = HashMap::new();
    // The ground truths the filters keep, but for the racks (known once every annotation is
    // read): sample, annotation token, centre, label, box.
    let mut kept: Vec<(String, String, [f64; 3], Labelled, EvalBox)> = Vec::new();
    let annotations_path = table(input, "sample_annotation");
    let mut annotation_errors: Option<DatasetError> = None;
    stream_table(&annotations_path, |row: AnnotationRow| {
        let Some(scene) = sample_scene.get(row.sample_token.as_str()) else {
            return Err(format!(
                "sample_annotation {:?} names the unknown sample {:?}",
                row.token, row.sample_token
            ));
        };
        if !kept_scenes.contains(scene) {
            return Ok(());
        }
        let Some((_, ego)) = key_frames.get(row.sample_token.as_str()) else {
            annotation_errors.get_or_insert_with(|| {
                missing_key_frame(
                    &annotations_path,
                    format!("sample_annotation {:?}", row.token),
                    &row.sample_token,
                )
            });
            return Ok(());
        };
        let at = |what: &str| format!("sample_annotation {:?}: {what}", row.token);
        finite(&row.translation, "translation").map_err(|e| at(&e))?;
        finite(&row.size, "size").map_err(|e| at(&e))?;
        finite(&row.rotation, "rotation").map_err(|e| at(&e))?;
        if row.size.iter().any(|s| *s < 0.0) {
            return Err(at("size has a negative value"));
        }
        let [w, x, y, z] = row.rotation;
        let q = Quat::new(w, x, y, z).ok_or_else(|| at("rotation is zero"))?;
        track_points.insert(
            row.token.clone(),
            (row.translation, sample_time[row.sample_token.as_str()], row.prev, row.next),
        );
        let category = instance_class
            .get(&row.instance_token)
            .ok_or_else(|| at("its instance has no category"))?;
        if category == "static_object.bicycle_rack" {
            let half = [row.size[1] / 2.0, row.size[0] / 2.0, row.size[2] / 2.0];
            racks
                .entry(row.sample_token.clone())
                .or_default()
                .push((Pose3 { t: row.translation, q }, half));
        }
        let class = if input.filters.classes {
            match detection_class(category) {
                Some(c) => c.to_owned(),
                None => return Ok(()),
            }
        } else {
            category.clone()
        };
        if input.filters.points && row.num_lidar_pts + row.num_radar_pts == 0 {
            return Ok(());
        }
        if !in_range(&class, ego, row.translation) {
            return Ok(());
        }
        let attribute = match row.attribute_tokens.as_slice() {
            [] => None,
            [token] => Some(
                attribute_names
                    .get(token)
                    .ok_or_else(|| at(&format!("no attribute has the token {token:?}")))?
                    .clone(),
            ),
            _ => return Err(at("more than one attribute (the devkit refuses these too)")),
        };
        let eval_box = EvalBox { attribute, ..global_box(&class, row.translation, row.size, q) };
        let label = Labelled {
            id: row.instance_token,
            class: Some(class),
            cuboid: to_ego(ego, row.translation, row.size, q),
            level: 1,
        };
        kept.push((row.sample_token, row.token, row.translation, label, eval_box));
        Ok(())
    })?;
    if let Some(e) = annotation_errors {
        return Err(e);
    }
    // The devkit's `box_velocity` (module docs).
    let velocity = |token: &str| -> Result<Option<[f64; 2]>, DatasetError> {
        let point = |token: &str| {
            track_points.get(token).ok_or_else(|| {
                DatasetError::invalid(
                    &annotations_path,
                    format!("prev or next {token:?}"),
                    "no such sample_annotation in the scene".to_owned(),
                )
            })
        };
        let current = point(token)?;
        let (has_prev, has_next) = (!current.2.is_empty(), !current.3.is_empty());
        if !has_prev && !has_next {
            return Ok(None);
        }
        let first = if has_prev { point(&current.2)? } else { current };
        let last = if has_next { point(&current.3)? } else { current };
        let time_diff = 1e-6 * last.1 as f64 - 1e-6 * first.1 as f64;
        let max_time_diff = if has_prev && has_next { 3.0 } else { 1.5 };
        Ok((time_diff <= max_time_diff)
            .then(|| [0, 1].map(|i| (last.0[i] - first.0[i]) / time_diff)))
    };
    for (sample, token, translation, label, eval_box) in kept {
        let class = label.class.as_deref().expect("set above");
        if in_rack(&racks, &sample, class, translation) {
            continue;
        }
        let time_ns = key_frames[sample.as_str()].0;
        let scene = sample_scene[sample.as_str()];
        let instant =
            by_scene.get_mut(scene).and_then(|s| s.get_mut(&time_ns)).expect("made above");
        instant.ground_truth.push(label);
        if input.samples {
            let eval_box = EvalBox { velocity: velocity(&token)?, ..eval_box };
            native.get_mut(sample.as_str()).expect("made above").ground_truth.push(eval_box);
        }
    }
    for (key, boxes) in &results.results {
        let Some((time_ns, ego)) = key_frames.get(key.as_str()) else {
            return Err(missing_key_frame(results_path, format!("results[{key:?}]"), key));
        };
        let instant = by_scene
            .get_mut(sample_scene[key.as_str()])
            .and_then(|s| s.get_mut(time_ns))
            .expect("made above");
        let sample = native.get_mut(key.as_str()).expect("made above");
        for (i, b) in boxes.iter().enumerate() {
            let bad = |problem: String| {
                DatasetError::invalid(results_path, format!("results[{key:?}][{i}]"), problem)
            };
            finite(&b.translation, "translation")
                .and_then(|()| finite(&b.size, "size"))
                .and_then(|()| finite(&b.rotation, "rotation"))
                .and_then(|()| finite(&[b.detection_score], "detection_score"))
                .and_then(|()| b.velocity.map_or(Ok(()), |v| finite(&v, "velocity")))
                .map_err(bad)?;
            if b.size.iter().any(|s| *s < 0.0) {
                return Err(bad("size has a negative value".into()));
            }
            if !(0.0..=1.0).contains(&b.detection_score) {
                return Err(bad(format!(
                    "detection_score {} is outside [0, 1]",
                    b.detection_score
                )));
            }
            if input.filters.classes && class_range(&b.detection_name).is_none() {
                return Err(bad(format!(
                    "detection_name {:?} is not one of the ten detection classes",
                    b.detection_name
                )));
            }
            if !in_range(&b.detection_name, ego, b.translation)
                || in_rack(&racks, key, &b.detection_name, b.translation)
            {
                continue;
            }
            let [w, x, y, z] = b.rotation;
            let q = Quat::new(w, x, y, z).ok_or_else(|| bad("rotation is zero".into()))?;
            instant.detections.push(Detected {
                score: b.detection_score,
                class: Some(b.detection_name.clone()),
                cuboid: to_ego(ego, b.translation, b.size, q),
            });
            if input.samples {
                sample.detections.push(EvalBox {
                    velocity: b.velocity,
                    attribute: b.attribute_name.clone().filter(|a| !a.is_empty()),
                    score: b.detection_score,
                    ..global_box(&b.detection_name, b.translation, b.size, q)
                });
            }
        }
    }
    let mut sequences = Vec::new();
    let mut samples = Vec::new();
    for scene in &scenes {
        let Some(instants) = by_scene.remove(scene.token.as_str()) else { continue };
        let mut track = tracks.remove(scene.token.as_str()).unwrap_or_default();
        track.sort_by_key(|p| p.0);
        track.dedup_by_key(|p| p.0);
        let instants: Vec<Instant> = instants.into_values().collect();
        samples.extend(instants.iter().map(|i| native.remove(i.id.as_str()).expect("made above")));
        sequences.push((annotations_path.clone(), Sequence { instants, ego_track: Some(track) }));
    }
    // The devkit's ten classes when the categories are mapped to them, else the categories.
    let config = match input.filters.classes {
        true => NuscenesConfig::devkit(),
        false => NuscenesConfig { classes: Classes::OfGroundTruth, ..NuscenesConfig::devkit() },
    };
    Ok(Read { sequences, samples: input.samples.then_some((config, samples)) })
}

/// What [`read`] gives.
pub struct Read {
    /// One sequence per scene (in the scene table's order), frames by time.
    pub sequences: Vec<(PathBuf, Sequence)>,
    /// When [`Input::samples`] asks for them: how nuScenes' metrics evaluate these samples,
    /// and each instant's boxes, in the sequences' order.
    pub samples: Option<(NuscenesConfig, Vec<Sample>)>,
}
