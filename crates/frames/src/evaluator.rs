//! One evaluation of every metric family asked for, frame by frame, in accumulators that
//! merge exactly, and its `egolab.metrics/1` document: what `egolab eval` and the Python
//! module's `Evaluator` both run, so that they cannot disagree.

use crate::{NamedPair, write_metrics_json_with};
use egolab_metrics::{Config, Evaluation, Frame, MetricsError, Report};
use egolab_official::nuscenes::{NuscenesReport, Sample};
use egolab_official::waymo::{CLASSES, WaymoReport};
use egolab_official::{NuscenesAccumulator, NuscenesConfig, WaymoAccumulator, WaymoConfig};

/// The metric families beside the egocentric ones, each with its settings.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Families {
    /// Waymo's AP/APH and its LET-AP/APH/APL: their two configurations.
    pub waymo: Option<[WaymoConfig; 2]>,
    /// nuScenes' mAP, TP errors and NDS.
    pub nuscenes: Option<NuscenesConfig>,
}

impl Families {
    /// Waymo's two configurations, with the per-class IoU thresholds of `config` where it
    /// names Waymo's classes (so that `--iou-thr VEHICLE=0.7` moves both metrics alike).
    pub fn waymo_for(config: &Config) -> [WaymoConfig; 2] {
        let mut plain = WaymoConfig::default();
        for (c, class) in CLASSES.iter().enumerate() {
            if let Some(&thr) = config.iou_thr_by_class.get(*class) {
                plain.iou_thresholds[c] = thr;
            }
        }
        [plain, WaymoConfig::let_default()]
    }
}

/// The accumulators of one evaluation. Frames added to separate evaluators and merged in
/// their order equal, bit for bit, one evaluator that saw them all in that order.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Evaluator {
    families: Families,
    keep_pairs: bool,
    egocentric: Evaluation,
    waymo: Option<[WaymoAccumulator; 2]>,
    nuscenes: Option<NuscenesAccumulator>,
    pairs: Vec<NamedPair>,
    n_pairs: usize,
}

/// Merging evaluators of different settings.
#[derive(Debug, thiserror::Error)]
#[error("the two evaluations have different settings (metric settings or families)")]
pub struct SettingsMismatch;

/// An evaluation's results, borrowed from its evaluator where they are not computed.
#[derive(Debug)]
pub struct Results<'a> {
    /// The settings.
    pub config: &'a Config,
    /// The egocentric metrics.
    pub report: Report,
    /// Waymo's results, plain and LET, with their configurations.
    pub waymo: Option<[(&'a WaymoConfig, WaymoReport); 2]>,
    /// nuScenes' results.
    pub nuscenes: Option<NuscenesReport>,
    /// The known pairs (empty unless the evaluator keeps them).
    pub pairs: &'a [NamedPair],
    /// How many known pairs there were, kept or not.
    pub n_pairs: usize,
}

impl Evaluator {
    /// An empty evaluation; `keep_pairs`: list each known pair's results in the output (the
    /// `pairs` array; without them it is empty and memory holds only the accumulators).
    pub fn new(
        config: Config,
        families: Families,
        keep_pairs: bool,
    ) -> Result<Evaluator, MetricsError> {
        let egocentric = Evaluation::new(config)?;
        Ok(Evaluator {
            waymo: families.waymo.clone().map(|c| c.map(WaymoAccumulator::new)),
            nuscenes: families.nuscenes.clone().map(NuscenesAccumulator::new),
            families,
            keep_pairs,
            egocentric,
            pairs: Vec::new(),
            n_pairs: 0,
        })
    }

    /// An empty evaluation with this one's settings (one frame's, on another thread).
    pub fn empty(&self) -> Evaluator {
        let config = self.egocentric.config().clone();
        Evaluator::new(config, self.families.clone(), self.keep_pairs)
            .expect("the settings were validated")
    }

    /// The families beside the egocentric metrics.
    pub fn families(&self) -> &Families {
        &self.families
    }

    /// The egocentric settings.
    pub fn config(&self) -> &Config {
        self.egocentric.config()
    }

    /// Adds a frame: `levels`, Waymo's difficulty level of each ground truth (1 for all when
    /// `None`); `sample`, nuScenes' own boxes of the frame (built from the frame when `None`).
    pub fn add_frame(&mut self, frame: &Frame, levels: Option<&[u8]>, sample: Option<&Sample>) {
        let results = self.egocentric.add_frame(frame);
        if let Some(waymo) = &mut self.waymo {
            waymo.iter_mut().for_each(|w| w.add_frame(frame, levels));
        }
        if let Some(nuscenes) = &mut self.nuscenes {
            match sample {
                Some(sample) => nuscenes.add_sample(sample),
                None => nuscenes.add_sample(&Sample::from_frame(frame)),
            }
        }
        self.n_pairs += results.len();
        if self.keep_pairs {
            self.pairs.extend(results.into_iter().map(|result| NamedPair {
                frame: frame.id().to_owned(),
                gt: frame.ground_truth()[result.gt_idx].id.clone(),
                result,
            }));
        }
    }

    /// Appends `other`'s frames after this one's.
    pub fn merge(&mut self, other: &Evaluator) -> Result<(), SettingsMismatch> {
        if self.families != other.families || self.keep_pairs != other.keep_pairs {
            return Err(SettingsMismatch);
        }
        self.egocentric.merge(&other.egocentric).map_err(|_| SettingsMismatch)?;
        if let (Some(mine), Some(theirs)) = (&mut self.waymo, &other.waymo) {
            mine.iter_mut().zip(theirs).for_each(|(mine, theirs)| mine.merge(theirs));
        }
        if let (Some(mine), Some(theirs)) = (&mut self.nuscenes, &other.nuscenes) {
            mine.merge(theirs);
        }
        self.n_pairs += other.n_pairs;
        self.pairs.extend_from_slice(&other.pairs);
        Ok(())
    }

    /// The number of frames added.
    pub fn frames(&self) -> u64 {
        self.egocentric.frames()
    }

    /// The metrics of all frames added so far.
    pub fn results(&self) -> Results<'_> {
        Results {
            config: self.egocentric.config(),
            report: self.egocentric.finish(),
            waymo: self
                .families
                .waymo
                .as_ref()
                .zip(self.waymo.as_ref())
                .map(|(c, w)| [(&c[0], w[0].finish()), (&c[1], w[1].finish())]),
            nuscenes: self.nuscenes.as_ref().map(NuscenesAccumulator::finish),
            pairs: &self.pairs,
            n_pairs: self.n_pairs,
        }
    }
}

impl Results<'_> {
    /// Writes the `egolab.metrics/1` document.
    pub fn write_json(&self, out: &mut dyn std::io::Write) -> std::io::Result<()> {
        let waymo = self.waymo.as_ref().map(|[(c0, r0), (c1, r1)]| ((*c0, r0), (*c1, r1)));
        write_metrics_json_with(
            out,
            self.config,
            &self.report,
            self.pairs,
            waymo,
            self.nuscenes.as_ref(),
        )
    }
}
