//! `egolab study`: the collision correlation study into a report folder.

use crate::args::StudyArgs;
use crate::exit;
use anyhow::Context;
use egolab_study::correlation::{self, Configuration, StudyInput, StudyOptions, Tables};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The built-in scenario set: what `egolab study` runs when no scenario is named.
pub const DEFAULT_SCENARIO: &str = "scenarios/paper-study.toml";

pub fn study(args: &StudyArgs) -> anyhow::Result<u8> {
    let paths = scenario_paths(&args.scenarios)?;
    let import = crate::paths::Import::new(args.commonroad.with.as_deref(), args.commonroad.ego())?;
    let mut files = Vec::new();
    for path in &paths {
        let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
        let sha256 = correlation::sha256_hex(&bytes);
        // A study of recorded traffic replays every vehicle recorded throughout, in turn.
        for file in import.load_all(path, egolab_commonroad::Ego::Every)? {
            files.push((file, sha256.clone()));
        }
    }
    let inputs: Vec<StudyInput<'_>> =
        files.iter().map(|(file, h)| StudyInput { file, sha256: Some(h.as_str()) }).collect();
    let configurations = Configuration::all(&args.presets, &args.shapes);
    let out_dir = match &args.out {
        Some(dir) => dir.clone(),
        None if args.closed_loop => {
            Path::new("reports").join(format!("{}-closed-loop", files[0].0.name()))
        }
        None => Path::new("reports").join(files[0].0.name()),
    };
    let target = crate::output::Target {
        flag: "--out",
        path: &out_dir,
        kind: crate::output::STUDY,
        force: args.force,
    };
    target.check_folder()?;
    let total: u64 = files.iter().map(|(f, _)| args.episodes.unwrap_or(f.episodes())).sum();
    let bar = crate::progress::episodes_bar(total, args.quiet);
    let tick = || bar.inc(1);
    let options = StudyOptions {
        episodes: args.episodes,
        seed: args.seed,
        configurations: &configurations,
        records: args.records,
        progress: Some(&tick),
        closed_loop: args.closed_loop,
    };
    let started = Instant::now();
    let run = || correlation::study(&inputs, options);
    let study = match args.jobs {
        Some(jobs) => rayon::ThreadPoolBuilder::new()
            .num_threads(jobs as usize)
            .build()
            .context("starting the worker threads")?
            .install(run),
        None => run(),
    }
    .map_err(crate::run::unwrap_scenario)?;
    bar.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();
    let tables = Tables::of(&study);
    let files = correlation::render(&study, &tables).context("making the report")?;
    let pair_times = study.pair_times();
    let info = serde_json::json!({
        "elapsed_s": elapsed,
        "episodes": study.episodes,
        "episodes_per_s": study.episodes as f64 / elapsed,
        "pair_times": pair_times,
        "pair_times_per_s": pair_times as f64 / elapsed,
        "threads": args.jobs.map_or_else(rayon::current_num_threads, |j| j as usize),
    });
    let mut info = serde_json::to_vec_pretty(&info)?;
    info.push(b'\n');
    let mut all: Vec<(String, Vec<u8>)> = files.into_iter().map(|f| (f.name, f.bytes)).collect();
    all.push(("run-info.json".into(), info));
    target.write_folder(|dir| {
        for (name, bytes) in &all {
            let path = dir.join(name);
            std::fs::write(&path, bytes).with_context(|| format!("writing {}", path.display()))?;
        }
        Ok(())
    })?;
    eprintln!(
        "egolab: {} episodes x {} configurations in {elapsed:.1} s ({:.2} episodes/s, {:.0} pair-times/s): wrote {} files to {}",
        study.episodes,
        study.configurations.len(),
        study.episodes as f64 / elapsed,
        pair_times as f64 / elapsed,
        all.len(),
        out_dir.display()
    );
    Ok(exit::OK)
}

/// The scenario files named: files as given, folders as the `*.toml` files directly in them
/// (sorted); none: the built-in set.
fn scenario_paths(given: &[PathBuf]) -> anyhow::Result<Vec<PathBuf>> {
    if given.is_empty() {
        let default = PathBuf::from(DEFAULT_SCENARIO);
        if !default.is_file() {
            return Err(exit::BadInput {
                message: format!("the built-in study set {DEFAULT_SCENARIO} is not here"),
                details: vec![],
                hint: Some("run egolab from the repository's root, or name scenario files".into()),
            }
            .into());
        }
        return Ok(vec![default]);
    }
    crate::paths::scenario_files(given)
}
