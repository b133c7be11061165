//! Output files written to a temporary file beside the target and renamed into place on
//! success, so a failed or interrupted command never leaves a half-written file: the one writer
//! of the command line's outputs and the dashboard's snapshots.

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use tempfile::NamedTempFile;

/// Temporary files of outputs being written, so that a signal's watchdog
/// (the command line's `Stop::watchdog`) can remove them before the process ends. Held while a file
/// is renamed into place, so that the watchdog sees each file either pending or in place. A
/// file dropped uncommitted removes itself and leaves a stale entry, which costs a failed
/// removal at most.
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Removes every pending temporary file and keeps the registry locked, so that no rename can
/// follow: for a process about to exit.
pub fn remove_pending() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    let mut pending = PENDING.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    for p in pending.drain(..) {
        let _ = std::fs::remove_file(p);
    }
    pending
}

/// A file being written; it appears at its path only on [`commit`](Self::commit).
pub struct AtomicFile {
    target: PathBuf,
    out: BufWriter<NamedTempFile>,
}

impl AtomicFile {
    /// Starts a file that will become `target`.
    pub fn create(target: &Path) -> Result<Self, std::io::Error> {
        regular_target(target).map_err(|m| std::io::Error::new(std::io::ErrorKind::InvalidInput, m))?;
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let mut builder = tempfile::Builder::new();
        // Temporary files are private (0600) by default; outputs are ordinary files, and a file
        // that is replaced keeps its permissions.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = std::fs::metadata(target).map_or(0o644, |m| m.permissions().mode() & 0o7777);
            builder.permissions(std::fs::Permissions::from_mode(mode));
        }
        let mut pending = PENDING.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        let tmp = builder.tempfile_in(dir).map_err(|e| with_path(e, target))?;
        pending.push(tmp.path().to_path_buf());
        Ok(Self { target: target.to_path_buf(), out: BufWriter::new(tmp) })
    }

    /// The target path.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Flushes, syncs and renames into place; on error the temporary file is removed.
    pub fn commit(self) -> Result<(), std::io::Error> {
        persist_all(vec![self.finish()?])
    }

    /// Flushes, syncs and renames into place unless `target` exists by then, which it leaves as
    /// it is (an error of kind `AlreadyExists`); on error the temporary file is removed.
    pub fn commit_new(self) -> Result<(), std::io::Error> {
        let (tmp, target) = self.finish()?;
        let mut pending = PENDING.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        if !pending.iter().any(|p| p == tmp.path()) {
            return Err(std::io::Error::new(std::io::ErrorKind::Interrupted, "interrupted by a signal"));
        }
        pending.retain(|p| p != tmp.path());
        tmp.persist_noclobber(&target).map(drop).map_err(|e| with_path(e.error, &target))
    }

    /// Flushes and syncs: the file is complete under its temporary name, still pending.
    fn finish(self) -> Result<(NamedTempFile, PathBuf), std::io::Error> {
        let target = self.target;
        let tmp = self.out.into_inner().map_err(|e| with_path(e.into_error(), &target))?;
        tmp.as_file().sync_all().map_err(|e| with_path(e, &target))?;
        Ok((tmp, target))
    }
}

/// Renames complete temporary files into place, all while the registry is locked: a watchdog
/// cleaning up for a signal waits for every rename, or has already removed every file.
fn persist_all(files: Vec<(NamedTempFile, PathBuf)>) -> Result<(), std::io::Error> {
    let mut pending = PENDING.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    if files.iter().any(|(tmp, _)| !pending.iter().any(|p| p == tmp.path())) {
        return Err(std::io::Error::new(std::io::ErrorKind::Interrupted, "interrupted by a signal"));
    }
    pending.retain(|p| !files.iter().any(|(tmp, _)| p == tmp.path()));
    // Past the first rename only a failing file system stops the others; the files not yet
    // renamed are then removed as their handles drop.
    for (tmp, target) in files {
        tmp.persist(&target).map_err(|e| with_path(e.error, &target))?;
    }
    Ok(())
}

/// Outputs of one command, each written whole under a temporary name and all renamed into place
/// by [`commit`](Self::commit): a command that fails or is interrupted before it replaces none
/// of them, and dropping the set uncommitted removes its files.
#[derive(Default)]
pub struct OutputSet {
    ready: Vec<(NamedTempFile, PathBuf)>,
}

impl OutputSet {
    /// Writes `target` with `fill`, to be renamed into place with the others.
    pub fn write(
        &mut self,
        target: &Path,
        fill: impl FnOnce(&mut AtomicFile) -> std::io::Result<()>,
    ) -> std::io::Result<()> {
        let mut f = AtomicFile::create(target)?;
        fill(&mut f).map_err(|e| with_path(e, target))?;
        self.ready.push(f.finish()?);
        Ok(())
    }

    /// Renames every file into place.
    pub fn commit(self) -> Result<(), std::io::Error> {
        persist_all(self.ready)
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.out.write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}

/// `target` is absent or a regular file: a symlink, device, FIFO or folder is refused, since
/// the rename that makes outputs atomic would replace it with a file (turning /dev/null, or a
/// link's target, into something else).
pub fn regular_target(target: &Path) -> Result<(), String> {
    let Ok(m) = std::fs::symlink_metadata(target) else { return Ok(()) };
    let what = if m.file_type().is_symlink() {
        "a symbolic link"
    } else if m.is_dir() {
        "a folder"
    } else if m.is_file() {
        return Ok(());
    } else {
        "a device, FIFO or socket"
    };
    Err(format!(
        "refusing to write {}: it is {what}, and ema-twin writes its outputs only as regular files (give a file path)",
        target.display()
    ))
}

/// Where `p` is: its canonical path, or its canonical folder and name if it does not exist yet.
fn identity(p: &Path) -> PathBuf {
    if let Ok(c) = p.canonicalize() {
        return c;
    }
    let dir = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = p.file_name().map(PathBuf::from).unwrap_or_default();
    dir.canonicalize().map_or_else(|_| p.to_path_buf(), |d| d.join(name))
}

/// Refuses an output (`(option, path)`) that is one of the `inputs` or another output, or is
/// not a regular file, before anything is run or written.
pub fn check_outputs(inputs: &[&Path], outputs: &[(&str, &Path)]) -> Result<(), String> {
    for (i, (opt, out)) in outputs.iter().enumerate() {
        regular_target(out).map_err(|e| format!("{opt}: {e}"))?;
        let id = identity(out);
        if let Some(input) = inputs.iter().find(|p| identity(p) == id) {
            return Err(format!(
                "{opt} {} is the input {}: refusing to overwrite it",
                out.display(),
                input.display()
            ));
        }
        if let Some((other, _)) = outputs[..i].iter().find(|(_, p)| identity(p) == id) {
            return Err(format!("{opt} and {other} name the same file {}: give each its own", out.display()));
        }
    }
    Ok(())
}

/// Names the file in an I/O error.
pub fn with_path(e: std::io::Error, p: &Path) -> std::io::Error {
    std::io::Error::new(e.kind(), format!("cannot write {}: {e}", p.display()))
}

/// Writes `target` atomically with `fill`.
pub fn write_atomically(
    target: &Path,
    fill: impl FnOnce(&mut AtomicFile) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let mut set = OutputSet::default();
    set.write(target, fill)?;
    set.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_set_replaces_nothing_until_committed_and_everything_then() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a.csv"), dir.path().join("b.csv"));
        std::fs::write(&a, "old a").unwrap();
        let names = || {
            let mut v: Vec<_> =
                std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
            v.sort();
            v
        };
        // Dropped uncommitted: the old file stays and no temporary file is left.
        let mut set = OutputSet::default();
        set.write(&a, |f| f.write_all(b"new a")).unwrap();
        set.write(&b, |f| f.write_all(b"new b")).unwrap();
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "old a");
        assert!(!b.exists());
        drop(set);
        assert_eq!(names(), vec!["a.csv"]);
        // A failed write in the middle: the set is abandoned, nothing replaced.
        let mut set = OutputSet::default();
        set.write(&b, |f| f.write_all(b"new b")).unwrap();
        let e = set.write(&a, |_| Err(std::io::Error::other("disk on fire"))).unwrap_err();
        assert!(e.to_string().contains("a.csv") && e.to_string().contains("disk on fire"), "{e}");
        drop(set);
        assert_eq!(names(), vec!["a.csv"]);
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "old a");
        // Committed: both in place.
        let mut set = OutputSet::default();
        set.write(&a, |f| f.write_all(b"new a")).unwrap();
        set.write(&b, |f| f.write_all(b"new b")).unwrap();
        set.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "new a");
        assert_eq!(std::fs::read_to_string(&b).unwrap(), "new b");
        assert_eq!(names(), vec!["a.csv", "b.csv"]);
    }

    #[test]
    fn a_signal_before_the_commit_removes_every_file_of_the_set() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.csv");
        let mut set = OutputSet::default();
        set.write(&a, |f| f.write_all(b"x")).unwrap();
        // What the watchdog does on a signal, to this set's files only (other tests run in
        // this process).
        {
            let mut pending = PENDING.lock().unwrap();
            for (tmp, _) in &set.ready {
                pending.retain(|p| p != tmp.path());
                std::fs::remove_file(tmp.path()).unwrap();
            }
        }
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
        let e = set.commit().unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::Interrupted);
        assert!(!a.exists());
    }
}
