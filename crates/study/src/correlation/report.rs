//! The study's files: `report.md` with its figures (PNG and SVG), `results.json` (provenance,
//! every table, the findings and each configuration's aggregate `egolab.metrics/1`), a CSV
//! per table and, when asked for, `records.csv`. Wall-clock figures are not here: they would
//! make `results.json` differ between identical runs (the CLI writes `run-info.json`).

use super::breakdown::{NEAR_M, distance_name};
use super::findings::findings;
use super::plots::figures;
use super::stats::CollisionSums;
use super::stats::RESAMPLES;
use super::tables::{Cell, ClosedLoopTables, Table, Tables, bootstrap_seed};
use super::{SHAPES, Study, TimeKey, shape_name};
use serde::Serialize;
use serde_json::value::RawValue;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// One file of the report folder.
pub struct ReportFile {
    /// Its name in the folder.
    pub name: String,
    /// Its bytes.
    pub bytes: Vec<u8>,
}

#[derive(Serialize)]
struct ScenarioOut<'a> {
    path: &'a str,
    name: &'a str,
    sha256: Option<&'a str>,
    seed: u64,
    episodes: u64,
}

#[derive(Serialize)]
struct PresetOut<'a> {
    name: &'a str,
    from: &'a str,
}

#[derive(Serialize)]
struct Bootstrap {
    resamples: usize,
    seed: u64,
    interval: &'static str,
}

#[derive(Serialize)]
struct ProvenanceOut<'a> {
    egolab_version: &'static str,
    scenarios: Vec<ScenarioOut<'a>>,
    episodes: u64,
    configurations: Vec<String>,
    presets: Vec<PresetOut<'a>>,
    primary: String,
    bootstrap: Bootstrap,
}

#[derive(Serialize)]
struct Results<'a> {
    format: &'static str,
    provenance: ProvenanceOut<'a>,
    findings: &'a [String],
    tables: BTreeMap<&'static str, &'a Table>,
    metrics: BTreeMap<String, Box<RawValue>>,
}

/// The format name of `results.json`.
pub const RESULTS_FORMAT: &str = "egolab.study/1";

/// Why the report of a study could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    /// plotters could not draw a figure (its error, whose type depends on the backend, as
    /// text).
    #[error("drawing {figure}: {message}")]
    Draw {
        /// The figure's file stem.
        figure: &'static str,
        /// plotters' message.
        message: String,
    },
    /// A figure could not be encoded as PNG.
    #[error("encoding {figure} as PNG")]
    Png {
        /// The figure's file stem.
        figure: &'static str,
        /// The encoder's error.
        #[source]
        source: image::ImageError,
    },
    /// A configuration's `egolab.metrics/1` block of `results.json` could not be written.
    #[error("writing the metrics of {configuration} into results.json")]
    Metrics {
        /// The configuration's name.
        configuration: String,
        /// The writer's error.
        #[source]
        source: std::io::Error,
    },
    /// `results.json` could not be written.
    #[error("writing results.json")]
    Json(#[source] serde_json::Error),
}

/// Every file of the report of `study`, in a fixed order; the same study gives the same bytes.
pub fn render(study: &Study, tables: &Tables) -> Result<Vec<ReportFile>, ReportError> {
    let findings = findings(study, tables);
    let figures = figures(study, tables)?;
    let mut files = Vec::new();
    let mut metrics = BTreeMap::new();
    for (c, (result, report)) in
        study.configurations.iter().zip(study.results.iter().zip(&tables.reports))
    {
        let mut bytes = Vec::new();
        egolab_frames::write_metrics_json(&mut bytes, result.evaluation.config(), report, &[])
            .map_err(|source| ReportError::Metrics { configuration: c.name(), source })?;
        // serde_json writes UTF-8, and what it writes parses.
        let text = String::from_utf8_lossy(&bytes);
        metrics.insert(
            c.name(),
            RawValue::from_string(text.trim_end().to_owned()).map_err(ReportError::Json)?,
        );
    }
    let results = Results {
        format: RESULTS_FORMAT,
        provenance: ProvenanceOut {
            egolab_version: env!("CARGO_PKG_VERSION"),
            scenarios: study
                .scenarios
                .iter()
                .map(|s| ScenarioOut {
                    path: &s.path,
                    name: &s.name,
                    sha256: s.sha256.as_deref(),
                    seed: s.seed,
                    episodes: s.episodes,
                })
                .collect(),
            episodes: study.episodes,
            configurations: study.configurations.iter().map(|c| c.name()).collect(),
            presets: study
                .presets
                .iter()
                .map(|p| PresetOut { name: &p.name, from: &p.origin })
                .collect(),
            primary: study.configurations[0].name(),
            bootstrap: Bootstrap {
                resamples: RESAMPLES,
                seed: bootstrap_seed(study),
                interval: "95% percentile, episodes resampled with replacement",
            },
        },
        findings: &findings,
        tables: tables.tables.all().into_iter().map(|t| (t.name, t)).collect(),
        metrics,
    };
    let mut json = serde_json::to_vec_pretty(&results).map_err(ReportError::Json)?;
    json.push(b'\n');
    files.push(ReportFile {
        name: "report.md".into(),
        bytes: markdown(study, tables, &findings, &figures).into_bytes(),
    });
    files.push(ReportFile { name: "results.json".into(), bytes: json });
    for table in tables.tables.all() {
        files.push(ReportFile {
            name: format!("{}.csv", table.name),
            bytes: table.csv().into_bytes(),
        });
    }
    for figure in figures {
        files.push(ReportFile { name: format!("{}.png", figure.name), bytes: figure.png });
        files.push(ReportFile {
            name: format!("{}.svg", figure.name),
            bytes: figure.svg.into_bytes(),
        });
    }
    if study.results.iter().any(|r| !r.records.is_empty()) {
        files.push(ReportFile {
            name: "records.csv".into(),
            bytes: records_csv(study).into_bytes(),
        });
    }
    Ok(files)
}

fn records_csv(study: &Study) -> String {
    let mut out = String::from(
        "configuration,frame,gt,detection,iou,t,sde,sde_lat,sde_lon,gt_collision,pred_collision\n",
    );
    for result in &study.results {
        for r in &result.records {
            let _ = writeln!(
                out,
                "{},{},{},{},{},{:?},{:?},{:?},{:?},{},{}",
                study.configurations[r.configuration].name(),
                r.frame,
                r.gt,
                r.detection,
                r.iou.map_or(String::new(), |v| format!("{v:?}")),
                r.t_s,
                r.sde.value(),
                r.sde.lat,
                r.sde.lon,
                r.gt_collision,
                r.pred_collision
            );
        }
    }
    out
}

/// A table as Markdown, numbers to three decimals, undefined values as "n/a".
fn md_table(table: &Table, keep: impl Fn(&[Cell]) -> bool) -> String {
    let mut s = format!(
        "| {} |\n|{}|\n",
        table.columns.join(" | "),
        table.columns.iter().map(|_| "---").collect::<Vec<_>>().join("|")
    );
    for row in table.rows.iter().filter(|r| keep(r)) {
        let cells: Vec<String> = row
            .iter()
            .map(|c| match c {
                Cell::Text(t) => t.clone(),
                Cell::Number(Some(v)) => format!("{v:.3}"),
                Cell::Number(None) => "n/a".into(),
                Cell::Count(n) => n.to_string(),
            })
            .collect();
        let _ = writeln!(s, "| {} |", cells.join(" | "));
    }
    s
}

fn markdown(
    study: &Study,
    tables: &Tables,
    findings: &[String],
    figures: &[super::plots::Figure],
) -> String {
    let mut s = String::new();
    let primary = study.configurations[0].name();
    let _ = writeln!(s, "# The collision correlation study\n");
    let files = &tables.tables.scenario_files;
    let _ = writeln!(
        s,
        "{} episodes of {} scenario{} from {} file{} (below), each perceived by {} configurations (detector preset and shape) from the same simulated world and lidar scans. The primary configuration, whose collision cases Table 1 and Fig. 3 show, is **{primary}**. egolab {}; every number below is in `results.json` and in the CSV file named with each table. Bootstrap intervals: {RESAMPLES} resamples of the episodes, 95% percentile.\n",
        study.episodes,
        study.scenarios.len(),
        if study.scenarios.len() == 1 { "" } else { "s" },
        files.rows.len(),
        if files.rows.len() == 1 { "" } else { "s" },
        study.configurations.len(),
        env!("CARGO_PKG_VERSION"),
    );
    let _ = writeln!(
        s,
        "Scenario files (`scenario_files.csv`; their seeds and SHA-256 in `results.json`): the primary configuration's known pairs at t = 0 and collision cases over all t, the last time any pair is scored (a recording's horizon) and the last with a collision case.\n"
    );
    s.push_str(&md_table(files, |_| true));
    let _ = writeln!(s);
    let _ = writeln!(s, "## What this shows\n");
    for f in findings {
        let _ = writeln!(s, "- {f}");
    }
    let figure = |s: &mut String, name: &str| {
        if let Some(f) = figures.iter().find(|f| f.name == name) {
            let _ = writeln!(
                s,
                "![{}]({}.png)\n\n*{}* ([SVG]({}.svg))\n",
                f.caption, f.name, f.caption, f.name
            );
        }
    };
    let _ = writeln!(s, "\n## Table 1: IoU and SDE of TP and FP/FN collision cases\n");
    let _ = writeln!(
        s,
        "{primary}, cases pooled over t = 0 to the horizon, the paper's values (Waymo Open Dataset, PV-RCNN) beside ours; IoU against the true outline (our default) or the annotated box (the paper's IoU); the collision truth the true outline (our default) or the annotated box (the protocol the paper's supplement gives for its Table 1; its Table 6 repeats it with contours). `table1.csv`.\n"
    );
    s.push_str(&md_table(&tables.tables.table1, |_| true));
    let _ = writeln!(s, "\n## Fig. 3: CDA, mIoU and mSDE@t against time\n");
    figure(&mut s, "fig3");
    let _ = writeln!(s, "Correlation with CDA across t (`fig3_correlations.csv`):\n");
    s.push_str(&md_table(&tables.tables.fig3_correlations, |_| true));
    let _ = writeln!(s, "\nThe curves (`fig3_curves.csv`):\n");
    s.push_str(&md_table(&tables.tables.fig3_curves, |_| true));
    rests_on_section(&mut s, study, tables);
    let _ = writeln!(s, "\n## Table 2: mSDE by distance\n");
    let _ = writeln!(
        s,
        "Mean SDE at t = 0 (m) of known pairs by the ground truth's distance from the ego; the paper's where it reports one (`table2.csv`).\n"
    );
    s.push_str(&md_table(&tables.tables.table2, |_| true));
    let _ = writeln!(s, "\n## Fig. 4: mSDE of the objects within [0, {NEAR_M}) m over t\n");
    figure(&mut s, "fig4_near_msde_by_t");
    fig4_section(&mut s, study, tables);
    let _ = writeln!(s, "\n## Tables 3-4: SDE-APD, IoU-APD and IoU-AP\n");
    let _ = writeln!(
        s,
        "At t = 0, every configuration (`ap.csv`; by distance in `ap_by_distance.csv`, by time in `ap_by_t.csv`).\n"
    );
    s.push_str(&md_table(&tables.tables.ap, |_| true));
    let _ = writeln!(s, "\n## Fig. 6: SDE-AP and IoU-AP by distance\n");
    figure(&mut s, "fig6_ap_by_distance");
    let _ = writeln!(s, "## Fig. 7-8: SDE-APD@t by representation\n");
    figure(&mut s, "fig7_sde_apd_by_t");
    let _ = writeln!(s, "## Supplement: SDE-APD against delta and beta\n");
    figure(&mut s, "fig_sweeps");
    s.push_str(&md_table(&tables.tables.sweep_delta, |_| true));
    s.push('\n');
    s.push_str(&md_table(&tables.tables.sweep_beta, |_| true));
    let _ = writeln!(s, "\n## Supplement: lateral and longitudinal composition of SDE\n");
    let _ = writeln!(
        s,
        "|SDE_lat| and |SDE_lon| at t = 0 over known pairs; `lat_max_share`: the share of pairs where |SDE_lat| is the larger (ties apart). `composition.csv`.\n"
    );
    s.push_str(&md_table(&tables.tables.composition, |_| true));
    let _ =
        writeln!(s, "\n## Realism: does the primary configuration err as a real detector does?\n");
    let _ = writeln!(
        s,
        "{primary}: collision cases and misses among them, the box IoU of collision cases under each collision truth, the share of known pairs at t = 0 whose signed SDE is negative (the detection falls short of the truth towards the ego), and the lat/lon composition, beside the paper's values where it reports them. `realism.csv`.\n"
    );
    s.push_str(&md_table(&tables.tables.realism, |_| true));
    let _ = writeln!(s, "\n## Supplement: signed SDE\n");
    figure(&mut s, "fig_sde_histogram");
    let _ = writeln!(s, "Every configuration's counts are in `sde_histogram.csv`.\n");
    let _ = writeln!(s, "## CVC fallbacks\n");
    let _ = writeln!(
        s,
        "CVC detections with fewer than 3 non-collinear points inside the box, reported as the box (`cvc_fallbacks.csv`).\n"
    );
    s.push_str(&md_table(&tables.tables.cvc_fallbacks, |_| true));
    if let Some(closed) = &tables.tables.closed_loop {
        closed_loop_section(&mut s, closed);
    }
    s
}

/// What Fig. 3's curves rest on: the primary configuration's collision cases by encounter type
/// and by distance at t = 0, at t = 0 and at the last time, and the objects that make most of
/// them.
fn rests_on_section(s: &mut String, study: &Study, tables: &Tables) {
    let Some(breakdown) = &study.results[0].breakdown else { return };
    let _ = writeln!(s, "\n### What the curves rest on\n");
    let longer =
        |row: &Vec<Cell>, h: f64| matches!(row.get(5), Some(Cell::Number(Some(t))) if *t > h);
    if let Some(h) =
        tables.horizon.filter(|h| tables.tables.scenario_files.rows.iter().any(|r| longer(r, *h)))
    {
        let _ = writeln!(
            s,
            "Every curve, correlation and breakdown stops at t = {h} s, the shortest horizon among the scenario files (the `last_t_scored` column above): beyond it the pooled curves would rest on fewer files at each step.\n"
        );
    }
    let _ = writeln!(
        s,
        "The primary configuration's collision cases by what the object is to the ego (read off each frame's poses: `docs/study.md`, \"Encounter types\"; every time in `encounters.csv`) and by its distance at t = 0 (`distances.csv`), at t = 0 and at the last time.\n"
    );
    let last = tables.curve.last().map(|p| TimeKey::of(p.t_s));
    s.push_str(&group_summary(&breakdown.by_encounter, "encounter", |e| e.name().to_owned(), last));
    let _ = writeln!(s);
    s.push_str(&group_summary(&breakdown.by_distance, "distance at t = 0", distance_name, last));
    let contributors = &tables.tables.contributors;
    if let Some((key, share)) = breakdown.largest_contributor() {
        let _ = writeln!(
            s,
            "\nThe road users that make the most collision cases (a scenario's object over every episode it appears in; all t; `contributors.csv` lists {}): the largest, `{}` of {}, makes {:.1}% of them.\n",
            contributors.rows.len(),
            key.1,
            key.0,
            100.0 * share
        );
        let top = Table {
            rows: contributors.rows.iter().take(5).cloned().collect(),
            ..contributors.clone()
        };
        s.push_str(&md_table(&top, |_| true));
    }
}

/// One breakdown summarised per group: its collision cases over every time up to `last` and
/// their share, and the cases, CDA and mSDE@t at t = 0 and at `last`.
fn group_summary<K: Copy + Ord>(
    sums: &BTreeMap<(K, TimeKey), CollisionSums>,
    group: &str,
    name: impl Fn(K) -> String,
    last: Option<TimeKey>,
) -> String {
    let within = |t: TimeKey| Some(t) <= last;
    let total: u64 = sums.iter().filter(|((_, t), _)| within(*t)).map(|(_, s)| s.cases()).sum();
    let mut groups: Vec<K> = sums.keys().map(|(k, _)| *k).collect();
    groups.dedup();
    let t_last = last.map_or(0.0, TimeKey::seconds);
    let mut out = format!(
        "| {group} | cases, all t | share | cases, t = 0 | CDA, t = 0 | mSDE, t = 0 | cases, t = {t_last} s | CDA, t = {t_last} s | mSDE@t, t = {t_last} s |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|\n"
    );
    let f3 = |v: Option<f64>| v.map_or("n/a".to_owned(), |v| format!("{v:.3}"));
    for k in groups {
        let cases: u64 =
            sums.iter().filter(|((g, t), _)| *g == k && within(*t)).map(|(_, s)| s.cases()).sum();
        let at =
            |t: Option<TimeKey>| t.and_then(|t| sums.get(&(k, t))).copied().unwrap_or_default();
        let (first, end) = (at(Some(TimeKey::of(0.0))), at(last));
        let _ = writeln!(
            out,
            "| {} | {cases} | {} | {} | {} | {} | {} | {} | {} |",
            name(k),
            f3((total > 0).then(|| cases as f64 / total as f64)),
            first.cases(),
            f3(first.cda()),
            f3(first.msde()),
            end.cases(),
            f3(end.cda()),
            f3(end.msde()),
        );
    }
    out
}

/// Fig. 4's numbers for the primary preset: mSDE@t of box, CVC and StarPoly at each time, with
/// the pair-times behind each.
fn fig4_section(s: &mut String, study: &Study, tables: &Tables) {
    let preset = &study.configurations[0].preset;
    let shapes: Vec<(usize, &'static str)> = SHAPES
        .into_iter()
        .filter_map(|shape| {
            study
                .configurations
                .iter()
                .position(|c| &c.preset == preset && c.shape == shape)
                .map(|i| (i, shape_name(shape)))
        })
        .collect();
    let _ = writeln!(
        s,
        "{preset}: mean SDE@t (m) of the known pairs whose object is within {NEAR_M} m of the ego at t = 0 (Table 2's first two buckets), with the pair-times behind each; every configuration in `fig4.csv`.\n"
    );
    let header: Vec<String> = shapes.iter().map(|(_, n)| format!("{n} mSDE@t (pairs)")).collect();
    let _ = writeln!(s, "| t (s) | {} |", header.join(" | "));
    let _ = writeln!(s, "|---:|{}|", vec!["---:"; shapes.len()].join("|"));
    let Some(&(first, _)) = shapes.first() else { return };
    for t in
        study.results[first].near.keys().filter(|t| tables.horizon.is_none_or(|h| t.seconds() <= h))
    {
        let cells: Vec<String> = shapes
            .iter()
            .map(|&(i, _)| match study.results[i].near.get(t) {
                Some(&(sum, n)) if n > 0 => format!("{:.3} ({n})", sum / n as f64),
                _ => "n/a".to_owned(),
            })
            .collect();
        let _ = writeln!(s, "| {} | {} |", t.seconds(), cells.join(" | "));
    }
}

/// The closed-loop section: outcomes by configuration, the rank agreements, SDE-APD against
/// IoU-AP.
fn closed_loop_section(s: &mut String, tables: &ClosedLoopTables) {
    let _ = writeln!(s, "\n## Closed loop\n");
    let _ = writeln!(
        s,
        "Every episode driven again in closed loop by each configuration, and by perfect perception \
         (true outlines) as the reference: the ego's planner sees only the perceived shapes, \
         through the ego's tracker and its predictions (docs/scenario-format.md, \"Closed loop\"); \
         `perfect perception, no tracker` drives on the true outlines as they are, each one's \
         speed from the frame before, so the two reference rows differ by what the tracker does. \
         Rates are shares of episodes with at least one \
         ego collision, phantom braking (hard braking with no true outline in the ego's path) or \
         hard braking; `min_ttc_median` and `min_ttc_p10` are the median and 10th percentile of each \
         episode's least time to collision, s; `progress_mean` the mean metres driven. The \
         tracker's own quality against the true centres of the road users within the planner's \
         lookahead (CLEAR MOT, matched within 2 m): `mota`, `motp` (m), the share of confirmed \
         tracks on no road user and identity switches per 1,000 matches; the share of episodes \
         with a goal (a CommonRoad planning problem's) that reached it. `at_fault_collision_rate` \
         counts the collisions nuPlan counts against the ego (not a standing ego's, not a \
         rear-end, not a side swipe within its lane); `score_mean` is the mean of nuPlan's \
         closed-loop score of each drive (docs/scenario-format.md, \"Closed loop\"). Next to \
         them, the configuration's open-loop metrics (`closed_loop.csv`).\n"
    );
    s.push_str(&md_table(&tables.by_configuration, |_| true));
    let _ = writeln!(
        s,
        "\nHow each open-loop metric ranks the configurations by each outcome: Kendall's tau and \
         Spearman's rho across the detector configurations, signed so that positive means the \
         better metric goes with the better outcome, with 95% bootstrap intervals over episodes \
         (`closed_loop_ranks.csv`).\n"
    );
    s.push_str(&md_table(&tables.ranks, |_| true));
    let _ = writeln!(
        s,
        "\nSDE-APD's agreement minus IoU-AP's, with its 95% bootstrap interval: a claim only where \
         the interval excludes 0 (`closed_loop_sde_vs_iou.csv`).\n"
    );
    let versus = &tables.sde_vs_iou;
    s.push_str(&md_table(versus, |_| true));
    let claims: Vec<String> = versus
        .rows
        .iter()
        .filter_map(|row| match (&row[0], &row[1], &row[5]) {
            (Cell::Text(outcome), Cell::Text(correlation), Cell::Text(verdict))
                if !verdict.starts_with("no claim") =>
            {
                Some(format!("{verdict} by {outcome} ({correlation})"))
            }
            _ => None,
        })
        .collect();
    let _ = writeln!(
        s,
        "\n{}",
        if claims.is_empty() {
            "On these episodes neither metric ranks the configurations by any outcome better than the \
             other beyond the bootstrap's uncertainty."
                .to_owned()
        } else {
            format!("Claims that hold beyond the bootstrap's uncertainty: {}.", claims.join("; "))
        }
    );
}
