//! The scenario picker: the scenario files under a folder (the shipped library by default),
//! one of them selected.

use std::path::{Path, PathBuf};

/// Folders deep the picker looks.
const MAX_DEPTH: usize = 4;
/// Files it lists at most.
const MAX_ENTRIES: usize = 1000;

/// The files on offer and the one selected.
#[derive(Debug, Clone, PartialEq)]
pub struct Picker {
    /// Scenario files, sorted.
    pub entries: Vec<PathBuf>,
    /// Index of the selected one.
    pub selected: usize,
}

impl Picker {
    /// The regular `.toml` files under `dir`, sorted; symbolic links are not followed (a linked
    /// folder could loop), as `check` does.
    pub fn scan(dir: &Path) -> Self {
        let mut entries = Vec::new();
        walk(dir, 0, &mut entries);
        entries.sort();
        Self { entries, selected: 0 }
    }

    /// Moves the selection by `by` entries, clamped to the list.
    pub fn step(&mut self, by: i32) {
        let last = self.entries.len().saturating_sub(1);
        self.selected = self.selected.saturating_add_signed(by as isize).min(last);
    }

    /// The selected file, if the list is not empty.
    pub fn chosen(&self) -> Option<&Path> {
        self.entries.get(self.selected).map(PathBuf::as_path)
    }
}

fn walk(dir: &Path, depth: usize, out: &mut Vec<PathBuf>) {
    let Ok(rd) = std::fs::read_dir(dir) else { return };
    let mut items: Vec<_> = rd.filter_map(Result::ok).collect();
    items.sort_by_key(|e| e.file_name());
    for e in items {
        if out.len() >= MAX_ENTRIES {
            return;
        }
        let Ok(kind) = e.file_type() else { continue };
        let path = e.path();
        if kind.is_dir() && depth < MAX_DEPTH {
            walk(&path, depth + 1, out);
        } else if kind.is_file() && path.extension().is_some_and(|x| x == "toml") {
            out.push(path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_picker_lists_scenario_files_and_clamps_its_selection() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("sub")).unwrap();
        for f in ["b.toml", "a.toml", "notes.txt", "sub/c.toml"] {
            std::fs::write(dir.path().join(f), "").unwrap();
        }
        #[cfg(unix)]
        std::os::unix::fs::symlink(dir.path(), dir.path().join("sub/loop")).unwrap();
        let mut p = Picker::scan(dir.path());
        let names: Vec<_> =
            p.entries.iter().map(|e| e.strip_prefix(dir.path()).unwrap().to_owned()).collect();
        assert_eq!(names, [PathBuf::from("a.toml"), "b.toml".into(), "sub/c.toml".into()]);
        p.step(-5);
        assert_eq!(p.selected, 0);
        p.step(10);
        assert_eq!(p.chosen().unwrap().file_name().unwrap(), "c.toml");
        assert_eq!(Picker::scan(&dir.path().join("missing")).chosen(), None);
    }
}
