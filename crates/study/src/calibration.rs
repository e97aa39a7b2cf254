//! The calibration study (issues 5 and 18): the perception models on
//! `scenarios/calibration.toml`, each statistic beside the paper's, split into those the
//! parameters were fitted to and those held out, at several seeds.
//!
//! - Fitted: Table 2's box and StarPoly cells of `pvrcnn-like` and `gt-box` (mSDE at t = 0
//!   of known pairs by ground-truth distance) and the orderings StarPoly < box; each other
//!   detector preset's missing IoU-AP over `pvrcnn-like`'s in the published proportion
//!   (what [`fit_scales`] fits).
//! - Held out: Table 2's CVC cells and their orderings against the box (CVC below the box
//!   near, above it far); Table 3's SDE-APD of each detector preset's boxes and the
//!   detectors' order by it; the lat/lon composition of `pvrcnn-like`'s SDE; the StarPoly
//!   estimators ([`ESTIMATORS`]: the learned network and the fit) below the box. Table 1
//!   needs collision cases over a horizon, which this scene does not score: the study's
//!   `realism` table reports it.
//!
//! Ground truth is the aggregated lidar points, as in the paper (the scenario sets
//! `boundary = "points"`). Every seed's numbers come from one study in which each episode is
//! simulated once for all configurations.

use crate::correlation::{ConfigResult, Configuration, Study, StudyOptions, shape_name, study};
use crate::error::RunError;
use crate::paper::{COMPOSITION, TABLE2, TABLE3, Table3Row};
use egolab_metrics::SdeSummary;
use egolab_scenario::{BUCKETS, ScenarioFile, ShapeKind};
use std::fmt::Write;

/// How far a Table 2 cell or a composition value may be from the paper's, relative (issue 5:
/// 25%).
pub const TOLERANCE: f64 = 0.25;
/// How far a preset's missing IoU-AP over the shared model's may be from the published
/// ratio, relative: what `--fit-scales` fits.
pub const SCALE_TOLERANCE: f64 = 0.1;
/// How far an AP may be from the paper's, absolute.
pub const AP_TOLERANCE: f64 = 0.05;
/// How far the share of pairs whose lateral part is the larger may be from the paper's 52%.
pub const SHARE_TOLERANCE: f64 = 0.10;
/// Seeds the calibration runs by default: the file's and the next four.
pub const SEEDS: u64 = 5;

/// The StarPoly estimators the paper's Table 2 has no column for (issue 21), measured beside
/// its rows: the learned network and the learning-free fit, on PV-RCNN-like boxes and on the
/// annotated ones. Nothing was fitted to them: their checks are held out.
pub const ESTIMATORS: [(&str, ShapeKind); 4] = [
    ("pvrcnn-like", ShapeKind::StarpolyLearned),
    ("gt-box", ShapeKind::StarpolyLearned),
    ("pvrcnn-like", ShapeKind::StarpolyFit),
    ("gt-box", ShapeKind::StarpolyFit),
];

/// One Table 2 representation's cells at one seed: ours per bucket (`None`: no pairs there)
/// and the number of pairs.
pub type Cells = [(Option<f64>, usize); 4];

/// A plain study of `file` with `configurations` (no records, progress or closed loop), at
/// `seed` or the file's own: what every calibration step runs.
pub(crate) fn plain_study(
    file: &ScenarioFile,
    configurations: &[Configuration],
    episodes: Option<u64>,
    seed: Option<u64>,
) -> Result<Study, RunError> {
    let options = StudyOptions {
        episodes,
        seed,
        configurations,
        records: false,
        progress: None,
        closed_loop: false,
    };
    study(&[file.into()], options)
}

/// One configuration's Table 2 cells: its mean SDE at t = 0 per bucket and its pairs.
pub(crate) fn cells(result: &ConfigResult) -> Cells {
    result.buckets.map(|(sum, n)| ((n > 0).then(|| sum / n as f64), n as usize))
}

/// What one seed's study measured.
#[derive(Clone, Debug, PartialEq)]
pub struct Measured {
    /// The seed.
    pub seed: u64,
    /// Table 2's rows, in [`TABLE2`]'s order.
    pub table2: Vec<Cells>,
    /// The [`ESTIMATORS`]' cells, in that order.
    pub estimators: Vec<Cells>,
    /// CVC detections and how many fell back to the box, per Table 2 row.
    pub cvc: Vec<(u64, u64)>,
    /// IoU-AP and SDE-APD of each detector preset's boxes, in [`TABLE3`]'s order.
    pub table3: Vec<(Option<f64>, Option<f64>)>,
    /// The lat/lon composition of `pvrcnn-like`'s box SDE.
    pub composition: SdeSummary,
}

/// One of the calibration's checks, with its verdict at every seed.
#[derive(Clone, Debug, PartialEq)]
pub struct Check {
    /// What it checks: `pvrcnn-like box [0, 5) m: within 25% of 0.107`.
    pub what: String,
    /// Whether the parameters were fitted to it.
    pub fitted: bool,
    /// Whether it holds, per seed in the calibration's order.
    pub holds: Vec<bool>,
}

impl Check {
    /// Whether it holds at the first (the file's) seed.
    pub fn holds_at_first_seed(&self) -> bool {
        self.holds.first().copied().unwrap_or(false)
    }
}

/// The study's result.
#[derive(Clone, Debug, PartialEq)]
pub struct Calibration {
    /// Each seed's numbers, the file's seed first.
    pub seeds: Vec<Measured>,
    /// Each check, in the report's order.
    pub checks: Vec<Check>,
}

/// Run `file` at `seeds` seeds from its own, with each row of [`TABLE2`] and each detector of
/// [`TABLE3`] (its box) as configurations.
pub fn calibrate(
    file: &ScenarioFile,
    episodes: Option<u64>,
    seeds: u64,
) -> Result<Calibration, RunError> {
    let mut configurations: Vec<Configuration> = TABLE2
        .iter()
        .map(|row| Configuration { preset: row.preset.to_owned(), shape: row.shape })
        .chain(ESTIMATORS.iter().map(|&(p, shape)| Configuration { preset: p.to_owned(), shape }))
        .collect();
    let table3_index: Vec<usize> = TABLE3
        .iter()
        .map(|row| {
            let wanted = Configuration { preset: row.preset.to_owned(), shape: ShapeKind::Box };
            configurations.iter().position(|c| *c == wanted).unwrap_or_else(|| {
                configurations.push(wanted);
                configurations.len() - 1
            })
        })
        .collect();
    let first = file.seed();
    let measured = (first..first + seeds.max(1))
        .map(|seed| {
            let study = plain_study(file, &configurations, episodes, Some(seed))?;
            let reports: Vec<_> = study.results.iter().map(|r| r.evaluation.finish()).collect();
            let shared_box = table3_index
                [TABLE3.iter().position(|r| r.preset == SHARED_MODEL).expect("in Table 3")];
            Ok(Measured {
                seed,
                table2: study.results[..TABLE2.len()].iter().map(cells).collect(),
                estimators: study.results[TABLE2.len()..TABLE2.len() + ESTIMATORS.len()]
                    .iter()
                    .map(cells)
                    .collect(),
                cvc: study.results[..TABLE2.len()]
                    .iter()
                    .map(|r| (r.counts.cvc, r.counts.cvc_fallbacks))
                    .collect(),
                table3: table3_index
                    .iter()
                    .map(|&i| (reports[i].iou_ap, reports[i].sde_apd))
                    .collect(),
                composition: reports[shared_box].sde_summary,
            })
        })
        .collect::<Result<Vec<Measured>, RunError>>()?;
    let per_seed: Vec<Vec<Verdict>> = measured.iter().map(checks).collect();
    let checks = per_seed[0]
        .iter()
        .enumerate()
        .map(|(k, (what, fitted, _))| Check {
            what: what.clone(),
            fitted: *fitted,
            holds: per_seed.iter().map(|checks| checks[k].2).collect(),
        })
        .collect();
    Ok(Calibration { seeds: measured, checks })
}

/// The preset whose error model every detector preset shares, each with its own `scale`.
pub const SHARED_MODEL: &str = "pvrcnn-like";

/// The name a trial preset goes by while its scale is fitted.
const TRIAL: &str = "scale-trial";

/// One detector preset's noise scale, fitted to its published IoU-AP.
#[derive(Clone, Debug, PartialEq)]
pub struct ScaleFit {
    /// The paper's row of the detector.
    pub row: Table3Row,
    /// The IoU-AP sought on the calibration scene.
    pub target: f64,
    /// The scale found ([`SHARED_MODEL`]'s own is kept).
    pub scale: f64,
    /// Whether the bisection stopped at an end of its range (the target out of reach).
    pub at_bound: bool,
    /// IoU-AP of the shared model at that scale.
    pub iou_ap: Option<f64>,
    /// SDE-APD there: an outcome, not fitted.
    pub sde_apd: Option<f64>,
}

/// Halvings of the bisection on `log2(scale)` over [-4, 4]: the scale to within a factor of
/// 2^(8 / 2^12), 0.14%.
const BISECTIONS: u32 = 12;

/// Each detector of [`TABLE3`] as [`SHARED_MODEL`]'s error model with every error rate
/// (standard deviations, misses, false positives: `DetectorParams::scale`) times one scale, the scale set so that its box IoU-AP on `file` is its
/// published one, in the following sense. The calibration scene holds objects within 40 m
/// and Waymo's validation set objects to 75 m and beyond, where IoU-AP is lost, so absolute
/// IoU-AP cannot be matched; the shared model's own level is fixed by Table 2 (PV-RCNN's
/// boxes, fitted), and each other detector's missing AP, `1 - IoU-AP`, is set in the
/// published proportion to PV-RCNN's: `target = 1 - (1 - ap_pv) (1 - AP_d) / (1 - AP_pv)`
/// with `ap_pv` ours and `AP` published. IoU-AP falls as the scale grows; the scale is
/// bisected on `log2(scale)` in [-4, 4], with the file's seed and common random numbers.
/// SDE-APD at the fitted scale is an outcome to compare with the paper's Table 3.
pub fn fit_scales(file: &ScenarioFile, episodes: Option<u64>) -> Result<Vec<ScaleFit>, RunError> {
    let shared = file.read_preset(SHARED_MODEL)?;
    let own_scale = shared.params(egolab_scenario::Draw::Lower)?.scale;
    let measure = |scale: f64| -> Result<(Option<f64>, Option<f64>), RunError> {
        let trial = file.clone().with_preset(TRIAL, shared.with_number("scale", scale));
        let configurations = [Configuration { preset: TRIAL.to_owned(), shape: ShapeKind::Box }];
        let report =
            plain_study(&trial, &configurations, episodes, None)?.results[0].evaluation.finish();
        Ok((report.iou_ap, report.sde_apd))
    };
    let (pv_ap, pv_apd) = measure(own_scale)?;
    let pv_ap = pv_ap.unwrap_or(0.0);
    let published = TABLE3.iter().find(|r| r.preset == SHARED_MODEL).expect("in Table 3").iou_ap;
    TABLE3
        .iter()
        .map(|row| {
            if row.preset == SHARED_MODEL {
                return Ok(ScaleFit {
                    row: *row,
                    target: pv_ap,
                    scale: own_scale,
                    at_bound: false,
                    iou_ap: Some(pv_ap),
                    sde_apd: pv_apd,
                });
            }
            let target = 1.0 - (1.0 - pv_ap) * (1.0 - row.iou_ap) / (1.0 - published);
            let (mut lo, mut hi) = (-4.0f64, 4.0f64);
            for _ in 0..BISECTIONS {
                let mid = 0.5 * (lo + hi);
                let (ap, _) = measure(mid.exp2())?;
                if ap.unwrap_or(0.0) > target { lo = mid } else { hi = mid }
            }
            let scale = (0.5 * (lo + hi)).exp2();
            let (iou_ap, sde_apd) = measure(scale)?;
            Ok(ScaleFit {
                row: *row,
                target,
                scale,
                at_bound: lo == -4.0 || hi == 4.0,
                iou_ap,
                sde_apd,
            })
        })
        .collect()
}

/// The scale fit's report, Markdown.
pub fn render_scales(fits: &[ScaleFit], scenario: &str, episodes: u64) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Calibration of the perception models: detector presets from published accuracy\n"
    );
    let _ = writeln!(
        s,
        "`egolab calibrate {scenario} --fit-scales` ({episodes} episodes, the file's seed). Every detector preset is `{SHARED_MODEL}`'s error model with every error rate (its standard deviations, miss probability and false-positive rates) times one `scale`, set so that the preset's box IoU-AP on this scene stands to `{SHARED_MODEL}`'s as the published IoU-AP (the paper's Table 3) does: the missing AP `1 - IoU-AP` in the published proportion (this scene's objects are within 40 m, Waymo's reach 75 m and beyond, so absolute IoU-AP cannot be matched; `{SHARED_MODEL}`'s own level is fixed by Table 2). SDE-APD is not fitted: it is the outcome to compare.\n"
    );
    let _ = writeln!(
        s,
        "| detector | preset | published IoU-AP | target here | scale | IoU-AP here | SDE-APD here | paper SDE-APD |"
    );
    let _ = writeln!(s, "|---|---|---:|---:|---:|---:|---:|---:|");
    for fit in fits {
        let _ = writeln!(
            s,
            "| {} | {} | {:.3} | {:.3} | {:.4}{} | {} | {} | {:.3} |",
            fit.row.detector,
            fit.row.preset,
            fit.row.iou_ap,
            fit.target,
            fit.scale,
            if fit.at_bound { " (at the bound)" } else { "" },
            f3(fit.iou_ap),
            f3(fit.sde_apd),
            fit.row.sde_apd
        );
    }
    let mut ours: Vec<&ScaleFit> = fits.iter().collect();
    ours.sort_by(|a, b| {
        b.sde_apd.unwrap_or(f64::NEG_INFINITY).total_cmp(&a.sde_apd.unwrap_or(f64::NEG_INFINITY))
    });
    let ours: Vec<&str> = ours.iter().map(|f| f.row.detector).collect();
    let _ = writeln!(s, "\nBy SDE-APD, the paper: {}; ours: {}.", paper_order(), ours.join(" > "));
    s
}

/// Whether `ours` is within `tolerance` of `paper`, relative.
fn near(ours: Option<f64>, paper: f64, tolerance: f64) -> bool {
    ours.is_some_and(|v| (v - paper).abs() <= tolerance * paper)
}

/// One check: what it says, whether it was fitted, whether it holds.
type Verdict = (String, bool, bool);

/// One seed's checks, the same list at every seed: Table 2's, Table 3's, the composition's.
fn checks(m: &Measured) -> Vec<Verdict> {
    let mut out = table2_checks(m);
    out.extend(table3_checks(m));
    out.extend(composition_checks(m));
    out
}

/// Table 2's: each cell within 25% (box and StarPoly fitted, CVC held out), and per bucket
/// StarPoly below box (fitted) and CVC below box near, above far (held out).
fn table2_checks(m: &Measured) -> Vec<Verdict> {
    let mut out = Vec::new();
    for (row, cells) in TABLE2.iter().zip(&m.table2) {
        let fitted = row.shape != ShapeKind::Cvc;
        for (bucket, ((ours, _), paper)) in cells.iter().zip(row.msde).enumerate() {
            out.push((
                format!(
                    "Table 2, {} {} {}: within 25% of {paper}",
                    row.preset,
                    shape_name(row.shape),
                    bucket_name(bucket)
                ),
                fitted,
                near(*ours, paper, TOLERANCE),
            ));
        }
    }
    let value = |preset: &str, shape: ShapeKind, bucket: usize| {
        TABLE2
            .iter()
            .zip(&m.table2)
            .find(|(r, _)| r.preset == preset && r.shape == shape)
            .and_then(|(_, cells)| cells[bucket].0)
    };
    for bucket in 0..4 {
        let (star, bbox, cvc) = (
            value("pvrcnn-like", ShapeKind::StarpolyOracle, bucket),
            value("pvrcnn-like", ShapeKind::Box, bucket),
            value("pvrcnn-like", ShapeKind::Cvc, bucket),
        );
        let b = bucket_name(bucket);
        out.push((
            format!("Table 2, StarPoly < box in {b}"),
            true,
            matches!((star, bbox), (Some(s), Some(x)) if s < x),
        ));
        let (want, ok) = if bucket < 2 {
            ("CVC < box", matches!((cvc, bbox), (Some(c), Some(x)) if c < x))
        } else {
            ("CVC > box", matches!((cvc, bbox), (Some(c), Some(x)) if c > x))
        };
        out.push((format!("Table 2, {want} in {b}"), false, ok));
    }
    for (k, (preset, shape)) in ESTIMATORS.iter().enumerate() {
        if *shape != ShapeKind::StarpolyLearned {
            continue;
        }
        for bucket in 0..4 {
            let (ours, bbox) = (m.estimators[k][bucket].0, value(preset, ShapeKind::Box, bucket));
            out.push((
                format!("{preset} StarPoly learned < {preset} box in {}", bucket_name(bucket)),
                false,
                matches!((ours, bbox), (Some(s), Some(x)) if s < x),
            ));
        }
    }
    out
}

/// Table 3's: each other detector's missing IoU-AP in the published proportion to the shared
/// model's (fitted), each SDE-APD within [`AP_TOLERANCE`] and the paper's order (held out).
fn table3_checks(m: &Measured) -> Vec<Verdict> {
    let mut out = Vec::new();
    let shared = TABLE3.iter().position(|r| r.preset == SHARED_MODEL).expect("in Table 3");
    let shared_ap = m.table3[shared].0;
    for (row, (iou_ap, sde_apd)) in TABLE3.iter().zip(&m.table3) {
        let within =
            |ours: Option<f64>, paper: f64| ours.is_some_and(|v| (v - paper).abs() <= AP_TOLERANCE);
        if row.preset != SHARED_MODEL {
            // What --fit-scales fits: the missing IoU-AP in the published proportion to the
            // shared model's.
            let published = (1.0 - row.iou_ap) / (1.0 - TABLE3[shared].iou_ap);
            let ours = iou_ap.zip(shared_ap).map(|(d, pv)| (1.0 - d) / (1.0 - pv));
            out.push((
                format!(
                    "Table 3, {} ({}) missing IoU-AP over {SHARED_MODEL}'s: within {:.0}% of the published ratio {published:.3}",
                    row.preset,
                    row.detector,
                    100.0 * SCALE_TOLERANCE
                ),
                true,
                near(ours, published, SCALE_TOLERANCE),
            ));
        }
        out.push((
            format!(
                "Table 3, {} ({}) SDE-APD: within {AP_TOLERANCE} of {}",
                row.preset, row.detector, row.sde_apd
            ),
            false,
            within(*sde_apd, row.sde_apd),
        ));
    }
    out.push((
        format!("Table 3, detectors in the paper's order by SDE-APD ({})", paper_order()),
        false,
        order_by_sde_apd(m).is_some_and(|order| order == paper_order()),
    ));
    out
}

/// The composition's (held out): means and medians within 25%, the lateral share within
/// [`SHARE_TOLERANCE`].
fn composition_checks(m: &Measured) -> Vec<Verdict> {
    let mut out = Vec::new();
    for (what, get, paper) in composition_rows() {
        let ours = get(&m.composition);
        let (holds, within) = if what.starts_with("share") {
            (
                ours.is_some_and(|v| (v - paper).abs() <= SHARE_TOLERANCE),
                format!("{SHARE_TOLERANCE}"),
            )
        } else {
            (near(ours, paper, TOLERANCE), "25%".to_owned())
        };
        out.push((
            format!("composition, pvrcnn-like box {what}: within {within} of {paper}"),
            false,
            holds,
        ));
    }
    out
}

/// A statistic of the composition.
type Statistic = fn(&SdeSummary) -> Option<f64>;

/// The composition's statistics as the calibration reports and checks them, with the paper's
/// values ([`COMPOSITION`]).
fn composition_rows() -> [(&'static str, Statistic, f64); 5] {
    [
        ("mean abs(SDE_lat), m", |c| c.lat_mean, COMPOSITION[0]),
        ("median abs(SDE_lat), m", |c| c.lat_median, COMPOSITION[1]),
        ("mean abs(SDE_lon), m", |c| c.lon_mean, COMPOSITION[2]),
        ("median abs(SDE_lon), m", |c| c.lon_median, COMPOSITION[3]),
        ("share with the lateral part the larger", lateral_share, COMPOSITION[4]),
    ]
}

/// The share of pairs whose lateral part is the larger.
fn lateral_share(c: &SdeSummary) -> Option<f64> {
    (c.n > 0).then(|| c.lat_max as f64 / c.n as f64)
}

/// The paper's detectors, best SDE-APD first: [`TABLE3`]'s order.
fn paper_order() -> String {
    TABLE3.iter().map(|r| r.detector).collect::<Vec<_>>().join(" > ")
}

/// Our detectors by SDE-APD, best first (ties in Table 3's order); `None` when one is
/// undefined.
fn order_by_sde_apd(m: &Measured) -> Option<String> {
    let mut scored: Vec<(f64, &str)> = TABLE3
        .iter()
        .zip(&m.table3)
        .map(|(row, (_, sde_apd))| sde_apd.map(|v| (v, row.detector)))
        .collect::<Option<_>>()?;
    scored.sort_by(|a, b| b.0.total_cmp(&a.0));
    Some(scored.iter().map(|(_, d)| *d).collect::<Vec<_>>().join(" > "))
}

pub(crate) fn bucket_name(bucket: usize) -> String {
    let [lo, hi] = BUCKETS[bucket];
    format!("[{lo}, {hi}) m")
}

/// `min-max` of the defined values, three decimals.
fn range(values: impl Iterator<Item = Option<f64>>) -> String {
    let values: Vec<f64> = values.flatten().collect();
    match (values.iter().copied().reduce(f64::min), values.iter().copied().reduce(f64::max)) {
        (Some(lo), Some(hi)) => format!("{lo:.3}-{hi:.3}"),
        _ => "none".to_owned(),
    }
}

fn f3(value: Option<f64>) -> String {
    value.map_or("none".to_owned(), |v| format!("{v:.3}"))
}

impl Calibration {
    /// Whether every fitted check holds at the file's seed (held-out checks may fail: the
    /// report says which hold).
    pub fn passed(&self) -> bool {
        self.checks.iter().filter(|c| c.fitted).all(Check::holds_at_first_seed)
    }

    /// The report, Markdown, fixed precision.
    pub fn render(&self, scenario: &str, episodes: u64) -> String {
        let mut s = String::new();
        let seeds: Vec<String> = self.seeds.iter().map(|m| m.seed.to_string()).collect();
        let _ = writeln!(s, "# Calibration of the perception models against the paper\n");
        let _ = writeln!(
            s,
            "`egolab calibrate {scenario}`: {episodes} episodes per configuration at each of {} seeds ({}); the first is the file's, whose numbers the tables show, with the range over all seeds beside them. Ground truth is the aggregated lidar points. Fitted: Table 2's box and StarPoly cells and the orderings StarPoly < box, and each detector preset's missing IoU-AP over pvrcnn-like's in the published proportion (`egolab calibrate --fit-scales`, `reports/preset-scales.md`); the exit code is theirs, at the file's seed. Held out: Table 2's CVC cells and orderings, the StarPoly estimators (the learned network and the fit, which nothing was fitted to) against the box, Table 3's SDE-APD and the detectors' order by it, and the lat/lon composition; they may fail, and the checks below say where they hold. The shared error model's parameters come from the search of issue 5, which scored every Table 2 cell, the CVC ones included, refitted with its a priori components on by `--search` on the fitted cells alone (`reports/calibration-search.md`, `docs/perception-models.md`): for them only Table 3's SDE-APD and the composition are truly unseen. Absolute IoU-AP cannot be matched on this scene (its objects are within 40 m, Waymo's reach 75 m and beyond).\n",
            self.seeds.len(),
            seeds.join(", ")
        );
        self.table2_section(&mut s);
        self.estimators_section(&mut s);
        self.table3_section(&mut s);
        self.composition_section(&mut s);
        self.checks_section(&mut s);
        s
    }

    /// Table 2 with each cell's range over the seeds.
    fn table2_section(&self, s: &mut String) {
        let first = &self.seeds[0];
        let _ = writeln!(s, "## Table 2: mSDE (m) by ground-truth distance\n");
        let _ = writeln!(
            s,
            "Each cell: ours at the file's seed / paper (pairs), then the range over seeds.\n"
        );
        let _ = writeln!(
            s,
            "| representation | fitted | [0, 5) m | [5, 10) m | [10, 20) m | [20, 40) m | CVC fallbacks |"
        );
        let _ = writeln!(s, "|---|---|---:|---:|---:|---:|---:|");
        for (k, row) in TABLE2.iter().enumerate() {
            let cells: Vec<String> = (0..4)
                .map(|bucket| {
                    let (ours, n) = first.table2[k][bucket];
                    let spread = range(self.seeds.iter().map(|m| m.table2[k][bucket].0));
                    match ours {
                        Some(v) => format!("{v:.3} / {:.3} ({n}); {spread}", row.msde[bucket]),
                        None => format!("none / {:.3}", row.msde[bucket]),
                    }
                })
                .collect();
            let (cvc, fallbacks) = first.cvc[k];
            let fallbacks = if cvc == 0 { String::new() } else { format!("{fallbacks} of {cvc}") };
            let fitted = if row.shape == ShapeKind::Cvc { "no" } else { "yes" };
            let _ = writeln!(
                s,
                "| {} {} | {fitted} | {} | {fallbacks} |",
                row.preset,
                shape_name(row.shape),
                cells.join(" | ")
            );
        }
    }

    /// The StarPoly estimators beside the paper's StarPoly column, the oracle and the box.
    fn estimators_section(&self, s: &mut String) {
        let first = &self.seeds[0];
        let _ =
            writeln!(s, "\n## StarPoly estimated: the learned network and the fit (held out)\n");
        let _ = writeln!(
            s,
            "mSDE (m) at the file's seed (range over seeds), then the paper's StarPoly column for the same boxes, this scene's StarPoly oracle (the true outline with noise, fitted to that column) and box. `starpoly-learned` is the network shipped in `crates/starnet/model/` (trained on other scenes' `mvf-like` boxes, `reports/starpoly-training/`); `starpoly-fit` minimises the same losses on the frame's returns alone.\n"
        );
        let _ = writeln!(s, "| representation | [0, 5) m | [5, 10) m | [10, 20) m | [20, 40) m |");
        let _ = writeln!(s, "|---|---:|---:|---:|---:|");
        let row_of = |preset: &str, shape: ShapeKind| {
            TABLE2.iter().position(|r| r.preset == preset && r.shape == shape)
        };
        for (k, (preset, shape)) in ESTIMATORS.iter().enumerate() {
            let paper = row_of(preset, ShapeKind::StarpolyOracle).expect("a Table 2 row");
            let bbox = row_of(preset, ShapeKind::Box).expect("a Table 2 row");
            let cells: Vec<String> = (0..4)
                .map(|bucket| {
                    let spread = range(self.seeds.iter().map(|m| m.estimators[k][bucket].0));
                    format!(
                        "{} ({spread}); paper {:.3}, oracle {}, box {}",
                        f3(first.estimators[k][bucket].0),
                        TABLE2[paper].msde[bucket],
                        f3(first.table2[paper][bucket].0),
                        f3(first.table2[bbox][bucket].0),
                    )
                })
                .collect();
            let _ = writeln!(s, "| {preset} {} | {} |", shape_name(*shape), cells.join(" | "));
        }
    }

    /// Table 3 and the detectors' order by SDE-APD at each seed.
    fn table3_section(&self, s: &mut String) {
        let first = &self.seeds[0];
        let _ = writeln!(
            s,
            "\n## Table 3: each detector preset's boxes (IoU-AP fitted in proportion, SDE-APD held out)\n"
        );
        let _ = writeln!(s, "Ours at the file's seed (range over seeds) / the paper's.\n");
        let _ = writeln!(s, "| detector | preset | IoU-AP | SDE-APD |");
        let _ = writeln!(s, "|---|---|---:|---:|");
        for (k, row) in TABLE3.iter().enumerate() {
            let (iou_ap, sde_apd) = first.table3[k];
            let _ = writeln!(
                s,
                "| {} | {} | {} ({}) / {:.3} | {} ({}) / {:.3} |",
                row.detector,
                row.preset,
                f3(iou_ap),
                range(self.seeds.iter().map(|m| m.table3[k].0)),
                row.iou_ap,
                f3(sde_apd),
                range(self.seeds.iter().map(|m| m.table3[k].1)),
                row.sde_apd
            );
        }
        let orders: Vec<String> = self
            .seeds
            .iter()
            .map(|m| {
                format!("seed {}: {}", m.seed, order_by_sde_apd(m).unwrap_or("undefined".into()))
            })
            .collect();
        let _ = writeln!(
            s,
            "\nBy SDE-APD, the paper: {}. Ours: {}.\n",
            paper_order(),
            orders.join("; ")
        );
    }

    /// The lat/lon composition of the shared model's box SDE.
    fn composition_section(&self, s: &mut String) {
        let first = &self.seeds[0];
        let _ = writeln!(s, "## Composition of `pvrcnn-like` box SDE at t = 0 (held out)\n");
        let _ = writeln!(s, "| statistic | ours | range over seeds | paper |");
        let _ = writeln!(s, "|---|---:|---:|---:|");
        for (what, get, paper) in composition_rows() {
            let _ = writeln!(
                s,
                "| {what} | {} | {} | {paper:.3} |",
                f3(get(&first.composition)),
                range(self.seeds.iter().map(|m| get(&m.composition)))
            );
        }
    }

    /// The checks, fitted first, each with the seeds it holds at.
    fn checks_section(&self, s: &mut String) {
        let _ = writeln!(s, "\n## Checks\n");
        let _ = writeln!(
            s,
            "[x]: holds at the file's seed; then how many of the {} seeds it holds at.\n",
            self.seeds.len()
        );
        for fitted in [true, false] {
            let _ = writeln!(s, "### {}\n", if fitted { "Fitted" } else { "Held out" });
            for check in self.checks.iter().filter(|c| c.fitted == fitted) {
                let at = check.holds.iter().filter(|&&h| h).count();
                let _ = writeln!(
                    s,
                    "- [{}] {} ({at} of {})",
                    if check.holds_at_first_seed() { "x" } else { " " },
                    check.what,
                    check.holds.len()
                );
            }
            let group: Vec<&Check> = self.checks.iter().filter(|c| c.fitted == fitted).collect();
            let _ = writeln!(
                s,
                "\n{} of {} {} checks hold at the file's seed.\n",
                group.iter().filter(|c| c.holds_at_first_seed()).count(),
                group.len(),
                if fitted { "fitted" } else { "held-out" }
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A seed whose every statistic is the paper's, but for what `change` alters.
    fn measured(change: impl FnOnce(&mut Measured)) -> Measured {
        let mut m = Measured {
            seed: 1,
            table2: TABLE2.iter().map(|row| row.msde.map(|v| (Some(v), 100))).collect(),
            // The estimators at the paper's StarPoly numbers for their boxes.
            estimators: ESTIMATORS
                .iter()
                .map(|(preset, _)| {
                    let row = TABLE2
                        .iter()
                        .find(|r| r.preset == *preset && r.shape == ShapeKind::StarpolyOracle)
                        .unwrap();
                    row.msde.map(|v| (Some(v), 100))
                })
                .collect(),
            cvc: vec![(0, 0); TABLE2.len()],
            table3: TABLE3.iter().map(|row| (Some(row.iou_ap), Some(row.sde_apd))).collect(),
            composition: SdeSummary {
                n: 100,
                sde_mean: Some(0.2),
                sde_median: Some(0.15),
                lat_mean: Some(COMPOSITION[0]),
                lat_median: Some(COMPOSITION[1]),
                lon_mean: Some(COMPOSITION[2]),
                lon_median: Some(COMPOSITION[3]),
                lat_max: 52,
                lon_max: 48,
                ties: 0,
            },
        };
        change(&mut m);
        m
    }

    fn failing(m: &Measured) -> Vec<String> {
        checks(m).into_iter().filter(|c| !c.2).map(|c| c.0).collect()
    }

    #[test]
    fn the_papers_own_numbers_pass_every_check_and_each_departure_fails_its_own() {
        // The paper's Table 2 has CVC above box only from 10 m (0.155 > 0.140), which is
        // what the orderings ask: its own numbers pass all 53 checks (24 cells, 8
        // orderings, 8 learned-below-box, 3 IoU-AP ratios, 4 SDE-APDs, 1 order, 5
        // composition values).
        let paper = measured(|_| {});
        assert_eq!(checks(&paper).len(), 53);
        assert_eq!(failing(&paper), Vec::<String>::new());
        // The learned shape on annotated boxes at 0.133 m in [20, 40) m, above the box's
        // 0.132, fails that ordering alone.
        let learned = measured(|m| m.estimators[1][3].0 = Some(0.133));
        assert_eq!(failing(&learned), ["gt-box StarPoly learned < gt-box box in [20, 40) m"]);
        // 26% above a cell fails that cell alone (and not its ordering: 0.107 x 1.26 = 0.135
        // stays above the StarPoly's 0.063 and the CVC's 0.090).
        let high = measured(|m| m.table2[0][0].0 = Some(0.107 * 1.26));
        assert_eq!(failing(&high), ["Table 2, pvrcnn-like box [0, 5) m: within 25% of 0.107"]);
        // PV-RCNN's SDE-APD up by 0.06 fails its check and, above PointPillars' 0.817 and
        // MVF++'s 0.834, the order.
        let pv = TABLE3.iter().position(|r| r.preset == "pvrcnn-like").unwrap();
        let better = measured(|m| m.table3[pv].1 = Some(0.808 + 0.06));
        assert_eq!(
            failing(&better),
            [
                "Table 3, pvrcnn-like (PV-RCNN) SDE-APD: within 0.05 of 0.808",
                "Table 3, detectors in the paper's order by SDE-APD (5F-MVF++ > MVF++ > PointPillars > PV-RCNN)"
            ]
        );
        assert_eq!(order_by_sde_apd(&better).unwrap(), "5F-MVF++ > PV-RCNN > MVF++ > PointPillars");
        // 70% lateral is 0.18 from 0.52: outside 0.1.
        let lateral = measured(|m| (m.composition.lat_max, m.composition.lon_max) = (70, 30));
        assert_eq!(failing(&lateral).len(), 1);
    }

    #[test]
    fn only_fitted_checks_decide_the_verdict() {
        let checks = |fitted_holds: bool, held_out_holds: bool| Calibration {
            seeds: vec![],
            checks: vec![
                Check { what: "a".into(), fitted: true, holds: vec![fitted_holds, false] },
                Check { what: "b".into(), fitted: false, holds: vec![held_out_holds] },
            ],
        };
        assert!(checks(true, false).passed());
        assert!(!checks(false, true).passed());
    }
}
