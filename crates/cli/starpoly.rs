//! `egolab starpoly train` and `egolab starpoly eval`: the learned StarPoly's network trained
//! on, and scored against, simulated detections.

use crate::args::{StarpolyCommand, StarpolyData, StarpolyEvalArgs, StarpolyTrainArgs};
use crate::exit::{self, BadInput};
use crate::output::{STARPOLY_MODEL, STARPOLY_TRAINING, Target};
use anyhow::Context;
use egolab_scenario::ScenarioFile;
use egolab_starnet::{
    LossValues, LossWeights, NetConfig, Sample, StarNet, TrainOptions, Trainer, evaluate,
};
use egolab_study::starpoly_data::{DataOptions, samples};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

pub fn starpoly(command: &StarpolyCommand) -> anyhow::Result<u8> {
    match command {
        StarpolyCommand::Train(args) => train(args),
        StarpolyCommand::Eval(args) => eval(args),
    }
}

/// What `train` reads by default, and `eval`.
const TRAIN_DEFAULTS: (&str, &str) = ("scenarios/paper-study.toml", "mvf-like");
const EVAL_DEFAULTS: (&str, &str) = ("scenarios/calibration.toml", "pvrcnn-like");

/// The scenarios (given, or `defaults.0`), read, and the preset (given, or `defaults.1`).
fn load(
    data: &StarpolyData,
    defaults: (&str, &'static str),
) -> anyhow::Result<(Vec<PathBuf>, Vec<ScenarioFile>, String)> {
    let paths = if data.scenarios.is_empty() {
        vec![PathBuf::from(defaults.0)]
    } else {
        data.scenarios.clone()
    };
    let files = paths.iter().map(|p| Ok(ScenarioFile::load(p)?)).collect::<anyhow::Result<_>>()?;
    Ok((paths, files, data.preset.clone().unwrap_or_else(|| defaults.1.to_owned())))
}

/// The samples of episodes `range` (per file) of `files`, with a bar.
fn gather(
    (files, preset): (&[ScenarioFile], &str),
    data: &StarpolyData,
    (first, count): (u64, u64),
    config: &NetConfig,
    what: &str,
) -> anyhow::Result<Vec<Sample>> {
    let bar = crate::progress::bar(count * files.len() as u64, "episodes", data.quiet);
    bar.set_message(what.to_owned());
    let tick = || bar.inc(1);
    let refs: Vec<&ScenarioFile> = files.iter().collect();
    let options = DataOptions {
        preset,
        episodes: first..first + count,
        seed: data.seed,
        progress: Some(&tick),
    };
    let run = || samples(&refs, config, &options);
    let out = match data.jobs {
        Some(jobs) => rayon::ThreadPoolBuilder::new()
            .num_threads(jobs as usize)
            .build()
            .context("starting the thread pool")?
            .install(run),
        None => run(),
    }
    .map_err(crate::run::unwrap_scenario)?;
    bar.finish_and_clear();
    Ok(out)
}

fn read_model(path: &Path) -> anyhow::Result<StarNet> {
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    StarNet::from_safetensors(&bytes).map_err(|e| {
        BadInput { message: format!("{}: {e}", path.display()), details: vec![], hint: None }.into()
    })
}

fn train(args: &StarpolyTrainArgs) -> anyhow::Result<u8> {
    let out = Target { flag: "--out", path: &args.out, kind: STARPOLY_MODEL, force: args.force };
    out.check_file()?;
    let report = args.report.as_deref().map(|path| Target {
        flag: "--report",
        path,
        kind: STARPOLY_TRAINING,
        force: args.force,
    });
    if let Some(report) = &report {
        report.check_folder()?;
    }
    let net = match &args.init {
        Some(path) => read_model(path)?,
        None => {
            let config = NetConfig {
                points: args.points as usize,
                encoder: args.encoder.iter().map(|&w| w as usize).collect(),
                hidden: args.hidden as usize,
                directions: egolab_geom::DEFAULT_DIRECTIONS,
            };
            StarNet::new(config, args.train_seed).map_err(|e| BadInput {
                message: e.to_string(),
                details: vec![],
                hint: None,
            })?
        }
    };
    let (paths, files, preset) = load(&args.data, TRAIN_DEFAULTS)?;
    let episodes =
        args.data.episodes.unwrap_or_else(|| files.iter().map(|f| f.episodes()).min().unwrap_or(1));
    let started = Instant::now();
    let config = net.config().clone();
    let input = (files.as_slice(), preset.as_str());
    let training = gather(input, &args.data, (0, episodes), &config, "training data")?;
    let validation = gather(
        input,
        &args.data,
        (episodes, args.validation_episodes),
        &config,
        "validation data",
    )?;
    if training.is_empty() {
        return Err(BadInput {
            message: format!(
                "no detected object in {} episodes of the scenarios with preset {}",
                episodes, preset
            ),
            details: vec![],
            hint: Some("use scenarios with road users the lidar sees".into()),
        }
        .into());
    }
    let data_s = started.elapsed().as_secs_f64();
    let options = TrainOptions {
        epochs: args.epochs as usize,
        batch: args.batch as usize,
        learning_rate: args.learning_rate,
        seed: args.train_seed,
        mirror: !args.no_mirror,
        ..TrainOptions::default()
    };
    let weights = options.weights;
    let batch = options.batch;
    let mut rows = vec![Row {
        epoch: 0,
        train: evaluate(Some(&net), &training, weights, batch)?,
        validation: evaluate(Some(&net), &validation, weights, batch)?,
    }];
    let boxes = evaluate(None, &validation, weights, batch)?;
    let mut trainer = Trainer::new(net, options)?;
    let steps_per_epoch = training.len().div_ceil(batch) as u64;
    let bar = crate::progress::bar(steps_per_epoch * args.epochs, "steps", args.data.quiet);
    for epoch in 1..=args.epochs as usize {
        bar.set_message(format!("epoch {epoch}"));
        let train = trainer.epoch(&training, &mut || bar.inc(1))?;
        let validation = evaluate(Some(trainer.net()), &validation, weights, batch)?;
        if !args.data.quiet {
            // A line per epoch, on a terminal or not (a CI log shows how training goes).
            bar.suspend(|| {
                eprintln!(
                    "epoch {epoch}/{}: training loss {:.4}, held-out {:.4}",
                    args.epochs, train.total, validation.total
                )
            });
        }
        rows.push(Row { epoch, train, validation });
        let bytes = trainer.net().to_safetensors()?;
        out.write_file(|w| w.write_all(&bytes))?;
    }
    bar.finish_and_clear();
    let train_s = started.elapsed().as_secs_f64() - data_s;
    let text = render(
        args,
        Data {
            paths: &paths,
            preset: &preset,
            training: &training,
            validation: &validation,
            episodes,
        },
        trainer.net(),
        &rows,
        boxes,
        (data_s, train_s),
    );
    if let Some(report) = &report {
        report.write_folder(|dir| {
            std::fs::write(dir.join("report.md"), &text)?;
            std::fs::write(dir.join("curve.csv"), curve_csv(&rows))?;
            Ok(())
        })?;
    }
    eprint!("{}", summary_line(&rows, boxes));
    Ok(exit::OK)
}

/// One epoch's mean losses (epoch 0: before training).
struct Row {
    epoch: usize,
    train: LossValues,
    validation: LossValues,
}

impl Row {
    /// The epoch, then L, L_c, L_a, L_t of training and of the held-out samples, with
    /// `digits` decimals: the curve's CSV row and the report's table row.
    fn cells(&self, digits: usize) -> Vec<String> {
        let (t, v) = (self.train, self.validation);
        std::iter::once(self.epoch.to_string())
            .chain(
                [
                    t.total,
                    t.coverage,
                    t.accuracy,
                    t.tightness,
                    v.total,
                    v.coverage,
                    v.accuracy,
                    v.tightness,
                ]
                .map(|x| format!("{x:.digits$}")),
            )
            .collect()
    }
}

fn summary_line(rows: &[Row], boxes: LossValues) -> String {
    let last = rows.last().expect("epoch 0 at least");
    format!(
        "trained {} epochs: held-out loss {:.4} (coverage {:.4}), the boxes' {:.4} (coverage {:.4})\n",
        last.epoch, last.validation.total, last.validation.coverage, boxes.total, boxes.coverage
    )
}

fn curve_csv(rows: &[Row]) -> String {
    let mut csv = String::from(
        "epoch,train_loss,train_coverage,train_accuracy,train_tightness,validation_loss,validation_coverage,validation_accuracy,validation_tightness\n",
    );
    for r in rows {
        let _ = writeln!(csv, "{}", r.cells(6).join(","));
    }
    csv
}

/// What a training run read.
struct Data<'a> {
    paths: &'a [PathBuf],
    preset: &'a str,
    training: &'a [Sample],
    validation: &'a [Sample],
    episodes: u64,
}

fn render(
    args: &StarpolyTrainArgs,
    Data { paths, preset, training, validation, episodes }: Data<'_>,
    net: &StarNet,
    rows: &[Row],
    boxes: LossValues,
    (data_s, train_s): (f64, f64),
) -> String {
    let c = net.config();
    let scenarios: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
    let mut md = String::from("# StarPoly training\n\n");
    let _ = writeln!(
        md,
        "`egolab starpoly train --scenarios {} --preset {}{} --episodes {episodes} --validation-episodes {} --train-seed {} --epochs {} --batch {}{} --out {}`\n",
        scenarios.join(" "),
        preset,
        args.data.seed.map(|s| format!(" --seed {s}")).unwrap_or_default(),
        args.validation_episodes,
        args.train_seed,
        args.epochs,
        args.batch,
        if args.no_mirror { " --no-mirror" } else { "" },
        args.out.display(),
    );
    let _ = writeln!(
        md,
        "Data: {} training samples (episodes 0-{} of each file{}) and {} held-out ones (the next {}), one per object the `{}` detector reports in a frame. Network: {} points per crop, encoder {:?}, hidden {}, {} radii; {} parameters. Adam (beta1 0.9, beta2 0.99, learning rate {}), batches of {}, loss L_c + {} L_a + {} L_t. Time: {:.0} s simulating, {:.0} s training.\n",
        training.len(),
        episodes.saturating_sub(1),
        if args.no_mirror {
            ""
        } else {
            "; each mirrored across its box's axis with probability 1/2 in every epoch"
        },
        validation.len(),
        args.validation_episodes,
        preset,
        c.points,
        c.encoder,
        c.hidden,
        c.directions,
        net.parameter_count(),
        args.learning_rate,
        args.batch,
        LossWeights::default().accuracy,
        LossWeights::default().tightness,
        data_s,
        train_s,
    );
    let _ = writeln!(
        md,
        "The detection boxes themselves (the network's starting point) on the held-out samples: loss {:.4}, coverage {:.4}, accuracy {:.4}, tightness {:.4}.\n",
        boxes.total, boxes.coverage, boxes.accuracy, boxes.tightness
    );
    md.push_str("## Loss curve (means over samples; epoch 0 is the untrained network)\n\n| epoch | train L | train L_c | train L_a | train L_t | held-out L | held-out L_c | held-out L_a | held-out L_t |\n|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for r in rows {
        let _ = writeln!(md, "| {} |", r.cells(4).join(" | "));
    }
    md.push_str("\nAn epoch's training losses are the means over its batches before each step; the held-out ones are measured after the epoch.\n");
    md
}

fn eval(args: &StarpolyEvalArgs) -> anyhow::Result<u8> {
    let (owned, name);
    let net: &StarNet = match &args.model {
        Some(path) => {
            owned = read_model(path)?;
            name = path.display().to_string();
            &owned
        }
        None => {
            name = egolab_starnet::SHIPPED_NAME.to_owned();
            egolab_starnet::shipped()
        }
    };
    let (_, files, preset) = load(&args.data, EVAL_DEFAULTS)?;
    let episodes =
        args.data.episodes.unwrap_or_else(|| files.iter().map(|f| f.episodes()).min().unwrap_or(1));
    let data = gather((&files, &preset), &args.data, (0, episodes), net.config(), "samples")?;
    let weights = LossWeights::default();
    let boxes = evaluate(None, &data, weights, 256)?;
    let learned = evaluate(Some(net), &data, weights, 256)?;
    let mut text = format!(
        "{} samples ({} episodes per file, preset {}); mean losses per object:\n\n| shape | L | L_c | L_a | L_t |\n|---|---:|---:|---:|---:|\n",
        data.len(),
        episodes,
        preset
    );
    for (what, v) in [("detection box".to_owned(), boxes), (name, learned)] {
        let _ = writeln!(
            text,
            "| {what} | {:.4} | {:.4} | {:.4} | {:.4} |",
            v.total, v.coverage, v.accuracy, v.tightness
        );
    }
    crate::output::write_stdout(&text)?;
    Ok(exit::OK)
}
