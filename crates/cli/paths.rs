//! Scenario paths as the commands take them: files as given, folders as their scenario files;
//! egolab's own (`*.toml`) and CommonRoad files (`*.xml`), made into scenarios alike.

use crate::exit;
use anyhow::Context;
use egolab_commonroad::{Ego, Settings};
use egolab_scenario::{ScenarioFile, Source};
use std::path::{Path, PathBuf};

/// Files as given; a folder as the scenario files (`*.toml`, and CommonRoad `*.xml`) directly
/// in it, sorted (so `scenarios/` leaves out `scenarios/detectors/`). A folder without one is
/// bad input.
pub fn scenario_files(given: &[PathBuf]) -> anyhow::Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for path in given {
        if path.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(path)
                .with_context(|| format!("reading {}", path.display()))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "toml" || x == "xml"))
                .collect();
            if found.is_empty() {
                return Err(exit::BadInput {
                    message: format!(
                        "{}: no scenario files (*.toml, or CommonRoad *.xml) in this folder",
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

/// How CommonRoad files become scenarios: the companion settings (`--with`) and who the ego is.
#[derive(Clone, Debug, Default)]
pub struct Import {
    /// The settings file, read, and its path.
    pub settings: Option<(PathBuf, Settings)>,
    /// The ego, over the settings' choice.
    pub ego: Option<Ego>,
}

impl Import {
    /// `--with FILE` read (none: the defaults), with `ego` chosen on the command line.
    pub fn new(with: Option<&Path>, ego: Option<Ego>) -> anyhow::Result<Import> {
        let settings = with
            .map(|path| -> anyhow::Result<_> {
                let text = std::fs::read_to_string(path)
                    .with_context(|| format!("reading {}", path.display()))?;
                Ok((path.to_owned(), Settings::parse(&path.display().to_string(), &text)?))
            })
            .transpose()?;
        Ok(Import { settings, ego })
    }

    /// The egolab scenario (TOML text) of the CommonRoad file at `path`.
    fn scenario_toml(&self, path: &Path) -> anyhow::Result<String> {
        let cr = egolab_commonroad::read(path)?;
        let default = Settings::default();
        let settings = self.settings.as_ref().map_or(&default, |(_, s)| s);
        Ok(egolab_commonroad::scenario_toml(&cr, &path.display().to_string(), settings, self.ego)?)
    }

    /// Where the presets the scenario names are read: `detectors/` beside the settings file,
    /// else the shipped `scenarios/detectors/` (of the working folder, else of this checkout).
    pub fn presets(&self) -> PathBuf {
        if let Some((path, _)) = &self.settings {
            return path.parent().unwrap_or(Path::new("")).to_owned();
        }
        let here = Path::new("scenarios");
        if here.join("detectors").is_dir() {
            here.to_owned()
        } else {
            Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios")
        }
    }

    /// Read the scenario at `path`: an egolab file as it is, a CommonRoad file (`*.xml`)
    /// converted with these settings (its problems then name the file it came from).
    pub fn load(&self, path: &Path) -> anyhow::Result<ScenarioFile> {
        if path.extension().is_none_or(|x| x != "xml") {
            return Ok(ScenarioFile::load(path)?);
        }
        let text = self.scenario_toml(path)?;
        let with = self.settings.as_ref().map(|(p, _)| format!(" --with {}", p.display()));
        ScenarioFile::from_source_with_presets(
            Source::new(path.display().to_string(), text),
            &self.presets(),
        )
        .map_err(|err| {
            anyhow::Error::new(err).context(format!(
                "{} as a scenario is invalid (the lines are those of `egolab import {}{} --out FILE`)",
                path.display(),
                path.display(),
                with.unwrap_or_default()
            ))
        })
    }
}
