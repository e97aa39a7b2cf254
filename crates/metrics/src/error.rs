//! Errors of frame construction; evaluation itself cannot fail.

use thiserror::Error;

/// A rule of a frame that its parts break (eval-format.md's list of errors).
#[derive(Clone, Debug, Error, PartialEq)]
#[non_exhaustive]
pub enum MetricsError {
    /// The ego's length or width is negative or not finite.
    #[error("ego {field} must be a finite non-negative number of metres, got {value}")]
    EgoSize {
        /// `length` or `width`.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// The ego has no pose.
    #[error("the ego needs at least one pose")]
    NoEgoPose,
    /// The first ego pose is not at t = 0.
    #[error("the first time must be 0, got {t_s}")]
    FirstTimeNotZero {
        /// The first time.
        t_s: f64,
    },
    /// Ego times are not strictly increasing.
    #[error("times are not increasing: pose {index} has t = {t_s}")]
    TimesNotIncreasing {
        /// Index of the offending pose.
        index: usize,
        /// Its time.
        t_s: f64,
    },
    /// Two ground truths of a frame share an id.
    #[error("ground truth {gt_idx}: duplicate id {id:?}")]
    DuplicateGroundTruthId {
        /// Index of the second one.
        gt_idx: usize,
        /// The id.
        id: String,
    },
    /// A ground truth's times are not the first times of the ego's list.
    #[error("ground truth {gt_idx}: times are not the first times of the ego's list")]
    GroundTruthTimes {
        /// Its index.
        gt_idx: usize,
    },
    /// A detection's score is outside [0, 1].
    #[error("detection {det_idx}: score {score} outside [0, 1]")]
    ScoreOutOfRange {
        /// Its index.
        det_idx: usize,
        /// The score.
        score: f64,
    },
    /// A detection names a ground truth the frame does not have.
    #[error("detection {det_idx}: object {object} names no ground truth of its frame")]
    UnknownObject {
        /// Its index.
        det_idx: usize,
        /// The index given.
        object: usize,
    },
    /// A setting is out of its range.
    #[error("{name} = {value}: expected {expected}")]
    Config {
        /// The setting's name, as on the command line.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What it may be.
        expected: &'static str,
    },
    /// Two evaluations with different settings cannot be merged.
    #[error("cannot merge evaluations made with different settings")]
    ConfigMismatch,
}

/// Every rule a frame breaks, in the order [`Frame::new`](crate::Frame::new) checks them (it
/// reports them all, not only the first).
#[derive(Clone, Debug, PartialEq)]
pub struct FrameErrors(pub Vec<MetricsError>);

/// The problems, `; `-separated.
impl std::fmt::Display for FrameErrors {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let errors: Vec<String> = self.0.iter().map(MetricsError::to_string).collect();
        f.write_str(&errors.join("; "))
    }
}

impl std::error::Error for FrameErrors {}

impl IntoIterator for FrameErrors {
    type Item = MetricsError;
    type IntoIter = std::vec::IntoIter<MetricsError>;

    fn into_iter(self) -> Self::IntoIter {
        self.0.into_iter()
    }
}
