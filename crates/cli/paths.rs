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

/// A `--with` settings file, read.
#[derive(Clone, Debug)]
pub struct SettingsFile {
    /// As given.
    pub path: PathBuf,
    /// Its text, to locate the problems of the fields it sets.
    pub source: Source,
    /// What it sets.
    pub settings: Settings,
}

/// How CommonRoad files become scenarios: the companion settings (`--with`) and who the ego is.
#[derive(Clone, Debug, Default)]
pub struct Import {
    /// The settings file, if given.
    pub settings: Option<SettingsFile>,
    /// The ego, over the settings' choice.
    pub ego: Option<Ego>,
}

impl Import {
    /// `--with FILE` read (none: the defaults), with `ego` chosen on the command line.
    pub fn new(with: Option<&Path>, ego: Option<Ego>) -> anyhow::Result<Import> {
        let settings = with
            .map(|path| -> anyhow::Result<_> {
                let text = egolab_scenario::read_text(path)?;
                let name = path.display().to_string();
                let settings = Settings::parse(&name, &text)?;
                Ok(SettingsFile {
                    path: path.to_owned(),
                    source: Source::new(name, text),
                    settings,
                })
            })
            .transpose()?;
        Ok(Import { settings, ego })
    }

    /// The egolab scenarios (TOML text) of the CommonRoad file at `path`, with `default` as
    /// the ego unless the flags or the settings choose.
    fn scenarios_toml(&self, path: &Path, default: Ego) -> anyhow::Result<Vec<String>> {
        let cr = egolab_commonroad::read(path)?;
        let fallback = Settings::default();
        let settings = self.settings.as_ref().map_or(&fallback, |s| &s.settings);
        let file = path.display().to_string();
        Ok(egolab_commonroad::scenarios_toml(&cr, &file, settings, self.ego, default)?)
    }

    /// Where the presets the scenario names are read: `detectors/` beside the settings file,
    /// else the shipped `scenarios/detectors/` of the working folder; a name found in neither
    /// is a built-in preset (`egolab presets`).
    pub fn presets(&self) -> PathBuf {
        if let Some(SettingsFile { path, .. }) = &self.settings {
            return path.parent().unwrap_or(Path::new("")).to_owned();
        }
        PathBuf::from("scenarios")
    }

    /// Read the scenario at `path`: an egolab file as it is, a CommonRoad file (`*.xml`)
    /// converted with these settings (its problems then name the file it came from), its ego
    /// the one vehicle [`Ego::Auto`] picks unless chosen.
    pub fn load(&self, path: &Path) -> anyhow::Result<ScenarioFile> {
        if path.extension().is_none_or(|x| x != "xml") {
            return Ok(ScenarioFile::load(path)?);
        }
        let mut texts = self.scenarios_toml(path, Ego::Auto)?;
        if texts.len() > 1 {
            return Err(exit::BadInput {
                message: format!(
                    "{}: ego = \"every\" makes {} scenarios, one per recorded vehicle; this \
                     command runs one",
                    path.display(),
                    texts.len()
                ),
                details: vec![],
                hint: Some("name one with --ego-obstacle ID, or run `egolab study`".to_owned()),
            }
            .into());
        }
        self.file_of(path, texts.remove(0))
    }

    /// Every scenario at `path`: an egolab file, or those of a CommonRoad file with `default`
    /// as the ego unless chosen ([`Ego::Every`]: one per recorded vehicle, for a study).
    pub fn load_all(&self, path: &Path, default: Ego) -> anyhow::Result<Vec<ScenarioFile>> {
        if path.extension().is_none_or(|x| x != "xml") {
            return Ok(vec![ScenarioFile::load(path)?]);
        }
        self.scenarios_toml(path, default)?.into_iter().map(|t| self.file_of(path, t)).collect()
    }

    /// The scenario `text` made from the CommonRoad file at `path`, checked.
    fn file_of(&self, path: &Path, text: String) -> anyhow::Result<ScenarioFile> {
        let source = Source::new(path.display().to_string(), text);
        ScenarioFile::from_source_with_presets(source, &self.presets()).map_err(|err| {
            // A problem of a field the settings file sets is shown where that file sets it.
            let err = match &self.settings {
                Some(settings) => err.map_problems(|mut problem| {
                    if let Some(at) =
                        Some(&problem.field).filter(|f| !f.is_empty()).and_then(|f| settings.source.find(f))
                    {
                        problem.location = Some(at);
                    }
                    problem
                }),
                None => err,
            };
            let with = self.settings.as_ref().map(|s| format!(" --with {}", s.path.display()));
            anyhow::Error::new(err).context(format!(
                "{} as a scenario is invalid (the lines are those of `egolab import {}{} --out FILE`)",
                path.display(),
                path.display(),
                with.unwrap_or_default()
            ))
        })
    }
}
