//! `egolab starpoly train` and `eval`: a model trained from the simulator, checkpointed, read
//! back and scored, and bad input refused.

use crate::support::{egolab, root, scratch, text};

/// Two training episodes and one held out of the cut-in scene: about 60 samples, seconds.
fn tiny_training(dir: &std::path::Path, out: &str, extra: &[&str]) -> std::process::Output {
    let scenario = root().join("scenarios/cut-in.toml");
    let mut args = vec![
        "starpoly",
        "train",
        "--scenarios",
        scenario.to_str().unwrap(),
        "--preset",
        "pvrcnn-like",
        "--episodes",
        "2",
        "--validation-episodes",
        "1",
        "--epochs",
        "2",
        "--points",
        "32",
        "--encoder",
        "8,16",
        "--hidden",
        "16",
        "--out",
        out,
        "-q",
    ];
    args.extend(extra);
    egolab(dir, &args)
}

#[test]
fn training_writes_weights_and_a_curve_that_eval_reads() {
    let dir = scratch("starpoly-train");
    let out = tiny_training(&dir, "model.safetensors", &["--report", "training"]);
    let (_, stderr) = text(&out);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("trained 2 epochs"), "{stderr}");
    // The curve: a header and epochs 0 (untrained), 1 and 2.
    let curve = std::fs::read_to_string(dir.join("training/curve.csv")).unwrap();
    assert_eq!(curve.lines().count(), 4, "{curve}");
    assert!(curve.starts_with("epoch,train_loss,"), "{curve}");
    let report = std::fs::read_to_string(dir.join("training/report.md")).unwrap();
    assert!(report.contains("encoder [8, 16]"), "{report}");
    // The same command again gives the same weights (and may replace its own output).
    let first = std::fs::read(dir.join("model.safetensors")).unwrap();
    let again = tiny_training(&dir, "model.safetensors", &[]);
    assert!(again.status.success(), "{}", text(&again).1);
    assert_eq!(std::fs::read(dir.join("model.safetensors")).unwrap(), first);
    // eval reads it and reports the boxes' losses beside its own.
    let scenario = root().join("scenarios/cut-in.toml");
    let eval = egolab(
        &dir,
        &[
            "starpoly",
            "eval",
            "--model",
            "model.safetensors",
            "--scenarios",
            scenario.to_str().unwrap(),
            "--episodes",
            "1",
            "-q",
        ],
    );
    let (stdout, stderr) = text(&eval);
    assert!(eval.status.success(), "{stderr}");
    assert!(
        stdout.contains("| detection box |") && stdout.contains("| model.safetensors |"),
        "{stdout}"
    );
}

#[test]
fn bad_models_and_foreign_outputs_are_refused() {
    let dir = scratch("starpoly-bad");
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    let out = tiny_training(&dir, "notes.txt", &[]);
    let (_, stderr) = text(&out);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("--out notes.txt") && stderr.contains("did not write"), "{stderr}");
    assert_eq!(std::fs::read_to_string(dir.join("notes.txt")).unwrap(), "mine");
    let eval = egolab(&dir, &["starpoly", "eval", "--model", "notes.txt", "--episodes", "1"]);
    let (_, stderr) = text(&eval);
    assert_eq!(eval.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("notes.txt") && stderr.contains("safetensors"), "{stderr}");
    let sizes = egolab(&dir, &["starpoly", "train", "--encoder", "0", "--out", "m.safetensors"]);
    assert_eq!(sizes.status.code(), Some(2), "{}", text(&sizes).1);
    // A preset that does not exist is bad input (2), named, not a bug (3); nothing is written.
    let scenario = root().join("scenarios/cut-in.toml");
    let preset = egolab(
        &dir,
        &[
            "starpoly",
            "train",
            "--scenarios",
            scenario.to_str().unwrap(),
            "--preset",
            "nope",
            "--episodes",
            "1",
            "--out",
            "m.safetensors",
        ],
    );
    let (_, stderr) = text(&preset);
    assert_eq!(preset.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("nope") && !stderr.contains("a bug in egolab"), "{stderr}");
    assert!(!dir.join("m.safetensors").exists());
}
