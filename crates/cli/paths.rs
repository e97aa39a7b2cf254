//! Scenario paths as the commands take them: files as given, folders as their scenario files.

use crate::exit;
use anyhow::Context;
use std::path::PathBuf;

/// Files as given; a folder as the `*.toml` files directly in it, sorted (so `scenarios/`
/// leaves out `scenarios/detectors/`). A folder without one is bad input.
pub fn scenario_files(given: &[PathBuf]) -> anyhow::Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for path in given {
        if path.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(path)
                .with_context(|| format!("reading {}", path.display()))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "toml"))
                .collect();
            if found.is_empty() {
                return Err(exit::BadInput {
                    message: format!(
                        "{}: no scenario files (*.toml) in this folder",
                        path.display()
                    ),
                    details: vec![],
                    hint: None,
                }
                .into());
            }
            found.sort();
            out.extend(found);
        } else {
            out.push(path.clone());
        }
    }
    Ok(out)
}
