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
    let name = files[0].0.name();
    let out = match (&args.out, args.shard) {
        (Some(path), _) => path.clone(),
        (None, Some(shard)) => {
            PathBuf::from(format!("{name}.shard-{}-of-{}.partial", shard.index, shard.count))
        }
        (None, None) => default_folder(&name, args.closed_loop),
    };
    let folder = crate::output::Target {
        flag: "--out",
        path: &out,
        kind: crate::output::STUDY,
        force: args.force,
    };
    let partial = crate::output::Target {
        flag: "--out",
        path: &out,
        kind: crate::output::PARTIAL,
        force: args.force,
    };
    match args.shard {
        Some(_) => partial.check_file()?,
        None => folder.check_folder()?,
    }
    let total: u64 = files.iter().map(|(f, _)| args.episodes.unwrap_or(f.episodes())).sum();
    let mine = args.shard.map_or(total, |s| {
        (0..total).filter(|g| g % u64::from(s.count) == u64::from(s.index)).count() as u64
    });
    let bar = crate::progress::episodes_bar(mine, args.quiet);
    let tick = || bar.inc(1);
    let options = StudyOptions {
        episodes: args.episodes,
        seed: args.seed,
        configurations: &configurations,
        records: args.records,
        progress: Some(&tick),
        closed_loop: args.closed_loop,
    };
    let threads = args.jobs.map_or_else(rayon::current_num_threads, |j| j as usize);
    let in_pool = |run: &(dyn Fn() -> anyhow::Result<Ran> + Sync)| match args.jobs {
        Some(jobs) => rayon::ThreadPoolBuilder::new()
            .num_threads(jobs as usize)
            .build()
            .context("starting the worker threads")?
            .install(run),
        None => run(),
    };
    let started = Instant::now();
    let ran = in_pool(&|| {
        Ok(match args.shard {
            Some(shard) => Ran::Shard(
                correlation::study_shard(&inputs, options, shard)
                    .map_err(crate::run::unwrap_scenario)?,
            ),
            None => Ran::Study(
                correlation::study(&inputs, options).map_err(crate::run::unwrap_scenario)?,
            ),
        })
    })?;
    bar.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();
    match ran {
        Ran::Shard(shard) => {
            crate::output::emit(Some(partial), |w| w.write_all(&shard.to_bytes()))?;
            eprintln!(
                "egolab: shard {} of {}: {} episode(s) x {} configurations in {elapsed:.1} s ({:.2} episodes/s): wrote {}; merge every shard's with `egolab merge`",
                args.shard.map_or(0, |s| s.index),
                shard.definition().shards,
                shard.episodes(),
                configurations.len(),
                shard.episodes() as f64 / elapsed,
                out.display()
            );
        }
        Ran::Study(study) => {
            let pair_times = study.pair_times();
            let info = serde_json::json!({
                "elapsed_s": elapsed,
                "episodes": study.episodes,
                "episodes_per_s": study.episodes as f64 / elapsed,
                "pair_times": pair_times,
                "pair_times_per_s": pair_times as f64 / elapsed,
                "threads": threads,
            });
            let written = write_report(&study, &folder, info)?;
            eprintln!(
                "egolab: {} episodes x {} configurations in {elapsed:.1} s ({:.2} episodes/s, {:.0} pair-times/s): wrote {written} files to {}",
                study.episodes,
                study.configurations.len(),
                study.episodes as f64 / elapsed,
                pair_times as f64 / elapsed,
                out.display()
            );
        }
    }
    Ok(exit::OK)
}

/// What a study run gives: the whole study, or one shard's partial.
enum Ran {
    Study(correlation::Study),
    Shard(correlation::Partial),
}

/// Where a study's report goes by default: reports/NAME (NAME-closed-loop).
pub(crate) fn default_folder(name: &str, closed_loop: bool) -> PathBuf {
    match closed_loop {
        true => Path::new("reports").join(format!("{name}-closed-loop")),
        false => Path::new("reports").join(name),
    }
}

/// The report folder of `study`, with `info` as run-info.json; the number of files written.
pub(crate) fn write_report(
    study: &correlation::Study,
    target: &crate::output::Target<'_, crate::output::FolderKind>,
    info: serde_json::Value,
) -> anyhow::Result<usize> {
    let tables = Tables::of(study);
    let files = correlation::render(study, &tables).context("making the report")?;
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
    Ok(all.len())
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
