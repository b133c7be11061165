//! Where a recording is written before it is in place: a private folder beside the target,
//! created under a random name that nobody can have planted (`.NAME.XXXXXX.part`, mode 0700),
//! holding the one file the SDK writes. The SDK opens its file by path, following links and
//! truncating; inside a folder only this process can enter, there is nothing to follow. The file
//! is renamed onto the target when complete, and the folder goes with every other end.

use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// The SDK's file inside the folder.
const FILE: &str = "recording.rrd";
/// The last bytes of a complete `.rrd`: the fixed part of its stream footer, `RRF2FOOT` and a
/// count, after the footer's entries. The SDK writes it when the stream's last handle drops,
/// and reports a failure to its log only.
const FOOTER_BYTES: u64 = 12;
const FOOTER_MAGIC: &[u8; 8] = b"RRF2FOOT";
/// What a write probe writes to learn why the SDK's file writer stopped, bytes.
const PROBE_BYTES: usize = 1 << 20;

/// A recording's file on its way to `target`.
#[derive(Debug)]
pub(super) struct Part {
    dir: tempfile::TempDir,
    target: PathBuf,
}

impl Part {
    /// Creates the private folder beside `target`.
    pub(super) fn create(target: &Path) -> std::io::Result<Self> {
        let parent = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let dir = tempfile::Builder::new()
            .prefix(&format!(".{name}."))
            .suffix(".part")
            .permissions(std::os::unix::fs::PermissionsExt::from_mode(0o700))
            .tempdir_in(parent)?;
        Ok(Self { dir, target: target.to_path_buf() })
    }

    /// The file the SDK is to write.
    pub(super) fn file(&self) -> PathBuf {
        self.dir.path().join(FILE)
    }

    /// The target path.
    pub(super) fn target(&self) -> &Path {
        &self.target
    }

    /// Checks, once the stream is closed, that the file ends with its footer; when it does not,
    /// says why writing failed if the disk says so (a full disk, a quota, a size limit).
    pub(super) fn check_complete(&self) -> Result<(), String> {
        let ends_whole = || -> std::io::Result<bool> {
            let mut f = std::fs::File::open(self.file())?;
            if f.metadata()?.len() < FOOTER_BYTES {
                return Ok(false);
            }
            f.seek(SeekFrom::End(-(FOOTER_BYTES as i64)))?;
            let mut tail = [0u8; 8];
            f.read_exact(&mut tail)?;
            Ok(&tail == FOOTER_MAGIC)
        };
        match ends_whole() {
            Ok(true) => Ok(()),
            Ok(false) => Err(self.why_unwritten("the file writer stopped before the end of the recording")),
            Err(e) => Err(self.why_unwritten(&e.to_string())),
        }
    }

    /// `sdk`'s report of a failed write, with the cause when a write beside the file fails too.
    pub(super) fn why_unwritten(&self, sdk: &str) -> String {
        let probe = || -> std::io::Result<()> {
            let mut f = tempfile::tempfile_in(self.dir.path())?;
            f.write_all(&[0u8; PROBE_BYTES])?;
            f.sync_all()
        };
        match probe() {
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::StorageFull | std::io::ErrorKind::QuotaExceeded
                ) =>
            {
                format!("the disk holding {} is full ({e})", self.dir_display())
            }
            Err(e) => format!("{sdk}: writing in {} fails: {e}", self.dir_display()),
            Ok(()) => sdk.to_string(),
        }
    }

    fn dir_display(&self) -> String {
        let parent = self.dir.path().parent().unwrap_or(Path::new("."));
        if parent.as_os_str().is_empty() { ".".to_string() } else { parent.display().to_string() }
    }

    /// Renames the file onto the target, which keeps its permissions if it is a file already
    /// (0644 otherwise); the folder is removed whatever happens.
    pub(super) fn commit(self) -> std::io::Result<PathBuf> {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::symlink_metadata(&self.target)
            .ok()
            .filter(std::fs::Metadata::is_file)
            .map_or(0o644, |m| m.permissions().mode() & 0o7777);
        std::fs::set_permissions(self.file(), std::fs::Permissions::from_mode(mode))?;
        std::fs::rename(self.file(), &self.target)?;
        Ok(self.target)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::fs::PermissionsExt;

    #[test]
    fn the_folder_is_private_unguessable_and_gone_unless_committed() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("t.rrd");
        let (a, b) = (Part::create(&target).unwrap(), Part::create(&target).unwrap());
        assert_ne!(a.file(), b.file(), "two recordings of one target share a name");
        let folder = a.file().parent().unwrap().to_path_buf();
        let m = std::fs::symlink_metadata(&folder).unwrap();
        assert!(m.is_dir() && m.permissions().mode() & 0o777 == 0o700, "{m:?}");
        let name = folder.file_name().unwrap().to_string_lossy().into_owned();
        assert!(name.starts_with(".t.rrd.") && name.ends_with(".part"), "{name}");
        assert!(!name.contains(&std::process::id().to_string()), "{name} carries the pid");
        // A file without the footer is not complete; dropped, the folder goes.
        std::fs::write(a.file(), vec![7u8; 100]).unwrap();
        assert!(a.check_complete().is_err());
        drop((a, b));
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn a_commit_keeps_the_mode_of_the_file_it_replaces() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("t.rrd");
        std::fs::write(&target, "old").unwrap();
        std::fs::set_permissions(&target, std::fs::Permissions::from_mode(0o600)).unwrap();
        let p = Part::create(&target).unwrap();
        let mut whole = vec![0u8; 40];
        whole.extend_from_slice(b"RRF2FOOT\x01\0\0\0");
        std::fs::write(p.file(), &whole).unwrap();
        assert_eq!(p.check_complete(), Ok(()));
        assert_eq!(p.commit().unwrap(), target);
        assert_eq!(std::fs::read(&target).unwrap(), whole);
        assert_eq!(std::fs::metadata(&target).unwrap().permissions().mode() & 0o777, 0o600);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "the folder was left");
    }
}
