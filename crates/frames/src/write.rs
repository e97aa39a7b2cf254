//! Writing `egolab.metrics/1` (shared/spec/metrics-output.md): keys exactly as specified, in
//! the order of its example, undefined values as `null`, floats in shortest round-trip form.

use egolab_metrics::{CollisionTruth, Config, Interp, IouRegion, PairResult, Report};
use egolab_official::nuscenes::{self, NuscenesReport};
use egolab_official::waymo::{CLASSES, LEVELS, WaymoConfig, WaymoReport};
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::Write;

/// The format tag of the output.
pub const METRICS_FORMAT: &str = "egolab.metrics/1";

/// A known pair with the ids the output names it by.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NamedPair {
    /// The frame's id.
    pub frame: String,
    /// The ground truth's id.
    pub gt: String,
    /// The pair's results.
    pub result: PairResult,
}

#[derive(Serialize)]
struct Output<'a> {
    format: &'static str,
    config: ConfigOut,
    pairs: Vec<PairOut<'a>>,
    ap: ApOut,
    collision: CollisionOut,
    #[serde(skip_serializing_if = "Option::is_none")]
    by_class: Option<BTreeMap<&'a str, ClassOut>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    waymo: Option<WaymoOut>,
    #[serde(skip_serializing_if = "Option::is_none")]
    waymo_let: Option<WaymoOut>,
    #[serde(skip_serializing_if = "Option::is_none")]
    nuscenes: Option<NuscenesOut<'a>>,
}

/// `nuscenes` (`--metrics nuscenes`): the devkit's `metrics_summary.json` keys
/// (docs/metrics.md), `null` for what was not computed.
#[derive(Serialize)]
struct NuscenesOut<'a> {
    config: NuscenesConfigOut<'a>,
    label_aps: BTreeMap<&'a str, BTreeMap<String, f64>>,
    mean_dist_aps: &'a BTreeMap<String, f64>,
    mean_ap: Option<f64>,
    label_tp_errors: BTreeMap<&'a str, BTreeMap<&'static str, Option<f64>>>,
    tp_errors: BTreeMap<&'static str, Option<f64>>,
    tp_scores: BTreeMap<&'static str, Option<f64>>,
    nd_score: Option<f64>,
}

#[derive(Serialize)]
struct NuscenesConfigOut<'a> {
    classes: Vec<&'a str>,
    dist_fcn: &'static str,
    dist_ths: [f64; 4],
    dist_th_tp: f64,
    min_recall: f64,
    min_precision: f64,
    mean_ap_weight: f64,
}

fn nuscenes_out(report: &NuscenesReport) -> NuscenesOut<'_> {
    let by_metric = |values: &[Option<f64>; 5]| -> BTreeMap<&'static str, Option<f64>> {
        nuscenes::TP_METRICS.iter().copied().zip(values.iter().copied()).collect()
    };
    NuscenesOut {
        config: NuscenesConfigOut {
            classes: report.classes.iter().map(String::as_str).collect(),
            dist_fcn: "center_distance",
            dist_ths: nuscenes::DIST_THS,
            dist_th_tp: nuscenes::DIST_TH_TP,
            min_recall: nuscenes::MIN_RECALL,
            min_precision: nuscenes::MIN_PRECISION,
            mean_ap_weight: nuscenes::MEAN_AP_WEIGHT,
        },
        label_aps: report
            .label_aps
            .iter()
            .map(|(c, aps)| {
                // The devkit's keys, Python's `str` of the thresholds: "0.5", "1.0", ...
                let keys = nuscenes::DIST_THS.map(|t| format!("{t:?}"));
                (c.as_str(), keys.into_iter().zip(*aps).collect())
            })
            .collect(),
        mean_dist_aps: &report.mean_dist_aps,
        mean_ap: report.mean_ap,
        label_tp_errors: report
            .label_tp_errors
            .iter()
            .map(|(c, errors)| (c.as_str(), by_metric(errors)))
            .collect(),
        tp_errors: by_metric(&report.tp_errors),
        tp_scores: by_metric(&report.tp_scores),
        nd_score: report.nd_score,
    }
}

/// `waymo` (`--metrics waymo`): docs/metrics.md.
#[derive(Serialize)]
struct WaymoOut {
    config: WaymoConfigOut,
    #[serde(skip_serializing_if = "Option::is_none")]
    longitudinal_error_tolerance: Option<LetOut>,
    by_class: BTreeMap<&'static str, BTreeMap<&'static str, WaymoLevelOut>>,
    by_range: BTreeMap<&'static str, BTreeMap<&'static str, BTreeMap<&'static str, WaymoLevelOut>>>,
}

#[derive(Serialize)]
struct WaymoConfigOut {
    iou_thresholds: BTreeMap<&'static str, f64>,
    score_cutoffs: usize,
    desired_recall_delta: f64,
    box_type: &'static str,
    matcher: &'static str,
}

#[derive(Serialize)]
struct LetOut {
    sensor: [f64; 3],
    fraction: f64,
    min_m: f64,
}

#[derive(Serialize)]
struct WaymoLevelOut {
    ap: f64,
    aph: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    apl: Option<f64>,
}

fn waymo_out(config: &WaymoConfig, report: &WaymoReport) -> WaymoOut {
    let with_let = config.let_config.is_some();
    let levels =
        |m: &[egolab_official::waymo::LevelMetrics; 2]| -> BTreeMap<&'static str, WaymoLevelOut> {
            LEVELS
                .iter()
                .zip(m)
                .map(|(l, m)| {
                    (*l, WaymoLevelOut { ap: m.ap, aph: m.aph, apl: with_let.then_some(m.apl) })
                })
                .collect()
        };
    let mut by_range: BTreeMap<&'static str, BTreeMap<&'static str, _>> = BTreeMap::new();
    for (class, range, m) in &report.by_range {
        by_range.entry(*class).or_default().insert(*range, levels(m));
    }
    WaymoOut {
        config: WaymoConfigOut {
            iou_thresholds: CLASSES.iter().copied().zip(config.iou_thresholds).collect(),
            score_cutoffs: config.score_cutoffs.len(),
            desired_recall_delta: f64::from(config.desired_recall_delta),
            box_type: "TYPE_2D",
            matcher: "TYPE_HUNGARIAN",
        },
        longitudinal_error_tolerance: config.let_config.map(|l| LetOut {
            sensor: l.sensor,
            fraction: l.fraction,
            min_m: l.min_m,
        }),
        by_class: report.by_class.iter().map(|(c, m)| (*c, levels(m))).collect(),
        by_range,
    }
}

#[derive(Serialize)]
struct ConfigOut {
    delta: f64,
    beta: f64,
    gate: f64,
    dmin: f64,
    iou_thr: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    iou_thr_by_class: Option<BTreeMap<String, f64>>,
    ego_scale: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    iou_region: Option<&'static str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    collision_truth: Option<&'static str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    interp: Option<&'static str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    buckets: Option<Vec<[f64; 2]>>,
}

#[derive(Serialize)]
struct PairOut<'a> {
    frame: &'a str,
    gt: &'a str,
    detection: usize,
    iou: Option<f64>,
    by_t: Vec<PairTimeOut>,
}

#[derive(Serialize)]
struct PairTimeOut {
    t: f64,
    sde: f64,
    sde_lat: f64,
    sde_lon: f64,
    gt_collision: bool,
    pred_collision: bool,
}

#[derive(Serialize)]
struct ApOut {
    sde_ap: Option<f64>,
    sde_apd: Option<f64>,
    iou_ap: Option<f64>,
    iou_apd: Option<f64>,
    by_t: Vec<ApTimeOut>,
    buckets: Vec<BucketOut>,
}

#[derive(Serialize)]
struct ApTimeOut {
    t: f64,
    sde_ap: Option<f64>,
    sde_apd: Option<f64>,
}

#[derive(Serialize)]
struct BucketOut {
    min: f64,
    max: f64,
    sde_ap: Option<f64>,
    iou_ap: Option<f64>,
}

#[derive(Serialize)]
struct CollisionOut {
    by_t: Vec<CollisionTimeOut>,
    table1: Table1Out,
}

#[derive(Serialize)]
struct CollisionTimeOut {
    t: f64,
    tp: u64,
    fp: u64,
    #[serde(rename = "fn")]
    fn_: u64,
    cda: Option<f64>,
    miou: Option<f64>,
    msde: Option<f64>,
}

#[derive(Serialize)]
struct Table1Out {
    tp: StatsOut,
    fpfn: StatsOut,
}

#[derive(Serialize)]
struct StatsOut {
    iou_mean: Option<f64>,
    iou_median: Option<f64>,
    sde_mean: Option<f64>,
    sde_median: Option<f64>,
}

#[derive(Serialize)]
struct ClassOut {
    sde_ap: Option<f64>,
    sde_apd: Option<f64>,
    iou_ap: Option<f64>,
    iou_apd: Option<f64>,
}

fn config_out(config: &Config) -> ConfigOut {
    let defaults = Config::default();
    ConfigOut {
        delta: config.delta_m,
        beta: config.beta,
        gate: config.gate_m,
        dmin: config.d_min_m,
        iou_thr: config.iou_thr,
        iou_thr_by_class: (!config.iou_thr_by_class.is_empty())
            .then(|| config.iou_thr_by_class.clone()),
        ego_scale: config.ego_scale,
        iou_region: (config.iou_region != IouRegion::Boundary).then_some("box"),
        collision_truth: (config.collision_truth != CollisionTruth::Boundary).then_some("box"),
        interp: (config.interp != Interp::AllPoint).then_some("101"),
        buckets: (config.buckets != defaults.buckets)
            .then(|| config.buckets.iter().map(|b| [b.min_m, b.max_m]).collect()),
    }
}

fn stats_out(s: &egolab_metrics::CaseStats) -> StatsOut {
    StatsOut {
        iou_mean: s.iou_mean,
        iou_median: s.iou_median,
        sde_mean: s.sde_mean,
        sde_median: s.sde_median,
    }
}

/// Writes the `egolab.metrics/1` document of an evaluation to `out`, as pretty JSON with a
/// final newline, streaming (a large evaluation's document is never held whole in memory).
pub fn write_metrics_json(
    out: &mut dyn Write,
    config: &Config,
    report: &Report,
    pairs: &[NamedPair],
) -> std::io::Result<()> {
    write_metrics_json_with(out, config, report, pairs, None, None)
}

/// Waymo's results of one configuration, for the output.
pub type WaymoResults<'a> = (&'a WaymoConfig, &'a WaymoReport);

/// [`write_metrics_json`] with the other metric families asked for (`--metrics`): Waymo's
/// AP and APH under the top-level key `waymo`, its LET-AP, LET-APH and LET-APL under
/// `waymo_let`, nuScenes' mAP, TP errors and NDS under `nuscenes`.
pub fn write_metrics_json_with(
    out: &mut dyn Write,
    config: &Config,
    report: &Report,
    pairs: &[NamedPair],
    waymo: Option<(WaymoResults<'_>, WaymoResults<'_>)>,
    nuscenes: Option<&NuscenesReport>,
) -> std::io::Result<()> {
    let output = Output {
        format: METRICS_FORMAT,
        config: config_out(config),
        pairs: pairs
            .iter()
            .map(|p| PairOut {
                frame: &p.frame,
                gt: &p.gt,
                detection: p.result.det_idx,
                iou: p.result.iou,
                by_t: p
                    .result
                    .by_t
                    .iter()
                    .map(|a| PairTimeOut {
                        t: a.t_s,
                        sde: a.sde.value(),
                        sde_lat: a.sde.lat,
                        sde_lon: a.sde.lon,
                        gt_collision: a.gt_collision,
                        pred_collision: a.pred_collision,
                    })
                    .collect(),
            })
            .collect(),
        ap: ApOut {
            sde_ap: report.sde_ap,
            sde_apd: report.sde_apd,
            iou_ap: report.iou_ap,
            iou_apd: report.iou_apd,
            by_t: report
                .ap_by_t
                .iter()
                .map(|a| ApTimeOut { t: a.t_s, sde_ap: a.sde_ap, sde_apd: a.sde_apd })
                .collect(),
            buckets: report
                .buckets
                .iter()
                .map(|b| BucketOut {
                    min: b.min_m,
                    max: b.max_m,
                    sde_ap: b.sde_ap,
                    iou_ap: b.iou_ap,
                })
                .collect(),
        },
        collision: CollisionOut {
            by_t: report
                .collision_by_t
                .iter()
                .map(|c| CollisionTimeOut {
                    t: c.t_s,
                    tp: c.summary.tp,
                    fp: c.summary.fp,
                    fn_: c.summary.fn_,
                    cda: c.summary.cda,
                    miou: c.summary.miou,
                    msde: c.summary.msde,
                })
                .collect(),
            table1: Table1Out {
                tp: stats_out(&report.table1.tp),
                fpfn: stats_out(&report.table1.fpfn),
            },
        },
        by_class: report.by_class.as_ref().map(|classes| {
            classes
                .iter()
                .map(|(name, c)| {
                    (
                        name.as_str(),
                        ClassOut {
                            sde_ap: c.sde_ap,
                            sde_apd: c.sde_apd,
                            iou_ap: c.iou_ap,
                            iou_apd: c.iou_apd,
                        },
                    )
                })
                .collect()
        }),
        waymo: waymo.map(|((c, r), _)| waymo_out(c, r)),
        waymo_let: waymo.map(|(_, (c, r))| waymo_out(c, r)),
        nuscenes: nuscenes.map(nuscenes_out),
    };
    serde_json::to_writer_pretty(&mut *out, &output).map_err(std::io::Error::from)?;
    out.write_all(b"\n")
}
