//! `ema-twin check`: the shipped scenario library passes; a failed expectation is reported with
//! its measured value, in the table, the exit code and the JUnit XML.

use std::path::Path;
use std::process::{Command, Output};

fn check(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ema-twin")).arg("check").args(args).output().unwrap()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The JUnit file's suites: (name, tests, failures, errors) and the testcase count.
fn junit(path: &Path) -> (Vec<(String, usize, usize, usize)>, usize) {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("JUnit XML does not parse: {e}"));
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "testsuites");
    let n = |node: roxmltree::Node, a: &str| node.attribute(a).unwrap().parse::<usize>().unwrap();
    let suites: Vec<_> = root
        .children()
        .filter(|c| c.has_tag_name("testsuite"))
        .map(|s| (s.attribute("name").unwrap().to_string(), n(s, "tests"), n(s, "failures"), n(s, "errors")))
        .collect();
    let cases = root.descendants().filter(|c| c.has_tag_name("testcase")).count();
    assert_eq!(n(root, "tests"), cases);
    assert_eq!(n(root, "failures"), suites.iter().map(|s| s.2).sum::<usize>());
    (suites, cases)
}

/// The whole `scenarios/` folder, as `cargo test` promises: every file runs, every
/// expectation holds, and the JUnit file accounts for all of them.
#[test]
fn the_scenario_library_passes() {
    let dir = tempfile::tempdir().unwrap();
    let xml = dir.path().join("check.xml");
    let out = check(&["scenarios", "--junit", xml.to_str().unwrap()]);
    let text = stdout(&out);
    assert!(out.status.success(), "{text}{}", String::from_utf8_lossy(&out.stderr));
    let files = text.lines().filter(|l| l.starts_with("pass ")).count();
    assert!(files >= 59, "{text}");
    assert!(!text.contains("skip ") && !text.contains("FAIL") && !text.contains("ERROR"), "{text}");
    assert!(text.contains("scenarios/paper/table9_case1.toml") && text.contains("soak_1h"), "{text}");
    let (suites, cases) = junit(&xml);
    assert_eq!(suites.len(), files);
    assert!(suites.iter().all(|s| s.2 == 0 && s.3 == 0));
    let summary = text.lines().find(|l| l.contains("expectations held")).unwrap();
    assert!(summary.contains(&format!("{cases} of {cases} expectations held")), "{summary}");
}

const WRONG: &str = r#"
[profile]
kind = "trapezoid"
speed_rpm = 3000

# Table 4 case 1 is 9.61 A: this bound is wrong on purpose.
[[expect]]
signal = "iq_a"
window_s = "steady"
stat = "max"
max = 9.0

[[expect]]
alarm = "jam"
window_s = "run"

[[expect]]
health = "healthy"
at_s = 18.9
"#;

#[test]
fn a_failed_expectation_reports_what_was_measured() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("nested")).unwrap();
    std::fs::write(dir.path().join("nested/wrong.toml"), WRONG).unwrap();
    std::fs::copy("tests/bad_scenarios/jam_severity.toml", dir.path().join("broken.toml")).unwrap();
    std::fs::copy("scenarios/paper_500rpm.toml", dir.path().join("good.toml")).unwrap();
    std::fs::write(dir.path().join("bare.toml"), "[profile]\nkind = \"trapezoid\"\nspeed_rpm = 100\n")
        .unwrap();
    std::fs::write(dir.path().join("notes.txt"), "not a scenario").unwrap();
    let xml = dir.path().join("out/check.xml");
    std::fs::create_dir(dir.path().join("out")).unwrap();
    let out = check(&[dir.path().to_str().unwrap(), "--junit", xml.to_str().unwrap(), "--jobs", "2"]);
    let text = stdout(&out);
    assert_eq!(out.status.code(), Some(1), "{text}");
    // The peak Iq of the healthy 3000 rpm cycle, as `ema-twin reproduce` gives it.
    assert!(text.contains("FAILED: iq_a max over 2-19 s <= 9 A; measured max 9.5827 A at"), "{text}");
    assert!(text.contains("FAILED: alarm jam raised over 0-20 s; measured never up"), "{text}");
    assert!(!text.contains("health at 18.9 s Healthy"), "passing expectations are not listed: {text}");
    assert!(text.contains("FAIL     1/3"), "{text}");
    assert!(text.contains("ERROR") && text.contains("broken.toml:7: field `faults[0].severity`"), "{text}");
    assert!(text.contains("pass     7/7") && text.contains("good.toml"), "{text}");
    assert!(text.contains("skip") && text.contains("bare.toml (no expectations)"), "{text}");
    assert!(!text.contains("notes.txt"), "{text}");
    assert!(text.contains("2 scenarios run, 2 failed, 1 without expectations skipped"), "{text}");
    let (suites, cases) = junit(&xml);
    assert_eq!(suites.len(), 3, "{suites:?}");
    assert_eq!(cases, 3 + 7 + 1);
    let failing = suites.iter().find(|s| s.0 == "wrong").unwrap();
    assert_eq!((failing.1, failing.2, failing.3), (3, 2, 0));
    assert!(suites.iter().any(|s| s.3 == 1), "the invalid file is an errored suite: {suites:?}");
    let raw = std::fs::read_to_string(&xml).unwrap();
    assert!(raw.contains(r#"<failure message="measured max 9.5827 A at"#), "{raw}");
    // -v lists the passing ones too.
    let out = check(&["-v", dir.path().join("nested").to_str().unwrap()]);
    assert!(stdout(&out).contains("ok: health at 18.9 s Healthy; measured Healthy"), "{}", stdout(&out));
}

#[test]
fn bad_paths_are_errors_not_empty_passes() {
    let out = check(&["no/such/folder"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no/such/folder: No such file or directory"));
    let dir = tempfile::tempdir().unwrap();
    let out = check(&[dir.path().to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no scenario files (*.toml) under"));
    // An unwritable JUnit target fails the command and leaves nothing behind.
    let xml = dir.path().join("missing-dir/check.xml");
    let out = check(&["scenarios/paper_500rpm.toml", "--junit", xml.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot write"), "{out:?}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}
