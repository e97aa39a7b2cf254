//! "What this shows": the paper's qualitative findings checked against the study's numbers,
//! one sentence each, every number and every verdict computed, none written in advance.

use super::stats::CollisionSums;
use super::tables::{Tables, table1_protocols};
use super::{PRESETS, Study, TimeKey, shape_name};
use egolab_metrics::stats::spearman;
use egolab_scenario::BUCKETS;
use egolab_scenario::ShapeKind;
use std::collections::BTreeMap;

/// IoU of TP and FP/FN cases counts as "close" within this (mean IoU).
pub const IOU_CLOSE: f64 = 0.05;
/// FP/FN SDE counts as "clearly higher" at this ratio to TP SDE (the paper's is 1.42).
pub const SDE_HIGHER: f64 = 1.2;
/// mIoU counts as "flat" when its range over t stays within this.
pub const MIOU_FLAT: f64 = 0.05;
/// A finding needs at least this many cases behind each number it compares: collision cases
/// per time (Fig. 3 and its correlations), TP and FP/FN cases (Table 1), known pairs per time
/// (SDE-APD@t) or per distance bucket (Table 2), ground truths (the rankings). Below it the
/// finding says "insufficient evidence" instead of a verdict (issue 19).
pub const MIN_CASES: u64 = 100;
/// No one object should make more than this share of the collision cases: above it a finding
/// on them may be one object's story.
pub const LARGEST_SHARE: f64 = 0.05;
/// Fig. 3's split says which part moves CDA only when CDA moves by at least this from t = 0
/// to the last time (the same band as mIoU's "flat").
pub const CDA_MOVES: f64 = 0.05;
/// Fig. 3's split names the encounter types with at least this share of the cases at t = 0 or
/// at the last time.
pub const SHARE_NAMED: f64 = 0.05;

/// "insufficient evidence" and why, for a count below [`MIN_CASES`].
fn insufficient(what: &str, n: u64) -> String {
    format!("insufficient evidence ({what}: {n}, fewer than the {MIN_CASES} needed)")
}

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
    fig3_split(study, tables, &mut out);
    starpoly_ahead(study, tables, &mut out);
    table2_orderings(study, &mut out);
    rankings(study, tables, &mut out);
    largest_contributor(study, &mut out);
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
    // (collision truth, FP/FN cases, FP/FN SDE over TP SDE, the verdict when there is one).
    let mut verdicts: Vec<(&str, u64, f64, Option<bool>)> = Vec::new();
    for protocol in protocols {
        let what = format!(
            "IoU against {}, collision truth {}",
            protocol.iou_against, protocol.collision_truth
        );
        let report = protocol.report;
        let count = |f: fn(&egolab_metrics::CollisionSummary) -> u64| -> u64 {
            report.collision_by_t.iter().map(|c| f(&c.summary)).sum()
        };
        let (n_tp, n_fpfn) = (count(|c| c.tp), count(|c| c.fp + c.fn_));
        let t = &report.table1;
        let (Some(iou_tp), Some(iou_fpfn), Some(sde_tp), Some(sde_fpfn)) =
            (t.tp.iou_mean, t.fpfn.iou_mean, t.tp.sde_mean, t.fpfn.sde_mean)
        else {
            out.push(format!("Table 1 ({what}): too few TP or FP/FN collision cases to compare."));
            continue;
        };
        let close = (iou_tp - iou_fpfn).abs() < IOU_CLOSE;
        let higher = sde_fpfn > SDE_HIGHER * sde_tp;
        let enough = n_tp.min(n_fpfn) >= MIN_CASES;
        verdicts.push((
            protocol.collision_truth,
            n_fpfn,
            sde_fpfn / sde_tp,
            enough.then_some(close && higher),
        ));
        let conclusion = if enough {
            verdict(close && higher).to_owned()
        } else {
            insufficient("the fewer kind of case", n_tp.min(n_fpfn))
        };
        out.push(format!(
            "Table 1 ({primary}, {what}; {n_tp} TP and {n_fpfn} FP/FN cases): mean IoU of TP collision cases {iou_tp:.3}, of FP/FN cases {iou_fpfn:.3} (close, within {IOU_CLOSE}: {}); mean SDE {sde_tp:.3} m vs {sde_fpfn:.3} m, FP/FN {:.2} times TP (clearly higher, above {SDE_HIGHER}: {}). The paper's finding, that IoU cannot tell the two kinds of case apart while SDE can: {conclusion}.",
            if close { "yes" } else { "no" },
            sde_fpfn / sde_tp,
            if higher { "yes" } else { "no" },
        ));
    }
    collision_truth(&verdicts, out);
}

/// Where Table 1's verdict differs between the true outline and the annotated box as the
/// collision truth (the same detections, the same SDE), says so: the difference is then the
/// collision truth's, the cases where a detection reaches the ego's box and only one of the
/// two true shapes does.
fn collision_truth(verdicts: &[(&str, u64, f64, Option<bool>)], out: &mut Vec<String>) {
    let (Some(outline), Some(labelled)) = (
        verdicts.iter().find(|v| v.0 == "true outline"),
        verdicts.iter().rev().find(|v| v.0 == "box"),
    ) else {
        return;
    };
    let (Some(a), Some(b)) = (outline.3, labelled.3) else { return };
    if a == b {
        return;
    }
    out.push(format!(
        "Table 1's collision truth: against the true outline {} FP/FN cases and FP/FN SDE {:.2} times TP's, against the annotated box {} and {:.2} times; with the same detections, the verdict changes with the collision truth alone. The cases that move are those where the detection and only one of the two true shapes reach the ego's box: the band between the body and its label (the labelling margin and the mirrors), which every detection of the object reaches or misses whatever its error.",
        outline.1, outline.2, labelled.1, labelled.2,
    ));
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
        let (fewest, at) = fewest_cases(tables);
        let conclusion = if fewest < MIN_CASES {
            insufficient(&format!("collision cases at t = {at} s"), fewest)
        } else {
            verdict(falls && flat && rises).to_owned()
        };
        out.push(format!(
            "Fig. 3 ({primary}; {fewest} to {} collision cases per time): CDA goes from {:.3} at t = {} s to {:.3} at t = {} s (falls: {}); mIoU spans {:.3} over t (flat, within {MIOU_FLAT}: {}); mSDE@t goes from {:.3} m to {:.3} m (rises: {}). The paper's picture: {conclusion}.",
            tables.curve.iter().map(|p| p.sums.cases()).max().unwrap_or(0),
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
        ));
    } else {
        out.push(
            "Fig. 3: fewer than three times with collision cases; no trend to read.".to_owned(),
        );
    }
}

/// The fewest collision cases at one time of Fig. 3's curve, and that time (0 without one).
fn fewest_cases(tables: &Tables) -> (u64, f64) {
    tables
        .curve
        .iter()
        .map(|p| (p.sums.cases(), p.t_s))
        .min_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)))
        .unwrap_or((0, 0.0))
}

/// Fig. 3's correlations with CDA, and whether their intervals exclude 0.
fn correlations(tables: &Tables, out: &mut Vec<String>) {
    let (fewest, at) = fewest_cases(tables);
    for (what, [pearson, spearman]) in &tables.correlations {
        let excludes_zero =
            matches!((pearson.low, pearson.high), (Some(lo), Some(hi)) if hi < 0.0 || lo > 0.0);
        let conclusion = if fewest < MIN_CASES {
            insufficient(&format!("collision cases at t = {at} s"), fewest)
        } else {
            format!(
                "the Pearson interval {} 0",
                if excludes_zero { "excludes" } else { "includes" }
            )
        };
        out.push(format!(
            "Correlation of {what} with CDA across t ({} times, at least {fewest} collision cases each): Pearson {} (95% bootstrap interval over episodes {} to {}), Spearman {} ({} to {}); {conclusion}.",
            tables.curve.len(),
            f3(pearson.estimate),
            f3(pearson.low),
            f3(pearson.high),
            f3(spearman.estimate),
            f3(spearman.low),
            f3(spearman.high),
        ));
    }
}

/// Fig. 3's change from t = 0 to the last time, split by encounter type ([`Split`]): whether
/// CDA and mSDE@t move because the cases come from other kinds of encounter later, or because
/// each kind is seen worse.
fn fig3_split(study: &Study, tables: &Tables, out: &mut Vec<String>) {
    let Some(breakdown) = &study.results[0].breakdown else { return };
    let (Some(first), Some(last)) = (tables.curve.first(), tables.curve.last()) else { return };
    let later = TimeKey::of(last.t_s);
    let (Some(cda), Some(msde)) =
        (breakdown.split(later, CollisionSums::cda), breakdown.split(later, CollisionSums::msde))
    else {
        return;
    };
    let shares: Vec<String> = cda
        .shares
        .iter()
        .filter(|(_, w0, w1)| w0.max(*w1) >= SHARE_NAMED)
        .map(|(e, w0, w1)| format!("{} {:.0}% to {:.0}%", e.name(), 100.0 * w0, 100.0 * w1))
        .collect();
    let fewest = first.sums.cases().min(last.sums.cases());
    let conclusion = if fewest < MIN_CASES {
        // A sentence of its own here.
        let why = insufficient("collision cases at t = 0 or the last time", fewest);
        format!("I{}", why.strip_prefix('i').unwrap_or(&why))
    } else if (cda.to - cda.from).abs() < CDA_MOVES {
        format!(
            "CDA hardly changes (by {:+.3}, less than {CDA_MOVES}): no fall or rise to trace",
            cda.to - cda.from
        )
    } else if cda.mix.abs() >= cda.within.abs() {
        "CDA's change is mostly the mix of encounters, not the paper's reading of its Fig. 3 (the objects met later were farther at t = 0, so seen worse: a change within)".to_owned()
    } else {
        "CDA's change is mostly within the kinds of encounter, as the paper reads its Fig. 3 (the objects met later were farther at t = 0, so seen worse), not the mix".to_owned()
    };
    out.push(format!(
        "Fig. 3 split by encounter type from t = 0 to t = {} s (`encounters.csv`; docs/study.md, \"Mix and within\"): CDA {:.3} to {:.3}, {:+.3} from which encounters make the cases and {:+.3} from CDA within each; mSDE@t {:.3} m to {:.3} m, {:+.3} m mix and {:+.3} m within. Shares of the cases: {}. {conclusion}.",
        last.t_s,
        cda.from,
        cda.to,
        cda.mix,
        cda.within,
        msde.from,
        msde.to,
        msde.mix,
        msde.within,
        shares.join(", "),
    ));
}

/// Known pairs of configuration `idx` at each time (its pooled curve's pair-times).
fn pairs_by_t(study: &Study, idx: usize) -> BTreeMap<TimeKey, u64> {
    let mut out = BTreeMap::new();
    for curve in &study.results[idx].curves {
        for (t, sums) in curve {
            *out.entry(*t).or_default() += sums.pairs;
        }
    }
    out
}

/// Fig. 7-8: StarPoly ahead of box and CVC on SDE-APD at every t up to the horizon, per preset;
/// a time with fewer than [`MIN_CASES`] known pairs in one of the three is not compared.
fn starpoly_ahead(study: &Study, tables: &Tables, out: &mut Vec<String>) {
    for (preset, star) in PRESETS
        .iter()
        .flat_map(|p| [ShapeKind::StarpolyLearned, ShapeKind::StarpolyOracle].map(|s| (*p, s)))
    {
        let idx = |shape: ShapeKind| {
            study.configurations.iter().position(|c| c.preset == preset && c.shape == shape)
        };
        let (Some(b), Some(c), Some(s)) = (idx(ShapeKind::Box), idx(ShapeKind::Cvc), idx(star))
        else {
            continue;
        };
        let pairs = [pairs_by_t(study, b), pairs_by_t(study, c), pairs_by_t(study, s)];
        let (bt, ct, st) = (tables.sde_apd_by_t(b), tables.sde_apd_by_t(c), tables.sde_apd_by_t(s));
        let (mut ahead, mut compared, mut thin) = (0, 0, 0);
        let mut fewest = u64::MAX;
        let mut behind_at = Vec::new();
        for ((bx, cv), sp) in bt.iter().zip(&ct).zip(&st) {
            if tables.horizon.is_some_and(|h| sp.0 > h) {
                continue;
            }
            let t = TimeKey::of(sp.0);
            let n = pairs.iter().map(|p| p.get(&t).copied().unwrap_or(0)).min().unwrap_or(0);
            if let (Some(bv), Some(cv), Some(sv)) = (bx.1, cv.1, sp.1) {
                if n < MIN_CASES {
                    thin += 1;
                    continue;
                }
                fewest = fewest.min(n);
                compared += 1;
                if sv > bv && sv > cv {
                    ahead += 1;
                } else {
                    behind_at.push(format!("{}", sp.0));
                }
            }
        }
        let conclusion = if compared == 0 {
            insufficient("times with enough known pairs", 0)
        } else {
            verdict(ahead == compared).to_owned()
        };
        out.push(format!(
            "SDE-APD@t of {preset}: {} is ahead of both box and CVC at {ahead} of {compared} times{}{}{}; the paper's finding (ahead at every t): {conclusion}.",
            shape_name(star),
            if behind_at.is_empty() { String::new() } else { format!(" (not at t = {} s)", behind_at.join(", ")) },
            if compared > 0 { format!(", each with at least {fewest} known pairs") } else { String::new() },
            if thin > 0 { format!(" ({thin} times with fewer than {MIN_CASES} pairs not compared)") } else { String::new() },
        ));
    }
}

/// Table 2's orderings of the shapes by mSDE: for the primary preset StarPoly < box, StarPoly
/// < CVC and CVC < box near, > box far; for the annotated box (`gt-box`), its CVC > its box in
/// every bucket. An ordering whose cells have fewer than [`MIN_CASES`] pairs is not judged.
fn table2_orderings(study: &Study, out: &mut Vec<String>) {
    let preset = study.configurations[0].preset.clone();
    let cell = |preset: &str, shape: ShapeKind, bucket: usize| {
        study.configurations.iter().position(|c| c.preset == preset && c.shape == shape).and_then(
            |i| {
                let (sum, n) = study.results[i].buckets[bucket];
                (n > 0).then(|| (sum / n as f64, n))
            },
        )
    };
    let mut orderings: Vec<(String, Option<bool>)> = Vec::new();
    let mut fewest = u64::MAX;
    let mut judge = |what: String, a: Option<(f64, u64)>, b: Option<(f64, u64)>| {
        if let (Some((a, na)), Some((b, nb))) = (a, b) {
            let n = na.min(nb);
            if n < MIN_CASES {
                orderings.push((what, None));
            } else {
                fewest = fewest.min(n);
                orderings.push((what, Some(a < b)));
            }
        }
    };
    for (bucket, [lo, hi]) in BUCKETS.iter().enumerate() {
        let range = format!("[{lo}, {hi}) m");
        let p = |shape| cell(&preset, shape, bucket);
        let (b, c, s) = (p(ShapeKind::Box), p(ShapeKind::Cvc), p(ShapeKind::StarpolyOracle));
        judge(format!("StarPoly oracle < box in {range}"), s, b);
        judge(format!("StarPoly oracle < CVC in {range}"), s, c);
        let l = p(ShapeKind::StarpolyLearned);
        judge(format!("StarPoly learned < box in {range}"), l, b);
        judge(format!("StarPoly learned < CVC in {range}"), l, c);
        if bucket < 2 {
            judge(format!("CVC < box in {range}"), c, b);
        } else {
            judge(format!("CVC > box in {range}"), b, c);
        }
        if preset != "gt-box" {
            let g = |shape| cell("gt-box", shape, bucket);
            judge(
                format!("gt-box CVC > gt-box box in {range}"),
                g(ShapeKind::Box),
                g(ShapeKind::Cvc),
            );
        }
    }
    if orderings.is_empty() {
        return;
    }
    let names = |want: Option<bool>| -> Vec<&str> {
        orderings.iter().filter(|o| o.1 == want).map(|o| o.0.as_str()).collect()
    };
    let (held, failed, thin) = (names(Some(true)), names(Some(false)), names(None));
    let judged = held.len() + failed.len();
    out.push(format!(
        "Table 2 ({preset}{}): {} of {judged} of the paper's orderings hold{}{}.",
        if judged > 0 { format!("; each cell at least {fewest} pairs") } else { String::new() },
        held.len(),
        if failed.is_empty() {
            String::new()
        } else {
            format!("; these do not: {}", failed.join(", "))
        },
        if thin.is_empty() {
            String::new()
        } else {
            format!(
                "; insufficient evidence (fewer than {MIN_CASES} pairs) for: {}",
                thin.join(", ")
            )
        },
    ));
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
        let n = boxes.iter().map(|&i| tables.reports[i].n_ground_truth).min().unwrap_or(0);
        out.push(format!(
            "Detectors ({} boxes; {n} ground truths) ranked by SDE-APD: {}; by IoU-AP: {} ({}).",
            shape_name(ShapeKind::Box),
            by_sde.join(" > "),
            by_iou.join(" > "),
            if n < MIN_CASES {
                insufficient("ground truths", n)
            } else if by_sde == by_iou {
                "the same order".to_owned()
            } else {
                "the orders differ".to_owned()
            },
        ));
    }
}

/// How much of the primary configuration's collision cases the single largest object makes:
/// above [`LARGEST_SHARE`] the curves may tell that object's story.
fn largest_contributor(study: &Study, out: &mut Vec<String>) {
    let Some(breakdown) = &study.results[0].breakdown else { return };
    let Some(((scenario, id), share)) = breakdown.largest_contributor() else { return };
    out.push(format!(
        "Collision cases ({}, all t): {} from {} road users (a scenario's object over every episode it appears in); the largest single contributor, `{id}` of {scenario}, makes {:.1}% of them: {}.",
        study.configurations[0].name(),
        breakdown.cases(),
        breakdown.contributors.len(),
        100.0 * share,
        if share <= LARGEST_SHARE {
            format!("at most {:.0}%, no one road user carries the curves", 100.0 * LARGEST_SHARE)
        } else {
            format!("more than {:.0}%, one road user may be carrying the curves", 100.0 * LARGEST_SHARE)
        },
    ));
}
