//! The scenario reader on arbitrary text: it never panics, and a scenario it accepts plans
//! episode 0 without panicking and, when small, runs it (nothing `validate` accepts may panic
//! or abort in `run`). Presets are read from the shipped `scenarios/detectors/` (run from
//! the repository's root, as `fuzz/run` does).
#![no_main]

use egolab_scenario::{Draw, ScenarioFile, Source};
use std::path::Path;

/// Worlds up to this many body-steps are also run.
const RUN_BUDGET: f64 = 4000.0;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let source = Source::new("fuzz.toml", text);
    let Ok(file) = ScenarioFile::from_source_with_presets(source, Path::new("scenarios")) else {
        return;
    };
    let Ok(scenario) = file.resolve(Draw::Episode { seed: file.seed(), episode: 0 }) else {
        return;
    };
    let Ok(episode) = egolab_sim::Episode::new(&scenario, file.seed(), 0) else { return };
    let timing = scenario.timing;
    let body_steps =
        (timing.duration + timing.eval_horizon) / timing.dt * (scenario.objects.len() + 1) as f64;
    if body_steps <= RUN_BUDGET {
        let _ = episode.run();
    }
});
