//! `egolab eval` and `egolab validate`.

use crate::args::{CollisionTruthArg, EvalArgs, InterpArg, IouRegionArg, MetricArgs, MetricFamily};
use crate::exit::{self, BadInput};
use crate::{output, summary};
use anyhow::Context;
use egolab_frames::{EvalDefinition, EvalPartial, Evaluator, Families, read_frames_with};
use egolab_metrics::{CollisionTruth, Config, DistanceBucket, Frame, Interp, IouRegion};
use egolab_official::NuscenesConfig;
use egolab_official::nuscenes::Sample;
use rayon::prelude::*;
use std::io::Read;
use std::path::Path;

fn config(args: &MetricArgs) -> anyhow::Result<Config> {
    let config = Config {
        delta_m: args.delta,
        beta: args.beta,
        gate_m: args.gate,
        d_min_m: args.dmin,
        iou_thr: args.iou_thr.default,
        iou_thr_by_class: args.iou_thr.by_class.clone(),
        ego_scale: args.ego_scale,
        iou_region: match args.iou_region {
            IouRegionArg::Boundary => IouRegion::Boundary,
            IouRegionArg::Box => IouRegion::Box,
        },
        collision_truth: match args.collision_truth {
            CollisionTruthArg::Boundary => CollisionTruth::Boundary,
            CollisionTruthArg::Box => CollisionTruth::Box,
        },
        interp: match args.interp {
            InterpArg::AllPoint => Interp::AllPoint,
            InterpArg::Point101 => Interp::Point101,
        },
        buckets: args
            .buckets
            .0
            .windows(2)
            .map(|w| DistanceBucket { min_m: w[0], max_m: w[1] })
            .collect(),
    };
    config.validate().map_err(|e| BadInput {
        message: format!("invalid setting: {e}"),
        details: vec![],
        hint: Some("see egolab eval --help for the ranges".into()),
    })?;
    Ok(config)
}

fn open(path: &Path) -> anyhow::Result<Box<dyn Read + Send>> {
    if path == Path::new("-") {
        return Ok(Box::new(std::io::stdin()));
    }
    let file = std::fs::File::open(path)
        .with_context(|| format!("opening frames file {}", path.display()))?;
    Ok(Box::new(file))
}

/// Threads for parsing and evaluating frames: `--jobs`, else every core (the splitter and the
/// in-order merge are light and share them).
fn threads(jobs: Option<usize>) -> usize {
    jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// Streams the frames of `path` through `map` (with their index) on `jobs` threads and into
/// `consume` in file order.
fn stream_frames<T: Send>(
    path: &Path,
    jobs: Option<usize>,
    map: impl Fn(usize, Frame) -> T + Sync,
    consume: impl FnMut(T),
) -> anyhow::Result<usize> {
    let input = open(path)?;
    read_frames_with(input, threads(jobs), map, consume)
        .with_context(|| format!("reading frames file {}", path.display()))
}

/// A frame, its index in the input, and what its data set's reader knows beyond it: Waymo
/// difficulty levels, nuScenes' own boxes.
type Input = (usize, Frame, Option<Vec<u8>>, Option<Sample>);

/// The SHA-256 of a file's bytes, read streaming.
fn file_sha256(path: &Path) -> anyhow::Result<String> {
    use sha2::{Digest, Sha256};
    let mut hasher = Sha256::new();
    let mut file = open(path)?;
    std::io::copy(&mut file, &mut hasher).with_context(|| format!("reading {}", path.display()))?;
    Ok(hasher.finalize().iter().map(|b| format!("{b:02x}")).collect())
}

/// The SHA-256 of frames as `egolab.frames/1` text (a data set's frames: what they hold,
/// whichever files they came from).
fn frames_sha256(frames: &[Frame]) -> anyhow::Result<String> {
    use sha2::{Digest, Sha256};
    let mut hasher = Sha256::new();
    egolab_frames::write_frames_json(&mut hasher, frames)?;
    Ok(hasher.finalize().iter().map(|b| format!("{b:02x}")).collect())
}

pub fn eval(args: &EvalArgs) -> anyhow::Result<u8> {
    let stem = args
        .frames
        .as_deref()
        .and_then(Path::file_stem)
        .map_or_else(|| args.dataset.format_name(), |s| s.to_string_lossy().into_owned());
    let shard_out = args.shard.map(|s| {
        args.out
            .clone()
            .unwrap_or_else(|| format!("{stem}.shard-{}-of-{}.partial", s.index, s.count).into())
    });
    let target = match &shard_out {
        Some(path) => {
            let target = output::Target {
                flag: "--out",
                path,
                kind: output::EVAL_PARTIAL,
                force: args.force,
            };
            if !target.is_stdout() {
                target.check_file()?;
            }
            Some(target)
        }
        None => output::eval_out(args.out.as_deref(), args.force)?,
    };
    let config = config(&args.metric)?;
    // nuScenes' mAP, TP errors and NDS: from the reader's own boxes and classes for nuScenes'
    // files, any other input's own classes and bird's-eye boxes.
    let with_nuscenes = args.metrics_include(MetricFamily::Nuscenes);
    let mut dataset = crate::dataset::read(&args.dataset, with_nuscenes)?;
    let native = dataset.as_mut().and_then(|d| d.nuscenes.take());
    let families = Families {
        waymo: args.metrics_include(MetricFamily::Waymo).then(|| Families::waymo_for(&config)),
        nuscenes: with_nuscenes.then(|| {
            native.as_ref().map_or_else(NuscenesConfig::frames, |(config, _)| config.clone())
        }),
    };
    // A shard's definition: the input's hash and frame count, then its range of frames.
    let definition = match args.shard {
        None => None,
        Some(shard) => {
            let (source, sha256, frames) = match (&args.frames, &dataset) {
                (_, Some(d)) => (
                    format!("--format {}", args.dataset.format_name()),
                    frames_sha256(&d.frames)?,
                    d.frames.len(),
                ),
                (Some(path), None) => {
                    let n = egolab_frames::count_frames(open(path)?)
                        .with_context(|| format!("reading frames file {}", path.display()))?;
                    (path.display().to_string(), file_sha256(path)?, n)
                }
                (None, None) => unreachable!("clap requires FRAMES without --format"),
            };
            Some(EvalDefinition {
                egolab: env!("CARGO_PKG_VERSION").to_owned(),
                source,
                sha256,
                frames: frames as u64,
                shards: shard.count,
            })
        }
    };
    let range = definition.as_ref().zip(args.shard).map(|(d, s)| d.range(s.index));
    // Per-pair results are kept only for the JSON output (and partials), which list them; the
    // summary needs their count alone.
    let template = Evaluator::new(config, families, args.json || args.shard.is_some())?;
    // Each frame is evaluated on its own, on any thread, into a one-frame evaluation; merged
    // in file order these equal, bit for bit, one evaluation of the whole file.
    let evaluate_frame = |(index, frame, levels, native): Input| {
        if range.as_ref().is_some_and(|r| !r.contains(&(index as u64))) {
            return None;
        }
        let mut one = template.empty();
        one.add_frame(&frame, levels.as_deref(), native.as_ref());
        Some(one)
    };
    let mut merged = template.empty();
    let mut consume = |one: Option<Evaluator>| {
        one.into_iter().for_each(|one| merged.merge(&one).expect("same settings"))
    };
    let jobs = args.jobs.map(|n| n as usize);
    let source = match (&args.frames, dataset) {
        (_, Some(dataset)) => {
            let note = crate::dataset::note(&dataset.frames);
            if let (Some(note), true) = (note, args.json) {
                eprintln!("egolab: note: {note}");
            }
            // In memory already: evaluated in parallel, a chunk of frames at a time (so that
            // only a chunk's one-frame evaluations wait to be merged), merged in order, as a
            // file's frames are; each chunk's frames are dropped once evaluated.
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads(jobs)).build()?;
            let mut native = native.map(|(_, samples)| samples.into_iter());
            let mut inputs = dataset
                .frames
                .into_iter()
                .zip(dataset.levels.into_iter().map(Some))
                .enumerate()
                .map(|(index, (frame, levels))| {
                    (index, frame, levels, native.as_mut().and_then(Iterator::next))
                });
            loop {
                let chunk: Vec<_> = inputs.by_ref().take(1024).collect();
                if chunk.is_empty() {
                    break;
                }
                let evaluated: Vec<_> =
                    pool.install(|| chunk.into_par_iter().map(evaluate_frame).collect());
                evaluated.into_iter().for_each(&mut consume);
            }
            let source = format!("--format {}", args.dataset.format_name());
            match note {
                Some(note) => format!("{source}\n({note})"),
                None => source,
            }
        }
        (Some(path), None) => {
            stream_frames(
                path,
                jobs,
                |index, frame| evaluate_frame((index, frame, None, None)),
                consume,
            )?;
            path.display().to_string()
        }
        (None, None) => unreachable!("clap requires FRAMES without --format"),
    };
    if let (Some(definition), Some(shard)) = (definition, args.shard) {
        let frames = merged.frames();
        let partial = EvalPartial::new(definition, shard.index, merged);
        output::emit(target, |out| out.write_all(&partial.to_bytes()))?;
        eprintln!(
            "egolab: shard {} of {}: {frames} of {} frames evaluated: wrote {}; merge every shard's with `egolab merge`",
            shard.index,
            shard.count,
            partial.definition().frames,
            shard_out.as_deref().unwrap_or(Path::new("-")).display()
        );
        return Ok(exit::OK);
    }
    let results = merged.results();
    if args.json {
        output::emit(target, |out| results.write_json(out))?;
    } else {
        let mut text = summary::render(&source, &results.report, results.n_pairs);
        if let Some([(_, w), (_, l)]) = &results.waymo {
            text += &summary::render_waymo(w, l);
        }
        if let Some(n) = &results.nuscenes {
            text += &summary::render_nuscenes(n);
        }
        output::emit(target, |out| out.write_all(text.as_bytes()))?;
    }
    Ok(exit::OK)
}

/// Checks one frames file and prints what it holds.
pub fn validate(path: &Path, jobs: Option<usize>) -> anyhow::Result<u8> {
    let mut n_frames = 0;
    let (mut n_gt, mut n_det) = (0, 0);
    stream_frames(
        path,
        jobs,
        |_, frame| (frame.ground_truth().len(), frame.detections().len()),
        |(gts, dets)| {
            n_frames += 1;
            n_gt += gts;
            n_det += dets;
        },
    )?;
    output::write_stdout(&format!(
        "{}: valid egolab.frames/1 ({n_frames} frames, {n_gt} ground truths, {n_det} detections)\n",
        path.display()
    ))?;
    Ok(exit::OK)
}
