//! Sharded studies and evaluations (issue 25): shards merged in any order and grouping give
//! the one run's files byte for byte; incomplete, duplicated and foreign sets are refused by
//! name; a shard rerun gives the same bytes.

use crate::support::{egolab, root, scratch, text};
use std::path::Path;

/// Every file of a report folder but run-info.json (wall-clock figures and, for a merge, the
/// shards it came from), by name.
fn report_files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().unwrap() != "run-info.json")
        .map(|p| {
            (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap())
        })
        .collect();
    files.sort();
    files
}

fn args(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

fn ok(dir: &Path, args: &[&str]) -> String {
    let out = egolab(dir, args);
    let (_, stderr) = text(&out);
    assert!(out.status.success(), "egolab {args:?}: {stderr}");
    stderr
}

fn refused(dir: &Path, args: &[&str]) -> String {
    let out = egolab(dir, args);
    let (_, stderr) = text(&out);
    assert_eq!(out.status.code(), Some(2), "egolab {args:?} should be refused: {stderr}");
    stderr
}

/// Two scenario files (11 episodes between them: the round-robin deal crosses files), two
/// presets and two shapes, a shard count that does not divide the episodes.
const STUDY: [&str; 10] = [
    "study",
    "crossing.toml",
    "cut-in.toml",
    "--episodes",
    "5",
    "--presets",
    "pvrcnn-like,gt-box",
    "--shapes",
    "box,cvc",
    "--quiet",
];

#[test]
fn seven_shards_merged_in_any_order_and_in_stages_are_the_one_run() {
    let dir = scratch("shards");
    for name in ["crossing.toml", "cut-in.toml"] {
        std::fs::copy(root().join("scenarios").join(name), dir.join(name)).unwrap();
    }
    let with = |extra: &[&str]| -> Vec<String> {
        STUDY.iter().chain(extra).map(|s| s.to_string()).collect()
    };
    ok(&dir, &args(&with(&["--out", "whole"])));
    for k in 0..7 {
        let shard = format!("{k}/7");
        let out = format!("s{k}.partial");
        ok(&dir, &args(&with(&["--shard", &shard, "--out", &out])));
    }
    // 10 episodes (5 of each file) dealt round-robin: shards 0-2 hold 2, the others 1.
    let size = |k: usize| std::fs::metadata(dir.join(format!("s{k}.partial"))).unwrap().len();
    assert!(size(0) > size(6), "shard 0 has two episodes, shard 6 one");

    // A shard run again is the same bytes.
    let first = std::fs::read(dir.join("s3.partial")).unwrap();
    ok(&dir, &args(&with(&["--shard", "3/7", "--out", "again.partial", "--jobs", "1"])));
    assert_eq!(first, std::fs::read(dir.join("again.partial")).unwrap());

    let whole = report_files(&dir.join("whole"));
    assert!(whole.iter().any(|(n, _)| n == "results.json") && whole.len() > 10);
    ok(
        &dir,
        &[
            "merge",
            "s5.partial",
            "s2.partial",
            "s0.partial",
            "s6.partial",
            "s3.partial",
            "s1.partial",
            "s4.partial",
            "--out",
            "shuffled",
        ],
    );
    assert!(report_files(&dir.join("shuffled")) == whole, "a shuffled merge is the one run");
    // Two stages: merges of non-adjacent shards, then a merge of merges.
    ok(
        &dir,
        &["merge", "s6.partial", "s1.partial", "s3.partial", "--partial", "--out", "a.partial"],
    );
    ok(&dir, &["merge", "s4.partial", "s0.partial", "--partial", "--out", "b.partial"]);
    ok(&dir, &["merge", "b.partial", "s5.partial", "a.partial", "s2.partial", "--out", "staged"]);
    assert!(report_files(&dir.join("staged")) == whole, "a two-stage merge is the one run");
    let info: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("staged/run-info.json")).unwrap()).unwrap();
    assert_eq!(info["shard_count"], 7);
    assert_eq!(info["shards"][1]["partial"], "a.partial", "the provenance lists each shard's file");

    // An incomplete set names what is missing.
    let e = refused(&dir, &["merge", "s0.partial", "a.partial", "--out", "x"]);
    assert!(e.contains("shards 2, 4, 5 of 7 are missing"), "{e}");
    assert!(!dir.join("x").exists());
    // A shard twice names both files.
    let e = refused(&dir, &["merge", "a.partial", "s3.partial", "--out", "x"]);
    assert!(e.contains("s3.partial: shard 3 of 7 is also in a.partial"), "{e}");
    // A foreign shard: another study (other episodes), another shard count, not a partial.
    let foreign: Vec<String> = STUDY
        .iter()
        .map(|s| if *s == "5" { "4".to_string() } else { s.to_string() })
        .chain(["--shard", "1/7", "--out", "foreign.partial"].map(String::from))
        .collect();
    ok(&dir, &args(&foreign));
    let e = refused(&dir, &["merge", "s0.partial", "foreign.partial", "--out", "x"]);
    assert!(
        e.contains("foreign.partial: not of the same study") && e.contains("4 episodes"),
        "{e}"
    );
    ok(&dir, &args(&with(&["--shard", "1/6", "--out", "six.partial"])));
    let e = refused(&dir, &["merge", "s0.partial", "six.partial", "--out", "x"]);
    assert!(e.contains("6 shards against 7"), "{e}");
    std::fs::write(dir.join("junk.partial"), "{}").unwrap();
    let e = refused(&dir, &["merge", "junk.partial", "--out", "x"]);
    assert!(e.contains("junk.partial: not an egolab study partial"), "{e}");
    // A partial is not replaced by a study's folder, nor a report by a partial.
    let e = refused(&dir, &args(&with(&["--shard", "0/7", "--out", "whole"])));
    assert!(e.contains("whole"), "{e}");
    assert!(!dir.join("x").exists());
}

#[test]
fn evaluation_shards_merge_into_the_whole_document() {
    let dir = scratch("eval-shards");
    ok(&dir, &["run", root().join("scenarios/crossing.toml").to_str().unwrap(), "--out", "run"]);
    let frames = "run/frames.json";
    ok(&dir, &["eval", frames, "--json", "--metrics", "all", "--out", "whole.json"]);
    for k in 0..4 {
        ok(
            &dir,
            &[
                "eval",
                frames,
                "--metrics",
                "all",
                "--shard",
                &format!("{k}/4"),
                "--out",
                &format!("e{k}.partial"),
            ],
        );
    }
    ok(&dir, &["merge", "e3.partial", "e0.partial", "--partial", "--out", "ends.partial"]);
    ok(&dir, &["merge", "e2.partial", "ends.partial", "e1.partial", "--out", "merged.json"]);
    assert_eq!(
        std::fs::read(dir.join("whole.json")).unwrap(),
        std::fs::read(dir.join("merged.json")).unwrap()
    );
    let e = refused(&dir, &["merge", "e0.partial", "e2.partial"]);
    assert!(e.contains("shards [1, 3] of 4 are missing"), "{e}");
    // Other settings are another evaluation.
    ok(&dir, &["eval", frames, "--shard", "1/4", "--out", "egocentric.partial"]);
    let e = refused(&dir, &["merge", "e0.partial", "egocentric.partial"]);
    assert!(
        e.contains("egocentric.partial: not of the same evaluation: different metric settings"),
        "{e}"
    );
}

#[test]
fn a_killed_shard_leaves_nothing_behind() {
    let dir = scratch("shard-killed");
    std::fs::copy(root().join("scenarios/cut-in.toml"), dir.join("cut-in.toml")).unwrap();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_egolab"))
        .args(["study", "cut-in.toml", "--episodes", "200", "--shard", "0/2", "--quiet"])
        .args(["--presets", "pvrcnn-like", "--shapes", "box", "--out", "s0.partial"])
        .current_dir(&dir)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    assert!(child.try_wait().unwrap().is_none(), "100 episodes take longer than 1.5 s");
    let _ = std::process::Command::new("kill").args(["-TERM", &child.id().to_string()]).status();
    assert_eq!(child.wait().unwrap().code(), Some(130), "a signal ends the shard with 130");
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "cut-in.toml")
        .collect();
    assert!(left.is_empty(), "a killed shard left {left:?}");
}
