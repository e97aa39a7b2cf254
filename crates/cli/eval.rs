//! `egolab eval` and `egolab validate`.

use crate::args::{EvalArgs, InterpArg, IouRegionArg, MetricArgs};
use crate::exit::{self, BadInput};
use crate::{output, summary};
use anyhow::Context;
use egolab_frames::{NamedPair, read_frames};
use egolab_metrics::{Config, DistanceBucket, Evaluation, Frame, Interp, IouRegion};
use std::io::Read;
use std::path::Path;
use std::sync::mpsc;

/// Frames in flight between the parsing thread and the evaluating one.
const PIPELINE_DEPTH: usize = 64;

fn config(args: &MetricArgs) -> anyhow::Result<Config> {
    let config = Config {
        delta_m: args.delta,
        beta: args.beta,
        gate_m: args.gate,
        d_min_m: args.dmin,
        iou_thr: args.iou_thr,
        ego_scale: args.ego_scale,
        iou_region: match args.iou_region {
            IouRegionArg::Boundary => IouRegion::Boundary,
            IouRegionArg::Box => IouRegion::Box,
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

/// Reads `path` on a second thread while `on_frame` runs on this one: parsing and evaluating
/// overlap on two cores, and the frames still reach `on_frame` in file order.
fn stream_frames(path: &Path, mut on_frame: impl FnMut(Frame)) -> anyhow::Result<usize> {
    let input = open(path)?;
    let (send, receive) = mpsc::sync_channel::<Frame>(PIPELINE_DEPTH);
    let parser = std::thread::spawn(move || read_frames(input, |frame| drop(send.send(frame))));
    for frame in receive {
        on_frame(frame);
    }
    let n = parser.join().map_err(|_| anyhow::anyhow!("the frames parser panicked"))?;
    n.with_context(|| format!("reading frames file {}", path.display()))
}

pub fn eval(args: &EvalArgs) -> anyhow::Result<u8> {
    let config = config(&args.metric)?;
    let mut evaluation = Evaluation::new(config.clone())?;
    let mut pairs: Vec<NamedPair> = Vec::new();
    stream_frames(&args.frames, |frame| {
        for result in evaluation.add_frame(&frame) {
            let gt = frame.ground_truth()[result.gt_idx].id.clone();
            pairs.push(NamedPair { frame: frame.id().to_owned(), gt, result });
        }
    })?;
    let report = evaluation.finish();
    let text = if args.json {
        egolab_frames::metrics_json(&config, &report, &pairs)
    } else {
        summary::render(&args.frames, &report, pairs.len())
    };
    output::emit(args.out.as_deref(), &text)?;
    Ok(exit::OK)
}

pub fn validate(path: &Path) -> anyhow::Result<u8> {
    let mut n_frames = 0;
    let (mut n_gt, mut n_det) = (0, 0);
    stream_frames(path, |frame| {
        n_frames += 1;
        n_gt += frame.ground_truth().len();
        n_det += frame.detections().len();
    })?;
    output::write_stdout(&format!(
        "{}: valid egolab.frames/1 ({n_frames} frames, {n_gt} ground truths, {n_det} detections)\n",
        path.display()
    ))?;
    Ok(exit::OK)
}
