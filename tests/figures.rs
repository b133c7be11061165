//! The figures the README and docs quote from a command are what that command prints today:
//! a change that moves a result (a regenerated dataset, a new default) fails here until the
//! documents say the new figure.

use std::path::Path;
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn read(rel: &str) -> String {
    std::fs::read_to_string(root().join(rel)).unwrap()
}

fn ema(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_ema-twin")).args(args).current_dir(root()).output().unwrap();
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

fn json(args: &[&str]) -> serde_json::Value {
    serde_json::from_str(&ema(args)).unwrap()
}

/// A fraction as the documents quote a percentage: one decimal.
fn pct(x: &serde_json::Value) -> String {
    format!("{:.1}", 100.0 * x.as_f64().unwrap_or_else(|| panic!("not a number: {x}")))
}

fn quoted(doc: &str, text: &str, figure: &str) {
    assert!(text.contains(figure), "{doc} does not say \"{figure}\"");
}

#[test]
fn the_classification_figures_are_what_classify_prints() {
    let v = json(&["classify", "--nested", "--json"]);
    let readme = read("README.md");
    let dataset = read("docs/dataset.md");
    let seeds = v["seeds"].as_u64().unwrap();
    let paper = format!("{} +- {} % over {seeds} fold seeds", pct(&v["accuracy"]), pct(&v["accuracy_sd"]));
    quoted("README.md", &readme, &paper);
    let n = &v["improved_nested"];
    let nested = format!(
        "{} +- {} % over {seeds} fold seeds with k chosen by nested",
        pct(&n["accuracy"]),
        pct(&n["accuracy_sd"])
    );
    quoted("README.md", &readme, &nested);
    let ceiling = format!("ceiling of {} %", pct(&v["ceiling_accuracy"]));
    quoted("README.md", &readme, &ceiling);
    quoted("docs/dataset.md", &dataset, &format!("**{} %**", pct(&v["ceiling_accuracy"])));
    quoted(
        "docs/dataset.md",
        &dataset,
        &format!("{} +- {} % (k = 1)", pct(&v["accuracy"]), pct(&v["accuracy_sd"])),
    );
    let improved = &v["improved"];
    quoted(
        "docs/dataset.md",
        &dataset,
        &format!(
            "{} +- {} % (k = {}, on the score)",
            pct(&improved["accuracy"]),
            pct(&improved["accuracy_sd"]),
            improved["k"]
        ),
    );
    // Every line of classify's output that dataset.md quotes (an indented "accuracy" line of a
    // command block) is a line classify prints.
    let text = ema(&["classify"]);
    let printed: Vec<&str> = text.lines().map(str::trim).collect();
    let quotes: Vec<&str> = dataset
        .lines()
        .filter_map(|l| l.strip_prefix("    "))
        .map(str::trim)
        .filter(|l| l.starts_with("accuracy "))
        .collect();
    assert!(quotes.len() >= 2, "{quotes:?}");
    for q in quotes {
        assert!(printed.contains(&q), "docs/dataset.md quotes \"{q}\", classify prints:\n{text}");
    }
}

#[test]
fn the_reproduction_figures_are_what_reproduce_prints() {
    let v = json(&["reproduce", "--json"]);
    let cells = v["cells"].as_array().unwrap();
    let passed = cells.iter().filter(|c| c["pass"] == true).count();
    let largest = |in_table9: bool| {
        cells
            .iter()
            .filter(|c| (c["table"] == 9) == in_table9)
            .map(|c| c["error_pct"].as_f64().unwrap().abs())
            .fold(0.0, f64::max)
    };
    let readme = read("README.md");
    let figure = format!(
        "{passed} of {} cells within tolerance; largest error {:.2} % outside Table 9",
        cells.len(),
        largest(false)
    );
    quoted("README.md", &readme, &figure);
    // "Table 9 within 1.0 %": a bound the cells keep.
    assert!(readme.contains("Table 9 within 1.0 %") && largest(true) <= 1.0, "Table 9: {}", largest(true));
    quoted("docs/model.md", &read("docs/model.md"), &format!("{:.2} %", largest(false)));
}

#[test]
fn the_scenario_library_figures_are_the_library_s() {
    // `check` holds every expectation (tests/check.rs); the README counts them.
    fn walk(dir: &Path, files: &mut usize, expects: &mut usize) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, files, expects);
            } else if p.extension().is_some_and(|x| x == "toml") {
                *files += 1;
                let text = std::fs::read_to_string(&p).unwrap();
                *expects += text.lines().filter(|l| l.trim() == "[[expect]]").count();
            }
        }
    }
    let (mut files, mut expects) = (0, 0);
    walk(&root().join("scenarios"), &mut files, &mut expects);
    quoted("README.md", &read("README.md"), &format!("{files} scenarios, {expects} expectations, all held"));
}
