//! `egolab convert` and the `--format` input of `egolab eval`: a data set's own files, read
//! by `egolab_datasets` into frames.

use crate::args::{ConvertArgs, DatasetArgs, DatasetFormat, DifficultyArg};
use crate::exit::{self, BadInput};
use crate::output;
use egolab_datasets::{Dataset, Input, Timing, av2, kitti, nuscenes, waymo};
use egolab_metrics::Frame;
use std::path::PathBuf;

fn usage(message: String, hint: &str) -> anyhow::Error {
    BadInput { message, details: vec![], hint: Some(hint.to_owned()) }.into()
}

/// The data-set flags given, each with the formats it belongs to; one given for another
/// format is refused (it would be silently ignored otherwise).
fn check_flags(args: &DatasetArgs, format: Option<DatasetFormat>) -> anyhow::Result<()> {
    use DatasetFormat::*;
    let flags: [(&str, bool, &[DatasetFormat]); 17] = [
        ("--gt", args.gt.is_some(), &[Waymo]),
        ("--pred", !args.pred.is_empty(), &[Waymo]),
        ("--poses", args.poses.is_some(), &[Waymo]),
        ("--difficulty", args.difficulty.is_some(), &[Waymo]),
        ("--dataroot", args.dataroot.is_some(), &[Nuscenes]),
        ("--version", args.version.is_some(), &[Nuscenes]),
        ("--split", args.split.is_some(), &[Nuscenes]),
        ("--filters", args.filters.is_some(), &[Nuscenes]),
        ("--results", args.results.is_some(), &[Nuscenes, Kitti]),
        ("--annotations", args.annotations.is_some(), &[Av2]),
        ("--detections", args.detections.is_some(), &[Av2]),
        ("--labels", args.labels.is_some(), &[Kitti]),
        ("--dt", args.dt.is_some(), &[Waymo, Nuscenes, Av2, Kitti]),
        ("--horizon", args.horizon.is_some(), &[Waymo, Nuscenes, Av2, Kitti]),
        ("--ego-length", args.ego_length.is_some(), &[Waymo, Nuscenes, Av2, Kitti]),
        ("--ego-width", args.ego_width.is_some(), &[Waymo, Nuscenes, Av2, Kitti]),
        ("--ego-ahead", args.ego_ahead.is_some(), &[Waymo, Nuscenes, Av2, Kitti]),
    ];
    for (flag, given, formats) in flags {
        if !given {
            continue;
        }
        match format {
            None => {
                return Err(usage(
                    format!("{flag} is a data-set flag, but no --format was given"),
                    "add --format waymo|nuscenes|av2|kitti (docs/formats.md)",
                ));
            }
            Some(f) if !formats.contains(&f) => {
                let belongs: Vec<String> = formats.iter().map(|f| f.name()).collect();
                return Err(usage(
                    format!("{flag} is not read by --format {}", f.name()),
                    &format!("{flag} belongs to --format {}", belongs.join(" or ")),
                ));
            }
            Some(_) => {}
        }
    }
    Ok(())
}

fn required(value: &Option<PathBuf>, flag: &str, format: DatasetFormat) -> anyhow::Result<PathBuf> {
    value.clone().ok_or_else(|| {
        usage(
            format!("--format {} needs {flag}", format.name()),
            "see egolab convert --help and docs/formats.md",
        )
    })
}

fn filters(text: &str) -> anyhow::Result<nuscenes::Filters> {
    text.parse().map_err(|e| {
        usage(
            format!("--filters: {e}"),
            "use a comma-separated list of classes, range, points and racks, or none",
        )
    })
}

/// The input the flags describe (`None`: no `--format`), refusing a flag of another format
/// and a missing required one.
fn input(args: &DatasetArgs) -> anyhow::Result<Option<Input>> {
    check_flags(args, args.format)?;
    let Some(format) = args.format else { return Ok(None) };
    Ok(Some(match format {
        DatasetFormat::Waymo => {
            if args.pred.is_empty() {
                return Err(usage(
                    "--format waymo needs --pred".into(),
                    "give one or more prediction Objects files",
                ));
            }
            Input::Waymo(waymo::Input {
                ground_truth: required(&args.gt, "--gt", format)?,
                predictions: args.pred.clone(),
                poses: args.poses.clone(),
                difficulty: match args.difficulty.unwrap_or(DifficultyArg::Level2) {
                    DifficultyArg::Level1 => waymo::Difficulty::Level1,
                    DifficultyArg::Level2 => waymo::Difficulty::Level2,
                },
            })
        }
        DatasetFormat::Nuscenes => Input::Nuscenes(nuscenes::Input {
            dataroot: required(&args.dataroot, "--dataroot", format)?,
            version: args.version.clone().unwrap_or_else(|| "v1.0-trainval".into()),
            split: match args.split.as_deref() {
                None | Some("results") => nuscenes::Split::Results,
                Some("all") => nuscenes::Split::All,
                Some(file) if std::path::Path::new(file).is_file() => {
                    nuscenes::Split::Scenes(file.into())
                }
                Some(other) => {
                    return Err(usage(
                        format!(
                            "--split {other:?}: not \"results\", \"all\" or a file of scene names"
                        ),
                        "egolab does not ship the devkit's split lists: python -c \"from nuscenes.utils.splits import val; print('\\n'.join(val))\" > val.txt, then --split val.txt",
                    ));
                }
            },
            results: required(&args.results, "--results", format)?,
            filters: args.filters.as_deref().map(filters).transpose()?.unwrap_or_default(),
            samples: false,
        }),
        DatasetFormat::Av2 => Input::Av2(av2::Input {
            annotations: required(&args.annotations, "--annotations", format)?,
            detections: required(&args.detections, "--detections", format)?,
        }),
        DatasetFormat::Kitti => Input::Kitti(kitti::Input {
            labels: required(&args.labels, "--labels", format)?,
            results: required(&args.results, "--results", format)?,
        }),
    }))
}

/// What the frames of a data set's files cannot show, said beside the results: `Some` when
/// no frame has an ego pose after t = 0 (Waymo without `--poses`, KITTI, a log without its
/// ego poses), so SDE@t and the collision study are t = 0 only.
pub fn note(frames: &[Frame]) -> Option<&'static str> {
    frames.iter().all(|f| f.ego().poses.len() <= 1).then_some(
        "the files give no ego pose after t = 0 (Waymo: add --poses; KITTI has single frames): t = 0 only",
    )
}

/// The frames of a data set's files, or `None` without `--format`.
/// The data set `args` name, if any; `nuscenes_samples`: with nuScenes' own boxes for its
/// metrics (`--format nuscenes` only).
pub fn read(args: &DatasetArgs, nuscenes_samples: bool) -> anyhow::Result<Option<Dataset>> {
    let Some(mut input) = input(args)? else { return Ok(None) };
    if let Input::Nuscenes(nuscenes) = &mut input {
        nuscenes.samples = nuscenes_samples;
    }
    let defaults = Timing::default();
    let timing = Timing {
        dt_s: args.dt.unwrap_or(defaults.dt_s),
        horizon_s: args.horizon.unwrap_or(defaults.horizon_s),
    };
    let mut ego = input.default_ego();
    ego.length_m = args.ego_length.unwrap_or(ego.length_m);
    ego.width_m = args.ego_width.unwrap_or(ego.width_m);
    ego.center_ahead_m = args.ego_ahead.unwrap_or(ego.center_ahead_m);
    Ok(Some(egolab_datasets::read(&input, &timing, &ego)?))
}

/// `egolab convert`.
pub fn convert(args: &ConvertArgs) -> anyhow::Result<u8> {
    let target =
        output::Target { flag: "--out", path: &args.out, kind: output::FRAMES, force: args.force };
    if !target.is_stdout() {
        target.check_file()?;
    }
    if args.dataset.format.is_none() {
        return Err(usage(
            "egolab convert needs --format".into(),
            "--format waymo|nuscenes|av2|kitti (docs/formats.md)",
        ));
    }
    let frames = read(&args.dataset, false)?.expect("--format was given");
    if let Some(note) = note(&frames.frames) {
        eprintln!("egolab: note: {note}");
    }
    if frames.levels.iter().flatten().any(|&level| level > 1) {
        eprintln!(
            "egolab: note: egolab.frames/1 has no difficulty level: the LEVEL_2 marks are not written (eval --format waymo --metrics waymo keeps them)"
        );
    }
    let frames = frames.frames;
    output::emit(Some(target), |out| egolab_frames::write_frames_json(out, &frames))?;
    Ok(exit::OK)
}
