//! The README's two commands share one build: every crate that `cargo build` compiles is
//! resolved with the same features when `cargo test` compiles it, so that whichever of the two
//! runs second compiles only ema-twin. A test-only dependency that turns on a feature of a
//! shared crate (a decoder asking for `parking_lot/arc_lock`) breaks that, and this test names
//! the crate and the feature to ask for in `[dependencies]`.

use std::collections::BTreeSet;
use std::process::Command;

/// Every package with its features, as cargo resolves the build with these `edges`.
fn resolved(edges: &str) -> BTreeSet<String> {
    let out = Command::new(env!("CARGO"))
        .args(["tree", "--offline", "--locked", "--prefix", "none", "-f", "{p} [{f}]", "-e", edges])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo runs");
    assert!(out.status.success(), "cargo tree: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| l.trim_end_matches(" (*)").to_string())
        .filter(|l| !l.is_empty())
        .collect()
}

#[test]
fn the_build_and_the_tests_resolve_every_shared_crate_alike() {
    let build = resolved("normal,build");
    let tests = resolved("normal,build,dev");
    // The names, not the feature lists: a crate of the build that the tests resolve otherwise
    // shows as a name in both with different features.
    let name = |l: &String| l.split(" [").next().unwrap_or_default().to_string();
    assert!(build.iter().any(|l| l.starts_with("ema-twin ")), "{build:?}");
    let differing: Vec<String> = build
        .iter()
        .filter(|l| !tests.contains(*l))
        .map(|l| {
            let n = name(l);
            let t: Vec<&String> = tests.iter().filter(|x| name(x) == n).collect();
            format!("{l}  (the tests: {t:?})")
        })
        .collect();
    assert!(
        differing.is_empty(),
        "crates the build resolves with other features than the tests (ask for the tests' features in [dependencies]):\n{}",
        differing.join("\n")
    );
    // The tests' graph holds the test-only crates beside the build's.
    assert!(tests.len() > build.len());
}
