//! Pinned Python venvs for the reference oracles, each made on first use under cargo's target
//! folder and reused by later runs. The tests that need one fail, never skip, when it cannot
//! be made.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// A venv: its folder name under target/, the interpreter that makes it, and its pip
/// installs, each a list of exact pins (the oracles' answers must not drift under the
/// tests). An install whose first item is `--no-deps` takes its pins as they are: the
/// packages' declared dependencies would pull what the oracle does not use (CUDA torch).
struct Venv {
    name: &'static str,
    interpreter: &'static str,
    installs: &'static [&'static [&'static str]],
}

/// shapely, jsonschema, mcap, xmlschema, commonroad-io.
const ORACLE: Venv = Venv {
    name: "oracle-venv",
    interpreter: "python3",
    installs: &[&[
        "shapely==2.1.2",
        "numpy==2.3.5",
        "jsonschema==4.25.1",
        "mcap==1.6.0",
        "xmlschema==4.3.2",
        "elementpath==5.1.4",
        "commonroad-io==2026.1",
    ]],
};

/// The Waymo Open Dataset's metrics op (shared/peer-data/PROVENANCE.md): its wheel declares
/// TensorFlow 2.12 but its `metrics_ops.so` loads under 2.13 only; Python 3.11.
const WAYMO: Venv = Venv {
    name: "waymo-venv",
    interpreter: "python3.11",
    installs: &[&["tensorflow-cpu==2.13.0"], &["--no-deps", "waymo-open-dataset-tf-2-12-0==1.6.7"]],
};

/// The `av2` package and `nuscenes-devkit`, with exactly the modules their readers import
/// (`av2.utils.io`, `av2.geometry`, `nuscenes.nuscenes`, `nuscenes.eval`); their full
/// dependency lists bring torch and CUDA.
const DATASETS: Venv = Venv {
    name: "datasets-venv",
    interpreter: "python3",
    installs: &[&[
        "--no-deps",
        "av2==0.3.6",
        "nuscenes-devkit==1.2.0",
        "numpy==2.3.5",
        "pandas==3.0.6",
        "python-dateutil==4.0.0",
        "tzdata==2026.6",
        "pyarrow==26.0.1",
        "scipy==1.17.1",
        "pyquaternion==0.9.9",
        "universal_pathlib==0.2.6",
        "fsspec==2025.10.0",
        "opencv-python-headless==4.10.0.84",
        "matplotlib==3.10.8",
        "contourpy==1.3.3",
        "cycler==0.12.1",
        "fonttools==4.69.1",
        "kiwisolver==1.5.1",
        "packaging==26.4",
        "pillow==13.0.0",
        "pyparsing==3.3.4",
        "scikit-learn==1.7.2",
        "joblib==1.5.2",
        "threadpoolctl==3.6.0",
        "cachetools==6.2.1",
        "tqdm==4.67.1",
    ]],
};

/// The oracle venv's python (shapely, jsonschema, mcap, xmlschema, commonroad-io).
pub fn python() -> PathBuf {
    static PYTHON: OnceLock<PathBuf> = OnceLock::new();
    PYTHON.get_or_init(|| make(&ORACLE)).clone()
}

/// The python of the Waymo metrics op's venv.
pub fn waymo_python() -> PathBuf {
    static PYTHON: OnceLock<PathBuf> = OnceLock::new();
    PYTHON.get_or_init(|| make(&WAYMO)).clone()
}

/// The python of the `av2` and `nuscenes-devkit` venv.
pub fn datasets_python() -> PathBuf {
    static PYTHON: OnceLock<PathBuf> = OnceLock::new();
    PYTHON.get_or_init(|| make(&DATASETS)).clone()
}

/// The venv's python, installing it once per build folder (and once per process).
fn make(spec: &Venv) -> PathBuf {
    let target = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .parent()
        .expect("tmp dir is inside target")
        .to_path_buf();
    let venv = target.join(spec.name);
    let python = venv.join("bin").join("python");
    let stamp = venv.join("egolab-requirements.txt");
    let wanted = format!(
        "{}\n{}",
        spec.interpreter,
        spec.installs.iter().map(|i| i.join(" ")).collect::<Vec<_>>().join("\n")
    );
    if std::fs::read_to_string(&stamp).is_ok_and(|s| s == wanted) {
        return python;
    }
    // Another test binary may be building it: take a lock folder, waiting for it.
    let lock = target.join(format!("{}.lock", spec.name));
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
        run(Command::new(spec.interpreter).args(["-m", "venv"]).arg(&venv))?;
        for install in spec.installs {
            run(Command::new(&python)
                .args(["-m", "pip", "install", "--quiet", "--disable-pip-version-check"])
                .args(*install))?;
        }
        std::fs::write(&stamp, &wanted).map_err(|e| e.to_string())
    })();
    let _ = std::fs::remove_dir(&lock);
    if let Err(e) = result {
        panic!("cannot set up the Python venv at {}: {e}", venv.display());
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
