//! Output paths (issue 16): `--out` never replaces what egolab did not write unless `--force`
//! is said, a folder is published whole, temporaries never outlive their run, and `--out -`
//! writes to standard output. Every command runs under `hostile_input::bounded`'s bounds.

use crate::hostile_input::bounded;
use crate::support::{root, scratch, text};
use std::path::Path;
use std::process::Command;

fn cut_in() -> String {
    root().join("scenarios/cut-in.toml").display().to_string()
}

fn example() -> String {
    root().join("examples/frames.json").display().to_string()
}

/// The names in `dir` that start with a dot: temporaries, or what is left of them.
fn hidden(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect()
}

fn refused(dir: &Path, args: &[&str], wanted: &str) {
    let out = bounded(dir, args);
    let (_, stderr) = text(&out);
    assert_eq!(out.status.code(), Some(2), "egolab {args:?}: {stderr}");
    assert!(stderr.contains(wanted), "egolab {args:?}: {stderr}");
}

#[test]
fn a_study_does_not_replace_a_folder_or_file_it_did_not_write() {
    let dir = scratch("out-study");
    std::fs::create_dir(dir.join("mine")).unwrap();
    std::fs::write(dir.join("mine/notes.txt"), "my notes").unwrap();
    std::fs::write(dir.join("afile"), "my data").unwrap();
    let study = |out: &str, force: bool| {
        let mut args =
            vec!["study", "--episodes", "1", "--presets", "gt-box", "--shapes", "box", "-q"];
        args.extend(["--out", out]);
        if force {
            args.push("--force");
        }
        let scenario = cut_in();
        bounded(&dir, &[&["study", &scenario][..], &args[1..]].concat())
    };
    for (out, wanted) in [
        ("mine", "--out mine: holds notes.txt, which this command does not write"),
        ("afile", "--out afile: is a file, and egolab writes a folder here"),
    ] {
        let run = study(out, false);
        let (_, stderr) = text(&run);
        assert_eq!(run.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains(wanted) && stderr.contains("--force"), "{stderr}");
    }
    assert_eq!(std::fs::read_to_string(dir.join("mine/notes.txt")).unwrap(), "my notes");
    assert_eq!(std::fs::read_to_string(dir.join("afile")).unwrap(), "my data");
    assert!(hidden(&dir).is_empty(), "{:?}", hidden(&dir));
    // Its own earlier report is replaced without --force; another folder with it.
    assert!(study("report", false).status.success());
    std::fs::write(dir.join("report/report.md"), "stale").unwrap();
    assert!(study("report", false).status.success());
    assert_ne!(std::fs::read_to_string(dir.join("report/report.md")).unwrap(), "stale");
    assert!(study("mine", true).status.success());
    assert!(!dir.join("mine/notes.txt").exists() && dir.join("mine/results.json").exists());
    assert!(hidden(&dir).is_empty(), "{:?}", hidden(&dir));
}

#[test]
fn a_file_output_refuses_special_files_links_folders_and_others_files() {
    let dir = scratch("out-file");
    let frames = example();
    assert!(Command::new("mkfifo").arg(dir.join("fifo")).status().unwrap().success());
    std::os::unix::fs::symlink("nowhere", dir.join("dangling")).unwrap();
    std::fs::write(dir.join("theirs.json"), "{\"theirs\": true}").unwrap();
    std::fs::write(dir.join("file"), "x").unwrap();
    let eval = |out: &str| {
        ["eval".to_owned(), frames.clone(), "--json".into(), "--out".into(), out.into()]
    };
    let cases = [
        ("fifo", "--out fifo: is a FIFO, not a regular file"),
        ("/dev/null", "--out /dev/null: is a device, not a regular file"),
        ("dangling", "--out dangling: is a symbolic link"),
        ("theirs.json", "--out theirs.json: exists and is not an output of this command"),
        ("file/m.json", "--out file/m.json: file is not a folder"),
        ("/", "--out /: is not a name to write to"),
        (".", "--out .: is not a name to write to"),
        ("sub/", "--out sub/: is not a name to write to"),
    ];
    for (out, wanted) in cases {
        let args = eval(out);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(&dir, &args, wanted);
    }
    let meta = std::fs::symlink_metadata(dir.join("fifo")).unwrap();
    assert!(std::os::unix::fs::FileTypeExt::is_fifo(&meta.file_type()), "the FIFO is still one");
    assert!(std::os::unix::fs::FileTypeExt::is_char_device(
        &std::fs::metadata("/dev/null").unwrap().file_type()
    ));
    assert!(std::fs::symlink_metadata(dir.join("dangling")).unwrap().file_type().is_symlink());
    assert_eq!(std::fs::read_to_string(dir.join("theirs.json")).unwrap(), "{\"theirs\": true}");
    // The folder egolab writes into is not one that is a file; a missing one is created.
    let out = bounded(&dir, &["eval", &frames, "--json", "--out", "new/m.json"]);
    assert!(out.status.success(), "{}", text(&out).1);
    // Its own earlier output is replaced; with --force the others are, and a device is
    // written into as it is.
    let out = bounded(&dir, &["eval", &frames, "--out", "new/m.json"]);
    assert!(out.status.success(), "{}", text(&out).1);
    assert!(std::fs::read_to_string(dir.join("new/m.json")).unwrap().starts_with("egolab eval "));
    for out in ["theirs.json", "dangling", "/dev/null"] {
        let run = bounded(&dir, &["eval", &frames, "--json", "--out", out, "--force"]);
        assert!(run.status.success(), "{out}: {}", text(&run).1);
    }
    assert!(std::fs::read_to_string(dir.join("theirs.json")).unwrap().contains("egolab.metrics/1"));
    assert!(std::fs::symlink_metadata(dir.join("dangling")).unwrap().file_type().is_file());
    assert!(std::os::unix::fs::FileTypeExt::is_char_device(
        &std::fs::metadata("/dev/null").unwrap().file_type()
    ));
    assert!(hidden(&dir).is_empty(), "{:?}", hidden(&dir));
}

#[test]
fn out_dash_writes_to_standard_output() {
    let dir = scratch("out-dash");
    let frames = example();
    let to_file = bounded(&dir, &["eval", &frames, "--json", "--out", "m.json"]);
    assert!(to_file.status.success());
    let to_stdout = bounded(&dir, &["eval", &frames, "--json", "--out", "-"]);
    assert!(to_stdout.status.success());
    assert_eq!(to_stdout.stdout, std::fs::read(dir.join("m.json")).unwrap());
    assert!(!dir.join("-").exists());
    refused(
        &dir,
        &["check", &cut_in(), "--out", "-"],
        "--out -: standard output carries the check's table",
    );
}

#[test]
fn a_run_folder_is_one_runs_whatever_runs_at_once_and_stale_temporaries_go() {
    let dir = scratch("out-run");
    let scenario = cut_in();
    let run = |out: &str, seed: &str| {
        Command::new(env!("CARGO_BIN_EXE_egolab"))
            .args(["run", &scenario, "--episodes", "1", "--seed", seed, "--out", out])
            .current_dir(&dir)
            .output()
            .unwrap()
    };
    let files = ["frames.json", "metrics.json", "summary.md"];
    let read = |out: &str| files.map(|f| std::fs::read(dir.join(out).join(f)).unwrap());
    assert!(run("seed1", "1").status.success() && run("seed2", "2").status.success());
    let (one, two) = (read("seed1"), read("seed2"));
    assert_ne!(one, two);
    // Leftovers of killed runs (dead process ids) beside the folder, in this scheme and the
    // earlier one, go with the next write; a live process's stay.
    let dead = (4_000_000..).find(|pid| !Path::new(&format!("/proc/{pid}")).exists()).unwrap();
    let alive = std::process::id();
    for name in [
        format!(".both.egolab-tmp-{dead}-0"),
        format!(".both.tmp-{dead}"),
        format!(".both.old-{dead}"),
    ] {
        std::fs::create_dir(dir.join(name)).unwrap();
    }
    std::fs::write(dir.join(format!(".both.egolab-tmp-{alive}-0")), "live").unwrap();
    // Two writers at once: the folder is one run's or the other's, never a mix.
    std::thread::scope(|s| {
        let a = s.spawn(|| run("both", "1"));
        let b = s.spawn(|| run("both", "2"));
        assert!(a.join().unwrap().status.success() && b.join().unwrap().status.success());
    });
    let both = read("both");
    assert!(both == one || both == two, "the folder mixes two runs");
    assert_eq!(hidden(&dir), vec![format!(".both.egolab-tmp-{alive}-0")]);
}

#[test]
fn an_interrupted_run_leaves_nothing_behind() {
    let dir = scratch("out-signal");
    let scenario = cut_in();
    // 12 episodes: long enough to catch the run while it writes its temporary folder.
    let mut child = Command::new(env!("CARGO_BIN_EXE_egolab"))
        .args(["run", &scenario, "--episodes", "12", "--out", "out"])
        .current_dir(&dir)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    while hidden(&dir).is_empty() && started.elapsed().as_secs() < 120 {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    assert!(!hidden(&dir).is_empty(), "the run was not caught writing its temporary folder");
    let _ = Command::new("kill").args(["-TERM", &child.id().to_string()]).status();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "a signal ends the run with 130");
    assert!(!dir.join("out").exists(), "nothing half-written is published");
    assert!(hidden(&dir).is_empty(), "{:?}", hidden(&dir));
}
