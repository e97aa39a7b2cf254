//! The `egolab` command line: argument parsing, error printing and exit codes around the
//! library crates.

mod args;
mod check;
mod dataset;
mod eval;
mod exit;
mod merge;
mod output;
mod paths;
mod progress;
mod run;
mod starpoly;
mod study;
mod summary;

use args::{Cli, Command, SchemaFormat};
use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    output::cleanup_on_signal();
    if cli.unlimited {
        egolab_scenario::limits::lift_work_limits();
    }
    match run(cli) {
        Ok(code) => ExitCode::from(code),
        Err(err) => {
            if exit::is_broken_pipe(&err) {
                return ExitCode::from(exit::OK);
            }
            report(&err);
            ExitCode::from(exit::code(&err))
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<u8> {
    match cli.command {
        Command::Eval(args) => eval::eval(&args),
        Command::Convert(args) => dataset::convert(&args),
        Command::Run(args) => run::run(&args),
        Command::Study(args) => study::study(&args),
        Command::Merge(args) => merge::merge(&args),
        Command::Check(args) => check::check(&args),
        Command::Calibrate {
            scenario,
            episodes,
            seeds,
            fit_scales,
            search,
            search_seed,
            out,
            force,
        } => {
            let target = out.as_deref().map(|path| output::Target {
                flag: "--out",
                path,
                kind: output::CALIBRATION,
                force,
            });
            if fit_scales {
                run::fit_scales(&scenario, episodes, target)
            } else if let Some(iterations) = search {
                run::search(&scenario, episodes, (iterations, search_seed), target)
            } else {
                run::calibrate(&scenario, (episodes, seeds), target)
            }
        }
        Command::Starpoly(command) => starpoly::starpoly(&command),
        Command::Validate { files, jobs } => run::validate(&files, jobs.map(|n| n as usize)),
        Command::Import(args) => run::import(&args),
        Command::Presets => {
            let mut text = String::from(
                "Built-in detector presets (a file detectors/NAME.toml beside a scenario overrides one):\n",
            );
            for (name, _) in egolab_scenario::presets::BUILT_IN {
                let preset = egolab_scenario::Preset::built_in(name).expect("listed");
                let params = preset.params(egolab_scenario::Draw::Lower)?;
                text.push_str(&format!(
                    "  {name:<18} {}\n",
                    params.description.unwrap_or_default()
                ));
            }
            output::write_stdout(&text)?;
            Ok(exit::OK)
        }
        Command::Schema { format } => {
            let schema = match format {
                SchemaFormat::Frames => egolab_frames::frames_schema(),
                SchemaFormat::Scenario => egolab_scenario::scenario_schema(),
            };
            let mut text = serde_json::to_string_pretty(&schema)?;
            text.push('\n');
            output::write_stdout(&text)?;
            Ok(exit::OK)
        }
    }
}

/// `egolab: error: <message>`, a `Caused by:` line per source, the problem list, a hint.
pub(crate) fn report(err: &anyhow::Error) {
    eprintln!("egolab: error: {err}");
    let mut bad: Option<&exit::BadInput> = None;
    for cause in err.chain().skip(1) {
        eprintln!("Caused by: {cause}");
    }
    for cause in err.chain() {
        if let Some(b) = cause.downcast_ref::<exit::BadInput>() {
            bad = Some(b);
        }
        if let Some(scenario) = cause.downcast_ref::<egolab_scenario::ScenarioError>() {
            // The first problem is the message itself.
            for p in scenario.problems().iter().skip(1) {
                eprintln!("  {p}");
            }
        }
        if let Some(egolab_frames::FramesError::Invalid { problems, total }) = cause.downcast_ref()
        {
            for p in problems {
                eprintln!("  {p}");
            }
            if *total > problems.len() {
                eprintln!("  ... and {} more", total - problems.len());
            }
        }
    }
    if let Some(bad) = bad {
        for line in &bad.details {
            eprintln!("  {line}");
        }
        if let Some(hint) = &bad.hint {
            eprintln!("(hint: {hint})");
        }
    }
    if exit::code(err) == exit::INTERNAL {
        eprintln!(
            "(hint: this is a bug in egolab; please report it with the command that caused it)"
        );
    }
}
