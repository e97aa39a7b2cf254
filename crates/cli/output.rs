//! Where results go: standard output, a file or a folder. A file or folder is published whole
//! by one rename, so a reader sees the old one or the new one; and `--out` never replaces
//! what egolab did not write unless the user says `--force` (docs/limits.md, "Output paths").
//!
//! What counts as egolab's own: a file whose first 4 KiB carry the mark of that output (its
//! format name, title or generator line), or a folder of plain files named as that command
//! names its files. Chosen over a marker file so that the committed reports, written before
//! this rule, are recognised as they are.

use crate::exit::BadInput;
use anyhow::Context;
use std::ffi::OsString;
use std::fs::Metadata;
use std::io::{BufWriter, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

/// A file a command writes: earlier outputs carry one of these marks in their first 4 KiB.
#[derive(Clone, Copy, Debug)]
pub struct FileKind(&'static [&'static [u8]]);

/// A folder a command writes: plain files, each named as one of `names` or ending in one of
/// `endings`.
#[derive(Clone, Copy, Debug)]
pub struct FolderKind {
    names: &'static [&'static str],
    endings: &'static [&'static str],
}

/// `egolab eval`: the summary table or `egolab.metrics/1`.
pub const EVAL: FileKind = FileKind(&[b"\"format\": \"egolab.metrics/1\"", b"egolab eval "]);
/// `egolab calibrate`'s report.
pub const CALIBRATION: FileKind = FileKind(&[b"# Calibration of the perception models"]);
/// `egolab import`'s scenario (its first line says what it was made from).
pub const IMPORTED: FileKind = FileKind(&[b"as an egolab scenario (docs/scenario-format.md"]);
/// `egolab check --out`.
pub const CHECK: FileKind = FileKind(&[b"\"format\": \"egolab.check/1\""]);
/// `egolab check --junit`.
pub const JUNIT: FileKind = FileKind(&[b"<testsuites name=\"egolab check\""]);
/// `egolab run --record`: MCAP whose header names egolab as the library.
pub const RECORDING: FileKind = FileKind(&[egolab_record::LIBRARY_MARK.as_bytes()]);
/// `egolab starpoly train --out`: a network's weights, whose safetensors header names the
/// format.
pub const STARPOLY_MODEL: FileKind = FileKind(&[egolab_starnet::FORMAT.as_bytes()]);
/// `egolab starpoly train --report`.
pub const STARPOLY_TRAINING: FolderKind =
    FolderKind { names: &["report.md", "curve.csv"], endings: &[] };
/// `egolab convert`: serde_json's pretty layout of an `egolab.frames/1` document's opening.
pub const FRAMES: FileKind = FileKind(&[b"{\n  \"format\": \"egolab.frames/1\",\n  \"frames\": ["]);
/// `egolab study --shard` and `egolab merge --partial`: a partial, whose first line says so.
pub const PARTIAL: FileKind = FileKind(&[egolab_study::correlation::PARTIAL_MAGIC]);
/// `egolab eval --shard` and `egolab merge --partial` of evaluation partials.
pub const EVAL_PARTIAL: FileKind = FileKind(&[egolab_frames::EVAL_MAGIC]);
/// `egolab run --out` (with a recording `--record DIR/NAME.mcap` inside it).
pub const RUN: FolderKind = FolderKind {
    names: &["frames.json", "metrics.json", "summary.md", "outcomes.json"],
    endings: &[".mcap"],
};
/// `egolab study --out`.
pub const STUDY: FolderKind = FolderKind {
    names: &["report.md", "results.json", "run-info.json", "records.csv"],
    endings: &[".csv", ".png", ".svg"],
};

/// `--out` of a command that writes what `egolab eval` writes (the summary or
/// `egolab.metrics/1`), checked before any work; `None`: standard output.
pub fn eval_out(path: Option<&Path>, force: bool) -> anyhow::Result<Option<Target<'_, FileKind>>> {
    let target = path.map(|path| Target { flag: "--out", path, kind: EVAL, force });
    if let Some(target) = target.filter(|t| !t.is_stdout()) {
        target.check_file()?;
    }
    Ok(target)
}

/// An output path as a command was given it: the flag that named it (for messages), the
/// path, what goes there (a [`FileKind`] or a [`FolderKind`]), and whether `--force` was said.
#[derive(Clone, Copy, Debug)]
pub struct Target<'a, K> {
    /// `--out`, `--junit`, `--record`.
    pub flag: &'static str,
    /// As given.
    pub path: &'a Path,
    /// What is written there.
    pub kind: K,
    /// `--force`: replace what egolab did not write.
    pub force: bool,
}

/// Where a file output goes, once checked.
enum Place {
    /// Nothing there, or egolab's own (or `--force`): a temporary file, then a rename.
    Replace,
    /// A FIFO or device with `--force`: written into as it is (it cannot be replaced).
    Into,
}

impl<K> Target<'_, K> {
    /// Whether the path is `-`: standard output.
    pub fn is_stdout(&self) -> bool {
        self.path == Path::new("-")
    }

    fn refuse(&self, what: impl std::fmt::Display, hint: Option<&str>) -> anyhow::Error {
        BadInput {
            message: format!("{} {}: {what}", self.flag, self.path.display()),
            details: vec![],
            hint: hint.map(str::to_owned),
        }
        .into()
    }

    fn refuse_unforced(&self, what: impl std::fmt::Display) -> anyhow::Error {
        self.refuse(
            format!("{what}; egolab does not replace what it did not write"),
            Some(&format!("choose another {}, or add --force to replace it", self.flag)),
        )
    }

    fn parent_path(&self) -> &Path {
        self.path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."))
    }

    /// Refuses a path under something that is not a folder (`FILE/out.json`).
    fn check_parent(&self) -> anyhow::Result<()> {
        for ancestor in self.parent_path().ancestors().filter(|a| !a.as_os_str().is_empty()) {
            match std::fs::metadata(ancestor) {
                Ok(meta) if meta.is_dir() => return Ok(()),
                Ok(_) => {
                    return Err(
                        self.refuse(format!("{} is not a folder", ancestor.display()), None)
                    );
                }
                Err(_) => continue,
            }
        }
        Ok(())
    }

    /// The folder the output goes in, created if missing.
    fn parent(&self) -> anyhow::Result<PathBuf> {
        self.check_parent()?;
        let parent = self.parent_path();
        std::fs::create_dir_all(parent)
            .with_context(|| format!("creating {}", parent.display()))?;
        Ok(parent.to_owned())
    }

    fn name(&self) -> anyhow::Result<OsString> {
        match self.path.file_name() {
            Some(name) if !self.path.as_os_str().to_string_lossy().ends_with('/') => {
                Ok(name.to_owned())
            }
            _ => Err(self.refuse("is not a name to write to", None)),
        }
    }
}

impl Target<'_, FileKind> {
    /// Checks a file output before any work, so that a refusal comes first, not after a run.
    pub fn check_file(&self) -> anyhow::Result<()> {
        self.place_file().map(|_| ())
    }

    fn place_file(&self) -> anyhow::Result<Place> {
        self.name()?;
        self.check_parent()?;
        let meta = match std::fs::symlink_metadata(self.path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Place::Replace),
            Err(e) => return Err(e).with_context(|| format!("reading {}", self.path.display())),
            Ok(meta) => meta,
        };
        let kind = file_type(&meta);
        match kind {
            FileType::Folder => Err(self.refuse(
                "is a folder; egolab writes a file here",
                Some(&format!("name a file, e.g. {}", self.path.join("NAME").display())),
            )),
            FileType::Link if self.force => Ok(Place::Replace),
            FileType::Link => Err(self.refuse_unforced("is a symbolic link")),
            FileType::Special(_) if self.force => Ok(Place::Into),
            FileType::Special(what) => Err(self.refuse(
                format!("is {what}, not a regular file; egolab does not replace it"),
                Some("add --force to write into it as it is"),
            )),
            FileType::File if self.force || carries_mark(self.path, self.kind.0) => {
                Ok(Place::Replace)
            }
            FileType::File => {
                Err(self.refuse_unforced("exists and is not an output of this command"))
            }
        }
    }

    /// Runs `write` on this file: through a temporary file beside it and a rename (or into a
    /// FIFO or device with `--force`).
    pub fn write_file(
        &self,
        write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
    ) -> anyhow::Result<()> {
        let place = self.place_file()?;
        let parent = self.parent()?;
        if let Place::Into = place {
            let file = std::fs::OpenOptions::new()
                .write(true)
                .open(self.path)
                .with_context(|| format!("opening {}", self.path.display()))?;
            let mut out = BufWriter::new(file);
            write(&mut out).with_context(|| format!("writing {}", self.path.display()))?;
            return out.flush().with_context(|| format!("writing {}", self.path.display()));
        }
        let name = self.name()?;
        remove_stale(&parent, &name);
        let tmp = Temporary::new(&parent, &name);
        let file = std::fs::File::create(&tmp.0)
            .with_context(|| format!("creating {}", tmp.0.display()))?;
        let mut out = BufWriter::new(file);
        write(&mut out).with_context(|| format!("writing {}", tmp.0.display()))?;
        let file = out
            .into_inner()
            .map_err(|e| e.into_error())
            .with_context(|| format!("writing {}", tmp.0.display()))?;
        file.sync_all().with_context(|| format!("writing {}", tmp.0.display()))?;
        std::fs::rename(&tmp.0, self.path)
            .with_context(|| format!("renaming {} to {}", tmp.0.display(), self.path.display()))?;
        tmp.published();
        Ok(())
    }
}

impl Target<'_, FolderKind> {
    /// Checks a folder output before any work.
    pub fn check_folder(&self) -> anyhow::Result<()> {
        self.name()?;
        self.check_parent()?;
        let FolderKind { names, endings } = self.kind;
        if let (Ok(here), Ok(target)) = (std::env::current_dir(), std::fs::canonicalize(self.path))
            && here.starts_with(&target)
        {
            return Err(
                self.refuse("is the working folder or holds it; egolab never replaces it", None)
            );
        }
        let meta = match std::fs::symlink_metadata(self.path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
            Err(e) => return Err(e).with_context(|| format!("reading {}", self.path.display())),
            Ok(meta) => meta,
        };
        match file_type(&meta) {
            FileType::Folder => {}
            FileType::Link if self.force => return Ok(()),
            FileType::Link => return Err(self.refuse_unforced("is a symbolic link")),
            FileType::File if self.force => return Ok(()),
            FileType::File => {
                return Err(self.refuse_unforced("is a file, and egolab writes a folder here"));
            }
            FileType::Special(what) => {
                return Err(self.refuse(format!("is {what}; egolab writes a folder here"), None));
            }
        }
        let mut foreign = None;
        for entry in std::fs::read_dir(self.path)
            .with_context(|| format!("reading {}", self.path.display()))?
        {
            let entry = entry.with_context(|| format!("reading {}", self.path.display()))?;
            let name = entry.file_name().to_string_lossy().into_owned();
            let plain = entry.file_type().is_ok_and(|t| t.is_file());
            if !plain {
                return Err(self.refuse(
                    format!("holds {name}, which is not a plain file; egolab replaces only folders of files"),
                    Some(&format!("choose another {}", self.flag)),
                ));
            }
            let ours = names.contains(&name.as_str()) || endings.iter().any(|e| name.ends_with(e));
            if !ours && foreign.is_none() {
                foreign = Some(name);
            }
        }
        match foreign {
            Some(name) if !self.force => {
                Err(self
                    .refuse_unforced(format!("holds {name}, which this command does not write")))
            }
            _ => Ok(()),
        }
    }

    /// Fills a temporary folder beside this one with `fill`, then puts it in place by one
    /// rename (an existing folder is swapped out atomically where the system can, and removed).
    pub fn write_folder(
        &self,
        fill: impl FnOnce(&Path) -> anyhow::Result<()>,
    ) -> anyhow::Result<()> {
        self.check_folder()?;
        let parent = self.parent()?;
        let name = self.name()?;
        remove_stale(&parent, &name);
        let tmp = Temporary::new(&parent, &name);
        std::fs::create_dir(&tmp.0).with_context(|| format!("creating {}", tmp.0.display()))?;
        fill(&tmp.0)?;
        publish_folder(&tmp.0, self.path)?;
        // After a swap the temporary name holds the old folder: it goes with the guard.
        drop(tmp);
        Ok(())
    }
}

/// Moves the filled folder `tmp` to `dir`, replacing what is there.
fn publish_folder(tmp: &Path, dir: &Path) -> anyhow::Result<()> {
    let context = || format!("renaming {} to {}", tmp.display(), dir.display());
    match std::fs::symlink_metadata(dir) {
        Ok(meta) if meta.is_dir() => swap(tmp, dir).with_context(context),
        Ok(_) => {
            std::fs::remove_file(dir).with_context(|| format!("removing {}", dir.display()))?;
            std::fs::rename(tmp, dir).with_context(context)
        }
        Err(_) => std::fs::rename(tmp, dir).with_context(context),
    }
}

/// Exchanges two folders in one step (Linux `renameat2(RENAME_EXCHANGE)`).
#[cfg(target_os = "linux")]
fn swap(a: &Path, b: &Path) -> std::io::Result<()> {
    nix::fcntl::renameat2(
        nix::fcntl::AT_FDCWD,
        a,
        nix::fcntl::AT_FDCWD,
        b,
        nix::fcntl::RenameFlags::RENAME_EXCHANGE,
    )
    .map_err(std::io::Error::from)
}

/// Elsewhere: the old folder moved aside, the new one in (a reader may find none between).
#[cfg(not(target_os = "linux"))]
fn swap(a: &Path, b: &Path) -> std::io::Result<()> {
    let aside = a.with_extension("aside");
    std::fs::rename(b, &aside)?;
    std::fs::rename(a, b)?;
    std::fs::rename(&aside, a)
}

enum FileType {
    File,
    Folder,
    Link,
    /// A FIFO, device or socket, named.
    Special(&'static str),
}

fn file_type(meta: &Metadata) -> FileType {
    use std::os::unix::fs::FileTypeExt;
    let t = meta.file_type();
    if t.is_symlink() {
        FileType::Link
    } else if t.is_dir() {
        FileType::Folder
    } else if t.is_file() {
        FileType::File
    } else if t.is_fifo() {
        FileType::Special("a FIFO")
    } else if t.is_char_device() || t.is_block_device() {
        FileType::Special("a device")
    } else {
        FileType::Special("a socket")
    }
}

/// Whether the first 4 KiB of the file at `path` hold one of `marks`.
fn carries_mark(path: &Path, marks: &[&[u8]]) -> bool {
    let mut head = Vec::with_capacity(4096);
    let read = std::fs::File::open(path).and_then(|f| f.take(4096).read_to_end(&mut head));
    read.is_ok() && marks.iter().any(|m| head.windows(m.len()).any(|w| w == *m))
}

/// The temporaries of this process, removed when a signal ends it (`cleanup_on_signal`).
static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
static COUNTER: AtomicU64 = AtomicU64::new(0);
/// What temporaries are called after the output's name: `.NAME.egolab-tmp-PID-N`.
const TMP_INFIX: &str = ".egolab-tmp-";

/// A temporary file or folder beside an output, removed when dropped (on an error, a panic or
/// after the swap) unless published; registered so that a signal removes it too.
struct Temporary(PathBuf);

impl Temporary {
    fn new(parent: &Path, name: &std::ffi::OsStr) -> Temporary {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let path = parent.join(format!(
            ".{}{TMP_INFIX}{}-{n}",
            name.to_string_lossy(),
            std::process::id()
        ));
        TEMPORARIES.lock().unwrap_or_else(|e| e.into_inner()).push(path.clone());
        Temporary(path)
    }

    /// Renamed into place: nothing left to remove.
    fn published(self) {
        forget(&self.0);
        std::mem::forget(self);
    }
}

impl Drop for Temporary {
    fn drop(&mut self) {
        remove_any(&self.0);
        forget(&self.0);
    }
}

fn forget(path: &Path) {
    TEMPORARIES.lock().unwrap_or_else(|e| e.into_inner()).retain(|p| p != path);
}

fn remove_any(path: &Path) {
    if std::fs::remove_file(path).is_err() {
        let _ = std::fs::remove_dir_all(path);
    }
}

/// Removes the temporaries of this process and exits with 130 on SIGINT, SIGTERM or SIGHUP,
/// so that an interrupted run leaves nothing behind.
pub fn cleanup_on_signal() {
    let _ = ctrlc::set_handler(|| {
        let paths = std::mem::take(&mut *TEMPORARIES.lock().unwrap_or_else(|e| e.into_inner()));
        for path in paths {
            // The writer goes on while this runs: a file it creates between the listing and
            // the removal of a folder makes one pass fail, and once the folder is gone it
            // can create none.
            for _ in 0..100 {
                remove_any(&path);
                if std::fs::symlink_metadata(&path).is_err() {
                    break;
                }
            }
        }
        std::process::exit(130);
    });
}

/// Removes temporaries that processes no longer running left beside `name` in `parent` (a
/// killed run cannot clean up after itself): this scheme's, and the `.NAME.tmp-PID` and
/// `.NAME.old-PID` of earlier egolab versions. A process's liveness is read from /proc; where
/// there is none, nothing is removed.
fn remove_stale(parent: &Path, name: &std::ffi::OsStr) {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let prefix = format!(".{}", name.to_string_lossy());
    let Ok(entries) = std::fs::read_dir(parent) else { return };
    for entry in entries.flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        let Some(rest) = file.strip_prefix(&prefix) else { continue };
        let pid = [TMP_INFIX, ".tmp-", ".old-"]
            .iter()
            .find_map(|infix| rest.strip_prefix(infix))
            .and_then(|tail| tail.split('-').next())
            .and_then(|pid| pid.parse::<u32>().ok());
        if let Some(pid) = pid
            && pid != std::process::id()
            && !Path::new(&format!("/proc/{pid}")).exists()
        {
            remove_any(&entry.path());
        }
    }
}

/// Writes `text` to stdout.
pub fn write_stdout(text: &str) -> anyhow::Result<()> {
    to_stdout(|out| out.write_all(text.as_bytes()))
}

fn to_stdout(write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) -> anyhow::Result<()> {
    let mut stdout = BufWriter::new(std::io::stdout().lock());
    write(&mut stdout)?;
    stdout.flush()?;
    Ok(())
}

/// Runs `write` on `target` if given and not `-`, else on stdout.
pub fn emit(
    target: Option<Target<'_, FileKind>>,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> anyhow::Result<()> {
    match target {
        Some(target) if !target.is_stdout() => target.write_file(write),
        _ => to_stdout(write),
    }
}
