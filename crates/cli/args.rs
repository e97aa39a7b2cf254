//! The command line.

use clap::{Args, Parser, Subcommand, ValueEnum};
use egolab_metrics::{CollisionTruth, Config, DistanceBucket, Interp, IouRegion};
use std::path::PathBuf;

/// egolab: is your 3D detector good where it matters for the car?
///
/// Egocentric metrics of 3D object detection (Deng et al., NeurIPS 2021): support distance
/// error (SDE, SDE@t), SDE-AP and SDE-APD next to IoU-AP, and collision detection accuracy.
#[derive(Debug, Parser)]
// `--version` is the program's only (not propagated): `eval --format nuscenes --version
// v1.0-mini` names the data set's version, as the devkit's `NuScenes(version=...)` does.
#[command(name = "egolab", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    /// Lift the work limits on scenarios (steps, objects, rays, samples, episodes per file;
    /// docs/limits.md), for a scenario larger than them on a machine that has the memory and
    /// time. The ranges of sizes and coordinates stay.
    #[arg(long, global = true)]
    pub unlimited: bool,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Evaluate an egolab.frames/1 file: SDE, SDE@t, IoU, collisions, SDE-AP/APD, IoU-AP/APD.
    ///
    /// Prints a summary table, or with --json the egolab.metrics/1 document
    /// (shared/spec/metrics-output.md). The file is read streaming and frames are parsed and
    /// evaluated on every core: memory holds a few frames per thread besides the results.
    /// Exit code 2 for a file that breaks the format, with every problem listed by frame,
    /// object and field.
    Eval(EvalArgs),
    /// Read a data set's own detection files and write them as egolab.frames/1.
    ///
    /// Waymo Objects protos, nuScenes tables and results, Argoverse 2 feather files or KITTI
    /// label text (docs/formats.md: what is read, every coordinate transform, what egolab
    /// cannot know): every box moved into the ego frame of its frame, the ego's and each
    /// object's future poses at the evaluation times where the files give poses. `egolab eval
    /// --format F` with the same flags scores exactly this file. Exit code 2 for a bad file,
    /// located by record or row and field; nothing is written then.
    Convert(ConvertArgs),
    /// Simulate a scenario file and score what its perception model saw.
    ///
    /// Writes three files into DIR: frames.json (egolab.frames/1: every perception frame of
    /// every episode, the ego's and objects' poses at the evaluation times), metrics.json
    /// (egolab.metrics/1 of those frames) and summary.md (collisions and the metrics table).
    /// Episodes run in parallel; the output is the same, byte for byte, for any thread count.
    /// Exit code 2 for a bad scenario, located by file, line, column and field.
    Run(RunArgs),
    /// The collision correlation study: does SDE, unlike IoU, track collision detection?
    ///
    /// Runs every episode of the scenarios (default: the built-in set,
    /// scenarios/paper-study.toml) once, perceives it with every detector preset and shape
    /// representation, and writes the report into DIR: report.md with its figures (PNG and
    /// SVG), results.json (provenance, every table, each configuration's egolab.metrics/1),
    /// a CSV file per table and run-info.json (wall-clock figures, kept apart so that
    /// results.json is the same for the same inputs on any machine and thread count).
    /// Shows a progress bar on a terminal. Use a release build: `cargo run --release -- study`.
    Study(StudyArgs),
    /// Merge the partials of a sharded study (`egolab study --shard K/N`) into its report.
    ///
    /// Partials may come in any order and grouping (a merge of merges too: --partial writes
    /// one). With every shard there, writes the report folder one `egolab study` run writes,
    /// byte for byte the same results.json and report files; run-info.json lists the shards
    /// and their timings. Exit code 2 for a missing, duplicated or foreign shard (another
    /// study's definition: scenarios, hashes, seeds, configurations, egolab's version), each
    /// named with its file.
    Merge(MergeArgs),
    /// Hold scenarios to their expectations on metric behaviour (`[[expect]]` tables).
    ///
    /// Runs every scenario (files, or the *.toml files of folders) that has expectations, on a
    /// study of the detectors they name, prints a table (scenario, expectation, value, bound,
    /// cases, status) and exits 0 only when every expectation holds; 1 when one fails or has
    /// too few cases ("insufficient evidence", never a pass); 2 for a malformed expectation
    /// (unknown metric, min > max, ...), located by file, line and field, before anything runs.
    /// Metrics: sde_ap, sde_apd, cda, miou, msde, collision_tp, collision_fp, collision_fn (at
    /// any evaluation time `at`); iou_ap, iou_apd; Table 1's tp_ and fpfn_ iou_mean,
    /// iou_median, sde_mean, sde_median; sde_mean, sde_median, lat_mean, lat_median, lon_mean,
    /// lon_median, lat_max_share (known pairs at t = 0); msde_bucket (Table 2, with a
    /// `bucket`); sde_ap and iou_ap also by `bucket`; sde_apd with `delta` and sde_apd, iou_apd
    /// with `beta` (the study's sweep rows); fig3_msde_pearson, fig3_msde_spearman,
    /// fig3_miou_pearson, fig3_miou_spearman and each with _low or _high (Fig. 3's
    /// correlations with CDA and their bootstrap intervals). docs/scenario-format.md
    /// ("Expectations") has the fields and what counts as a case.
    Check(CheckArgs),
    /// Measure the perception models against the paper: Table 2 (mSDE by distance), Table 3
    /// (IoU-AP and SDE-APD per detector) and the lat/lon composition of SDE.
    ///
    /// Runs the scenario at several seeds, each once for every configuration (pvrcnn-like
    /// box, CVC and oracle StarPoly; the annotated box, CVC and oracle StarPoly from it; the
    /// learned StarPoly and the StarPoly fit from both; every other detector preset's box),
    /// and prints each statistic next to the paper's with its range over the seeds. Fitted checks (Table 2's box and StarPoly cells within 25%, StarPoly
    /// below box in every bucket, each detector's IoU-AP relative to pvrcnn-like's) are told
    /// apart from held-out ones (Table 2's CVC cells and orderings, the learned StarPoly below
    /// the box, Table 3's SDE-APD and the detectors' order by it, the composition). Exit code 1 when a fitted check fails at the
    /// file's seed; held-out checks may fail. Use a release build: `cargo run --release --
    /// calibrate`.
    Calibrate {
        /// The calibration scenario.
        #[arg(default_value = "scenarios/calibration.toml")]
        scenario: PathBuf,
        /// Episodes per representation instead of the file's.
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=100_000))]
        episodes: Option<u64>,
        /// Seeds to run: the file's and the next N - 1, each a whole study; the report shows
        /// the file's numbers and the range over all.
        #[arg(
            long,
            value_name = "N",
            default_value_t = egolab_study::calibration::SEEDS,
            value_parser = clap::value_parser!(u64).range(1..=1000)
        )]
        seeds: u64,
        /// Instead, fit each detector preset's noise `scale` to its published IoU-AP (the
        /// shared error model of pvrcnn-like, bisected at the file's seed) and report the
        /// scales with the SDE-APD they give.
        #[arg(long = "fit-scales", conflicts_with_all = ["seeds", "search"])]
        fit_scales: bool,
        /// Instead, search the shared error model's and gt-box's StarPoly parameters for N
        /// steps, scored on the fitted Table 2 cells alone, and report the best point (the
        /// presets are not changed).
        #[arg(
            long,
            value_name = "N",
            conflicts_with = "seeds",
            value_parser = clap::value_parser!(u64).range(1..=100_000)
        )]
        search: Option<u64>,
        /// The search's seed.
        #[arg(long = "search-seed", value_name = "SEED", default_value_t = 1, requires = "search")]
        search_seed: u64,
        /// Write the report to FILE (atomically; "-": stdout) instead of stdout.
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
        /// Replace FILE even if egolab did not write it, or write into a FIFO or device.
        #[arg(long)]
        force: bool,
    },
    /// The learned StarPoly (the paper's PointNet on simulated lidar): train one, or score one.
    #[command(subcommand)]
    Starpoly(StarpolyCommand),
    /// Check files without running them: scenario files (*.toml), CommonRoad files (*.xml, read
    /// as egolab will read them) and frames files (others).
    ///
    /// Every file is checked; the exit code is 2 if any is invalid.
    Validate {
        /// The files ("-" for a frames file on standard input).
        #[arg(required = true, value_name = "FILE")]
        files: Vec<PathBuf>,
        /// Threads that parse frames (default: every core).
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1024))]
        jobs: Option<u32>,
    },
    /// Write a CommonRoad file (recorded traffic) as an egolab scenario that you can edit.
    ///
    /// Lanelets become polyline lanes, obstacles `trajectory` objects with library outlines
    /// fitted to their rectangles, and the ego a replayed recorded vehicle (or, with
    /// --planning-problem, the planning problem's vehicle under the egolab planner); --with
    /// merges a settings file over the defaults. `egolab run FILE.xml` runs the same scenario
    /// without writing it.
    Import(ImportArgs),
    /// List the built-in detector presets (what `perception.model.detector.preset` and
    /// `--presets` can name from any folder; a file detectors/NAME.toml beside a scenario
    /// overrides the built-in one of that name).
    Presets,
    /// Print the JSON Schema of a file format (the copy under docs/ is generated by this).
    Schema {
        /// Which format.
        #[arg(value_enum)]
        format: SchemaFormat,
    },
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum SchemaFormat {
    /// egolab.frames/1, the evaluation input.
    Frames,
    /// Scenario files (TOML), for editors with TOML schema support.
    Scenario,
}

/// How CommonRoad files (`*.xml`) become scenarios (docs/scenario-format.md, "CommonRoad").
#[derive(Debug, Args)]
pub struct CommonRoadArgs {
    /// Settings for CommonRoad files: a TOML file with any scenario field but `road` and
    /// `objects` (perception model, lidar, timing, episodes, seed, expectations, ...) and
    /// `[commonroad] ego = "auto" | "every" | "planning-problem" | ID`; preset names are read from
    /// `detectors/` beside it. Without it: 10 episodes of pvrcnn-like boxes, default lidar,
    /// presets from scenarios/detectors/.
    #[arg(long = "with", value_name = "SETTINGS.toml")]
    pub with: Option<PathBuf>,
    /// Replay this recorded obstacle of a CommonRoad file as the ego (open loop), as the paper
    /// does with the real driving trajectory. Default: the vehicle recorded from the file's
    /// first time step to its last (ties: nearest the planning problem's start).
    #[arg(long, value_name = "ID", conflicts_with = "planning_problem")]
    pub ego_obstacle: Option<i64>,
    /// Let the egolab planner drive the planning problem's vehicle from its initial state
    /// along its lanelet (closed loop) instead of replaying a recorded vehicle.
    #[arg(long)]
    pub planning_problem: bool,
}

impl CommonRoadArgs {
    /// The choice of ego the flags make, if they make one.
    pub fn ego(&self) -> Option<egolab_commonroad::Ego> {
        match (self.ego_obstacle, self.planning_problem) {
            (Some(id), _) => Some(egolab_commonroad::Ego::Obstacle(id)),
            (None, true) => Some(egolab_commonroad::Ego::PlanningProblem),
            (None, false) => None,
        }
    }
}

#[derive(Debug, Args)]
pub struct ImportArgs {
    /// The CommonRoad file (2020a or 2018b).
    #[arg(value_name = "FILE.xml")]
    pub file: PathBuf,
    /// Where to write the scenario (atomically; "-": stdout).
    #[arg(long, value_name = "FILE.toml")]
    pub out: PathBuf,
    /// Replace what is at the output path even if egolab did not write it (a file, a folder
    /// of plain files, a symbolic link), or write into a FIFO or device as it is.
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub commonroad: CommonRoadArgs,
}

#[derive(Debug, Args)]
pub struct RunArgs {
    /// The scenario file (egolab *.toml, or CommonRoad *.xml).
    pub scenario: PathBuf,
    #[command(flatten)]
    pub commonroad: CommonRoadArgs,
    /// The folder to write frames.json, metrics.json and summary.md into (created if missing;
    /// written whole: a temporary folder is filled, then renamed into place). An existing
    /// folder is replaced only if it holds nothing but these files (or with --force).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Replace what is at the output path even if egolab did not write it (a file, a folder
    /// of plain files, a symbolic link), or write into a FIFO or device as it is.
    #[arg(long)]
    pub force: bool,
    /// Episodes to run instead of the file's `episodes`.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    pub episodes: Option<u64>,
    /// Seed instead of the file's `seed`: sweeps and vehicle sizes are drawn from it.
    #[arg(long, value_name = "SEED")]
    pub seed: Option<u64>,
    /// Threads that simulate episodes (default: every core, or RAYON_NUM_THREADS).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub jobs: Option<u32>,
    /// Record an episode to FILE as MCAP with Foxglove schemas (open it in Foxglove): the
    /// scene, lidar points, ground-truth boxes, detections and the scaled ego collision box.
    #[arg(long, value_name = "FILE.mcap")]
    pub record: Option<PathBuf>,
    /// Which episode --record records (from 0).
    #[arg(long, value_name = "N", default_value_t = 0, requires = "record")]
    pub record_episode: u64,
}

#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Scenario files, or folders whose *.toml (and CommonRoad *.xml) files to check.
    #[arg(required = true, value_name = "PATH")]
    pub paths: Vec<PathBuf>,
    #[command(flatten)]
    pub commonroad: CommonRoadArgs,
    /// Also write JUnit XML (as Jenkins and other CI systems read it) to FILE.
    #[arg(long, value_name = "FILE")]
    pub junit: Option<PathBuf>,
    /// Also write every value (egolab.check/1 JSON) to FILE, a baseline for later runs.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Replace what is at the output path even if egolab did not write it (a file, a folder
    /// of plain files, a symbolic link), or write into a FIFO or device as it is.
    #[arg(long)]
    pub force: bool,
    /// Compare with an earlier run's --out file: every metric that moved by more than
    /// --baseline-tolerance is listed, and fails the check.
    #[arg(long, value_name = "FILE")]
    pub baseline: Option<PathBuf>,
    /// How far a metric may move from the baseline (absolute, >= 0).
    #[arg(long, value_name = "X", default_value_t = 1e-9, value_parser = parse_tolerance)]
    pub baseline_tolerance: f64,
    /// Episodes per scenario instead of each file's `episodes`.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    pub episodes: Option<u64>,
    /// Threads that run episodes (default: every core); results do not depend on it.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub jobs: Option<u32>,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

#[derive(Debug, Args)]
pub struct StudyArgs {
    /// Scenario files, or folders whose *.toml files (and CommonRoad *.xml files: recorded
    /// traffic, each replayed along every vehicle recorded throughout it, a scenario each) to
    /// run (default: the built-in set).
    #[arg(value_name = "SCENARIO")]
    pub scenarios: Vec<PathBuf>,
    #[command(flatten)]
    pub commonroad: CommonRoadArgs,
    /// The report folder (default: reports/NAME, NAME the first scenario's). Written whole
    /// or not at all: a temporary folder is filled, then renamed into place. An existing
    /// folder is replaced only if it holds nothing but report files (or with --force).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Replace what is at the output path even if egolab did not write it (a file, a folder
    /// of plain files, a symbolic link), or write into a FIFO or device as it is.
    #[arg(long)]
    pub force: bool,
    /// Episodes per scenario instead of each file's `episodes`.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    pub episodes: Option<u64>,
    /// Seed instead of each file's `seed`.
    #[arg(long, value_name = "SEED")]
    pub seed: Option<u64>,
    /// Threads that run episodes (default: every core, or RAYON_NUM_THREADS); the results are
    /// the same for any number.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub jobs: Option<u32>,
    /// Detector presets (files detectors/NAME.toml beside each scenario), comma-separated;
    /// the first is the primary one, whose collision cases Table 1 and Fig. 3 show.
    #[arg(
        long,
        value_name = "NAMES",
        value_delimiter = ',',
        default_values = egolab_study::correlation::PRESETS
    )]
    pub presets: Vec<String>,
    /// Shape representations, comma-separated; the first goes with the primary preset.
    #[arg(long, value_name = "SHAPES", value_delimiter = ',', default_values_t = egolab_study::correlation::SHAPES, value_parser = clap::value_parser!(egolab_scenario::ShapeKind))]
    pub shapes: Vec<egolab_scenario::ShapeKind>,
    /// Also write records.csv: every known pair at every time, for every configuration.
    #[arg(long)]
    pub records: bool,
    /// Also drive every episode in closed loop with each configuration and with perfect
    /// perception, and report the outcomes (collision, phantom-braking and hard-braking rates,
    /// time to collision, progress) beside the open-loop metrics, with how well SDE-APD and
    /// IoU-AP rank the configurations by them (default folder: reports/NAME-closed-loop).
    #[arg(long)]
    pub closed_loop: bool,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
    /// Run only shard K of N (K from 0) and write a partial, not a report: its episodes'
    /// results and the study's definition, for `egolab merge` (the (scenario, episode) list
    /// dealt round-robin; each episode's randomness keyed by the episode, so shards reproduce
    /// the one run bit for bit). --out names the partial file (default:
    /// NAME.shard-K-of-N.partial). On Slurm: --shard $SLURM_ARRAY_TASK_ID/N (deploy/).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<egolab_study::correlation::Shard>,
}

/// `egolab merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Partial files of one study (`egolab study --shard`, or merges of them), in any order.
    #[arg(value_name = "PARTIAL", required = true)]
    pub partials: Vec<PathBuf>,
    /// The report folder when every shard is there (default: reports/NAME), or with
    /// --partial the merged partial file.
    #[arg(long, value_name = "PATH")]
    pub out: Option<PathBuf>,
    /// Write the merge as a partial file (some shards may be missing): a stage of a merge
    /// tree.
    #[arg(long)]
    pub partial: bool,
    /// Replace what is at the output path even if egolab did not write it.
    #[arg(long)]
    pub force: bool,
}

#[derive(Debug, Args)]
pub struct EvalArgs {
    /// The frames file ("-" for standard input); not with --format.
    #[arg(required_unless_present = "format", conflicts_with = "format")]
    pub frames: Option<PathBuf>,
    #[command(flatten)]
    pub dataset: DatasetArgs,
    /// Print egolab.metrics/1 JSON instead of the summary table.
    #[arg(long)]
    pub json: bool,
    /// Write the output to FILE (atomically: a temporary file, then a rename; "-": stdout)
    /// instead of stdout.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Replace what is at the output path even if egolab did not write it (a file, a folder
    /// of plain files, a symbolic link), or write into a FIFO or device as it is.
    #[arg(long)]
    pub force: bool,
    /// Threads that parse and evaluate frames (default: every core). The results are the same,
    /// byte for byte, for any number.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub jobs: Option<u32>,
    /// Metric families to report, comma-separated: egocentric (SDE, SDE-AP/APD, IoU-AP/APD,
    /// collisions: always reported, egolab.metrics/1 holds them), waymo (the Waymo Open
    /// Dataset's AP, APH and LET-AP/APH/APL per type, range and difficulty level, as its
    /// official library computes them with bird's-eye boxes), nuscenes (nuScenes' mAP, TP
    /// errors and NDS, as its devkit computes them), all. See docs/metrics.md.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "egocentric",
        value_name = "LIST"
    )]
    pub metrics: Vec<MetricFamily>,
    #[command(flatten)]
    pub metric: MetricArgs,
    /// Evaluate only shard K of N (K from 0): the frames [K n / N, (K + 1) n / N) of the n in
    /// the input, into a partial for `egolab merge`, which puts the shards back together into
    /// the document --json writes, bit for bit. --out names the partial (default:
    /// NAME.shard-K-of-N.partial). Every shard still reads and checks the whole input.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<egolab_study::correlation::Shard>,
}

impl EvalArgs {
    /// Whether `--metrics` asks for `family`.
    pub fn metrics_include(&self, family: MetricFamily) -> bool {
        self.metrics.iter().any(|m| *m == family || *m == MetricFamily::All)
    }
}

/// A family of metrics (`--metrics`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MetricFamily {
    /// egolab's own (always reported).
    Egocentric,
    /// Waymo's AP and APH, and LET-AP, LET-APH and LET-APL.
    Waymo,
    /// nuScenes' mAP, TP errors and NDS.
    Nuscenes,
    /// Every family.
    All,
}

/// The metric settings; defaults are `egolab_metrics::Config::default()`, the spec's
/// (shared/spec/metrics.md), read at start-up so that they are written once.
#[derive(Debug, Args)]
pub struct MetricArgs {
    /// SDE threshold of a true positive, metres.
    #[arg(long, default_value_t = Config::default().delta_m, value_name = "M")]
    pub delta: f64,
    /// Inverse-distance exponent of SDE-APD and IoU-APD (0 gives plain AP).
    #[arg(long, default_value_t = Config::default().beta)]
    pub beta: f64,
    /// Matching gate on centre distance, metres (closed).
    #[arg(long, default_value_t = Config::default().gate_m, value_name = "M")]
    pub gate: f64,
    /// Lower clamp of the APD distance, metres (> 0).
    #[arg(long, default_value_t = Config::default().d_min_m, value_name = "M")]
    pub dmin: f64,
    /// IoU threshold of an IoU-AP true positive: one number, and/or per ground-truth class,
    /// comma-separated: "0.7", "vehicle=0.7,pedestrian=0.5,cyclist=0.5" (Waymo's), "0.6,car=0.7"
    /// (classes not named take the plain number, default 0.7). Class thresholds of vehicle,
    /// pedestrian, sign and cyclist also replace Waymo's own for --metrics waymo (not its LET).
    #[arg(long = "iou-thr", value_name = "THR", default_value = "0.7", value_parser = parse_iou_thr)]
    pub iou_thr: IouThr,
    /// Growth of the ego box for the collision test: length and width times 1 + SCALE.
    #[arg(long = "ego-scale", default_value_t = Config::default().ego_scale, value_name = "SCALE")]
    pub ego_scale: f64,
    /// Regions IoU compares: true boundaries (default) or boxes, as the paper's IoU.
    #[arg(long = "iou-region", value_enum, default_value_t = Config::default().iou_region.into())]
    pub iou_region: IouRegionArg,
    /// Ground-truth shape of the collision test: the true boundary (default) or the box, as
    /// the paper's supplement computed its Table 1 (metrics.md, exact rule 17). SDE, IoU and
    /// the predicted collision do not change.
    #[arg(
        long = "collision-truth",
        value_enum,
        default_value_t = Config::default().collision_truth.into()
    )]
    pub collision_truth: CollisionTruthArg,
    /// Area under the precision-recall curve: every recall step, or 101 points.
    #[arg(long, value_enum, default_value_t = Config::default().interp.into())]
    pub interp: InterpArg,
    /// Distance-bucket edges in metres, increasing: "0,5,10,20,40" gives [0,5), [5,10), ...
    #[arg(
        long,
        value_name = "EDGES",
        default_value_t = Edges::of(&Config::default().buckets),
        value_parser = parse_edges
    )]
    pub buckets: Edges,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum IouRegionArg {
    /// Ground-truth boundary polygons and detection polygons where given, else boxes.
    Boundary,
    /// Boxes wherever there is one.
    Box,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum CollisionTruthArg {
    /// The ground truth's boundary (polygon or points), else its box.
    Boundary,
    /// The ground truth's box, moved with the object.
    Box,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum InterpArg {
    /// Sum over every recall step of the monotone precision envelope.
    AllPoint,
    /// Mean of the envelope at recall 0, 0.01, ..., 1.
    #[value(name = "101")]
    Point101,
}

/// Distance-bucket edges, checked: at least two, finite, non-negative, increasing.
#[derive(Clone, Debug)]
pub struct Edges(pub Vec<f64>);

impl Edges {
    /// The edges of contiguous `buckets` (the default configuration's are).
    fn of(buckets: &[DistanceBucket]) -> Edges {
        let mut edges: Vec<f64> = buckets.iter().map(|b| b.min_m).collect();
        edges.extend(buckets.last().map(|b| b.max_m));
        Edges(edges)
    }
}

/// `0,5,10,20,40`, as `--buckets` takes them.
impl std::fmt::Display for Edges {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let edges: Vec<String> = self.0.iter().map(f64::to_string).collect();
        f.write_str(&edges.join(","))
    }
}

impl From<IouRegion> for IouRegionArg {
    fn from(region: IouRegion) -> IouRegionArg {
        match region {
            IouRegion::Boundary => IouRegionArg::Boundary,
            IouRegion::Box => IouRegionArg::Box,
        }
    }
}

impl From<CollisionTruth> for CollisionTruthArg {
    fn from(truth: CollisionTruth) -> CollisionTruthArg {
        match truth {
            CollisionTruth::Boundary => CollisionTruthArg::Boundary,
            CollisionTruth::Box => CollisionTruthArg::Box,
        }
    }
}

impl From<Interp> for InterpArg {
    fn from(interp: Interp) -> InterpArg {
        match interp {
            Interp::AllPoint => InterpArg::AllPoint,
            Interp::Point101 => InterpArg::Point101,
        }
    }
}

fn parse_edges(text: &str) -> Result<Edges, String> {
    let edges: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>().map_err(|_| format!("{s:?} is not a number")))
        .collect::<Result<_, _>>()?;
    if edges.len() < 2 {
        return Err("give at least two edges, e.g. 0,5,10".into());
    }
    if !edges.windows(2).all(|w| w[0] < w[1])
        || edges[0] < 0.0
        || !edges.iter().all(|e| e.is_finite())
    {
        return Err("edges must be finite, non-negative and increasing".into());
    }
    Ok(Edges(edges))
}

/// A tolerance: a finite number, not negative.
fn parse_tolerance(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
        _ => Err(format!("expected a finite number >= 0, found {text:?}")),
    }
}

#[derive(Debug, Subcommand)]
pub enum StarpolyCommand {
    /// Train a StarPoly network from scratch (or from --init) on simulated lidar.
    ///
    /// Simulates the scenarios' episodes, and for every object the preset's detector reports
    /// crops the frame's lidar returns within its box padded by 30 cm (clutter and neighbours
    /// included) as the input, with the object's returns aggregated over its episode (the
    /// coverage target) and this frame's returns on it (the visible boundary). Trains with Adam
    /// (beta1 0.9, beta2 0.99, learning rate 1e-3) on the paper's losses, L_c + 0.1 L_a + 0.1
    /// L_t, in batches of 64, and scores each epoch on held-out episodes (those after the
    /// training ones). After every epoch FILE holds that epoch's weights (a checkpoint: an
    /// interrupted run keeps the last whole epoch); --report writes the loss curve. Seeded:
    /// the same arguments on the same thread count give the same weights.
    Train(StarpolyTrainArgs),
    /// Score a StarPoly network on simulated detections: its losses against the boxes'.
    ///
    /// Prints the mean coverage, accuracy and tightness losses (and their weighted sum) of the
    /// detection boxes and of the network over every detected object of the scenarios'
    /// episodes. mSDE by distance, beside the paper's, is `egolab calibrate`'s.
    Eval(StarpolyEvalArgs),
}

/// Where samples come from: scenarios, a preset, episodes.
#[derive(Debug, Args)]
pub struct StarpolyData {
    /// Scenario files whose episodes give the samples (default: train on
    /// scenarios/paper-study.toml's generated urban scenes, score on
    /// scenarios/calibration.toml).
    #[arg(long = "scenarios", value_name = "SCENARIO", num_args = 1..)]
    pub scenarios: Vec<PathBuf>,
    /// The detector preset whose boxes are cropped (default: train on mvf-like's, as the paper
    /// trained on MVF++'s; score on pvrcnn-like's).
    #[arg(long, value_name = "NAME")]
    pub preset: Option<String>,
    /// Episodes per scenario instead of each file's.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub episodes: Option<u64>,
    /// Seed instead of each file's.
    #[arg(long, value_name = "SEED")]
    pub seed: Option<u64>,
    /// Threads (default: every core); the samples are the same for any number.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub jobs: Option<u32>,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

#[derive(Debug, Args)]
pub struct StarpolyTrainArgs {
    #[command(flatten)]
    pub data: StarpolyData,
    /// Episodes per scenario held out to score each epoch: the ones after the training
    /// episodes.
    #[arg(long, value_name = "N", default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub validation_episodes: u64,
    /// Seeds the network's initial weights and the order of the samples.
    #[arg(long, value_name = "SEED", default_value_t = 0)]
    pub train_seed: u64,
    /// Passes over the training samples.
    #[arg(long, value_name = "N", default_value_t = 4, value_parser = clap::value_parser!(u64).range(1..=10_000))]
    pub epochs: u64,
    /// Samples per step.
    #[arg(long, value_name = "N", default_value_t = 64, value_parser = clap::value_parser!(u64).range(1..=65_536))]
    pub batch: u64,
    /// Adam's learning rate.
    #[arg(long, value_name = "LR", default_value_t = 1e-3, value_parser = positive)]
    pub learning_rate: f64,
    /// Points per crop (the paper: 2048).
    #[arg(long, value_name = "N", default_value_t = 128, value_parser = clap::value_parser!(u64).range(1..=65_536))]
    pub points: u64,
    /// The PointNet's per-point layer widths, comma-separated (the paper: 64,128,1024).
    #[arg(long, value_name = "WIDTHS", value_delimiter = ',', default_value = "32,64,128", value_parser = clap::value_parser!(u64).range(1..=8192))]
    pub encoder: Vec<u64>,
    /// The fully-connected layer's width (the paper: 512).
    #[arg(long, value_name = "N", default_value_t = 128, value_parser = clap::value_parser!(u64).range(1..=8192))]
    pub hidden: u64,
    /// Show every sample as it is: without it, each is mirrored across its box's axis with
    /// probability 1/2 each epoch (vehicles are mirror-symmetric, and one-sided traffic shows
    /// most of them from one side only).
    #[arg(long)]
    pub no_mirror: bool,
    /// Start from these weights (a checkpoint) instead of fresh ones; the sizes are theirs.
    #[arg(long, value_name = "FILE.safetensors")]
    pub init: Option<PathBuf>,
    /// Where the weights go (safetensors), replaced atomically after every epoch.
    #[arg(long, value_name = "FILE.safetensors")]
    pub out: PathBuf,
    /// Also write a report folder: report.md (the command, the data, the losses per epoch)
    /// and curve.csv.
    #[arg(long, value_name = "DIR")]
    pub report: Option<PathBuf>,
    /// Replace what is at --out or --report even if egolab did not write it.
    #[arg(long)]
    pub force: bool,
}

#[derive(Debug, Args)]
pub struct StarpolyEvalArgs {
    #[command(flatten)]
    pub data: StarpolyData,
    /// The weights (default: the model shipped with egolab).
    #[arg(long, value_name = "FILE.safetensors")]
    pub model: Option<PathBuf>,
}

fn positive(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("{text:?} is not a positive number")),
    }
}

#[derive(Debug, Args)]
pub struct ConvertArgs {
    #[command(flatten)]
    pub dataset: DatasetArgs,
    /// The frames file to write (atomically: a temporary file, then a rename; "-": stdout).
    #[arg(long, value_name = "FILE", required = true)]
    pub out: PathBuf,
    /// Replace what is at the output path even if egolab did not write it.
    #[arg(long)]
    pub force: bool,
}

/// The data sets `--format` reads (docs/formats.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum DatasetFormat {
    /// Waymo Open Dataset v1 Objects protos: --gt, --pred, optional --poses.
    Waymo,
    /// nuScenes v1.0 tables and a results JSON: --dataroot, --version, --split, --results.
    Nuscenes,
    /// Argoverse 2 feather files: --annotations, --detections.
    Av2,
    /// KITTI object label text: --labels, --results.
    Kitti,
}

/// Waymo's difficulty levels (docs/formats.md, "Waymo").
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum DifficultyArg {
    /// LEVEL_1 ground truths only (LEVEL_2 ones are dropped, not "don't care").
    #[value(name = "level-1")]
    Level1,
    /// Every ground truth (Waymo's headline breakdown).
    #[value(name = "level-2")]
    Level2,
}

/// A data set's files and how they become frames: `egolab eval --format` and `egolab convert`.
#[derive(Debug, Args)]
pub struct DatasetArgs {
    /// Read a data set's own files instead of an egolab.frames/1 file.
    #[arg(long, value_enum, value_name = "FORMAT")]
    pub format: Option<DatasetFormat>,
    /// Waymo: the ground-truth Objects file.
    #[arg(long, value_name = "GT.bin", help_heading = "Waymo (--format waymo)")]
    pub gt: Option<PathBuf>,
    /// Waymo: the prediction Objects files (their objects pooled).
    #[arg(long, value_name = "PRED.bin", num_args = 1.., help_heading = "Waymo (--format waymo)")]
    pub pred: Vec<PathBuf>,
    /// Waymo: the frames' vehicle poses, a CSV with the header
    /// context_name,frame_timestamp_micros,x,y,heading (docs/formats.md). Without it only
    /// t = 0 is evaluated.
    #[arg(long, value_name = "CSV", help_heading = "Waymo (--format waymo)")]
    pub poses: Option<PathBuf>,
    /// Waymo: which ground truths count.
    #[arg(long, value_enum, value_name = "LEVEL", help_heading = "Waymo (--format waymo)")]
    pub difficulty: Option<DifficultyArg>,
    /// nuScenes: the data root, holding one folder per version.
    #[arg(long, value_name = "DIR", help_heading = "nuScenes (--format nuscenes)")]
    pub dataroot: Option<PathBuf>,
    /// nuScenes: the version folder [default: v1.0-trainval].
    #[arg(long, value_name = "VERSION", help_heading = "nuScenes (--format nuscenes)")]
    pub version: Option<String>,
    /// nuScenes: the scenes evaluated: "results" (those the results name), "all", or a file of
    /// scene names, one per line [default: results].
    #[arg(long, value_name = "SPLIT", help_heading = "nuScenes (--format nuscenes)")]
    pub split: Option<String>,
    /// nuScenes: the devkit's filters that apply, comma-separated from classes, range,
    /// points and racks, or "none" [default: classes,range,points,racks].
    #[arg(long, value_name = "LIST", help_heading = "nuScenes (--format nuscenes)")]
    pub filters: Option<String>,
    /// nuScenes: the results JSON; KITTI: the folder of result files.
    #[arg(long, value_name = "PATH", help_heading = "nuScenes and KITTI")]
    pub results: Option<PathBuf>,
    /// Argoverse 2: an annotations feather file, a log folder, or a folder of log folders.
    #[arg(long, value_name = "PATH", help_heading = "Argoverse 2 (--format av2)")]
    pub annotations: Option<PathBuf>,
    /// Argoverse 2: the detections feather file.
    #[arg(long, value_name = "FILE", help_heading = "Argoverse 2 (--format av2)")]
    pub detections: Option<PathBuf>,
    /// KITTI: the folder of label files.
    #[arg(long, value_name = "DIR", help_heading = "KITTI (--format kitti)")]
    pub labels: Option<PathBuf>,
    /// Spacing of the evaluation times, seconds [default: 0.5].
    #[arg(long, value_name = "S", value_parser = positive, help_heading = "Data sets: frames")]
    pub dt: Option<f64>,
    /// The last evaluation time, seconds [default: 10].
    #[arg(long, value_name = "S", value_parser = parse_tolerance, help_heading = "Data sets: frames")]
    pub horizon: Option<f64>,
    /// The ego's length, metres [default: the data set's car, docs/formats.md].
    #[arg(long, value_name = "M", value_parser = parse_tolerance, help_heading = "Data sets: frames")]
    pub ego_length: Option<f64>,
    /// The ego's width, metres [default: the data set's car].
    #[arg(long, value_name = "M", value_parser = parse_tolerance, help_heading = "Data sets: frames")]
    pub ego_width: Option<f64>,
    /// How far the ego box's centre lies ahead of the data set's vehicle origin, metres
    /// [default: the data set's car].
    #[arg(long, value_name = "M", value_parser = finite, allow_hyphen_values = true, help_heading = "Data sets: frames")]
    pub ego_ahead: Option<f64>,
}

impl DatasetFormat {
    /// The name `--format` takes for it.
    pub fn name(self) -> String {
        self.to_possible_value().map_or_else(String::new, |v| v.get_name().to_owned())
    }
}

impl DatasetArgs {
    /// The `--format` value as typed.
    pub fn format_name(&self) -> String {
        self.format.map(DatasetFormat::name).unwrap_or_default()
    }
}

fn finite(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("expected a finite number, found {text:?}")),
    }
}

/// `--iou-thr`: a threshold, and thresholds by class.
#[derive(Clone, Debug, PartialEq)]
pub struct IouThr {
    /// For classes not named.
    pub default: f64,
    /// By ground-truth class.
    pub by_class: std::collections::BTreeMap<String, f64>,
}

fn parse_iou_thr(text: &str) -> Result<IouThr, String> {
    let mut thr = IouThr { default: Config::default().iou_thr, by_class: Default::default() };
    let number = |v: &str| -> Result<f64, String> {
        match v.trim().parse::<f64>() {
            Ok(x) if (0.0..=1.0).contains(&x) => Ok(x),
            _ => Err(format!("{v:?} is not a number in [0, 1]")),
        }
    };
    for item in text.split(',') {
        match item.split_once('=') {
            Some((class, v)) if !class.trim().is_empty() => {
                if thr.by_class.insert(class.trim().to_owned(), number(v)?).is_some() {
                    return Err(format!("class {:?} is given twice", class.trim()));
                }
            }
            Some(_) => return Err(format!("{item:?}: expected CLASS=THR")),
            None => thr.default = number(item)?,
        }
    }
    Ok(thr)
}
