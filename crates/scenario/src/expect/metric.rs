//! The metrics an expectation can name, as types: what a name means is decided once, when the
//! file is read, so `egolab check` looks a value up with an exhaustive match.

use std::fmt;

/// Which of the paper's two measures a metric is built on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Measure {
    /// Support distance error.
    Sde,
    /// Intersection over union.
    Iou,
}

/// An average precision of `egolab.metrics/1`'s `ap`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Ap {
    /// SDE-AP(D) or IoU-AP(D).
    pub measure: Measure,
    /// The distance-weighted form (APD) rather than the plain AP.
    pub weighted: bool,
}

impl Ap {
    /// The four: SDE-AP, SDE-APD, IoU-AP, IoU-APD.
    pub const ALL: [Ap; 4] = [
        Ap { measure: Measure::Sde, weighted: false },
        Ap { measure: Measure::Sde, weighted: true },
        Ap { measure: Measure::Iou, weighted: false },
        Ap { measure: Measure::Iou, weighted: true },
    ];
}

/// A value of the collision block at one evaluation time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CollisionMetric {
    /// Collision detection accuracy.
    Cda,
    /// Mean IoU of the collision cases.
    Miou,
    /// Mean SDE@t of the collision cases.
    Msde,
    /// True-positive cases.
    Tp,
    /// False-positive cases.
    Fp,
    /// False-negative cases.
    Fn,
}

/// A mean or a median.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Statistic {
    /// The arithmetic mean.
    Mean,
    /// The median.
    Median,
}

/// Which collision cases a Table 1 value is over.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Table1Cases {
    /// The true positives.
    Tp,
    /// The false positives and false negatives.
    FpFn,
}

/// A cell of Table 1: a statistic of one measure over one group of collision cases.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Table1Metric {
    /// The cases.
    pub cases: Table1Cases,
    /// Their IoU or their SDE.
    pub measure: Measure,
    /// Mean or median.
    pub statistic: Statistic,
}

/// A value of the SDE composition over the known pairs at t = 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CompositionMetric {
    /// A statistic of the SDE.
    Sde(Statistic),
    /// A statistic of |SDE_lat|.
    Lat(Statistic),
    /// A statistic of |SDE_lon|.
    Lon(Statistic),
    /// The share of pairs whose |SDE_lat| is the larger.
    LatMaxShare,
}

/// A correlation coefficient of Fig. 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Coefficient {
    /// Pearson's r.
    Pearson,
    /// Spearman's rho.
    Spearman,
}

/// Which part of a bootstrapped correlation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Part {
    /// The estimate.
    Estimate,
    /// The 95% interval's lower end.
    Low,
    /// Its upper end.
    High,
}

/// A correlation of Fig. 3: of mSDE@t (or mIoU) with CDA over the evaluation times.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Fig3Metric {
    /// mSDE@t or mIoU.
    pub against: Measure,
    /// Pearson or Spearman.
    pub coefficient: Coefficient,
    /// Estimate or an interval end.
    pub part: Part,
}

/// Whether a metric has values by distance bucket.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Buckets {
    /// Only by bucket: an expectation must name one.
    Required,
    /// Over all distances, or by bucket at t = 0.
    Optional,
    /// Over all distances only.
    Unsupported,
}

/// One of the study's sweep tables.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sweep {
    /// `sweep_delta`: SDE-APD by SDE threshold.
    Delta,
    /// `sweep_beta`: SDE-APD and IoU-APD by exponent.
    Beta,
}

impl Sweep {
    /// The field an expectation names it by.
    pub fn field(self) -> &'static str {
        match self {
            Sweep::Delta => "delta",
            Sweep::Beta => "beta",
        }
    }

    /// The study's table.
    pub fn table(self) -> &'static str {
        match self {
            Sweep::Delta => "sweep_delta",
            Sweep::Beta => "sweep_beta",
        }
    }

    /// Its rows: [`DELTAS`](crate::DELTAS) or [`BETAS`](crate::BETAS).
    pub fn values(self) -> &'static [f64] {
        match self {
            Sweep::Delta => &crate::DELTAS,
            Sweep::Beta => &crate::BETAS,
        }
    }
}

/// Every metric an expectation can name: the aggregates of `egolab.metrics/1` (`ap`,
/// `collision`, the SDE composition), the study's Table 1 and Table 2, and Fig. 3's
/// correlations (with `delta` or `beta`, `sde_apd` and `iou_apd` also name the study's sweep
/// tables).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Metric {
    /// An average precision.
    Ap(Ap),
    /// A collision value at t.
    Collision(CollisionMetric),
    /// A cell of Table 1.
    Table1(Table1Metric),
    /// A value of the SDE composition.
    Composition(CompositionMetric),
    /// Table 2: the mean SDE at t = 0 of the known pairs in a bucket.
    MsdeBucket,
    /// A Fig. 3 correlation.
    Fig3(Fig3Metric),
}

impl Metric {
    /// Every metric, in the order docs and messages list them.
    pub const ALL: [Metric; 38] = {
        use CollisionMetric as C;
        use Measure::{Iou, Sde};
        use Statistic::{Mean, Median};
        const fn t1(cases: Table1Cases, measure: Measure, statistic: Statistic) -> Metric {
            Metric::Table1(Table1Metric { cases, measure, statistic })
        }
        const fn fig3(against: Measure, coefficient: Coefficient, part: Part) -> Metric {
            Metric::Fig3(Fig3Metric { against, coefficient, part })
        }
        let [sde_ap, sde_apd, iou_ap, iou_apd] = Ap::ALL;
        let (tp, fpfn) = (Table1Cases::Tp, Table1Cases::FpFn);
        let (pearson, spearman) = (Coefficient::Pearson, Coefficient::Spearman);
        let (estimate, low, high) = (Part::Estimate, Part::Low, Part::High);
        [
            Metric::Ap(sde_ap),
            Metric::Ap(sde_apd),
            Metric::Ap(iou_ap),
            Metric::Ap(iou_apd),
            Metric::Collision(C::Cda),
            Metric::Collision(C::Miou),
            Metric::Collision(C::Msde),
            Metric::Collision(C::Tp),
            Metric::Collision(C::Fp),
            Metric::Collision(C::Fn),
            t1(tp, Iou, Mean),
            t1(tp, Iou, Median),
            t1(tp, Sde, Mean),
            t1(tp, Sde, Median),
            t1(fpfn, Iou, Mean),
            t1(fpfn, Iou, Median),
            t1(fpfn, Sde, Mean),
            t1(fpfn, Sde, Median),
            Metric::Composition(CompositionMetric::Sde(Mean)),
            Metric::Composition(CompositionMetric::Sde(Median)),
            Metric::Composition(CompositionMetric::Lat(Mean)),
            Metric::Composition(CompositionMetric::Lat(Median)),
            Metric::Composition(CompositionMetric::Lon(Mean)),
            Metric::Composition(CompositionMetric::Lon(Median)),
            Metric::Composition(CompositionMetric::LatMaxShare),
            Metric::MsdeBucket,
            fig3(Sde, pearson, estimate),
            fig3(Sde, pearson, low),
            fig3(Sde, pearson, high),
            fig3(Sde, spearman, estimate),
            fig3(Sde, spearman, low),
            fig3(Sde, spearman, high),
            fig3(Iou, pearson, estimate),
            fig3(Iou, pearson, low),
            fig3(Iou, pearson, high),
            fig3(Iou, spearman, estimate),
            fig3(Iou, spearman, low),
            fig3(Iou, spearman, high),
        ]
    };

    /// The metric named `name`.
    pub fn parse(name: &str) -> Option<Metric> {
        Metric::ALL.into_iter().find(|m| m.name() == name)
    }

    /// How a scenario file names it (docs/scenario-format.md, "`[[expect]]`", says what each
    /// is and what its cases are).
    pub fn name(self) -> &'static str {
        use CompositionMetric as Comp;
        use Measure::{Iou, Sde};
        use Statistic::{Mean, Median};
        use Table1Cases::{FpFn, Tp};
        match self {
            Metric::Ap(Ap { measure: Sde, weighted: false }) => "sde_ap",
            Metric::Ap(Ap { measure: Sde, weighted: true }) => "sde_apd",
            Metric::Ap(Ap { measure: Iou, weighted: false }) => "iou_ap",
            Metric::Ap(Ap { measure: Iou, weighted: true }) => "iou_apd",
            Metric::Collision(CollisionMetric::Cda) => "cda",
            Metric::Collision(CollisionMetric::Miou) => "miou",
            Metric::Collision(CollisionMetric::Msde) => "msde",
            Metric::Collision(CollisionMetric::Tp) => "collision_tp",
            Metric::Collision(CollisionMetric::Fp) => "collision_fp",
            Metric::Collision(CollisionMetric::Fn) => "collision_fn",
            Metric::Table1(t) => match (t.cases, t.measure, t.statistic) {
                (Tp, Iou, Mean) => "tp_iou_mean",
                (Tp, Iou, Median) => "tp_iou_median",
                (Tp, Sde, Mean) => "tp_sde_mean",
                (Tp, Sde, Median) => "tp_sde_median",
                (FpFn, Iou, Mean) => "fpfn_iou_mean",
                (FpFn, Iou, Median) => "fpfn_iou_median",
                (FpFn, Sde, Mean) => "fpfn_sde_mean",
                (FpFn, Sde, Median) => "fpfn_sde_median",
            },
            Metric::Composition(Comp::Sde(Mean)) => "sde_mean",
            Metric::Composition(Comp::Sde(Median)) => "sde_median",
            Metric::Composition(Comp::Lat(Mean)) => "lat_mean",
            Metric::Composition(Comp::Lat(Median)) => "lat_median",
            Metric::Composition(Comp::Lon(Mean)) => "lon_mean",
            Metric::Composition(Comp::Lon(Median)) => "lon_median",
            Metric::Composition(Comp::LatMaxShare) => "lat_max_share",
            Metric::MsdeBucket => "msde_bucket",
            Metric::Fig3(f) => {
                use Coefficient::{Pearson, Spearman};
                use Part::{Estimate, High, Low};
                match (f.against, f.coefficient, f.part) {
                    (Sde, Pearson, Estimate) => "fig3_msde_pearson",
                    (Sde, Pearson, Low) => "fig3_msde_pearson_low",
                    (Sde, Pearson, High) => "fig3_msde_pearson_high",
                    (Sde, Spearman, Estimate) => "fig3_msde_spearman",
                    (Sde, Spearman, Low) => "fig3_msde_spearman_low",
                    (Sde, Spearman, High) => "fig3_msde_spearman_high",
                    (Iou, Pearson, Estimate) => "fig3_miou_pearson",
                    (Iou, Pearson, Low) => "fig3_miou_pearson_low",
                    (Iou, Pearson, High) => "fig3_miou_pearson_high",
                    (Iou, Spearman, Estimate) => "fig3_miou_spearman",
                    (Iou, Spearman, Low) => "fig3_miou_spearman_low",
                    (Iou, Spearman, High) => "fig3_miou_spearman_high",
                }
            }
        }
    }

    /// Whether it has a value at every evaluation time (`at`), or only at t = 0.
    pub fn by_time(self) -> bool {
        match self {
            Metric::Ap(ap) => ap.measure == Measure::Sde,
            Metric::Collision(_) => true,
            Metric::Table1(_) | Metric::Composition(_) | Metric::MsdeBucket | Metric::Fig3(_) => {
                false
            }
        }
    }

    /// Whether it has values by distance bucket.
    pub fn buckets(self) -> Buckets {
        match self {
            Metric::Ap(Ap { weighted: false, .. }) => Buckets::Optional,
            Metric::MsdeBucket => Buckets::Required,
            Metric::Ap(_)
            | Metric::Collision(_)
            | Metric::Table1(_)
            | Metric::Composition(_)
            | Metric::Fig3(_) => Buckets::Unsupported,
        }
    }

    /// Whether it has values by class (at t = 0 over all distances).
    pub fn by_class(self) -> bool {
        matches!(self, Metric::Ap(_))
    }

    /// Whether the study's `sweep` table has rows of it (box representations, at t = 0).
    pub fn swept(self, sweep: Sweep) -> bool {
        matches!(
            (self, sweep),
            (Metric::Ap(Ap { measure: Measure::Sde, weighted: true }), Sweep::Delta)
                | (Metric::Ap(Ap { weighted: true, .. }), Sweep::Beta)
        )
    }
}

impl fmt::Display for Metric {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Names for messages, `, `-separated, `last` (`" and "`, `" or "`, `", "`) before the last.
/// Written out one by one: collecting the names and calling `join` let the optimiser
/// constant-fold the whole list of metrics, which took a release build of this crate minutes
/// instead of seconds.
pub struct Names<I> {
    /// The names.
    pub names: I,
    /// What goes before the last.
    pub last: &'static str,
}

impl<I: Iterator<Item = &'static str> + Clone> fmt::Display for Names<I> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut names = self.names.clone().peekable();
        let mut first = true;
        while let Some(name) = names.next() {
            if !first {
                f.write_str(if names.peek().is_none() { self.last } else { ", " })?;
            }
            f.write_str(name)?;
            first = false;
        }
        Ok(())
    }
}

/// A class of road user with per-class values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Class {
    /// Cars, vans, trucks, buses.
    Vehicle,
    /// Cyclists.
    Cyclist,
    /// Pedestrians.
    Pedestrian,
}

impl Class {
    /// The three.
    pub const ALL: [Class; 3] = [Class::Vehicle, Class::Cyclist, Class::Pedestrian];

    /// How `egolab.frames/1` and scenario files name it.
    pub fn name(self) -> &'static str {
        match self {
            Class::Vehicle => "vehicle",
            Class::Cyclist => "cyclist",
            Class::Pedestrian => "pedestrian",
        }
    }

    /// The class named `name`.
    pub fn parse(name: &str) -> Option<Class> {
        Class::ALL.into_iter().find(|c| c.name() == name)
    }
}

/// A row of one of the study's tables of fixed rows (a distance bucket of
/// [`BUCKETS`](crate::BUCKETS), a delta of [`DELTAS`](crate::DELTAS), a beta of
/// [`BETAS`](crate::BETAS)): made only by finding a value in its table, so its index is always
/// one of the table's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row<T: 'static> {
    table: &'static [T],
    index: usize,
}

impl<T: PartialEq> Row<T> {
    /// The row of `table` holding `value`.
    pub fn find(table: &'static [T], value: &T) -> Option<Row<T>> {
        table.iter().position(|v| v == value).map(|index| Row { table, index })
    }

    /// Its position in the table.
    pub fn index(&self) -> usize {
        self.index
    }

    /// Its value.
    pub fn value(&self) -> &T {
        &self.table[self.index]
    }
}

/// A distance bucket `[min, max)` metres.
pub type Bucket = Row<[f64; 2]>;

#[cfg(test)]
mod tests {
    use super::*;

    /// The 38 names are distinct and each parses back to its metric; the list of names in
    /// messages is the docs' (4 APs, 6 collision values, 8 Table 1 cells, 7 composition
    /// values, Table 2, 12 Fig. 3 values).
    #[test]
    fn every_metric_has_its_own_name_and_parses_back() {
        let mut names: Vec<&str> = Metric::ALL.iter().map(|m| m.name()).collect();
        for m in Metric::ALL {
            assert_eq!(Metric::parse(m.name()), Some(m));
        }
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 4 + 6 + 8 + 7 + 1 + 12);
        assert_eq!(Metric::parse("sde_meen"), None);
        let listed = Names { names: Metric::ALL.iter().map(|m| m.name()), last: ", " };
        assert!(listed.to_string().starts_with("sde_ap, sde_apd, iou_ap, iou_apd, cda, "));
        let classes = Names { names: Class::ALL.iter().map(|c| c.name()), last: " or " };
        assert_eq!(classes.to_string(), "vehicle, cyclist or pedestrian");
    }

    /// docs/scenario-format.md says what each metric is: every name is in its table (the
    /// Fig. 3 interval ends as `_low` and `_high` after their estimate's name).
    #[test]
    fn the_scenario_format_documents_every_metric() {
        let docs = include_str!("../../../../docs/scenario-format.md");
        let table = &docs[docs.find("| metric | at | bucket |").expect("the metric table")..];
        for m in Metric::ALL {
            let name = m.name().trim_end_matches("_low").trim_end_matches("_high");
            assert!(table.contains(&format!("`{name}`")), "{name}");
        }
    }
}
