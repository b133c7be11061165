//! Snapshots: the plotted window as CSV and the screen as text, side by side in a folder, named
//! by the session time. Each file is written whole under a temporary name and then linked into
//! place only if nothing has that name, so a snapshot never replaces a file.

use super::history::{History, TRENDS};
use crate::atomic::AtomicFile;
use crate::twin::signals::TIME;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The trends of `h` as CSV: one row per trend point, the columns the signals' own names (as
/// `run --csv` names them) and file units.
pub fn csv(h: &History) -> String {
    use std::fmt::Write;
    let mut out = std::iter::once(TIME).chain(TRENDS.iter().map(|s| s.name)).collect::<Vec<_>>().join(",");
    out.push('\n');
    let mut columns = h.trends().map(|r| r.iter());
    'rows: loop {
        let mut line = String::new();
        for (i, c) in columns.iter_mut().enumerate() {
            let Some(&(t, v)) = c.next() else { break 'rows };
            if i == 0 {
                let _ = write!(line, "{t}");
            }
            let _ = write!(line, ",{v}");
        }
        out.push_str(&line);
        out.push('\n');
    }
    out
}

/// Writes `csv` and `screen` into `dir` as `snapshot-TTTT.TTTs.csv` and `.txt` (session time
/// `t_s`, s), with a `-N` suffix when those names are taken; returns the two paths.
pub fn write(dir: &Path, t_s: f64, csv: &str, screen: &str) -> std::io::Result<(PathBuf, PathBuf)> {
    let stem = format!("snapshot-{t_s:08.3}s");
    let name = free_stem(dir, &stem, &["csv", "txt"]).ok_or_else(|| {
        std::io::Error::new(std::io::ErrorKind::AlreadyExists, format!("{stem}: every name is taken"))
    })?;
    let (c, t) = (dir.join(format!("{name}.csv")), dir.join(format!("{name}.txt")));
    put(&c, csv)?;
    if let Err(e) = put(&t, screen) {
        // Half a snapshot is no snapshot.
        let _ = std::fs::remove_file(&c);
        return Err(e);
    }
    Ok((c, t))
}

/// `stem`, or `stem-2`, `stem-3`, ... up to 999: the first for which no file in `dir` has any
/// of the extensions `exts`.
pub fn free_stem(dir: &Path, stem: &str, exts: &[&str]) -> Option<String> {
    (1..1000)
        .map(|n| if n == 1 { stem.to_string() } else { format!("{stem}-{n}") })
        .find(|name| exts.iter().all(|x| dir.join(format!("{name}.{x}")).symlink_metadata().is_err()))
}

/// `text` to `path`, which must not exist.
fn put(path: &Path, text: &str) -> std::io::Result<()> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(text.as_bytes())?;
    f.commit_new()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_snapshot_never_replaces_a_file() {
        let dir = tempfile::tempdir().unwrap();
        let (c, t) = write(dir.path(), 12.3456, "a\n", "screen\n").unwrap();
        assert_eq!(c.file_name().unwrap(), "snapshot-0012.346s.csv");
        assert_eq!(std::fs::read_to_string(&t).unwrap(), "screen\n");
        // The same time again: a new pair beside the first, which stays as it was.
        let (c2, _) = write(dir.path(), 12.3456, "b\n", "other\n").unwrap();
        assert_eq!(c2.file_name().unwrap(), "snapshot-0012.346s-2.csv");
        assert_eq!(std::fs::read_to_string(&c).unwrap(), "a\n");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 4, "no temporary file left");
    }
}
