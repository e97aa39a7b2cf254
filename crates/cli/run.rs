//! `egolab run` (simulate a scenario into frames, metrics and a summary) and `egolab validate`.

use crate::{eval, exit, output, summary};
use anyhow::Context;
use egolab_scenario::ScenarioFile;
use egolab_study::{RunError, RunOptions, RunOutput};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

use crate::args::{ImportArgs, RunArgs};
use crate::paths::Import;

/// `egolab import`: a CommonRoad file as an egolab scenario, checked, then written.
pub fn import(args: &ImportArgs) -> anyhow::Result<u8> {
    if args.file.extension().is_none_or(|x| x != "xml") {
        return Err(exit::BadInput {
            message: format!(
                "{}: egolab import reads CommonRoad files (*.xml)",
                args.file.display()
            ),
            details: vec![],
            hint: Some("an egolab scenario (*.toml) is already one".to_owned()),
        }
        .into());
    }
    let target = output::Target {
        flag: "--out",
        path: &args.out,
        kind: output::IMPORTED,
        force: args.force,
    };
    if !target.is_stdout() {
        target.check_file()?;
    }
    let import = Import::new(args.commonroad.with.as_deref(), args.commonroad.ego())?;
    // Loading checks the scenario; its source is the text to write.
    let file = import.load(&args.file)?;
    output::emit(Some(target), |w| w.write_all(file.source().text().as_bytes()))?;
    let scenario = file.resolve(egolab_scenario::Draw::Lower)?;
    if target.is_stdout() {
        return Ok(exit::OK);
    }
    eprintln!(
        "egolab: wrote {} ({} objects, {} s, {} episodes); run it with `egolab run {} --out DIR` \
         (it reads its presets from {})",
        args.out.display(),
        scenario.objects.len(),
        scenario.timing.duration,
        file.episodes(),
        args.out.display(),
        args.out.parent().unwrap_or(Path::new("")).join("detectors").display()
    );
    Ok(exit::OK)
}

pub fn run(args: &RunArgs) -> anyhow::Result<u8> {
    let folder =
        output::Target { flag: "--out", path: &args.out, kind: output::RUN, force: args.force };
    folder.check_folder()?;
    let recording = args.record.as_deref().map(|path| output::Target {
        flag: "--record",
        path,
        kind: output::RECORDING,
        force: args.force,
    });
    if let Some(target) = recording.filter(|t| !t.is_stdout()) {
        target.check_file()?;
    }
    let import = Import::new(args.commonroad.with.as_deref(), args.commonroad.ego())?;
    let file = import.load(&args.scenario)?;
    let options = RunOptions {
        episodes: args.episodes,
        seed: args.seed,
        record: args.record.as_ref().map(|_| args.record_episode),
        detector: None,
    };
    let out = match args.jobs {
        Some(jobs) => rayon::ThreadPoolBuilder::new()
            .num_threads(jobs as usize)
            .build()
            .context("starting the worker threads")?
            .install(|| egolab_study::run(&file, options))
            .map_err(unwrap_scenario)?,
        None => egolab_study::run(&file, options).map_err(unwrap_scenario)?,
    };
    // A recording named inside the folder goes in with the rest (written after the swap, it
    // would be lost to, or survive from, another run).
    let recording_inside = recording
        .filter(|t| t.path.parent() == Some(args.out.as_path()))
        .and_then(|t| t.path.file_name());
    // The folder is filled apart and renamed into place whole, so that its files are always
    // of one run, however many run at once or are killed.
    folder.write_folder(|dir| {
        let file = |name: &str| -> anyhow::Result<std::io::BufWriter<std::fs::File>> {
            let path = dir.join(name);
            let file = std::fs::File::create(&path)
                .with_context(|| format!("creating {}", path.display()))?;
            Ok(std::io::BufWriter::new(file))
        };
        let mut frames = file("frames.json")?;
        egolab_frames::write_frames_json(&mut frames, &out.frames)?;
        frames.flush()?;
        let mut metrics = file("metrics.json")?;
        egolab_frames::write_metrics_json(&mut metrics, &out.config, &out.report, &out.pairs)?;
        metrics.flush()?;
        if !out.outcomes.is_empty() {
            let mut text = serde_json::to_string_pretty(&outcomes_json(&out))?;
            text.push('\n');
            file("outcomes.json")?.write_all(text.as_bytes())?;
        }
        // The summary names the frames file relative to itself, so that it does not depend on
        // where the run was written.
        let text = render(&args.scenario, Path::new("frames.json"), &out);
        file("summary.md")?.write_all(text.as_bytes())?;
        if let (Some(name), Some(bytes)) = (recording_inside, &out.recording) {
            std::fs::write(dir.join(name), bytes)?;
        }
        Ok(())
    })?;
    if let (Some(target), Some(bytes), None) = (recording, &out.recording, recording_inside) {
        output::emit(Some(target), |w| w.write_all(bytes))?;
    }
    eprintln!(
        "egolab: {} episode{}, {} frames, {} collision{}: wrote frames.json, metrics.json and summary.md to {}",
        out.episodes,
        if out.episodes == 1 { "" } else { "s" },
        out.frames.len(),
        out.collisions.len(),
        if out.collisions.len() == 1 { "" } else { "s" },
        args.out.display()
    );
    Ok(exit::OK)
}

/// `egolab calibrate`: the report, exit code 1 when a check fails.
pub fn calibrate(
    scenario: &Path,
    (episodes, seeds): (Option<u64>, u64),
    out: Option<output::Target<'_, output::FileKind>>,
) -> anyhow::Result<u8> {
    calibration_report(scenario, episodes, out, |file, name, shown| {
        let calibration = egolab_study::calibration::calibrate(file, episodes, seeds)?;
        Ok((calibration.render(name, shown), calibration.passed()))
    })
}

/// `egolab calibrate --fit-scales`: the detector presets' scales from published accuracy.
pub fn fit_scales(
    scenario: &Path,
    episodes: Option<u64>,
    out: Option<output::Target<'_, output::FileKind>>,
) -> anyhow::Result<u8> {
    calibration_report(scenario, episodes, out, |file, name, shown| {
        let fits = egolab_study::calibration::fit_scales(file, episodes)?;
        Ok((egolab_study::calibration::render_scales(&fits, name, shown), true))
    })
}

/// `egolab calibrate --search N`: the seeded parameter search on the fitted statistics.
pub fn search(
    scenario: &Path,
    episodes: Option<u64>,
    (iterations, seed): (u64, u64),
    out: Option<output::Target<'_, output::FileKind>>,
) -> anyhow::Result<u8> {
    calibration_report(scenario, episodes, out, |file, name, shown| {
        let found = egolab_study::search::search(file, episodes, iterations, seed)?;
        Ok((found.render(name, shown), true))
    })
}

/// What the three `calibrate` modes share: refuse a target egolab may not replace before any
/// work, load the scenario, let `make` compute the report (from the file, the scenario's name
/// and the episodes it ran) and whether it passed, and write it. Exit code 1 when it did not.
fn calibration_report(
    scenario: &Path,
    episodes: Option<u64>,
    out: Option<output::Target<'_, output::FileKind>>,
    make: impl FnOnce(&ScenarioFile, &str, u64) -> Result<(String, bool), RunError>,
) -> anyhow::Result<u8> {
    if let Some(target) = out.filter(|t| !t.is_stdout()) {
        target.check_file()?;
    }
    let file = Import::default().load(scenario)?;
    let shown = episodes.unwrap_or(file.episodes());
    let (text, passed) =
        make(&file, &scenario.display().to_string(), shown).map_err(unwrap_scenario)?;
    output::emit(out, |w| w.write_all(text.as_bytes()))?;
    Ok(if passed { exit::OK } else { exit::EXPECTATIONS_FAILED })
}

/// A bad scenario as itself, so that the exit code and the problem list see it.
pub(crate) fn unwrap_scenario(err: RunError) -> anyhow::Error {
    match err {
        RunError::Scenario(scenario) => scenario.into(),
        other => other.into(),
    }
}

/// The run's summary.md: what ran, the collisions rapier reported, the metrics table.
fn render(scenario: &Path, frames_path: &Path, out: &RunOutput) -> String {
    let mut s = String::new();
    let n_gt: usize = out.frames.iter().map(|f| f.ground_truth().len()).sum();
    let _ = writeln!(s, "# Run of `{}` ({})\n", out.name, scenario.display());
    let _ = writeln!(
        s,
        "Seed {}, {} episode{}, {} perception frames, {} ground-truth objects in them.\n",
        out.seed,
        out.episodes,
        if out.episodes == 1 { "" } else { "s" },
        out.frames.len(),
        n_gt
    );
    if let Some(preset) = &out.preset {
        let _ = writeln!(s, "Detector preset: {preset}.\n");
    }
    let _ = writeln!(s, "## Collisions\n");
    if out.collisions.is_empty() {
        let _ = writeln!(s, "None: no two outlines overlapped.\n");
    } else {
        let _ = writeln!(s, "Contacts rapier reported as the outlines began to overlap.\n");
        let _ = writeln!(s, "| episode | t (s) | between |\n|---:|---:|---|");
        for c in &out.collisions {
            let _ = writeln!(
                s,
                "| {} | {:.2} | {} and {} |",
                c.episode, c.t_s, c.between.0, c.between.1
            );
        }
        s.push('\n');
    }
    if !out.outcomes.is_empty() {
        let _ = writeln!(s, "## Closed-loop outcomes\n");
        let _ = writeln!(
            s,
            "The ego's planner drove on what it perceived. Per episode: its collisions (and how \
             many were its fault, by nuPlan's classes), its hard-braking events (and how many \
             had no true obstacle ahead), the least time to collision and distance to any true \
             outline, the metres it made along its route, its largest jerk, and nuPlan's \
             closed-loop score of the drive (docs/scenario-format.md, \"Closed loop\"; every \
             part of it in `outcomes.json`).\n"
        );
        let _ = writeln!(
            s,
            "| episode | collisions | at fault | hard braking | phantom | min TTC (s) | min distance (m) | progress (m) | max jerk (m/s^3) | score |\n|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
        );
        let opt = |v: Option<f64>| v.map_or_else(|| "-".to_owned(), |v| format!("{v:.2}"));
        for (episode, o) in out.outcomes.iter().enumerate() {
            let _ = writeln!(
                s,
                "| {episode} | {} | {} | {} | {} | {} | {} | {:.1} | {:.1} | {:.3} |",
                o.collisions.len(),
                o.collisions.iter().filter(|c| c.kind.at_fault()).count(),
                o.hard_braking.len(),
                o.phantom_braking(),
                opt(o.min_ttc),
                opt(o.min_distance),
                o.progress,
                o.max_jerk,
                o.scores.score
            );
        }
        s.push('\n');
    }
    let _ = writeln!(s, "## Metrics\n\n```text");
    s.push_str(&summary::render(&frames_path.display().to_string(), &out.report, out.pairs.len()));
    let _ = writeln!(s, "```");
    s
}

/// Each closed-loop episode's outcomes (`egolab.outcomes/1`), ids for the other parties.
fn outcomes_json(out: &RunOutput) -> serde_json::Value {
    use serde_json::json;
    json!({
        "format": "egolab.outcomes/1",
        "scenario": out.name,
        "seed": out.seed,
        "episodes": out.outcomes.iter().enumerate().map(|(episode, o)| json!({
            "episode": episode,
            "collisions": o.collisions.iter().map(|c| json!({
                "t": c.t,
                "with": out.actor_ids[episode][c.other],
                "relative_speed": c.relative_speed,
                "kind": format!("{:?}", c.kind),
                "at_fault": c.kind.at_fault(),
            })).collect::<Vec<_>>(),
            "hard_braking": o.hard_braking.iter().map(|h| json!({
                "t": h.t, "peak_decel": h.peak, "phantom": h.phantom,
            })).collect::<Vec<_>>(),
            "min_ttc": o.min_ttc,
            "min_distance": o.min_distance,
            "progress": o.progress,
            "max_jerk": o.max_jerk,
            "scores": {
                "no_at_fault_collisions": o.scores.no_at_fault_collisions,
                "drivable_area": o.scores.drivable_area,
                "driving_direction": o.scores.driving_direction,
                "making_progress": o.scores.making_progress,
                "progress_ratio": o.scores.progress_ratio,
                "ttc_within_bound": o.scores.ttc_within_bound,
                "speed_limit": o.scores.speed_limit,
                "comfortable": o.scores.comfortable,
                "score": o.scores.score,
            },
            "goal_reached": o.goal_reached,
            "tracking": o.tracking.map(|q| json!({
                "mota": q.mota(), "motp": q.motp(), "false_track_rate": q.false_track_rate(),
                "id_switches": q.id_switches,
            })),
        })).collect::<Vec<_>>(),
    })
}

/// Checks each file: scenarios (`.toml`) by the scenario reader, the rest as frames files.
pub fn validate(files: &[std::path::PathBuf], jobs: Option<usize>) -> anyhow::Result<u8> {
    let mut failed = Vec::new();
    for path in files {
        let res = if path.extension().is_some_and(|ext| ext == "toml") {
            ScenarioFile::load(path)
                .and_then(|file| egolab_study::check(&file).map(|()| file))
                .map(|file| {
                    println!(
                        "{}: valid scenario {:?} ({} episode{} planned)",
                        path.display(),
                        file.name(),
                        file.episodes(),
                        if file.episodes() == 1 { "" } else { "s" }
                    );
                })
                .map_err(anyhow::Error::from)
        } else if path.extension().is_some_and(|ext| ext == "xml") {
            egolab_commonroad::read(path)
                .map_err(anyhow::Error::from)
                .and_then(|cr| {
                    egolab_study::check(&Import::default().load(path)?)?;
                    Ok(cr)
                })
                .map(|cr| {
                    let problems = cr.planning_problems.len();
                    println!(
                        "{}: valid CommonRoad {} file {:?} ({} lanelets, {} dynamic and {} static obstacles, {problems} planning problem{})",
                        path.display(),
                        match cr.version {
                            egolab_commonroad::Version::V2018b => "2018b",
                            egolab_commonroad::Version::V2020a => "2020a",
                        },
                        cr.benchmark_id,
                        cr.lanelets.len(),
                        cr.dynamic_obstacles.len(),
                        cr.static_obstacles.len(),
                        if problems == 1 { "" } else { "s" }
                    );
                })
        } else {
            eval::validate(path, jobs).map(|_| ())
        };
        if let Err(err) = res {
            if files.len() == 1 {
                return Err(err);
            }
            crate::report(&err);
            failed.push(path.display().to_string());
        }
    }
    if failed.is_empty() {
        Ok(exit::OK)
    } else {
        Err(exit::BadInput {
            message: format!("{} of {} files are invalid", failed.len(), files.len()),
            details: failed,
            hint: None,
        }
        .into())
    }
}
