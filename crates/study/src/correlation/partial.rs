//! A study split into shards: each runs some of the study's episodes and keeps their results
//! as a [`Partial`]; partials merge in any order and grouping, and all of a study's shards
//! together give the [`Study`] one run gives, bit for bit.
//!
//! # Choices
//! - The work is the list of (scenario, episode) in input order; shard `K` of `N` takes the
//!   items whose place in it is `K` modulo `N`, so shards are balanced across scenarios of
//!   different lengths. Each episode's randomness is keyed by its scenario's seed and its
//!   episode number (as in one run), never by the shard.
//! - A partial keeps each episode's results, not their sum: the study's accumulators merge
//!   in episode order and some of their sums are plain floats, so folding the episodes in
//!   the one run's order is what makes any grouping of merges give the same bits.
//! - A partial is `egolab.study-partial/1`: a magic line, then postcard (serde, floats
//!   stored whole; `egolab_frames::partial_bytes`). Its [`Definition`] is everything that decides the results (the
//!   scenarios' paths, hashes, seeds and episodes, the presets read, the configurations, the
//!   options, the shard count, egolab's version); partials of different definitions do not
//!   merge.

use super::{
    EpisodeOut, Fold, PresetOrigin, Provenance, Study, StudyInput, StudyOptions, prepare, run_file,
};
use crate::correlation::Configuration;
use crate::error::RunError;
pub use egolab_frames::PartialError;
use std::collections::BTreeSet;

/// The first bytes of a partial file.
pub const MAGIC: &[u8] = b"egolab.study-partial/1: a shard of egolab study, read by egolab merge\n";

/// Shard `index` of `count` (`index` from 0).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// Which, from 0.
    pub index: u32,
    /// How many.
    pub count: u32,
}

impl std::str::FromStr for Shard {
    type Err = String;

    /// `K/N`, `0 <= K < N`.
    fn from_str(text: &str) -> Result<Shard, String> {
        let (k, n) = text
            .split_once('/')
            .ok_or_else(|| format!("{text:?} is not K/N (shard K of N, K from 0)"))?;
        let k: u32 = k.trim().parse().map_err(|_| format!("{text:?}: K is not a whole number"))?;
        let n: u32 = n.trim().parse().map_err(|_| format!("{text:?}: N is not a whole number"))?;
        if n == 0 || k >= n {
            return Err(format!("{text:?}: expected 0 <= K < N (shards are numbered from 0)"));
        }
        Ok(Shard { index: k, count: n })
    }
}

/// Everything that decides a study's results: shards of one study share it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Definition {
    /// egolab's version.
    pub egolab: String,
    /// The scenarios, in order, with their hashes, seeds and episodes.
    pub scenarios: Vec<Provenance>,
    /// The presets read.
    pub presets: Vec<PresetOrigin>,
    /// The configurations, the primary first.
    pub configurations: Vec<Configuration>,
    /// Every per-pair record kept.
    pub records: bool,
    /// The closed-loop drives too.
    pub closed_loop: bool,
    /// How many shards the study is split into.
    pub shards: u32,
}

impl Definition {
    /// What differs from `other`, said for a person, this one's first (`None`: the same
    /// study).
    pub fn difference(&self, other: &Definition) -> Option<String> {
        if self.egolab != other.egolab {
            return Some(format!("egolab {} against {}", self.egolab, other.egolab));
        }
        if self.shards != other.shards {
            return Some(format!("{} shards against {}", self.shards, other.shards));
        }
        if self.scenarios != other.scenarios {
            let said = |s: &[Provenance]| {
                s.iter()
                    .map(|p| {
                        let hash = p.sha256.as_deref().map_or("no hash", |h| &h[..h.len().min(12)]);
                        format!("{} ({hash}, seed {}, {} episodes)", p.path, p.seed, p.episodes)
                    })
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            return Some(format!(
                "scenarios {} against {}",
                said(&self.scenarios),
                said(&other.scenarios)
            ));
        }
        if self.configurations != other.configurations {
            let said = |c: &[Configuration]| {
                c.iter().map(Configuration::name).collect::<Vec<_>>().join(", ")
            };
            return Some(format!(
                "configurations {} against {}",
                said(&self.configurations),
                said(&other.configurations)
            ));
        }
        if self.presets != other.presets {
            return Some("presets read from different files".to_owned());
        }
        if (self.records, self.closed_loop) != (other.records, other.closed_loop) {
            return Some("different --records or --closed-loop".to_owned());
        }
        None
    }
}

/// Some shards of a study: their episodes' results.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Partial {
    definition: Definition,
    shards: BTreeSet<u32>,
    /// By (scenario, episode).
    episodes: Vec<EpisodeOut>,
}

/// Why partials do not merge into a study.
#[derive(Debug, PartialEq, Eq, thiserror::Error)]
pub enum MergeError {
    /// Of another study.
    #[error("not of the same study: {0}")]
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
    #[error("shards {} of {count} are missing (shards are numbered from 0)", list(.missing))]
    Missing {
        /// The missing shards.
        missing: Vec<u32>,
        /// Of how many.
        count: u32,
    },
}

fn list(shards: &[u32]) -> String {
    let shown: Vec<String> = shards.iter().take(20).map(u32::to_string).collect();
    let more = shards.len().saturating_sub(20);
    if more > 0 { format!("{} and {more} more", shown.join(", ")) } else { shown.join(", ") }
}

/// Shard `shard` of the study of `inputs`: only its episodes, simulated and scored.
pub fn study_shard(
    inputs: &[StudyInput<'_>],
    options: StudyOptions<'_>,
    shard: Shard,
) -> Result<Partial, RunError> {
    let prepared = prepare(inputs, &options)?;
    let keep = |place: u64| place % u64::from(shard.count) == u64::from(shard.index);
    let mut episodes = Vec::new();
    let mut first = 0;
    for (scenario, work) in prepared.files.iter().enumerate() {
        episodes.extend(run_file(scenario, work, &options, (first, &keep))?);
        first += work.episodes;
    }
    Ok(Partial {
        definition: Definition {
            egolab: env!("CARGO_PKG_VERSION").to_owned(),
            scenarios: prepared.scenarios,
            presets: prepared.presets,
            configurations: options.configurations.to_vec(),
            records: options.records,
            closed_loop: options.closed_loop,
            shards: shard.count,
        },
        shards: BTreeSet::from([shard.index]),
        episodes,
    })
}

impl Partial {
    /// The study it is of.
    pub fn definition(&self) -> &Definition {
        &self.definition
    }

    /// The shards it holds.
    pub fn shards(&self) -> &BTreeSet<u32> {
        &self.shards
    }

    /// Episodes it holds.
    pub fn episodes(&self) -> usize {
        self.episodes.len()
    }

    /// Both partials' shards in one; refuses another study's and a shard held twice.
    pub fn merge(mut self, other: Partial) -> Result<Partial, MergeError> {
        if let Some(difference) = other.definition.difference(&self.definition) {
            return Err(MergeError::Foreign(difference));
        }
        if let Some(&shard) = self.shards.intersection(&other.shards).next() {
            return Err(MergeError::Duplicate { shard, count: self.definition.shards });
        }
        self.shards.extend(other.shards);
        self.episodes.extend(other.episodes);
        self.episodes.sort_by_key(|e| (e.scenario, e.episode));
        Ok(self)
    }

    /// The study, when every shard is here: its episodes folded in the one run's order.
    pub fn finish(self) -> Result<Study, MergeError> {
        let count = self.definition.shards;
        let missing: Vec<u32> = (0..count).filter(|k| !self.shards.contains(k)).collect();
        if !missing.is_empty() {
            return Err(MergeError::Missing { missing, count });
        }
        let d = self.definition;
        let mut fold = Fold::new(&d.configurations, d.closed_loop);
        for out in self.episodes {
            fold.add(out);
        }
        Ok(fold.finish(d.scenarios, d.presets, d.configurations))
    }

    /// The partial file's bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        egolab_frames::partial_bytes(MAGIC, self)
    }

    /// A partial file's bytes read.
    pub fn from_bytes(bytes: &[u8]) -> Result<Partial, PartialError> {
        egolab_frames::read_partial(bytes, MAGIC, ("study", "egolab study --shard"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_are_k_of_n_from_zero() {
        assert_eq!("2/7".parse::<Shard>(), Ok(Shard { index: 2, count: 7 }));
        assert!("7/7".parse::<Shard>().unwrap_err().contains("0 <= K < N"));
        assert!("0/0".parse::<Shard>().is_err());
        assert!("3".parse::<Shard>().unwrap_err().contains("K/N"));
        assert!("a/2".parse::<Shard>().unwrap_err().contains("K is not"));
    }

    #[test]
    fn missing_shards_are_listed() {
        let e = MergeError::Missing { missing: vec![1, 4], count: 7 };
        assert_eq!(e.to_string(), "shards 1, 4 of 7 are missing (shards are numbered from 0)");
    }

    #[test]
    fn other_bytes_are_not_a_partial() {
        assert!(matches!(Partial::from_bytes(b"{}"), Err(PartialError::NotPartial { .. })));
        let mut cut = MAGIC.to_vec();
        cut.extend_from_slice(&[7, 1, 2]);
        assert!(matches!(Partial::from_bytes(&cut), Err(PartialError::Damaged(_))));
    }
}
