//! A pinned Python venv for the reference oracles, made on first use under cargo's target
//! folder. The tests that need it fail, never skip, when it cannot be made.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// Exact versions: the oracles' answers must not drift under the tests.
const REQUIREMENTS: &[&str] = &[
    "shapely==2.1.2",
    "numpy==2.3.5",
    "jsonschema==4.25.1",
    "mcap==1.6.0",
    "xmlschema==4.3.2",
    "elementpath==5.1.4",
    "commonroad-io==2026.1",
];

/// The venv's python, installing it once per build folder (and once per process).
pub fn python() -> PathBuf {
    static PYTHON: OnceLock<PathBuf> = OnceLock::new();
    PYTHON.get_or_init(make_venv).clone()
}

fn make_venv() -> PathBuf {
    let target = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .parent()
        .expect("tmp dir is inside target")
        .to_path_buf();
    let venv = target.join("oracle-venv");
    let python = venv.join("bin").join("python");
    let stamp = venv.join("egolab-requirements.txt");
    let wanted = REQUIREMENTS.join("\n");
    if std::fs::read_to_string(&stamp).is_ok_and(|s| s == wanted) {
        return python;
    }
    // Another test binary may be building it: take a lock folder, waiting for it.
    let lock = target.join("oracle-venv.lock");
    let mut waited = 0;
    while std::fs::create_dir(&lock).is_err() {
        if std::fs::read_to_string(&stamp).is_ok_and(|s| s == wanted) {
            return python;
        }
        std::thread::sleep(std::time::Duration::from_millis(500));
        waited += 1;
        assert!(waited < 1200, "timed out waiting for {} (remove it if stale)", lock.display());
    }
    let result = (|| {
        let _ = std::fs::remove_dir_all(&venv);
        run(Command::new("python3").args(["-m", "venv"]).arg(&venv))?;
        run(Command::new(&python)
            .args(["-m", "pip", "install", "--quiet", "--disable-pip-version-check"])
            .args(REQUIREMENTS))?;
        std::fs::write(&stamp, &wanted).map_err(|e| e.to_string())
    })();
    let _ = std::fs::remove_dir(&lock);
    if let Err(e) = result {
        panic!("cannot set up the Python oracle venv at {}: {e}", venv.display());
    }
    python
}

fn run(cmd: &mut Command) -> Result<(), String> {
    let out = cmd.output().map_err(|e| format!("{cmd:?}: {e}"))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(format!("{cmd:?} failed: {}", String::from_utf8_lossy(&out.stderr)))
    }
}
