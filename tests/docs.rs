//! The user's documents: the README gives the two commands and CI runs its test command; every
//! link between the documents resolves; the repository states its requirements in its own
//! words, never by pointing at an issue tracker; the README stays a user's page.

use std::path::{Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// README.md and every docs/*.md.
fn documents() -> Vec<PathBuf> {
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    docs.sort();
    docs.insert(0, root().join("README.md"));
    docs
}

/// The lines of `text` indented as a command block (four spaces, no list or table around).
fn command_lines(text: &str) -> Vec<String> {
    text.lines().filter_map(|l| l.strip_prefix("    ")).map(|l| l.trim().to_string()).collect()
}

#[test]
fn the_readme_gives_both_commands_and_ci_runs_its_test_command() {
    let readme = read(&root().join("README.md"));
    let commands = command_lines(&readme);
    assert!(commands.iter().any(|c| c == "cargo run --release"), "the main job's command");
    let test = commands.iter().find(|c| c.starts_with("cargo test")).expect("a test command in the README");
    let ci = read(&root().join(".ci/run"));
    let ci_commands: Vec<&str> =
        ci.lines().map(str::trim).filter(|l| !l.is_empty() && !l.starts_with('#')).collect();
    assert_eq!(ci_commands.last(), Some(&test.as_str()), "CI runs the README's test command last");
}

/// The relative link targets of markdown `text`: `[words](target)`, anchors and web links left
/// out.
fn links(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find("](") {
        rest = &rest[i + 2..];
        let Some(end) = rest.find(')') else { break };
        let target = rest[..end].split('#').next().unwrap_or("");
        if !target.is_empty() && !target.contains("://") {
            out.push(target.to_string());
        }
        rest = &rest[end..];
    }
    out
}

#[test]
fn every_link_between_the_documents_resolves() {
    let mut broken = Vec::new();
    for doc in documents() {
        let dir = doc.parent().unwrap();
        for target in links(&read(&doc)) {
            if !dir.join(&target).exists() {
                broken.push(format!("{}: {target}", doc.display()));
            }
        }
    }
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
    // The reader finds links at all.
    assert_eq!(links("see [the model](docs/model.md#calibration) or [x](https://a.b/c)"), ["docs/model.md"]);
}

/// Every text file under `dir` with one of `exts`.
fn files(dir: &Path, exts: &[&str], out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            files(&p, exts, out);
        } else if p.extension().is_some_and(|x| exts.iter().any(|e| x == *e)) {
            out.push(p);
        }
    }
}

/// Whether `line` points at an issue of this project's tracker ("the issue", "issue 12"); a
/// named crate's own tracker is a citation, not a requirement.
fn points_at_an_issue(line: &str) -> bool {
    let lower = line.to_lowercase();
    let words: Vec<&str> = lower.split(|c: char| !c.is_alphanumeric() && c != '\'').collect();
    words.windows(2).any(|w| {
        (w[0] == "the" && (w[1] == "issue" || w[1] == "issue's" || w[1] == "issues"))
            || ((w[0] == "issue" || w[0] == "issues")
                && w[1].chars().next().is_some_and(|c| c.is_ascii_digit()))
    })
}

#[test]
fn requirements_are_stated_in_the_repository_s_own_words() {
    let mut all = Vec::new();
    for dir in ["src", "tests", "docs", "scenarios", "assets"] {
        files(&root().join(dir), &["rs", "md", "toml", "py"], &mut all);
    }
    all.push(root().join("README.md"));
    all.push(root().join("Cargo.toml"));
    let mut found = Vec::new();
    for f in &all {
        // Lossy: the catalogue of bad scenarios holds a file that is not UTF-8 on purpose.
        let text = String::from_utf8_lossy(&std::fs::read(f).unwrap()).into_owned();
        for (n, line) in text.lines().enumerate() {
            // This test's own examples.
            if f.ends_with("tests/docs.rs") {
                continue;
            }
            if points_at_an_issue(line) {
                found.push(format!("{}:{}: {}", f.display(), n + 1, line.trim()));
            }
        }
    }
    assert!(found.is_empty(), "references to an issue:\n{}", found.join("\n"));
    assert!(points_at_an_issue("the target the issue sets") && points_at_an_issue("(issue 12, item 8)"));
    assert!(!points_at_an_issue("an issue of wear") && !points_at_an_issue("the tissue"));
}

#[test]
fn the_readme_is_a_user_s_page() {
    let readme = read(&root().join("README.md"));
    let lines = readme.lines().count();
    assert!((100..=180).contains(&lines), "README.md has {lines} lines");
    // Dated measurements belong in docs/performance.md.
    assert!(!readme.contains("2026-"), "a dated measurement in the README");
    assert!(readme.contains("docs/performance.md"));
}
