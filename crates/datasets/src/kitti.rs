//! KITTI object labels (`label_2/NNNNNN.txt`) and results in the same layout with a score,
//! as the KITTI devkit and OpenPCDet write them.
//!
//! A line is `type truncated occluded alpha left top right bottom height width length x y z
//! rotation_y [score]`: the box's bottom centre `(x, y, z)` in the rectified camera frame
//! (x right, y down, z forward) and its rotation about the camera's y axis, 0 when the
//! object's length points along camera +x. Seen from above in an ego frame with x forward and
//! y left (the camera's origin, no calibration needed):
//! `x_ego = z`, `y_ego = -x`, `heading = -rotation_y - pi/2` (the length axis
//! `(cos ry, 0, -sin ry)` of the camera frame becomes `(-sin ry, -cos ry)`), length and width
//! as given. The files hold single frames, so only t = 0 is evaluated. `DontCare` regions
//! have no counterpart in egolab's frames and are skipped (a detection on one counts as a
//! false positive, where KITTI's evaluation ignores it).

use crate::DatasetError;
use crate::timeline::{Cuboid, Detected, Instant, Labelled, Sequence};
use std::path::{Path, PathBuf};

/// What `--format kitti` reads.
#[derive(Clone, Debug, PartialEq)]
pub struct Input {
    /// The folder of label files.
    pub labels: PathBuf,
    /// The folder of result files (a missing file: no detections in that frame).
    pub results: PathBuf,
}

/// One parsed line.
#[derive(Clone, Debug, PartialEq)]
pub struct Line {
    /// `type`.
    pub class: String,
    /// The bird's-eye box in the ego frame.
    pub cuboid: Cuboid,
    /// `score`, when the line has one.
    pub score: Option<f64>,
}

/// Parses one line of a label or result file (`n`: its 1-based number).
pub fn parse_line(path: &Path, n: usize, line: &str) -> Result<Line, DatasetError> {
    const NAMES: [&str; 16] = [
        "type",
        "truncated",
        "occluded",
        "alpha",
        "left",
        "top",
        "right",
        "bottom",
        "height",
        "width",
        "length",
        "x",
        "y",
        "z",
        "rotation_y",
        "score",
    ];
    let cells: Vec<&str> = line.split_whitespace().collect();
    if !(cells.len() == 15 || cells.len() == 16) {
        return Err(DatasetError::invalid(
            path,
            format!("line {n}"),
            format!(
                "{} values, expected 15 (a label) or 16 (a result with its score)",
                cells.len()
            ),
        ));
    }
    let mut values = [0.0f64; 16];
    for (i, cell) in cells.iter().enumerate().skip(1) {
        values[i] = match cell.parse::<f64>() {
            Ok(v) if v.is_finite() => v,
            _ => {
                return Err(DatasetError::invalid(
                    path,
                    format!("line {n}, value {} ({})", i + 1, NAMES[i]),
                    format!("{cell:?} is not a finite number"),
                ));
            }
        };
    }
    for i in [9, 10] {
        if values[i] < 0.0 {
            return Err(DatasetError::invalid(
                path,
                format!("line {n}, value {} ({})", i + 1, NAMES[i]),
                format!("{} is negative", values[i]),
            ));
        }
    }
    let ry = values[14];
    let cuboid = Cuboid {
        x: values[13],
        y: -values[11],
        length: values[10],
        width: values[9],
        heading: -ry - std::f64::consts::FRAC_PI_2,
    };
    let score = (cells.len() == 16).then_some(values[15]);
    if let Some(s) = score
        && !(0.0..=1.0).contains(&s)
    {
        return Err(DatasetError::invalid(
            path,
            format!("line {n}, value 16 (score)"),
            format!("{s} is outside [0, 1] (egolab's scores are confidences; rescale first)"),
        ));
    }
    Ok(Line { class: cells[0].to_owned(), cuboid, score })
}

/// The file's objects with their 1-based line numbers.
fn read_lines(path: &Path) -> Result<Vec<(usize, Line)>, DatasetError> {
    let text = std::fs::read_to_string(path).map_err(|e| DatasetError::io(path, e))?;
    let mut lines = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() || line.split_whitespace().next() == Some("DontCare") {
            continue;
        }
        lines.push((i + 1, parse_line(path, i + 1, line)?));
    }
    Ok(lines)
}

/// One sequence of single-frame instants, one per label file (sorted by name, ids the file
/// stems); ground-truth ids `STEM/K`, K counting the file's objects from 1 (`DontCare`
/// lines skipped). A result file without a label file is an error.
pub fn read(input: &Input) -> Result<Vec<(PathBuf, Sequence)>, DatasetError> {
    let list = |dir: &Path| -> Result<Vec<PathBuf>, DatasetError> {
        let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
            .map_err(|e| DatasetError::io(dir, e))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "txt"))
            .collect();
        files.sort();
        Ok(files)
    };
    let labels = list(&input.labels)?;
    if labels.is_empty() {
        return Err(DatasetError::Usage(format!(
            "{}: no label files (*.txt)",
            input.labels.display()
        )));
    }
    for result in list(&input.results)? {
        if !input.labels.join(result.file_name().unwrap_or_default()).is_file() {
            return Err(DatasetError::invalid(
                &result,
                "the file",
                "has no label file of the same name".to_owned(),
            ));
        }
    }
    let mut sequences = Vec::with_capacity(labels.len());
    for (frame, label) in labels.iter().enumerate() {
        let stem = label.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let ground_truth = read_lines(label)?
            .into_iter()
            .enumerate()
            .map(|(k, (_, line))| Labelled {
                id: format!("{stem}/{}", k + 1),
                class: Some(line.class),
                cuboid: line.cuboid,
                level: 1,
            })
            .collect();
        let result = input.results.join(label.file_name().unwrap_or_default());
        let detections = if result.is_file() {
            let mut detections = Vec::new();
            for (n, line) in read_lines(&result)? {
                let score = line.score.ok_or_else(|| {
                    DatasetError::invalid(
                        &result,
                        format!("line {n}, value 16 (score)"),
                        "missing: a result line ends with its score".to_owned(),
                    )
                })?;
                detections.push(Detected { score, class: Some(line.class), cuboid: line.cuboid });
            }
            detections
        } else {
            Vec::new()
        };
        let instant = Instant { id: stem, time_ns: frame as i64, ground_truth, detections };
        sequences.push((label.clone(), Sequence { instants: vec![instant], ego_track: None }));
    }
    Ok(sequences)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first line of KITTI's training label 000008 (as the devkit's readme lays it out):
    /// a car 46.70 m ahead and 0.65 m to the left (camera x = -0.65 is left), rotation_y
    /// -1.59: facing away along the road, heading -(-1.59) - pi/2 = 0.019204 rad; length
    /// 3.64, width 1.67.
    #[test]
    fn camera_to_bird_eye() {
        let line =
            "Car 0.00 0 -1.58 587.01 173.33 614.12 200.12 1.65 1.67 3.64 -0.65 1.71 46.70 -1.59";
        let parsed = parse_line(Path::new("000008.txt"), 1, line).unwrap();
        assert_eq!(parsed.class, "Car");
        assert_eq!(parsed.score, None);
        let c = parsed.cuboid;
        assert_eq!((c.x, c.y, c.length, c.width), (46.70, 0.65, 3.64, 1.67));
        assert!((c.heading - (1.59 - std::f64::consts::FRAC_PI_2)).abs() < 1e-15);
        assert!((c.heading - 0.019_203_673).abs() < 1e-9);
    }

    /// rotation_y = 0: the length along camera +x (to the right), so heading -pi/2 (pointing
    /// to the ego's right); rotation_y = pi/2: the length axis (cos ry, 0, -sin ry) =
    /// (0, 0, -1) points backwards along camera -z, heading -pi.
    #[test]
    fn the_axes() {
        let at = |ry: f64| {
            let line = format!("Pedestrian 0 0 0 0 0 0 0 1.7 0.6 0.8 1.0 1.6 10.0 {ry} 0.9");
            parse_line(Path::new("r.txt"), 1, &line).unwrap()
        };
        let right = at(0.0);
        assert_eq!((right.cuboid.x, right.cuboid.y), (10.0, -1.0));
        assert_eq!(right.cuboid.heading, -std::f64::consts::FRAC_PI_2);
        assert_eq!(right.score, Some(0.9));
        assert!(
            (at(std::f64::consts::FRAC_PI_2).cuboid.heading + std::f64::consts::PI).abs() < 1e-15
        );
        let bad =
            parse_line(Path::new("r.txt"), 3, "Car 0 0 0 0 0 0 0 1 nan 1 1 1 1 0").unwrap_err();
        assert_eq!(
            bad.to_string(),
            "r.txt: line 3, value 10 (width): \"nan\" is not a finite number"
        );
    }
}
