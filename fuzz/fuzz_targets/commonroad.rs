//! The CommonRoad reader on arbitrary text: it never panics, and a file it reads becomes
//! scenario text that the scenario reader either accepts or refuses with located problems
//! (never a panic), as `egolab run FILE.xml` does with it.
#![no_main]

use egolab_commonroad::{Ego, Settings};
use egolab_scenario::{ScenarioFile, Source};
use std::path::Path;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(cr) = egolab_commonroad::parse("fuzz.xml", text) else { return };
    let Ok(texts) =
        egolab_commonroad::scenarios_toml(&cr, "fuzz.xml", &Settings::default(), None, Ego::Auto)
    else {
        return;
    };
    for text in texts {
        let source = Source::new("fuzz.xml", text);
        if let Ok(file) = ScenarioFile::from_source_with_presets(source, Path::new("scenarios")) {
            let _ = file.resolve(egolab_scenario::Draw::Lower);
        }
    }
});
