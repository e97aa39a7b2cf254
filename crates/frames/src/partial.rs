//! An evaluation split into shards by frame ranges: shard `K` of `N` evaluates frames
//! `[K n / N, (K + 1) n / N)` of the `n` in its input into an [`EvalPartial`]; partials merge in
//! any order and grouping, and all of them give the evaluation of the whole input, bit for
//! bit (each range's [`Evaluator`] is appended to the one before it, as `egolab eval` appends
//! frames).
//!
//! # Choices
//! Ranges are contiguous (the accumulators merge by appending, so a range can only follow
//! the range before it); a partial holds one evaluator per run of adjacent ranges and
//! coalesces runs as they meet. Its [`EvalDefinition`] is the input (as named, its SHA-256
//! and frame count), the settings and the shard count: partials of different definitions do
//! not merge. Stored as `egolab.eval-partial/1`: a magic line, then postcard.

use crate::Evaluator;
use std::collections::BTreeSet;
use std::ops::Range;

/// The first bytes of an evaluation's partial file.
pub const EVAL_MAGIC: &[u8] =
    b"egolab.eval-partial/1: a shard of egolab eval, read by egolab merge\n";

/// What decides an evaluation's results: its shards share it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EvalDefinition {
    /// egolab's version.
    pub egolab: String,
    /// The input as named (a frames file, or a data set's files).
    pub source: String,
    /// SHA-256 of the input's bytes, lowercase hex.
    pub sha256: String,
    /// Frames in the input.
    pub frames: u64,
    /// How many shards the evaluation is split into.
    pub shards: u32,
}

impl EvalDefinition {
    /// The frames of shard `index`.
    pub fn range(&self, index: u32) -> Range<u64> {
        let at = |k: u32| self.frames * u64::from(k) / u64::from(self.shards);
        at(index)..at(index + 1)
    }
}

/// Some shards of an evaluation.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct EvalPartial {
    definition: EvalDefinition,
    shards: BTreeSet<u32>,
    /// Runs of adjacent ranges, by first frame: `(first frame, evaluation of the run)`.
    runs: Vec<(u64, Evaluator)>,
}

/// Why evaluation partials do not merge.
#[derive(Debug, PartialEq, Eq, thiserror::Error)]
pub enum EvalMergeError {
    /// Of another evaluation.
    #[error("not of the same evaluation: {0}")]
    Foreign(String),
    /// A shard twice.
    #[error("shard {shard} of {count} is there twice")]
    Duplicate {
        /// The shard.
        shard: u32,
        /// Of how many.
        count: u32,
    },
    /// Shards missing.
    #[error("shards {missing:?} of {count} are missing (shards are numbered from 0)")]
    Missing {
        /// The missing shards.
        missing: Vec<u32>,
        /// Of how many.
        count: u32,
    },
}

/// Why a partial file (an evaluation's or a study's) cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum PartialError {
    /// Not a partial of this kind.
    #[error("not an egolab {kind} partial ({writer} writes them)")]
    NotPartial {
        /// "evaluation", "study".
        kind: &'static str,
        /// The command that writes them.
        writer: &'static str,
    },
    /// Damaged or of another layout.
    #[error("a damaged partial ({0})")]
    Damaged(String),
}

/// A partial file's bytes: its magic line, then `value` in postcard (floats stored whole).
pub fn partial_bytes<T: serde::Serialize>(magic: &[u8], value: &T) -> Vec<u8> {
    let mut bytes = magic.to_vec();
    postcard::to_io(value, &mut bytes).expect("writing to memory");
    bytes
}

/// A partial file's value, when `bytes` begin with `magic` and hold one value exactly.
pub fn read_partial<T: serde::de::DeserializeOwned>(
    bytes: &[u8],
    magic: &[u8],
    (kind, writer): (&'static str, &'static str),
) -> Result<T, PartialError> {
    let body = bytes.strip_prefix(magic).ok_or(PartialError::NotPartial { kind, writer })?;
    let (value, rest): (T, &[u8]) =
        postcard::take_from_bytes(body).map_err(|e| PartialError::Damaged(e.to_string()))?;
    if !rest.is_empty() {
        return Err(PartialError::Damaged(format!("{} bytes after its end", rest.len())));
    }
    Ok(value)
}

impl EvalPartial {
    /// Shard `index`'s partial: `evaluator` holds exactly the frames of its range.
    pub fn new(definition: EvalDefinition, index: u32, evaluator: Evaluator) -> EvalPartial {
        let range = definition.range(index);
        assert_eq!(evaluator.frames(), range.end - range.start, "the shard's frames");
        EvalPartial {
            definition,
            shards: BTreeSet::from([index]),
            runs: vec![(range.start, evaluator)],
        }
    }

    /// The evaluation it is of.
    pub fn definition(&self) -> &EvalDefinition {
        &self.definition
    }

    /// The shards it holds.
    pub fn shards(&self) -> &BTreeSet<u32> {
        &self.shards
    }

    /// Both partials' shards in one; refuses another evaluation's and a shard held twice.
    pub fn merge(mut self, other: EvalPartial) -> Result<EvalPartial, EvalMergeError> {
        let (mine, theirs) = (&self.definition, &other.definition);
        if mine != theirs {
            return Err(EvalMergeError::Foreign(format!(
                "{} ({} frames, {}) against {} ({} frames, {}), {} against {} shards",
                theirs.source,
                theirs.frames,
                &theirs.sha256[..theirs.sha256.len().min(12)],
                mine.source,
                mine.frames,
                &mine.sha256[..mine.sha256.len().min(12)],
                theirs.shards,
                mine.shards
            )));
        }
        if let Some(&shard) = self.shards.intersection(&other.shards).next() {
            return Err(EvalMergeError::Duplicate { shard, count: self.definition.shards });
        }
        let settings = |p: &EvalPartial| p.runs.first().map(|(_, e)| e.empty());
        if let (Some(mut a), Some(b)) = (settings(&self), settings(&other))
            && a.merge(&b).is_err()
        {
            return Err(EvalMergeError::Foreign("different metric settings".to_owned()));
        }
        self.shards.extend(other.shards);
        let mut runs = std::mem::take(&mut self.runs);
        runs.extend(other.runs);
        // Empty runs (a shard of no frames) first at their place, so that they join.
        runs.sort_by_key(|(start, e)| (*start, *start + e.frames()));
        for (start, evaluator) in runs {
            match self.runs.last_mut() {
                Some((first, run)) if *first + run.frames() == start => {
                    run.merge(&evaluator).expect("settings compared above");
                }
                _ => self.runs.push((start, evaluator)),
            }
        }
        Ok(self)
    }

    /// The whole evaluation, when every shard is here.
    pub fn finish(mut self) -> Result<Evaluator, EvalMergeError> {
        let count = self.definition.shards;
        let missing: Vec<u32> = (0..count).filter(|k| !self.shards.contains(k)).collect();
        if !missing.is_empty() {
            return Err(EvalMergeError::Missing { missing, count });
        }
        assert_eq!(self.runs.len(), 1, "every range present makes one run");
        Ok(self.runs.remove(0).1)
    }

    /// The partial file's bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        partial_bytes(EVAL_MAGIC, self)
    }

    /// A partial file's bytes read.
    pub fn from_bytes(bytes: &[u8]) -> Result<EvalPartial, PartialError> {
        read_partial(bytes, EVAL_MAGIC, ("evaluation", "egolab eval --shard"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn definition(frames: u64, shards: u32) -> EvalDefinition {
        EvalDefinition {
            egolab: "0".into(),
            source: "f.json".into(),
            sha256: "ab".into(),
            frames,
            shards,
        }
    }

    #[test]
    fn ranges_cover_the_frames_once_in_order() {
        // 10 frames in 4 shards: 10k/4 rounded down = 0, 2, 5, 7, 10.
        let d = definition(10, 4);
        let ranges: Vec<_> = (0..4).map(|k| d.range(k)).collect();
        assert_eq!(ranges, vec![0..2, 2..5, 5..7, 7..10]);
        // Fewer frames than shards: some ranges are empty.
        let d = definition(2, 3);
        assert_eq!((0..3).map(|k| d.range(k)).collect::<Vec<_>>(), vec![0..0, 0..1, 1..2]);
    }
}
