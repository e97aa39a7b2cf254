//! Every number of the paper that egolab sets its own beside, in one place, each with where
//! the paper reports it (`shared/seed/paper.tex`; `shared/spec/metrics.md`, "Numbers the paper
//! reports", lists the same). Nothing here is fitted: these are the targets the calibration
//! checks and the columns the study's tables print next to ours.

use egolab_scenario::ShapeKind;

/// One representation's row of the paper's Table 2: the mean SDE at t = 0 of known pairs, by
/// ground-truth distance bucket ([`BUCKETS`](egolab_scenario::BUCKETS)), metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Table2Row {
    /// The egolab preset standing for the paper's detector: `pvrcnn-like` for PV-RCNN's
    /// detections, `gt-box` for the shapes made from annotated boxes.
    pub preset: &'static str,
    /// Box, CVC or StarPoly.
    pub shape: ShapeKind,
    /// mSDE in [0, 5), [5, 10), [10, 20), [20, 40) m.
    pub msde: [f64; 4],
}

const fn row(preset: &'static str, shape: ShapeKind, msde: [f64; 4]) -> Table2Row {
    Table2Row { preset, shape, msde }
}

/// The paper's Table 2 ("mSDE of [0m, 5m)" and the rows below it, section 5.2), the
/// calibration's targets.
pub const TABLE2: [Table2Row; 6] = [
    row("pvrcnn-like", ShapeKind::Box, [0.107, 0.108, 0.140, 0.207]),
    row("pvrcnn-like", ShapeKind::Cvc, [0.090, 0.087, 0.155, 0.266]),
    row("pvrcnn-like", ShapeKind::StarpolyOracle, [0.063, 0.064, 0.086, 0.152]),
    row("gt-box", ShapeKind::Box, [0.059, 0.070, 0.094, 0.132]),
    row("gt-box", ShapeKind::Cvc, [0.083, 0.076, 0.142, 0.235]),
    row("gt-box", ShapeKind::StarpolyOracle, [0.046, 0.053, 0.068, 0.105]),
];

/// The paper's Table 1 (section 4.2, PV-RCNN's collision cases pooled over t): IoU mean,
/// median; SDE mean, median (m); the TP row, then the FP/FN row.
pub const TABLE1: [[f64; 4]; 2] = [[0.903, 0.912, 0.114, 0.094], [0.904, 0.903, 0.162, 0.153]];

/// The supplement's lat/lon composition of PV-RCNN's SDE (its table of |SDE_lat| against
/// |SDE_lon|): lat mean, median, lon mean, median (m), and the share of pairs whose lateral
/// part is the larger ("Contribution", 52%).
pub const COMPOSITION: [f64; 5] = [0.17, 0.12, 0.17, 0.11, 0.52];

/// One detector's row of the paper's Table 3 (section 5.3, with the supplement's IoU-APD):
/// the preset that stands for it, SDE-APD, IoU-APD and IoU-AP (Waymo Open Dataset
/// validation, vehicles).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Table3Row {
    /// The paper's name of the detector.
    pub detector: &'static str,
    /// The preset that imitates it.
    pub preset: &'static str,
    /// SDE-APD.
    pub sde_apd: f64,
    /// IoU-APD.
    pub iou_apd: f64,
    /// IoU-AP, the detector's published accuracy.
    pub iou_ap: f64,
}

/// The paper's Table 3, best SDE-APD first.
pub const TABLE3: [Table3Row; 4] = [
    Table3Row {
        detector: "5F-MVF++",
        preset: "mvf-5frame-like",
        sde_apd: 0.874,
        iou_apd: 0.989,
        iou_ap: 0.863,
    },
    Table3Row {
        detector: "MVF++",
        preset: "mvf-like",
        sde_apd: 0.834,
        iou_apd: 0.981,
        iou_ap: 0.814,
    },
    Table3Row {
        detector: "PointPillars",
        preset: "pointpillars-like",
        sde_apd: 0.817,
        iou_apd: 0.966,
        iou_ap: 0.720,
    },
    Table3Row {
        detector: "PV-RCNN",
        preset: "pvrcnn-like",
        sde_apd: 0.808,
        iou_apd: 0.972,
        iou_ap: 0.797,
    },
];
