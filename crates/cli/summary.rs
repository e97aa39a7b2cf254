//! The human-readable summary of `egolab eval`.

use egolab_metrics::Report;
use std::fmt::Write;

fn num(v: Option<f64>) -> String {
    v.map_or_else(|| "undefined".to_owned(), |x| format!("{x:.4}"))
}

fn metres(v: Option<f64>) -> String {
    v.map_or_else(|| "undefined".to_owned(), |x| format!("{x:.3} m"))
}

fn share(n: usize, total: usize) -> String {
    if total == 0 {
        "undefined".to_owned()
    } else {
        format!("{:.1}%", 100.0 * n as f64 / total as f64)
    }
}

/// The summary table: AP metrics, per-time metrics, buckets, Table 1, SDE composition and
/// classes. Fixed precision, so that the text is stable.
pub fn render(source: &str, r: &Report, n_pairs: usize) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "egolab eval {source}");
    let _ = writeln!(
        s,
        "{} frames, {} ground truths, {} detections, {} known pairs\n",
        r.n_frames, r.n_ground_truth, r.n_detections, n_pairs
    );
    let _ = writeln!(s, "{:<10} {:>10}", "metric", "value");
    for (name, v) in
        [("SDE-AP", r.sde_ap), ("SDE-APD", r.sde_apd), ("IoU-AP", r.iou_ap), ("IoU-APD", r.iou_apd)]
    {
        let _ = writeln!(s, "{name:<10} {:>10}", num(v));
    }
    let _ = writeln!(s, "\nper time (collisions over known pairs)");
    let _ = writeln!(
        s,
        "{:>6} {:>10} {:>10} {:>6} {:>6} {:>6} {:>10} {:>10} {:>10}",
        "t (s)", "SDE-AP@t", "SDE-APD@t", "TP", "FP", "FN", "CDA", "mIoU", "mSDE (m)"
    );
    for (ap, col) in r.ap_by_t.iter().zip(&r.collision_by_t) {
        let c = &col.summary;
        let _ = writeln!(
            s,
            "{:>6.2} {:>10} {:>10} {:>6} {:>6} {:>6} {:>10} {:>10} {:>10}",
            ap.t_s,
            num(ap.sde_ap),
            num(ap.sde_apd),
            c.tp,
            c.fp,
            c.fn_,
            num(c.cda),
            num(c.miou),
            num(c.msde)
        );
    }
    let _ = writeln!(s, "\ndistance buckets (t = 0, centre distance to the ego)");
    let _ = writeln!(s, "{:<14} {:>10} {:>10}", "range (m)", "SDE-AP", "IoU-AP");
    for b in &r.buckets {
        let _ = writeln!(
            s,
            "{:<14} {:>10} {:>10}",
            format!("[{}, {})", b.min_m, b.max_m),
            num(b.sde_ap),
            num(b.iou_ap)
        );
    }
    let _ = writeln!(s, "\ncollision cases, all times (paper Table 1)");
    let _ = writeln!(
        s,
        "{:<8} {:>10} {:>10} {:>12} {:>12}",
        "cases", "IoU mean", "IoU median", "SDE mean", "SDE median"
    );
    for (name, c) in [("TP", &r.table1.tp), ("FP/FN", &r.table1.fpfn)] {
        let _ = writeln!(
            s,
            "{name:<8} {:>10} {:>10} {:>12} {:>12}",
            num(c.iou_mean),
            num(c.iou_median),
            metres(c.sde_mean),
            metres(c.sde_median)
        );
    }
    let c = &r.sde_summary;
    let _ = writeln!(s, "\nSDE of known pairs at t = 0 ({} pairs)", c.n);
    let _ = writeln!(s, "{:<8} {:>12} {:>12} {:>10}", "part", "mean", "median", "is max");
    let rows = [
        ("SDE", c.sde_mean, c.sde_median, String::new()),
        ("|lat|", c.lat_mean, c.lat_median, share(c.lat_max, c.n)),
        ("|lon|", c.lon_mean, c.lon_median, share(c.lon_max, c.n)),
    ];
    for (part, mean, median, is_max) in rows {
        let _ = writeln!(s, "{part:<8} {:>12} {:>12} {is_max:>10}", metres(mean), metres(median));
    }
    let _ = writeln!(s, "{:<8} {:>12} {:>12} {:>10}", "ties", "", "", share(c.ties, c.n));
    if let Some(classes) = &r.by_class {
        let _ = writeln!(s, "\nper class (t = 0)");
        let _ = writeln!(
            s,
            "{:<16} {:>10} {:>10} {:>10} {:>10}",
            "class", "SDE-AP", "SDE-APD", "IoU-AP", "IoU-APD"
        );
        for (name, c) in classes {
            let _ = writeln!(
                s,
                "{name:<16} {:>10} {:>10} {:>10} {:>10}",
                num(c.sde_ap),
                num(c.sde_apd),
                num(c.iou_ap),
                num(c.iou_apd)
            );
        }
    }
    s
}

/// The Waymo metrics' tables (`--metrics waymo`): AP and APH per type and level, then per
/// range; LET-AP, LET-APH and LET-APL likewise.
pub fn render_waymo(w: &egolab_official::WaymoReport, l: &egolab_official::WaymoReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "\nWaymo detection metrics (bird's-eye boxes, Hungarian matching; docs/metrics.md)"
    );
    let _ = writeln!(
        s,
        "{:<24} {:>10} {:>10} {:>10} {:>10}",
        "breakdown", "L1 AP", "L1 APH", "L2 AP", "L2 APH"
    );
    let rows = |s: &mut String,
                r: &egolab_official::WaymoReport,
                cells: &dyn Fn(&egolab_official::waymo::LevelMetrics) -> Vec<f64>| {
        let names = r.by_class.iter().map(|(c, m)| ((*c).to_owned(), m));
        let ranges = r.by_range.iter().map(|(c, range, m)| (format!("{c} {range}"), m));
        for (name, m) in names.chain(ranges) {
            let _ = write!(s, "{name:<24}");
            for v in cells(&m[0]).into_iter().chain(cells(&m[1])) {
                let _ = write!(s, " {v:>10.4}");
            }
            s.push('\n');
        }
    };
    rows(&mut s, w, &|m| vec![m.ap, m.aph]);
    let _ = writeln!(
        s,
        "\nWaymo LET metrics (longitudinal error tolerance, the LET tool's settings; docs/metrics.md)"
    );
    let _ = writeln!(
        s,
        "{:<24} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "breakdown",
        "L1 LET-AP",
        "L1 LET-APH",
        "L1 LET-APL",
        "L2 LET-AP",
        "L2 LET-APH",
        "L2 LET-APL"
    );
    rows(&mut s, l, &|m| vec![m.ap, m.aph, m.apl]);
    s
}

/// nuScenes' metrics: per class its mean AP over thresholds and its TP errors (`-` where the
/// class has no such error or the input cannot give it), then mAP, the mean errors and NDS
/// ("undefined" where the input cannot give them).
pub fn render_nuscenes(n: &egolab_official::NuscenesReport) -> String {
    use egolab_official::nuscenes::TP_METRICS;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "\nnuScenes detection metrics (the devkit's detection_cvpr_2019; docs/metrics.md)"
    );
    let _ = write!(s, "{:<22} {:>10}", "class", "AP");
    for m in TP_METRICS {
        let _ = write!(s, " {m:>10}");
    }
    s.push('\n');
    let cell = |v: Option<f64>, dash: bool| match v {
        Some(v) => format!("{v:.4}"),
        None if dash => "-".to_owned(),
        None => "undefined".to_owned(),
    };
    for (class, errors) in &n.label_tp_errors {
        let _ = write!(s, "{class:<22} {:>10}", num(n.mean_dist_aps.get(class).copied()));
        for e in errors {
            let _ = write!(s, " {:>10}", cell(*e, true));
        }
        s.push('\n');
    }
    let _ = write!(s, "{:<22} {:>10}", "mean", num(n.mean_ap));
    for e in n.tp_errors {
        let _ = write!(s, " {:>10}", cell(e, false));
    }
    let _ = writeln!(s, "\nNDS {}", num(n.nd_score));
    s
}
