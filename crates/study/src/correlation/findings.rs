//! "What this shows": the paper's qualitative findings checked against the study's numbers,
//! one sentence each, every number and every verdict computed, none written in advance.

use super::tables::{Tables, table1_protocols};
use super::{PRESETS, Study, shape_name};
use egolab_metrics::stats::spearman;
use egolab_scenario::BUCKETS;
use egolab_scenario::ShapeKind;

/// IoU of TP and FP/FN cases counts as "close" within this (mean IoU).
pub const IOU_CLOSE: f64 = 0.05;
/// FP/FN SDE counts as "clearly higher" at this ratio to TP SDE (the paper's is 1.42).
pub const SDE_HIGHER: f64 = 1.2;
/// mIoU counts as "flat" when its range over t stays within this.
pub const MIOU_FLAT: f64 = 0.05;

fn verdict(holds: bool) -> &'static str {
    if holds { "holds" } else { "does not hold" }
}

fn f3(v: Option<f64>) -> String {
    v.map_or("undefined".to_owned(), |v| format!("{v:.3}"))
}

/// The findings, one Markdown bullet each.
pub fn findings(study: &Study, tables: &Tables) -> Vec<String> {
    let mut out = Vec::new();
    table1(study, tables, &mut out);
    fig3(study, tables, &mut out);
    correlations(tables, &mut out);
    starpoly_ahead(study, tables, &mut out);
    table2_orderings(study, &mut out);
    rankings(study, tables, &mut out);
    out
}

/// Table 1: IoU cannot tell TP from FP/FN collision cases apart, SDE can; under each scored
/// protocol (what IoU is against, which shape is the collision truth).
fn table1(study: &Study, tables: &Tables, out: &mut Vec<String>) {
    let primary = study.configurations[0].name();
    let protocols = table1_protocols(
        &tables.reports[0],
        tables.box_report.as_ref(),
        tables.box_truth_report.as_ref(),
    );
    for protocol in protocols {
        let what = format!(
            "IoU against {}, collision truth {}",
            protocol.iou_against, protocol.collision_truth
        );
        let report = protocol.report;
        let t = &report.table1;
        let (Some(iou_tp), Some(iou_fpfn), Some(sde_tp), Some(sde_fpfn)) =
            (t.tp.iou_mean, t.fpfn.iou_mean, t.tp.sde_mean, t.fpfn.sde_mean)
        else {
            out.push(format!("Table 1 ({what}): too few TP or FP/FN collision cases to compare."));
            continue;
        };
        let close = (iou_tp - iou_fpfn).abs() < IOU_CLOSE;
        let higher = sde_fpfn > SDE_HIGHER * sde_tp;
        out.push(format!(
            "Table 1 ({primary}, {what}): mean IoU of TP collision cases {iou_tp:.3}, of FP/FN cases {iou_fpfn:.3} (close, within {IOU_CLOSE}: {}); mean SDE {sde_tp:.3} m vs {sde_fpfn:.3} m, FP/FN {:.2} times TP (clearly higher, above {SDE_HIGHER}: {}). The paper's finding, that IoU cannot tell the two kinds of case apart while SDE can, {}.",
            if close { "yes" } else { "no" },
            sde_fpfn / sde_tp,
            if higher { "yes" } else { "no" },
            verdict(close && higher),
        ));
    }
}

/// Fig. 3: CDA falls over t, mIoU stays flat, mSDE@t rises.
fn fig3(study: &Study, tables: &Tables, out: &mut Vec<String>) {
    let primary = study.configurations[0].name();
    let t: Vec<f64> = tables.curve.iter().map(|p| p.t_s).collect();
    let series = |f: &dyn Fn(&super::tables::CurvePoint) -> Option<f64>| -> Vec<(f64, f64)> {
        tables.curve.iter().filter_map(|p| f(p).map(|v| (p.t_s, v))).collect()
    };
    let cda = series(&|p| p.sums.cda());
    let miou = series(&|p| p.sums.miou());
    let msde = series(&|p| p.sums.msde());
    let trend = |s: &[(f64, f64)]| -> Option<f64> {
        let (x, y): (Vec<f64>, Vec<f64>) = s.iter().copied().unzip();
        spearman(&x, &y)
    };
    if cda.len() >= 3 && !t.is_empty() {
        let falls = trend(&cda).is_some_and(|r| r < 0.0) && cda.last().unwrap().1 < cda[0].1;
        let range = |s: &[(f64, f64)]| {
            let (lo, hi) = s.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (_, v)| {
                (lo.min(*v), hi.max(*v))
            });
            hi - lo
        };
        let flat = !miou.is_empty() && range(&miou) <= MIOU_FLAT;
        let rises = trend(&msde).is_some_and(|r| r > 0.0) && msde.last().unwrap().1 > msde[0].1;
        out.push(format!(
            "Fig. 3 ({primary}): CDA goes from {:.3} at t = {} s to {:.3} at t = {} s (falls: {}); mIoU spans {:.3} over t (flat, within {MIOU_FLAT}: {}); mSDE@t goes from {:.3} m to {:.3} m (rises: {}). The paper's picture {}.",
            cda[0].1,
            cda[0].0,
            cda.last().unwrap().1,
            cda.last().unwrap().0,
            if falls { "yes" } else { "no" },
            if miou.is_empty() { f64::NAN } else { range(&miou) },
            if flat { "yes" } else { "no" },
            msde.first().map_or(f64::NAN, |p| p.1),
            msde.last().map_or(f64::NAN, |p| p.1),
            if rises { "yes" } else { "no" },
            verdict(falls && flat && rises),
        ));
    } else {
        out.push(
            "Fig. 3: fewer than three times with collision cases; no trend to read.".to_owned(),
        );
    }
}

/// Fig. 3's correlations with CDA, and whether their intervals exclude 0.
fn correlations(tables: &Tables, out: &mut Vec<String>) {
    for (what, [pearson, spearman]) in &tables.correlations {
        let excludes_zero =
            matches!((pearson.low, pearson.high), (Some(lo), Some(hi)) if hi < 0.0 || lo > 0.0);
        out.push(format!(
            "Correlation of {what} with CDA across t: Pearson {} (95% bootstrap interval over episodes {} to {}), Spearman {} ({} to {}); the Pearson interval {} 0.",
            f3(pearson.estimate),
            f3(pearson.low),
            f3(pearson.high),
            f3(spearman.estimate),
            f3(spearman.low),
            f3(spearman.high),
            if excludes_zero { "excludes" } else { "includes" },
        ));
    }
}

/// Fig. 7-8: StarPoly ahead of box and CVC on SDE-APD at every t, per preset.
fn starpoly_ahead(study: &Study, tables: &Tables, out: &mut Vec<String>) {
    for preset in PRESETS {
        let idx = |shape: ShapeKind| {
            study.configurations.iter().position(|c| c.preset == preset && c.shape == shape)
        };
        let (Some(b), Some(c), Some(s)) =
            (idx(ShapeKind::Box), idx(ShapeKind::Cvc), idx(ShapeKind::Starpoly))
        else {
            continue;
        };
        let (bt, ct, st) = (tables.sde_apd_by_t(b), tables.sde_apd_by_t(c), tables.sde_apd_by_t(s));
        let mut ahead = 0;
        let mut compared = 0;
        let mut behind_at = Vec::new();
        for ((bx, cv), sp) in bt.iter().zip(&ct).zip(&st) {
            if let (Some(bv), Some(cv), Some(sv)) = (bx.1, cv.1, sp.1) {
                compared += 1;
                if sv > bv && sv > cv {
                    ahead += 1;
                } else {
                    behind_at.push(format!("{}", sp.0));
                }
            }
        }
        out.push(format!(
            "SDE-APD@t of {preset}: StarPoly is ahead of both box and CVC at {ahead} of {compared} times{}; the paper's finding (ahead at every t) {}.",
            if behind_at.is_empty() { String::new() } else { format!(" (not at t = {} s)", behind_at.join(", ")) },
            verdict(compared > 0 && ahead == compared),
        ));
    }
}

/// Table 2's orderings of the shapes by mSDE, for the primary preset.
fn table2_orderings(study: &Study, out: &mut Vec<String>) {
    let preset = &study.configurations[0].preset;
    let msde = |shape: ShapeKind, bucket: usize| {
        study.configurations.iter().position(|c| &c.preset == preset && c.shape == shape).and_then(
            |i| {
                let (sum, n) = study.results[i].buckets[bucket];
                (n > 0).then(|| sum / n as f64)
            },
        )
    };
    let mut orderings = Vec::new();
    for (bucket, [lo, hi]) in BUCKETS.iter().enumerate() {
        let (b, c, s) = (
            msde(ShapeKind::Box, bucket),
            msde(ShapeKind::Cvc, bucket),
            msde(ShapeKind::Starpoly, bucket),
        );
        if let (Some(b), Some(s)) = (b, s) {
            orderings.push((format!("StarPoly < box in [{lo}, {hi}) m"), s < b));
        }
        if let (Some(b), Some(c)) = (b, c) {
            if bucket < 2 {
                orderings.push((format!("CVC < box in [{lo}, {hi}) m"), c < b));
            } else {
                orderings.push((format!("CVC > box in [{lo}, {hi}) m"), c > b));
            }
        }
    }
    if !orderings.is_empty() {
        let held: Vec<&str> = orderings.iter().filter(|o| o.1).map(|o| o.0.as_str()).collect();
        let failed: Vec<&str> = orderings.iter().filter(|o| !o.1).map(|o| o.0.as_str()).collect();
        out.push(format!(
            "Table 2 ({preset}): {} of {} of the paper's orderings hold{}.",
            held.len(),
            orderings.len(),
            if failed.is_empty() {
                String::new()
            } else {
                format!("; these do not: {}", failed.join(", "))
            },
        ));
    }
}

/// The detectors (box representations) ranked by SDE-APD and by IoU-AP.
fn rankings(study: &Study, tables: &Tables, out: &mut Vec<String>) {
    let boxes: Vec<usize> = study
        .configurations
        .iter()
        .enumerate()
        .filter(|(_, c)| c.shape == ShapeKind::Box && c.preset != "gt-box")
        .map(|(i, _)| i)
        .collect();
    if boxes.len() >= 2 {
        let rank = |f: &dyn Fn(usize) -> Option<f64>| -> Vec<String> {
            let mut v: Vec<(f64, &str)> = boxes
                .iter()
                .map(|&i| {
                    (f(i).unwrap_or(f64::NEG_INFINITY), study.configurations[i].preset.as_str())
                })
                .collect();
            v.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(b.1)));
            v.into_iter().map(|(_, n)| n.to_owned()).collect()
        };
        let by_sde = rank(&|i| tables.reports[i].sde_apd);
        let by_iou = rank(&|i| tables.reports[i].iou_ap);
        out.push(format!(
            "Detectors ({} boxes) ranked by SDE-APD: {}; by IoU-AP: {} ({}).",
            shape_name(ShapeKind::Box),
            by_sde.join(" > "),
            by_iou.join(" > "),
            if by_sde == by_iou { "the same order" } else { "the orders differ" },
        ));
    }
}
