//! Argoverse 2 sensor-data annotations and detections (Arrow IPC "feather" files, LZ4
//! buffers), as the `av2` package and its detection evaluation read them.
//!
//! Rows are cuboids: `timestamp_ns, track_uuid, category, length_m, width_m, height_m, qw,
//! qx, qy, qz, tx_m, ty_m, tz_m` in the ego-vehicle frame of their lidar sweep (x forward, y
//! left, z up; origin the rear axle's centre), plus `score` on detections and `log_id` where a
//! file covers several logs. The bird's-eye box is `(tx_m, ty_m, length_m, width_m, yaw)`,
//! yaw the rotated +x axis's heading ([`crate::rotation::Quat::yaw`]). A log's
//! `city_SE3_egovehicle.feather` (same quaternion and translation columns) places the ego in
//! the city frame; with it SDE@t is computed, and `track_uuid` follows the objects.

use crate::DatasetError;
use crate::arrow_columns::Table;
use crate::rotation::{Pose3, Quat};
use crate::timeline::{Cuboid, Detected, Instant, Labelled, Sequence};
use egolab_geom::Pose2;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What `--format av2` reads.
#[derive(Clone, Debug, PartialEq)]
pub struct Input {
    /// An annotations file, a log folder holding `annotations.feather`, or a split folder of
    /// log folders.
    pub annotations: PathBuf,
    /// The detections file.
    pub detections: PathBuf,
}

/// One cuboid row: `(log, timestamp_ns, track or "", category, score, box)`.
pub struct Row {
    /// The log (from `log_id`, else the caller's default).
    pub log: String,
    /// Sweep time.
    pub timestamp_ns: i64,
    /// `track_uuid` (annotations).
    pub track: Option<String>,
    /// `category`.
    pub category: String,
    /// `score` (detections), else 1.
    pub score: f64,
    /// Centre, size, rotation in the ego frame.
    pub center: [f64; 3],
    /// `(length, width, height)`.
    pub size: [f64; 3],
    /// The rotation.
    pub rotation: Quat,
}

impl Row {
    /// The bird's-eye box.
    pub fn cuboid(&self) -> Cuboid {
        Cuboid {
            x: self.center[0],
            y: self.center[1],
            length: self.size[0],
            width: self.size[1],
            heading: self.rotation.yaw(),
        }
    }
}

/// The cuboids of a feather file; `default_log` names them when the file has no `log_id`
/// (none: the column is required, the annotations holding several logs).
pub fn read_cuboids(
    path: &Path,
    default_log: Option<&str>,
    detections: bool,
) -> Result<Vec<Row>, DatasetError> {
    let table = Table::read(path)?;
    if default_log.is_none() && !table.has("log_id") {
        return Err(DatasetError::invalid(
            path,
            "column \"log_id\"",
            "missing: the annotations hold several logs, so each row must name its own".to_owned(),
        ));
    }
    let timestamps = table.i64s("timestamp_ns")?;
    let categories = table.strings("category")?;
    let tracks = if detections && !table.has("track_uuid") {
        None
    } else {
        Some(table.strings("track_uuid")?)
    };
    let logs = if table.has("log_id") { Some(table.strings("log_id")?) } else { None };
    let scores = if detections { Some(table.f64s("score")?) } else { None };
    let [l, w, h, qw, qx, qy, qz, tx, ty, tz] =
        ["length_m", "width_m", "height_m", "qw", "qx", "qy", "qz", "tx_m", "ty_m", "tz_m"]
            .map(|name| table.f64s(name));
    let (l, w, h, qw, qx, qy, qz, tx, ty, tz) = (l?, w?, h?, qw?, qx?, qy?, qz?, tx?, ty?, tz?);
    let mut rows = Vec::with_capacity(table.rows());
    for i in 0..table.rows() {
        let at = |column: &str| format!("row {i}, column {column:?}");
        let rotation = Quat::new(qw[i], qx[i], qy[i], qz[i]).ok_or_else(|| {
            DatasetError::invalid(
                path,
                at("qw"),
                "the quaternion (qw, qx, qy, qz) is zero".to_owned(),
            )
        })?;
        for (name, v) in [("length_m", l[i]), ("width_m", w[i]), ("height_m", h[i])] {
            if v < 0.0 {
                return Err(DatasetError::invalid(path, at(name), format!("{v} is negative")));
            }
        }
        let score = scores.as_ref().map_or(1.0, |s| s[i]);
        if !(0.0..=1.0).contains(&score) {
            return Err(DatasetError::invalid(
                path,
                at("score"),
                format!("{score} is outside [0, 1]"),
            ));
        }
        rows.push(Row {
            log: logs
                .as_ref()
                .map_or_else(|| default_log.unwrap_or_default().to_owned(), |l| l[i].clone()),
            timestamp_ns: timestamps[i],
            track: tracks.as_ref().map(|t| t[i].clone()),
            category: categories[i].clone(),
            score,
            center: [tx[i], ty[i], tz[i]],
            size: [l[i], w[i], h[i]],
            rotation,
        });
    }
    Ok(rows)
}

/// A log's `city_SE3_egovehicle.feather`: the ego's city poses by time.
pub fn read_ego_poses(path: &Path) -> Result<Vec<(i64, Pose3)>, DatasetError> {
    let table = Table::read(path)?;
    let timestamps = table.i64s("timestamp_ns")?;
    let [qw, qx, qy, qz, tx, ty, tz] =
        ["qw", "qx", "qy", "qz", "tx_m", "ty_m", "tz_m"].map(|name| table.f64s(name));
    let (qw, qx, qy, qz, tx, ty, tz) = (qw?, qx?, qy?, qz?, tx?, ty?, tz?);
    let mut poses = Vec::with_capacity(table.rows());
    for i in 0..table.rows() {
        let q = Quat::new(qw[i], qx[i], qy[i], qz[i]).ok_or_else(|| {
            DatasetError::invalid(
                path,
                format!("row {i}, column \"qw\""),
                "the quaternion is zero".to_owned(),
            )
        })?;
        poses.push((timestamps[i], Pose3 { t: [tx[i], ty[i], tz[i]], q }));
    }
    poses.sort_by_key(|p| p.0);
    if let Some(w) = poses.windows(2).find(|w| w[0].0 == w[1].0) {
        return Err(DatasetError::invalid(
            path,
            "column \"timestamp_ns\"",
            format!("two poses at {} ns", w[0].0),
        ));
    }
    Ok(poses)
}

/// The annotation files of `--annotations`, with the log each names by default (its folder's
/// name) and its ego-pose file when one lies beside it: the poses of that log, so rows that
/// name another log in `log_id` are evaluated at t = 0 only.
fn annotation_files(root: &Path) -> Result<Vec<(String, PathBuf, Option<PathBuf>)>, DatasetError> {
    let log_name =
        |dir: &Path| dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let with_poses = |file: PathBuf| {
        let dir = file.parent().map(Path::to_path_buf).unwrap_or_default();
        let poses = dir.join("city_SE3_egovehicle.feather");
        (log_name(&dir), file, poses.is_file().then_some(poses))
    };
    if root.is_file() {
        return Ok(vec![with_poses(root.to_path_buf())]);
    }
    let own = root.join("annotations.feather");
    if own.is_file() {
        return Ok(vec![with_poses(own)]);
    }
    let entries = std::fs::read_dir(root).map_err(|e| DatasetError::io(root, e))?;
    let mut logs: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path().join("annotations.feather")))
        .filter(|p| p.is_file())
        .collect();
    logs.sort();
    if logs.is_empty() {
        return Err(DatasetError::Usage(format!(
            "{}: no annotations.feather in the folder or in its log folders",
            root.display()
        )));
    }
    Ok(logs.into_iter().map(with_poses).collect())
}

/// The sequences of `input`: one per log (sorted by name), frames by sweep time, ids
/// `LOG/TIMESTAMP_NS`. A detection's log must be one of the annotations'.
pub fn read(input: &Input) -> Result<Vec<(PathBuf, Sequence)>, DatasetError> {
    let files = annotation_files(&input.annotations)?;
    let mut logs: BTreeMap<String, Log> = BTreeMap::new();
    for (default_log, file, poses) in files {
        let track = poses
            .as_deref()
            .map(read_ego_poses)
            .transpose()?
            .map(|p| p.into_iter().map(|(t, pose)| (t, pose.pose2())).collect::<Vec<_>>());
        for row in read_cuboids(&file, Some(&default_log), false)? {
            // The poses file is its folder's log's: rows of another `log_id` get none.
            let own = row.log == default_log;
            let log = logs.entry(row.log.clone()).or_insert_with(|| Log {
                path: file.clone(),
                ego_track: track.clone().filter(|_| own),
                instants: BTreeMap::new(),
            });
            let instant = log.instants.entry(row.timestamp_ns).or_insert_with(|| new_instant(&row));
            instant.ground_truth.push(Labelled {
                id: row.track.clone().unwrap_or_default(),
                class: Some(row.category.clone()),
                cuboid: row.cuboid(),
                level: 1,
            });
        }
    }
    // Detections without `log_id` belong to the one log there is.
    let only_log = (logs.len() == 1).then(|| logs.keys().next().cloned()).flatten();
    for (index, row) in
        read_cuboids(&input.detections, only_log.as_deref(), true)?.into_iter().enumerate()
    {
        let Some(log) = logs.get_mut(&row.log) else {
            return Err(DatasetError::invalid(
                &input.detections,
                format!("row {index}, column \"log_id\""),
                format!("{:?} is not a log of the annotations", row.log),
            ));
        };
        let instant = log.instants.entry(row.timestamp_ns).or_insert_with(|| new_instant(&row));
        instant.detections.push(Detected {
            score: row.score,
            class: Some(row.category.clone()),
            cuboid: row.cuboid(),
        });
    }
    Ok(logs
        .into_values()
        .map(|log| {
            (
                log.path,
                Sequence {
                    instants: log.instants.into_values().collect(),
                    ego_track: log.ego_track,
                },
            )
        })
        .collect())
}

/// One log as it is gathered: its annotations file (to locate later problems), its ego
/// poses, its instants by time.
struct Log {
    path: PathBuf,
    ego_track: Option<Vec<(i64, Pose2)>>,
    instants: BTreeMap<i64, Instant>,
}

fn new_instant(row: &Row) -> Instant {
    Instant {
        id: format!("{}/{}", row.log, row.timestamp_ns),
        time_ns: row.timestamp_ns,
        ground_truth: Vec::new(),
        detections: Vec::new(),
    }
}
