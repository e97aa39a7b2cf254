//! The collision correlation study (issue 6): many seeded episodes of one or more scenarios,
//! each perceived by every detector configuration (a preset and a shape representation), and
//! scored the paper's way: Table 1 (IoU and SDE of TP against FP/FN collision cases), Fig. 3
//! (CDA(t), mIoU(t), mSDE@t and their correlations, with bootstrap intervals over episodes),
//! Table 2 (mSDE by distance), Tables 3-4 and Fig. 6-8 (SDE-APD, IoU-APD, IoU-AP, by
//! distance and by time), the supplement's delta and beta sweeps, the lat/lon composition and
//! the signed SDE histogram.
//!
//! Each episode is simulated once and perceived by every configuration from the same world and
//! lidar scans (and the same perception draws: streams are keyed by frame, not by
//! configuration), so configurations differ only in what they are. Episodes run in parallel;
//! each yields compact accumulators ([`Evaluation`]s, per-time collision sums, bucket sums,
//! histogram counts), merged in episode order, so the results do not depend on the thread
//! count and memory never holds frames, lidar points or outlines beyond one episode's.

mod breakdown;
mod closed;
mod episode;
mod findings;
mod partial;
mod plots;
mod report;
mod stats;
mod tables;

pub use breakdown::{Breakdown, Encounter, NEAR_M, NearCurve};
pub use closed::ClosedLoopOutcomes;
pub use partial::{
    Definition, MAGIC as PARTIAL_MAGIC, MergeError, Partial, PartialError, Shard, study_shard,
};
pub use report::{ReportError, ReportFile, render};
pub use stats::{Against, CollisionSums, Curve, Interval, bootstrap, points};
pub use tables::{ClosedLoopTables, ReportTables, Tables, bootstrap_seed};

use crate::error::RunError;
use crate::plan::{plan, with_detector};
pub use egolab_metrics::TimeKey;
use egolab_metrics::{Config, Evaluation};
use egolab_perception::Counts;
use egolab_scenario::{Detector, Preset, ScenarioFile, ShapeKind};
use episode::EpisodeResult;
use rayon::prelude::*;
use std::collections::BTreeMap;

/// The detector presets of the default study, strongest first; `gt-box` is the annotated box
/// (the paper's "from GT boxes" columns).
pub const PRESETS: [&str; 5] =
    ["pvrcnn-like", "pointpillars-like", "mvf-like", "mvf-5frame-like", "gt-box"];

/// The shape representations of the default study (paper Sec. 4): the box, the CVC, the
/// learned StarPoly and the oracle's.
pub const SHAPES: [ShapeKind; 4] =
    [ShapeKind::Box, ShapeKind::Cvc, ShapeKind::StarpolyLearned, ShapeKind::StarpolyOracle];

/// The supplement's sweeps: defined beside the expectations that can name their rows.
pub use egolab_scenario::{BETAS, DELTAS};

/// One detector configuration: a preset and the shape it reports.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Configuration {
    /// The preset's name (`detectors/NAME.toml` beside the scenario).
    pub preset: String,
    /// The representation.
    pub shape: ShapeKind,
}

impl Configuration {
    /// Every preset with every shape, preset by preset (the first is the primary).
    pub fn all(presets: &[String], shapes: &[ShapeKind]) -> Vec<Configuration> {
        presets
            .iter()
            .flat_map(|preset| {
                shapes.iter().map(|&shape| Configuration { preset: preset.clone(), shape })
            })
            .collect()
    }

    /// "pvrcnn-like box", "gt-box StarPoly": how reports name it.
    pub fn name(&self) -> String {
        format!("{} {}", self.preset, shape_name(self.shape))
    }
}

/// How reports name a shape.
pub fn shape_name(shape: ShapeKind) -> &'static str {
    match shape {
        ShapeKind::Box => "box",
        ShapeKind::Cvc => "CVC",
        ShapeKind::StarpolyOracle => "StarPoly oracle",
        ShapeKind::StarpolyFit => "StarPoly fit",
        ShapeKind::StarpolyLearned => "StarPoly learned",
    }
}

/// Every preset of [`PRESETS`] with every shape of [`SHAPES`], preset by preset.
pub fn default_configurations() -> Vec<Configuration> {
    let presets: Vec<String> = PRESETS.iter().map(|p| (*p).to_owned()).collect();
    Configuration::all(&presets, &SHAPES)
}

/// What to run.
#[derive(Clone, Copy)]
pub struct StudyOptions<'a> {
    /// Episodes per scenario instead of each file's.
    pub episodes: Option<u64>,
    /// Seed instead of each file's.
    pub seed: Option<u64>,
    /// The configurations; the first is the primary one (Table 1 and Fig. 3 are its).
    pub configurations: &'a [Configuration],
    /// Keep every per-pair, per-time record (for `records.csv`).
    pub records: bool,
    /// Called once per finished episode, from any thread.
    pub progress: Option<&'a (dyn Fn() + Sync)>,
    /// Also drive every episode in closed loop with each configuration and with perfect
    /// perception ([`Study::closed_loop`]); closed-loop scenario files are then welcome, their
    /// open-loop metrics taken with the ego following its drive.
    pub closed_loop: bool,
}

/// Where a study's scenario came from (provenance in `results.json`).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Provenance {
    /// The path as given.
    pub path: String,
    /// The scenario's name.
    pub name: String,
    /// SHA-256 of the file's bytes, lowercase hex, when they were read from a file.
    pub sha256: Option<String>,
    /// The seed used.
    pub seed: u64,
    /// Episodes run.
    pub episodes: u64,
}

/// Where a study read a detector preset (provenance in `results.json`).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct PresetOrigin {
    /// The name the configuration gives.
    pub name: String,
    /// [`Preset::origin`]: its file, or `built-in preset NAME`.
    pub origin: String,
}

/// One per-pair, per-time record (`records.csv`).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PairRecord {
    /// Index into the study's configurations.
    pub configuration: usize,
    /// The frame's id (scenario, episode, time).
    pub frame: String,
    /// The ground truth's id.
    pub gt: String,
    /// The detection's index in its frame.
    pub detection: usize,
    /// IoU at t = 0 (default regions).
    pub iou: Option<f64>,
    /// Seconds ahead.
    pub t_s: f64,
    /// Signed SDE_lat@t and SDE_lon@t.
    pub sde: egolab_metrics::Sde,
    /// The collision tests at t.
    pub gt_collision: bool,
    /// The prediction's.
    pub pred_collision: bool,
}

/// Counts of signed SDE at t = 0 in fixed bins (the supplement's histogram).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Histogram {
    /// Counts of signed SDE_lat per bin of [`Histogram::edges`]; out-of-range values go to
    /// the end bins.
    pub lat: Vec<u64>,
    /// The same for SDE_lon.
    pub lon: Vec<u64>,
}

impl Histogram {
    /// Bin width, metres.
    pub const WIDTH: f64 = 0.05;
    /// Bins either side of 0.
    pub const HALF_BINS: usize = 12;

    fn new() -> Histogram {
        Histogram { lat: vec![0; 2 * Self::HALF_BINS], lon: vec![0; 2 * Self::HALF_BINS] }
    }

    /// The bin edges, metres: -0.6, -0.55, ..., 0.6.
    pub fn edges() -> Vec<f64> {
        (0..=2 * Self::HALF_BINS)
            .map(|i| (i as f64 - Self::HALF_BINS as f64) * Self::WIDTH)
            .collect()
    }

    fn bin(value: f64) -> usize {
        let i = (value / Self::WIDTH).floor() + Self::HALF_BINS as f64;
        i.clamp(0.0, (2 * Self::HALF_BINS - 1) as f64) as usize
    }

    fn add(&mut self, sde: egolab_metrics::Sde) {
        self.lat[Self::bin(sde.lat)] += 1;
        self.lon[Self::bin(sde.lon)] += 1;
    }

    fn merge(&mut self, other: &Histogram) {
        for (a, b) in self.lat.iter_mut().zip(&other.lat) {
            *a += b;
        }
        for (a, b) in self.lon.iter_mut().zip(&other.lon) {
            *a += b;
        }
    }
}

/// The supplement's sweeps of one configuration, at t = 0.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Sweeps {
    /// One evaluation per [`DELTAS`] value (beta = 3).
    pub delta: Vec<Evaluation>,
    /// One evaluation per [`BETAS`] value (delta = 0.2 m).
    pub beta: Vec<Evaluation>,
}

/// The sweeps' reports of one configuration, row by row.
#[derive(Clone, Debug)]
pub struct SweepReports {
    /// One per [`DELTAS`] value.
    pub delta: Vec<egolab_metrics::Report>,
    /// One per [`BETAS`] value.
    pub beta: Vec<egolab_metrics::Report>,
}

impl Sweeps {
    /// Every row's report.
    pub fn finish(&self) -> SweepReports {
        SweepReports {
            delta: self.delta.iter().map(Evaluation::finish).collect(),
            beta: self.beta.iter().map(Evaluation::finish).collect(),
        }
    }
}

/// One configuration's results over every episode, merged in episode order.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct ConfigResult {
    /// The metrics of every frame (default settings).
    pub evaluation: Evaluation,
    /// The same with `iou_region = "box"` (the paper's IoU), for the primary configuration.
    pub box_iou: Option<Evaluation>,
    /// The same with `collision_truth = "box"` too: the protocol of the paper's Table 1 (its
    /// supplement: ground-truth boxes; its Table 6 repeats it with contours), for the primary
    /// configuration.
    pub box_truth: Option<Evaluation>,
    /// The delta and beta sweeps, for box representations.
    pub sweeps: Option<Sweeps>,
    /// Per episode, the collision sums at each time (default IoU regions): what the
    /// bootstrap resamples.
    pub curves: Vec<BTreeMap<TimeKey, CollisionSums>>,
    /// The same with box IoU, for the primary configuration.
    pub box_curves: Vec<BTreeMap<TimeKey, CollisionSums>>,
    /// Fig. 4: SDE@t of the objects within [`NEAR_M`] of the ego at t = 0.
    pub near: NearCurve,
    /// The collision cases by encounter type, distance and object, for the primary
    /// configuration.
    pub breakdown: Option<Breakdown>,
    /// mSDE at t = 0 by the distance buckets of Table 2: (sum, pairs).
    pub buckets: [(f64, u64); 4],
    /// Signed SDE at t = 0.
    pub histogram: Histogram,
    /// CVC fallbacks.
    pub counts: Counts,
    /// Every per-pair, per-time record, when asked for.
    pub records: Vec<PairRecord>,
}

/// A finished study.
#[derive(Clone, Debug)]
pub struct Study {
    /// The scenarios, in the order given.
    pub scenarios: Vec<Provenance>,
    /// Where each preset was read, in the order first read (a name twice when scenario files
    /// in different folders read it from different files).
    pub presets: Vec<PresetOrigin>,
    /// The configurations; the first is the primary one.
    pub configurations: Vec<Configuration>,
    /// One per configuration, in the same order.
    pub results: Vec<ConfigResult>,
    /// Episodes run over all scenarios.
    pub episodes: u64,
    /// With [`StudyOptions::closed_loop`], every episode's closed-loop outcomes.
    pub closed_loop: Option<ClosedLoopOutcomes>,
}

impl Study {
    /// Pair-times scored over all configurations (known pairs times the times each is alive).
    pub fn pair_times(&self) -> u64 {
        self.results.iter().flat_map(|r| &r.curves).flat_map(|c| c.values()).map(|s| s.pairs).sum()
    }
}

/// One scenario file of a study, with the SHA-256 of its bytes when they were read from a
/// file (for the provenance).
#[derive(Clone, Copy, Debug)]
pub struct StudyInput<'a> {
    /// The file, read.
    pub file: &'a ScenarioFile,
    /// SHA-256 of its bytes, lowercase hex.
    pub sha256: Option<&'a str>,
}

/// The SHA-256 of a scenario file's bytes, lowercase hex: how the provenance names them.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::{Digest, Sha256};
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

impl<'a> From<&'a ScenarioFile> for StudyInput<'a> {
    /// A file without a hash: a check's or a calibration's, which write no provenance.
    fn from(file: &'a ScenarioFile) -> StudyInput<'a> {
        StudyInput { file, sha256: None }
    }
}

/// One scenario file's work: the file, its seed and episodes, its presets read.
struct FileWork<'a> {
    file: &'a ScenarioFile,
    seed: u64,
    episodes: u64,
    presets: Vec<(Detector, Preset)>,
}

/// A study's work, prepared: every file's presets read (refusing what the study cannot run),
/// and what the report says of the inputs.
struct Prepared<'a> {
    files: Vec<FileWork<'a>>,
    scenarios: Vec<Provenance>,
    presets: Vec<PresetOrigin>,
}

fn prepare<'a>(
    inputs: &[StudyInput<'a>],
    options: &StudyOptions<'_>,
) -> Result<Prepared<'a>, RunError> {
    let configurations = options.configurations;
    assert!(!configurations.is_empty(), "a study needs a configuration");
    if let Some(input) = inputs
        .iter()
        .find(|i| !options.closed_loop && i.file.mode() == egolab_scenario::Mode::ClosedLoop)
    {
        return Err(RunError::ClosedLoopStudy { scenario: input.file.source().name().to_owned() });
    }
    let mut prepared = Prepared { files: Vec::new(), scenarios: Vec::new(), presets: Vec::new() };
    for &StudyInput { file, sha256 } in inputs {
        let seed = options.seed.unwrap_or(file.seed());
        let episodes = options.episodes.unwrap_or(file.episodes());
        // Each preset is read once per file (presets live beside their scenario).
        let presets: Vec<(Detector, Preset)> = configurations
            .iter()
            .map(|c| {
                let detector =
                    Detector { preset: c.preset.clone(), shape: c.shape, cvc_padding: 0.0 };
                file.read_preset(&c.preset).map(|preset| (detector, preset))
            })
            .collect::<Result<_, _>>()?;
        for (detector, preset) in &presets {
            let origin =
                PresetOrigin { name: detector.preset.clone(), origin: preset.origin().to_owned() };
            if !prepared.presets.contains(&origin) {
                prepared.presets.push(origin);
            }
        }
        prepared.scenarios.push(Provenance {
            path: file.source().name().to_owned(),
            name: file.name(),
            sha256: sha256.map(str::to_owned),
            seed,
            episodes,
        });
        prepared.files.push(FileWork { file, seed, episodes, presets });
    }
    Ok(prepared)
}

/// One episode's results: every configuration's, and its closed-loop outcomes. What a shard
/// keeps (its partial holds these), and what the study folds in (scenario, episode) order.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
struct EpisodeOut {
    scenario: usize,
    episode: u64,
    results: EpisodeResult,
    closed: Option<closed::EpisodeOutcomes>,
}

/// The episodes of file `scenario` whose place in the study's list of (scenario, episode),
/// counted from `first`, `keep` takes; in parallel, returned in episode order.
fn run_file(
    scenario: usize,
    work: &FileWork<'_>,
    options: &StudyOptions<'_>,
    (first, keep): (u64, &(dyn Fn(u64) -> bool + Sync)),
) -> Result<Vec<EpisodeOut>, RunError> {
    let chosen: Vec<u64> = (0..work.episodes).filter(|e| keep(first + e)).collect();
    chosen
        .into_par_iter()
        .map(|episode| {
            let (results, closed) =
                one_episode(work.file, work.seed, episode, &work.presets, options)?;
            Ok(EpisodeOut { scenario, episode, results, closed })
        })
        .collect()
}

/// Episodes' results folded in order into a study's.
struct Fold {
    results: Vec<ConfigResult>,
    closed_loop: Option<ClosedLoopOutcomes>,
}

impl Fold {
    fn new(configurations: &[Configuration], closed_loop: bool) -> Fold {
        Fold {
            results: configurations
                .iter()
                .enumerate()
                .map(|(idx, c)| ConfigResult::new(idx == 0, c.shape == ShapeKind::Box))
                .collect(),
            closed_loop: closed_loop.then(|| ClosedLoopOutcomes {
                reference: Vec::new(),
                untracked_reference: Vec::new(),
                per_configuration: vec![Vec::new(); configurations.len()],
            }),
        }
    }

    fn add(&mut self, out: EpisodeOut) {
        for (result, part) in self.results.iter_mut().zip(out.results) {
            result.merge(part);
        }
        if let (Some(all), Some(closed)) = (self.closed_loop.as_mut(), out.closed) {
            all.reference.push(closed.reference);
            all.untracked_reference.push(closed.untracked_reference);
            for (per, o) in all.per_configuration.iter_mut().zip(closed.per_configuration) {
                per.push(o);
            }
        }
    }

    fn finish(
        self,
        scenarios: Vec<Provenance>,
        presets: Vec<PresetOrigin>,
        configurations: Vec<Configuration>,
    ) -> Study {
        let episodes = scenarios.iter().map(|s| s.episodes).sum();
        Study {
            scenarios,
            presets,
            configurations,
            results: self.results,
            episodes,
            closed_loop: self.closed_loop,
        }
    }
}

/// Run the study of `inputs`.
pub fn study(inputs: &[StudyInput<'_>], options: StudyOptions<'_>) -> Result<Study, RunError> {
    let prepared = prepare(inputs, &options)?;
    let mut fold = Fold::new(options.configurations, options.closed_loop);
    let mut first = 0;
    for (scenario, work) in prepared.files.iter().enumerate() {
        // A file's episodes are held until folded, then dropped: memory holds one file's.
        for out in run_file(scenario, work, &options, (first, &|_| true))? {
            fold.add(out);
        }
        first += work.episodes;
    }
    Ok(fold.finish(prepared.scenarios, prepared.presets, options.configurations.to_vec()))
}

/// Episode `episode_idx` of `file` simulated once and perceived and scored by every
/// configuration (`presets`, in the study's order), and with `options.closed_loop` driven again
/// by each.
fn one_episode(
    file: &ScenarioFile,
    seed: u64,
    episode_idx: u64,
    presets: &[(Detector, Preset)],
    options: &StudyOptions<'_>,
) -> Result<(EpisodeResult, Option<closed::EpisodeOutcomes>), RunError> {
    let (scenario, episode) = plan(file, seed, episode_idx)?;
    let record = episode.run();
    let mut out = Vec::with_capacity(presets.len());
    for (idx, (detector, preset)) in presets.iter().enumerate() {
        let scenario = with_detector(&scenario, detector, preset, seed, episode_idx)?;
        out.push(episode::perceive_and_score(
            &scenario,
            &file.name(),
            episode_idx,
            &episode,
            &record,
            episode::Scoring {
                configuration: idx,
                box_iou: idx == 0,
                sweeps: detector.shape == ShapeKind::Box,
                records: options.records,
            },
        ));
    }
    let closed = options
        .closed_loop
        .then(|| closed::episode(file, &scenario, presets, seed, episode_idx))
        .transpose()?;
    if let Some(progress) = options.progress {
        progress();
    }
    Ok((out, closed))
}

/// The evaluation of an empty configuration.
fn evaluation(config: Config) -> Evaluation {
    Evaluation::new(config).expect("the study's settings are valid")
}
