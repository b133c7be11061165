//! Output files written to a temporary file beside the target and renamed into place on
//! success, so a failed or interrupted command never leaves a half-written file.

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use tempfile::NamedTempFile;

/// Temporary files of outputs being written, so that a signal's watchdog
/// ([`super::stop::Stop::watchdog`]) can remove them before the process ends. Held while a file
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
        let target = self.target;
        let tmp = self.out.into_inner().map_err(|e| with_path(e.into_error(), &target))?;
        tmp.as_file().sync_all().map_err(|e| with_path(e, &target))?;
        // Locked through the rename: a watchdog cleaning up for a signal waits for it, or has
        // already removed the file.
        let mut pending = PENDING.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        let Some(i) = pending.iter().position(|p| p == tmp.path()) else {
            return Err(std::io::Error::new(std::io::ErrorKind::Interrupted, "interrupted by a signal"));
        };
        pending.swap_remove(i);
        tmp.persist(&target).map_err(|e| with_path(e.error, &target))?;
        Ok(())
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
    let mut f = AtomicFile::create(target)?;
    fill(&mut f).map_err(|e| with_path(e, target))?;
    f.commit()
}
