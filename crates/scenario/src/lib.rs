//! Scenario files: what a simulated run contains, written by hand in TOML.
//!
//! # Overview
//! [`ScenarioFile::load`] reads a file, checks it and keeps its text; [`ScenarioFile::resolve`]
//! turns it into a [`Scenario`] for one episode, drawing every sweep (a numeric field written
//! as `{ min = .., max = .. }` or as a list) from a ChaCha stream keyed by the seed, the episode
//! and the field ([`Draw`], [`draw::stream`]). Every problem is a [`Problem`] with the file,
//! line, column and field path; later stages that find problems the file cannot show on its
//! own (a route's lanes not meeting, a stop that cannot be made) locate them the same way with
//! [`Source::problem_at`]. [`scenario_schema`] is the JSON Schema of the format, generated
//! from these types. The format is documented field by field in `docs/scenario-format.md`.
//!
//! # Example
//! ```
//! use egolab_scenario::{Draw, ScenarioFile, Source};
//! let text = r#"
//! [road]
//! lanes = [{ id = "main", start = { x = 0, y = 0 }, segments = [{ line = 300 }] }]
//! [ego]
//! vehicle = { type = "sedan" }
//! drive = { route = ["main"], speed = { min = 10, max = 14 } }
//! "#;
//! let file = ScenarioFile::from_source(Source::new("demo.toml", text))?;
//! let scenario = file.resolve(Draw::Episode { seed: 1, episode: 0 })?;
//! assert!((10.0..=14.0).contains(&scenario.ego.drive().unwrap().speed));
//! # Ok::<(), egolab_scenario::ScenarioError>(())
//! ```
#![warn(missing_docs)]

mod actor;
mod closed_loop;
mod de;
pub mod draw;
mod error;
mod expect;
mod generate;
pub mod limits;
mod perception;
pub mod presets;
mod road;
mod scenario;
mod schema;
mod source;
mod validate;

pub use actor::{
    Behaviour, Drive, Ego, EgoMotion, LaneChange, Limits, Object, Parked, SpeedChange, Stop,
    StopAndGo, Trajectory, Vehicle, VehicleKind,
};
pub use closed_loop::{
    FollowsEgo, Goal, GoalRectangle, GoalState, Idm, Mode, Planner, Prediction, PredictionModel,
    Tracker, TrackerKind, Traffic, TrafficKind,
};
pub use draw::Draw;
pub use error::{FieldProblem, FieldProblems, Location, Problem, ScenarioError};
pub use expect::{
    Ap, BETAS, BUCKETS, Bounds, Bucket, Buckets, Class, Coefficient, CollisionMetric,
    CompositionMetric, DELTAS, Expectation, Fig3Metric, Measure, Metric, Names, Part, Reading, Row,
    Statistic, Subject, Sweep, Table1Cases, Table1Metric,
};
pub use generate::{Generate, Layouts};
pub use perception::{
    BoxNoise, Detector, DetectorParams, FalsePositives, Miss, Perception, PerceptionModel, Score,
    ShapeKind, StarNoise, TrackNoise,
};
pub use road::{ArcSegment, Lane, Road, Segment, StartPose};
pub use scenario::{BoundarySource, GroundTruth, Lidar, Mirrors, Mount, Scenario, Timing};
pub use schema::scenario_schema;
pub use source::{Source, TextError, read_text};
pub use validate::whole_multiple;

use expect::ExpectationFields;
use std::path::Path;

/// A scenario file, read and checked.
#[derive(Clone, Debug)]
pub struct ScenarioFile {
    source: Source,
    /// Where preset names are read from: `detectors/` of this folder (the file's own, unless
    /// it was made from another format: [`ScenarioFile::from_source_with_presets`]).
    presets: std::path::PathBuf,
    /// Its `[[expect]]` tables.
    expect: Vec<Expectation>,
    /// The scenario with every sweep at episode 0 of its own seed: its episodes and seed.
    nominal: Scenario,
    /// The detector preset the file names, read once (a preset's name is not swept).
    preset: Option<Preset>,
    /// Presets given in memory, found by name before any file or built-in one
    /// ([`ScenarioFile::with_preset`]).
    overrides: Vec<(String, Preset)>,
    /// Its `[generate]` table: each episode's road, ego and objects are drawn from it.
    generate: Option<Generate>,
}

/// A detector preset file, read; its sweeps are drawn per episode by [`Preset::params`].
#[derive(Clone, Debug)]
pub struct Preset {
    source: Source,
}

impl Preset {
    /// The built-in preset `name` ([`presets::BUILT_IN`]), if there is one.
    pub fn built_in(name: &str) -> Option<Preset> {
        presets::built_in(name)
            .map(|text| Preset { source: Source::new(format!("built-in preset {name}"), text) })
    }

    /// Where it was read: the file's path, or `built-in preset NAME` ([`presets::BUILT_IN`]).
    pub fn origin(&self) -> &str {
        self.source.name()
    }

    /// The same preset with the number at `path` (dotted, `scale` or `box.range_sd`) set to
    /// `value`: what a calibration tries without writing files. Comments are not kept.
    ///
    /// # Panics
    /// If the preset's text does not parse (it parsed when it was read) or a table on `path`
    /// is a value: callers name fields of [`DetectorParams`].
    pub fn with_number(&self, path: &str, value: f64) -> Preset {
        let mut table: toml::Table =
            self.source.text().parse().expect("a preset that was read parses");
        let mut keys: Vec<&str> = path.split('.').collect();
        let last = keys.pop().expect("a non-empty path");
        let mut at = &mut table;
        for key in keys {
            at = at
                .entry(key)
                .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                .as_table_mut()
                .expect("a preset's tables are tables");
        }
        at.insert(last.to_owned(), toml::Value::Float(value));
        let text = toml::to_string(&table).expect("a TOML table of finite numbers serialises");
        Preset { source: Source::new(format!("{} with {path} = {value}", self.origin()), text) }
    }

    /// The preset's parameters for `draw`, its problems located in its own file.
    pub fn params(&self, draw: Draw) -> Result<DetectorParams, ScenarioError> {
        let params: DetectorParams = deserialize(&self.source, draw)?;
        located(&self.source, validate::detector(&params))?;
        Ok(params)
    }
}

impl ScenarioFile {
    /// Read and check the file at `path`.
    pub fn load(path: &Path) -> Result<ScenarioFile, ScenarioError> {
        let text = source::read_text(path)?;
        ScenarioFile::from_source(Source::new(path.display().to_string(), text))
    }

    /// Check `source` as a scenario: its syntax, its types, and the rules of
    /// `docs/scenario-format.md`, with every range at its minimum and at its maximum.
    pub fn from_source(source: Source) -> Result<ScenarioFile, ScenarioError> {
        let presets = Path::new(source.name()).parent().unwrap_or(Path::new("")).to_owned();
        ScenarioFile::from_source_with_presets(source, &presets)
    }

    /// As [`ScenarioFile::from_source`], with preset names read from `detectors/` in
    /// `presets` instead of beside the file: for a scenario made from another format (a
    /// CommonRoad file), whose presets live with its settings.
    pub fn from_source_with_presets(
        source: Source,
        presets: &Path,
    ) -> Result<ScenarioFile, ScenarioError> {
        let generate = generate::read(&source)?;
        let lower = resolve_without_preset(&source, generate.as_ref(), Draw::Lower)?;
        let preset = match &lower.perception.model {
            PerceptionModel::Detector(detector) => Some(read_preset(
                &source,
                presets,
                &detector.preset,
                "perception.model.detector.preset",
            )?),
            PerceptionModel::GroundTruth => None,
        };
        let fields = read_expectations(&source)?;
        let probe = ScenarioFile {
            source,
            presets: presets.to_owned(),
            expect: Vec::new(),
            nominal: lower,
            preset,
            overrides: Vec::new(),
            generate,
        };
        probe.resolve(Draw::Lower)?;
        probe.resolve(Draw::Upper)?;
        let nominal = probe.resolve(Draw::Episode { seed: probe.nominal.seed, episode: 0 })?;
        let expect = validate::expectations(&nominal, &fields)
            .map_err(|problems| ScenarioError::Invalid(probe.source.problems_at(problems)))?;
        let file = ScenarioFile { nominal, expect, ..probe };
        file.check_subjects()?;
        Ok(file)
    }

    /// Every preset the expectations name must read and check (at both ends of its sweeps),
    /// so that `egolab check` finds a bad one before it simulates anything.
    fn check_subjects(&self) -> Result<(), ScenarioError> {
        for (idx, e) in self.expect.iter().enumerate() {
            for (role, subject) in [("detector", &e.detector), ("than", &e.than)] {
                let Some(subject) = subject else { continue };
                let field = format!("expect[{idx}].{role}.preset");
                let preset = read_preset(&self.source, &self.presets, &subject.preset, &field)?;
                preset.params(Draw::Lower)?;
                preset.params(Draw::Upper)?;
            }
        }
        Ok(())
    }

    /// The scenario of one episode.
    pub fn resolve(&self, draw: Draw) -> Result<Scenario, ScenarioError> {
        let mut scenario = resolve_without_preset(&self.source, self.generate.as_ref(), draw)?;
        if let Some(preset) = &self.preset {
            scenario.detector_params = Some(preset.params(draw)?);
        }
        Ok(scenario)
    }

    /// The detector preset `name` (as `perception.model.detector.preset` would name it), read
    /// beside this file.
    pub fn read_preset(&self, name: &str) -> Result<Preset, ScenarioError> {
        if let Some((_, preset)) = self.overrides.iter().find(|(n, _)| n == name) {
            return Ok(preset.clone());
        }
        read_preset(&self.source, &self.presets, name, "perception.model.detector.preset")
    }

    /// The file with `preset` standing for the preset `name` wherever a study's
    /// configuration names it ([`ScenarioFile::read_preset`]): a calibration tries
    /// parameters without writing files.
    pub fn with_preset(mut self, name: &str, preset: Preset) -> ScenarioFile {
        self.overrides.retain(|(n, _)| n != name);
        self.overrides.push((name.to_owned(), preset));
        self
    }

    /// The detector preset the file's perception model names, read (`None`: the ground
    /// truth).
    pub fn preset(&self) -> Option<&Preset> {
        self.preset.as_ref()
    }

    /// The file's text and name, to locate later problems.
    pub fn source(&self) -> &Source {
        &self.source
    }

    /// The seed the file sets (0 when it sets none).
    pub fn seed(&self) -> u64 {
        self.nominal.seed
    }

    /// How many episodes the file asks for.
    pub fn episodes(&self) -> u64 {
        self.nominal.episodes
    }

    /// The expectations `egolab check` holds the file to.
    pub fn expectations(&self) -> &[Expectation] {
        &self.expect
    }

    /// Whether the file asks for closed loop.
    pub fn mode(&self) -> Mode {
        self.nominal.mode
    }

    /// Whether the file is marked safe for a perfect driver in closed loop.
    pub fn closed_loop_safe(&self) -> bool {
        self.nominal.closed_loop_safe
    }

    /// The perception model the file names.
    pub fn perception_model(&self) -> &PerceptionModel {
        &self.nominal.perception.model
    }

    /// The scenario's name: its `name`, else the file's stem.
    pub fn name(&self) -> String {
        self.nominal.name.clone().unwrap_or_else(|| {
            Path::new(self.source.name())
                .file_stem()
                .map_or_else(|| "scenario".to_owned(), |stem| stem.to_string_lossy().into_owned())
        })
    }
}

/// The scenario of `draw`, checked, its preset's parameters not yet read. With `generate`, the
/// scene is the one drawn for the episode (for the bounds of the file's sweeps, `Draw::Lower`
/// and `Draw::Upper`, the first episode's scene at the file's seed), read from its generated
/// text, where a problem would be located (none should be: `generate/scene.rs`).
fn resolve_without_preset(
    source: &Source,
    generate: Option<&Generate>,
    draw: Draw,
) -> Result<Scenario, ScenarioError> {
    let generated;
    let source = match generate {
        Some(g) => {
            let (seed, episode) = match draw {
                Draw::Episode { seed, episode } => (seed, episode),
                Draw::Lower | Draw::Upper => (file_seed(source), 0),
            };
            generated = generate::scene_source(source, g, seed, episode);
            &generated
        }
        None => source,
    };
    let scenario: Scenario = deserialize(source, draw)?;
    located(source, validate::validate(&scenario))?;
    Ok(scenario)
}

/// The file's `seed` as the plain TOML reader sees it (0 when it sets none, as
/// [`Scenario::seed`]'s default).
fn file_seed(source: &Source) -> u64 {
    source
        .text()
        .parse::<toml::Table>()
        .ok()
        .and_then(|t| t.get("seed").and_then(toml::Value::as_integer))
        .and_then(|s| u64::try_from(s).ok())
        .unwrap_or(0)
}

/// `Ok` when there are no problems, else every problem located in `source`.
fn located(source: &Source, problems: Vec<FieldProblem>) -> Result<(), ScenarioError> {
    if problems.is_empty() {
        Ok(())
    } else {
        Err(ScenarioError::Invalid(source.problems_at(problems)))
    }
}

/// `source` as a `T`, sweeps drawn by `draw`, the first problem located.
fn deserialize<T: serde::de::DeserializeOwned>(
    source: &Source,
    draw: Draw,
) -> Result<T, ScenarioError> {
    de::from_document(source.document()?, draw).map_err(|err| {
        let offset = err.span.map_or(0, |span| span.start);
        ScenarioError::Invalid(vec![Problem {
            location: Some(source.location(offset)),
            field: err.path,
            message: err.message,
        }])
    })
}

/// The file's `[[expect]]` tables, read with the plain TOML reader (they hold no sweeps); a
/// problem is located at its span.
fn read_expectations(source: &Source) -> Result<Vec<ExpectationFields>, ScenarioError> {
    #[derive(serde::Deserialize)]
    struct Expectations {
        #[serde(default)]
        expect: Vec<ExpectationFields>,
    }
    toml::from_str::<Expectations>(source.text()).map(|e| e.expect).map_err(|err| {
        let offset = err.span().map_or(0, |span| span.start);
        let field = source
            .element_at("expect", offset)
            .map_or_else(|| "expect".to_owned(), |idx| format!("expect[{idx}]"));
        ScenarioError::Invalid(vec![Problem {
            location: Some(source.location(offset)),
            field,
            message: err.message().to_owned(),
        }])
    })
}

/// The preset file a detector names: `NAME` is `detectors/NAME.toml` in `dir` (the scenario
/// file's folder), a name ending in `.toml` a path relative to it. Without such a file, a
/// plain name is looked up among the built-in presets ([`presets::BUILT_IN`]).
pub fn preset_path(dir: &Path, preset: &str) -> std::path::PathBuf {
    if preset.ends_with(".toml") {
        dir.join(preset)
    } else {
        dir.join("detectors").join(format!("{preset}.toml"))
    }
}

/// Read the preset file `preset` names (in `dir`); a file that cannot be read is a problem of
/// the scenario's `field`.
fn read_preset(
    scenario: &Source,
    dir: &Path,
    preset: &str,
    field: &str,
) -> Result<Preset, ScenarioError> {
    let path = preset_path(dir, preset);
    if !preset.ends_with(".toml")
        && !path.exists()
        && let Some(built_in) = Preset::built_in(preset)
    {
        return Ok(built_in);
    }
    let text = source::read_text(&path).map_err(|err| match err {
        TextError::Io { source, .. } => ScenarioError::Invalid(vec![scenario.problem_at(
            field,
            format!(
                "cannot read the preset {}: {source} (built-in presets: {}; `egolab presets` \
                 lists them)",
                path.display(),
                presets::BUILT_IN.map(|(name, _)| name).join(", ")
            ),
        )]),
        not_utf8 => not_utf8.into(),
    })?;
    Ok(Preset { source: Source::new(path.display().to_string(), text) })
}
