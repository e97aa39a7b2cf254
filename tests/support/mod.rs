//! Helpers: a scratch folder and a command for the built binary, and the pinned Python venv.

pub mod python;
pub mod splitmix;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

/// A fresh, empty folder under cargo's scratch space for integration tests.
pub fn scratch(name: &str) -> PathBuf {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let dir =
        Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("{name}-{}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The repository root.
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Runs `egolab` with `args` in `dir`.
pub fn egolab(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_egolab"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary runs")
}

/// stdout and stderr as text.
pub fn text(out: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The recorded files (`EGOLAB_REAL_SCENARIOS`, default `../shared/real-scenarios`); `None`
/// (after saying so) when the folder is absent, a failure with `EGOLAB_REQUIRE_REAL=1`.
pub fn real_scenarios() -> Option<Vec<PathBuf>> {
    let dir = std::env::var_os("EGOLAB_REAL_SCENARIOS")
        .map_or_else(|| root().join("../shared/real-scenarios"), PathBuf::from);
    if !dir.is_dir() {
        assert!(
            std::env::var("EGOLAB_REQUIRE_REAL").as_deref() != Ok("1"),
            "EGOLAB_REQUIRE_REAL=1 but {} is not a folder (set EGOLAB_REAL_SCENARIOS)",
            dir.display()
        );
        eprintln!(
            "skipping: no recorded scenarios at {} (set EGOLAB_REAL_SCENARIOS)",
            dir.display()
        );
        return None;
    }
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "xml"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no .xml files in {}", dir.display());
    Some(files)
}
