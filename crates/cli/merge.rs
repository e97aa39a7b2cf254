//! `egolab merge`: the partials of a sharded study or evaluation put back together, in any
//! order and grouping, each problem naming its file.

use crate::args::MergeArgs;
use crate::exit::{self, BadInput};
use crate::output::{self, Target};
use anyhow::Context;
use egolab_frames::{EVAL_MAGIC, EvalPartial};
use egolab_study::correlation::Partial;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::time::Instant;

fn bad(message: String, hint: &str) -> anyhow::Error {
    BadInput { message, details: vec![], hint: Some(hint.to_owned()) }.into()
}

/// What the two kinds of partial share.
trait Shards: Sized {
    /// What writes this kind.
    const WRITER: &'static str;
    fn read(bytes: &[u8]) -> Result<Self, String>;
    fn shards(&self) -> &BTreeSet<u32>;
    fn count(&self) -> u32;
    fn merge(self, other: Self) -> Result<Self, String>;
    fn to_bytes(&self) -> Vec<u8>;
}

impl Shards for Partial {
    const WRITER: &'static str = "egolab study --shard";
    fn read(bytes: &[u8]) -> Result<Self, String> {
        Partial::from_bytes(bytes).map_err(|e| e.to_string())
    }
    fn shards(&self) -> &BTreeSet<u32> {
        Partial::shards(self)
    }
    fn count(&self) -> u32 {
        self.definition().shards
    }
    fn merge(self, other: Self) -> Result<Self, String> {
        Partial::merge(self, other).map_err(|e| e.to_string())
    }
    fn to_bytes(&self) -> Vec<u8> {
        Partial::to_bytes(self)
    }
}

impl Shards for EvalPartial {
    const WRITER: &'static str = "egolab eval --shard";
    fn read(bytes: &[u8]) -> Result<Self, String> {
        EvalPartial::from_bytes(bytes).map_err(|e| e.to_string())
    }
    fn shards(&self) -> &BTreeSet<u32> {
        EvalPartial::shards(self)
    }
    fn count(&self) -> u32 {
        self.definition().shards
    }
    fn merge(self, other: Self) -> Result<Self, String> {
        EvalPartial::merge(self, other).map_err(|e| e.to_string())
    }
    fn to_bytes(&self) -> Vec<u8> {
        EvalPartial::to_bytes(self)
    }
}

/// "0-3, 5": shards as ranges.
fn shard_list(shards: &BTreeSet<u32>) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut iter = shards.iter().copied().peekable();
    while let Some(start) = iter.next() {
        let mut end = start;
        while iter.peek() == Some(&(end + 1)) {
            end = iter.next().expect("peeked");
        }
        parts.push(if start == end { start.to_string() } else { format!("{start}-{end}") });
    }
    parts.join(", ")
}

/// Every file read and merged into one; which file brought each shard.
fn merge_all<P: Shards>(paths: &[PathBuf]) -> anyhow::Result<(P, BTreeMap<u32, PathBuf>)> {
    let mut merged: Option<P> = None;
    let mut from: BTreeMap<u32, PathBuf> = BTreeMap::new();
    for path in paths {
        let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
        let partial = P::read(&bytes).map_err(|e| {
            bad(format!("{}: {e}", path.display()), &format!("give the files {} wrote", P::WRITER))
        })?;
        for &shard in partial.shards() {
            if let Some(other) = from.get(&shard) {
                return Err(bad(
                    format!(
                        "{}: shard {shard} of {} is also in {}",
                        path.display(),
                        partial.count(),
                        other.display()
                    ),
                    "give each shard once",
                ));
            }
        }
        let shards: Vec<u32> = partial.shards().iter().copied().collect();
        merged = Some(match merged {
            None => partial,
            Some(all) => all.merge(partial).map_err(|e| {
                let first = from.values().next().map_or(Path::new("?"), |p| p.as_path());
                bad(
                    format!("{}: {e} (the second is {}'s)", path.display(), first.display()),
                    "merge only the shards of one run: same inputs, settings and egolab",
                )
            })?,
        });
        from.extend(shards.into_iter().map(|s| (s, path.clone())));
    }
    Ok((merged.expect("clap requires a partial"), from))
}

/// The partials as a merged partial file (`--partial`).
fn write_partial<P: Shards>(
    args: &MergeArgs,
    merged: &P,
    kind: output::FileKind,
) -> anyhow::Result<u8> {
    let out = args.out.clone().ok_or_else(|| {
        bad("egolab merge --partial needs --out FILE".into(), "name the merged partial's file")
    })?;
    let target = Target { flag: "--out", path: &out, kind, force: args.force };
    target.check_file()?;
    output::emit(Some(target), |w| w.write_all(&merged.to_bytes()))?;
    eprintln!(
        "egolab: merged shards {} of {} into {}",
        shard_list(merged.shards()),
        merged.count(),
        out.display()
    );
    Ok(exit::OK)
}

fn missing_hint(
    e: impl std::fmt::Display,
    from: &BTreeMap<u32, PathBuf>,
    writer: &str,
) -> anyhow::Error {
    bad(
        format!(
            "{e}: the partials given hold shards {}",
            shard_list(&from.keys().copied().collect())
        ),
        &format!(
            "run the missing shards with {writer} K/N, or write this merge as a stage with --partial"
        ),
    )
}

pub fn merge(args: &MergeArgs) -> anyhow::Result<u8> {
    let first = std::fs::read(&args.partials[0])
        .with_context(|| format!("reading {}", args.partials[0].display()))?;
    if first.starts_with(EVAL_MAGIC) { merge_evaluations(args) } else { merge_studies(args) }
}

fn merge_studies(args: &MergeArgs) -> anyhow::Result<u8> {
    let started = Instant::now();
    let (merged, from) = merge_all::<Partial>(&args.partials)?;
    if args.partial {
        return write_partial(args, &merged, output::PARTIAL);
    }
    let name = merged.definition().scenarios[0].name.clone();
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| crate::study::default_folder(&name, merged.definition().closed_loop));
    let folder = Target { flag: "--out", path: &out, kind: output::STUDY, force: args.force };
    folder.check_folder()?;
    let count = merged.count();
    let study = merged.finish().map_err(|e| missing_hint(e, &from, Partial::WRITER))?;
    let shards: Vec<serde_json::Value> = from
        .iter()
        .map(|(shard, path)| serde_json::json!({"shard": shard, "partial": path.display().to_string()}))
        .collect();
    // The merge's own provenance: which file gave which shard (results.json is the one run's).
    let info = serde_json::json!({
        "episodes": study.episodes,
        "merge_elapsed_s": started.elapsed().as_secs_f64(),
        "merged_from": args.partials.len(),
        "pair_times": study.pair_times(),
        "shard_count": count,
        "shards": shards,
    });
    let written = crate::study::write_report(&study, &folder, info)?;
    eprintln!(
        "egolab: merged {count} shards ({} episodes) from {} partials: wrote {written} files to {}",
        study.episodes,
        args.partials.len(),
        out.display()
    );
    Ok(exit::OK)
}

fn merge_evaluations(args: &MergeArgs) -> anyhow::Result<u8> {
    let (merged, from) = merge_all::<EvalPartial>(&args.partials)?;
    if args.partial {
        return write_partial(args, &merged, output::EVAL_PARTIAL);
    }
    let target = output::eval_out(args.out.as_deref(), args.force)?;
    let count = merged.count();
    let evaluator = merged.finish().map_err(|e| missing_hint(e, &from, EvalPartial::WRITER))?;
    output::emit(target, |out| evaluator.results().write_json(out))?;
    if let Some(path) = &args.out {
        eprintln!(
            "egolab: merged {count} shards ({} frames): wrote {}",
            evaluator.frames(),
            path.display()
        );
    }
    Ok(exit::OK)
}
