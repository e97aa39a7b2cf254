//! `egolab eval` and `egolab validate`.

use crate::args::{CollisionTruthArg, EvalArgs, InterpArg, IouRegionArg, MetricArgs, MetricFamily};
use crate::exit::{self, BadInput};
use crate::{output, summary};
use anyhow::Context;
use egolab_frames::{NamedPair, read_frames_with};
use egolab_metrics::{
    CollisionTruth, Config, DistanceBucket, Evaluation, Frame, Interp, IouRegion,
};
use egolab_official::nuscenes::Sample;
use egolab_official::{NuscenesAccumulator, NuscenesConfig, WaymoAccumulator, WaymoConfig};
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

/// Streams the frames of `path` through `map` on `jobs` threads and into `consume` in file
/// order.
fn stream_frames<T: Send>(
    path: &Path,
    jobs: Option<usize>,
    map: impl Fn(Frame) -> T + Sync,
    consume: impl FnMut(T),
) -> anyhow::Result<usize> {
    let input = open(path)?;
    read_frames_with(input, threads(jobs), map, consume)
        .with_context(|| format!("reading frames file {}", path.display()))
}

/// One frame's evaluations (egocentric, and Waymo's and nuScenes' when asked for), its known
/// pairs' count and, for the JSON output, the pairs.
struct Evaluated {
    egocentric: Evaluation,
    waymo: Option<[WaymoAccumulator; 2]>,
    nuscenes: Option<NuscenesAccumulator>,
    count: usize,
    named: Vec<NamedPair>,
}

/// A frame and what its data set's reader knows beyond it: Waymo difficulty levels, nuScenes'
/// own boxes.
type Input = (Frame, Option<Vec<u8>>, Option<Sample>);

pub fn eval(args: &EvalArgs) -> anyhow::Result<u8> {
    let target = args.out.as_deref().map(|path| output::Target {
        flag: "--out",
        path,
        kind: output::EVAL,
        force: args.force,
    });
    if let Some(target) = target.filter(|t| !t.is_stdout()) {
        target.check_file()?;
    }
    let config = config(&args.metric)?;
    let mut evaluation = Evaluation::new(config.clone())?;
    // Per-pair results are kept only for the JSON output, which lists them; the summary
    // needs their count alone.
    let mut pairs: Vec<NamedPair> = Vec::new();
    let mut n_pairs = 0;
    // Each frame is evaluated on its own, on any thread, into a one-frame evaluation; merged
    // in file order these equal, bit for bit, one evaluation of the whole file.
    // Waymo's AP/APH and its LET-AP/APH/APL: two configurations, two accumulators.
    let waymo_config = args.metrics_include(MetricFamily::Waymo).then(|| {
        let mut plain = WaymoConfig::default();
        for (c, class) in egolab_official::waymo::CLASSES.iter().enumerate() {
            if let Some(&thr) = args.metric.iou_thr.by_class.get(*class) {
                plain.iou_thresholds[c] = thr;
            }
        }
        [plain, WaymoConfig::let_default()]
    });
    let new_waymo = |c: &[WaymoConfig; 2]| c.clone().map(WaymoAccumulator::new);
    let mut waymo = waymo_config.as_ref().map(new_waymo);
    // nuScenes' mAP, TP errors and NDS: from the reader's own boxes and classes for nuScenes'
    // files, any other input's own classes and bird's-eye boxes.
    let with_nuscenes = args.metrics_include(MetricFamily::Nuscenes);
    let mut dataset = crate::dataset::read(&args.dataset, with_nuscenes)?;
    let native = dataset.as_mut().and_then(|d| d.nuscenes.take());
    let nuscenes_config = with_nuscenes
        .then(|| native.as_ref().map_or_else(NuscenesConfig::frames, |(config, _)| config.clone()));
    let mut nuscenes = nuscenes_config.clone().map(NuscenesAccumulator::new);
    let evaluate_frame = |(frame, levels, native): Input| {
        let mut one = Evaluation::new(config.clone()).expect("the config was validated");
        let results = one.add_frame(&frame);
        let one_waymo = waymo_config.as_ref().map(|c| {
            let mut w = new_waymo(c);
            w.iter_mut().for_each(|w| w.add_frame(&frame, levels.as_deref()));
            w
        });
        let one_nuscenes = nuscenes_config.as_ref().map(|c| {
            let mut n = NuscenesAccumulator::new(c.clone());
            n.add_sample(&native.unwrap_or_else(|| Sample::from_frame(&frame)));
            n
        });
        let count = results.len();
        let named: Vec<NamedPair> = if args.json {
            results
                .into_iter()
                .map(|result| NamedPair {
                    frame: frame.id().to_owned(),
                    gt: frame.ground_truth()[result.gt_idx].id.clone(),
                    result,
                })
                .collect()
        } else {
            Vec::new()
        };
        Evaluated { egocentric: one, waymo: one_waymo, nuscenes: one_nuscenes, count, named }
    };
    let mut consume = |one: Evaluated| {
        evaluation.merge(&one.egocentric).expect("same config");
        if let (Some(all), Some(one)) = (waymo.as_mut(), one.waymo.as_ref()) {
            all.iter_mut().zip(one).for_each(|(all, one)| all.merge(one));
        }
        if let (Some(all), Some(one)) = (nuscenes.as_mut(), one.nuscenes.as_ref()) {
            all.merge(one);
        }
        n_pairs += one.count;
        pairs.extend(one.named);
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
            let mut inputs =
                dataset.frames.into_iter().zip(dataset.levels.into_iter().map(Some)).map(
                    |(frame, levels)| (frame, levels, native.as_mut().and_then(Iterator::next)),
                );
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
            stream_frames(path, jobs, |frame| evaluate_frame((frame, None, None)), consume)?;
            path.display().to_string()
        }
        (None, None) => unreachable!("clap requires FRAMES without --format"),
    };
    let report = evaluation.finish();
    let waymo = waymo.map(|w| w.map(|w| w.finish()));
    let waymo =
        waymo_config.as_ref().zip(waymo.as_ref()).map(|(c, r)| ((&c[0], &r[0]), (&c[1], &r[1])));
    let nuscenes = nuscenes.map(|n| n.finish());
    if args.json {
        output::emit(target, |out| {
            egolab_frames::write_metrics_json_with(
                out,
                &config,
                &report,
                &pairs,
                waymo,
                nuscenes.as_ref(),
            )
        })?;
    } else {
        let mut text = summary::render(&source, &report, n_pairs);
        if let Some(((_, w), (_, l))) = waymo {
            text += &summary::render_waymo(w, l);
        }
        if let Some(n) = &nuscenes {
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
        |frame| (frame.ground_truth().len(), frame.detections().len()),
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
