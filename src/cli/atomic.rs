//! Output files written to a temporary file beside the target and renamed into place on
//! success, so a failed or interrupted command never leaves a half-written file.

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use tempfile::NamedTempFile;

/// A file being written; it appears at its path only on [`commit`](Self::commit).
pub struct AtomicFile {
    target: PathBuf,
    out: BufWriter<NamedTempFile>,
}

impl AtomicFile {
    /// Starts a file that will become `target`.
    pub fn create(target: &Path) -> Result<Self, std::io::Error> {
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let mut builder = tempfile::Builder::new();
        // Temporary files are private (0600) by default; outputs are ordinary files.
        #[cfg(unix)]
        builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o644));
        let tmp = builder.tempfile_in(dir).map_err(|e| with_path(e, target))?;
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
