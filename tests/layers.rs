//! The source's layers, read from the files themselves: every module path a file names (its
//! `use` declarations and the `crate::` and `super::` paths in its code) must lie in its own
//! layer or one before it, and no files may import each other round a circle.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The top-level modules, inside out: each may import only itself and the ones before it.
const LAYERS: [&str; 12] = [
    "units",
    "model",
    "control",
    "twin",
    "analysis",
    "health",
    "session",
    "scenario",
    "atomic",
    "recording",
    "dashboard",
    "cli",
];

/// The floors of `health`, inside out: a module of one may import only its own floor and the
/// ones before it.
const HEALTH_FLOORS: [&str; 6] = ["features", "classify", "monitor", "traces", "unit", "reports"];

/// A module path (`["twin", "run"]`) and the file that holds it.
type Modules = BTreeMap<Vec<String>, PathBuf>;

fn modules(src: &Path) -> Modules {
    fn walk(dir: &Path, prefix: &[String], out: &mut Modules) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
            if path.is_dir() {
                let mut p = prefix.to_vec();
                p.push(stem);
                walk(&path, &p, out);
            } else if path.extension().is_some_and(|x| x == "rs") {
                let mut p = prefix.to_vec();
                if stem != "mod" {
                    p.push(stem);
                }
                out.insert(p, path);
            }
        }
    }
    let mut out = Modules::new();
    walk(src, &[], &mut out);
    // The crate root and the binary are not layers.
    out.retain(|m, _| !(m.is_empty() || m == &["lib"] || m == &["main"]));
    out
}

/// `text` without comments and string literals, which name paths that are no imports.
fn code(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars().peekable();
    let mut prev = ' ';
    while let Some(c) = chars.next() {
        let before = std::mem::replace(&mut prev, c);
        match c {
            // A raw string, r"..." or r#"..."# (br too): it ends at a quote followed by as many
            // hashes as it opened with, whatever quotes it holds.
            'r' if !(before.is_alphanumeric() || before == '_') || before == 'b' => {
                let ahead: String = chars.clone().take_while(|&d| d == '#').collect();
                if chars.clone().nth(ahead.len()) != Some('"') {
                    out.push(c);
                    continue;
                }
                for _ in 0..=ahead.len() {
                    chars.next();
                }
                let close = format!("\"{ahead}");
                let mut tail = String::new();
                for d in chars.by_ref() {
                    tail.push(d);
                    if tail.ends_with(&close) {
                        break;
                    }
                }
                out.push_str("\"\"");
                prev = '"';
            }
            '/' if chars.peek() == Some(&'/') => {
                for d in chars.by_ref() {
                    if d == '\n' {
                        out.push('\n');
                        break;
                    }
                }
            }
            '"' => {
                let mut escaped = false;
                for d in chars.by_ref() {
                    if d == '"' && !escaped {
                        break;
                    }
                    escaped = d == '\\' && !escaped;
                }
                out.push_str("\"\"");
            }
            // A character literal such as '"' or '{' (lifetimes have no closing quote).
            '\'' => {
                let rest: String = chars.clone().take(3).collect();
                let close = if rest.starts_with('\\') { rest.chars().nth(2) } else { rest.chars().nth(1) };
                if close == Some('\'') {
                    let n = if rest.starts_with('\\') { 3 } else { 2 };
                    for _ in 0..n {
                        chars.next();
                    }
                    out.push_str("' '");
                } else {
                    out.push(c);
                }
            }
            _ => out.push(c),
        }
    }
    out
}

/// The paths a `use` tree names, braces expanded: `a::{b, c::d}` is `a::b` and `a::c::d`; a
/// glob keeps its `::*`.
fn expand(tree: &str) -> Vec<String> {
    let tree = tree.trim();
    let Some(open) = tree.find('{') else {
        let path = tree.split(" as ").next().unwrap().trim();
        return vec![path.to_string()];
    };
    let prefix = &tree[..open];
    let inner = &tree[open + 1..tree.rfind('}').unwrap()];
    let (mut parts, mut depth, mut start) = (Vec::new(), 0, 0);
    for (i, c) in inner.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(&inner[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    parts.push(&inner[start..]);
    parts
        .into_iter()
        .filter(|p| !p.trim().is_empty())
        .flat_map(expand)
        .map(|p| if p == "self" { prefix.trim_end_matches("::").to_string() } else { format!("{prefix}{p}") })
        .collect()
}

/// `code` split into its own text and its inline modules (`mod tests { ... }`), each with its
/// name: `super` inside one is the file's module.
fn inline_modules(code: &str) -> (String, Vec<(String, String)>) {
    let mut own = String::new();
    let mut inner = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find("mod ") {
        let boundary = rest[..i].chars().last().is_none_or(|c| !(c.is_alphanumeric() || c == '_'));
        let after = &rest[i + 4..];
        let name: String = after.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
        let tail = after[name.len()..].trim_start();
        if !boundary || name.is_empty() || !tail.starts_with('{') {
            own.push_str(&rest[..i + 4]);
            rest = after;
            continue;
        }
        own.push_str(&rest[..i]);
        let open = rest.len() - tail.len();
        let mut depth = 0;
        let mut end = rest.len();
        for (k, c) in rest[open..].char_indices() {
            match c {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = open + k + 1;
                        break;
                    }
                }
                _ => {}
            }
        }
        inner.push((name, rest[open + 1..end.saturating_sub(1)].to_string()));
        rest = &rest[end..];
    }
    own.push_str(rest);
    (own, inner)
}

/// The module paths file `module` names, resolved to absolute paths, its inline modules'
/// included.
fn named_paths(module: &[String], text: &str, all: &Modules) -> Vec<Vec<String>> {
    let (own, inner) = inline_modules(&code(text));
    let mut out = paths_in(module, &own, all);
    for (name, body) in inner {
        let mut m = module.to_vec();
        m.push(name);
        out.extend(paths_in(&m, &body, all).into_iter().filter(|p| p != module));
    }
    out.sort();
    out.dedup();
    out
}

/// The module paths the code of module `module` names.
fn paths_in(module: &[String], code: &str, all: &Modules) -> Vec<Vec<String>> {
    let mut paths = Vec::new();
    // `use` declarations, braces and all.
    let mut rest = code;
    while let Some(i) = rest.find("use ") {
        let before = rest[..i].chars().last();
        rest = &rest[i + 4..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        let Some(end) = rest.find(';') else { break };
        paths.extend(expand(&rest[..end]));
        rest = &rest[end..];
    }
    // A glob (`use crate::*`, `use super::*`) makes the modules under it names of their own.
    let globs: Vec<String> = paths.iter().filter_map(|p| p.strip_suffix("::*")).map(str::to_string).collect();
    for p in &mut paths {
        if let Some(base) = p.strip_suffix("::*") {
            *p = base.to_string();
        }
    }
    let glob_bases: Vec<Vec<String>> = globs.iter().filter_map(|g| resolve(module, g, all)).collect();
    // Paths in code: crate::a::b, super::a, and child modules by name (`run::cmd_run`).
    let bytes = code.as_bytes();
    let ident = |b: u8| b.is_ascii_alphanumeric() || b == b'_';
    let mut i = 0;
    while i < bytes.len() {
        if ident(bytes[i]) && (i == 0 || !(ident(bytes[i - 1]) || bytes[i - 1] == b':')) {
            let start = i;
            while i < bytes.len()
                && (ident(bytes[i]) || (bytes[i] == b':' && bytes.get(i + 1) == Some(&b':')))
            {
                i += if bytes[i] == b':' { 2 } else { 1 };
            }
            let p = code[start..i].trim_end_matches(':');
            if p.contains("::") {
                paths.push(p.to_string());
            }
        } else {
            i += 1;
        }
    }
    // `super` is the module's parent (a mod.rs file is its folder's module); a bare first
    // segment is a child module, or one under a glob.
    let mut out = Vec::new();
    for p in paths {
        let Some(abs) = resolve(module, &p, all).or_else(|| {
            glob_bases.iter().find_map(|b| {
                let mut under = b.clone();
                under.extend(p.split("::").map(|s| s.trim().to_string()).filter(|s| !s.is_empty()));
                (under.len() > b.len() && all.contains_key(&under[..=b.len()])).then_some(under)
            })
        }) else {
            continue;
        };
        // The longest prefix that is a module.
        if let Some(m) = (1..=abs.len()).rev().map(|n| abs[..n].to_vec()).find(|m| all.contains_key(m))
            && m != module
        {
            out.push(m);
        }
    }
    out.sort();
    out.dedup();
    out
}

/// Path `p`, as named in module `module`, made absolute; `None` for a bare name that is no
/// child module (a type, a crate).
fn resolve(module: &[String], p: &str, all: &Modules) -> Option<Vec<String>> {
    let segs: Vec<String> = p.split("::").map(|s| s.trim().to_string()).filter(|s| !s.is_empty()).collect();
    let first = segs.first()?;
    Some(match first.as_str() {
        "crate" => segs[1..].to_vec(),
        "super" | "self" => {
            let mut base = module.to_vec();
            let ups = segs.iter().take_while(|s| *s == "super").count();
            base.truncate(base.len().saturating_sub(ups));
            let skip = if first == "self" { 1 } else { ups };
            base.extend(segs[skip..].iter().cloned());
            base
        }
        name => {
            let mut b = module.to_vec();
            b.push(name.to_string());
            if !all.contains_key(&b) {
                return None;
            }
            b.extend(segs[1..].iter().cloned());
            b
        }
    })
}

fn graph() -> (Modules, BTreeMap<Vec<String>, Vec<Vec<String>>>) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let all = modules(&src);
    let mut deps = BTreeMap::new();
    for (m, file) in &all {
        let text = std::fs::read_to_string(file).unwrap();
        deps.insert(m.clone(), named_paths(m, &text, &all));
    }
    (all, deps)
}

fn show(m: &[String]) -> String {
    m.join("::")
}

type Deps = BTreeMap<Vec<String>, Vec<Vec<String>>>;

/// Every import of a module from a later layer, in words.
fn arrows_back_up(deps: &Deps) -> Vec<String> {
    let rank = |m: &[String]| {
        LAYERS.iter().position(|l| *l == m[0]).unwrap_or_else(|| panic!("{} is in no layer", m[0]))
    };
    let mut wrong = Vec::new();
    for (m, ds) in deps {
        for d in ds.iter().filter(|d| rank(d) > rank(m)) {
            wrong.push(format!("{} imports {}", show(m), show(d)));
        }
    }
    wrong
}

/// Every import of a later floor of `health` by a module of an earlier one, in words.
fn floors_back_up(deps: &Deps) -> Vec<String> {
    let floor = |m: &[String]| {
        (m.len() >= 2 && m[0] == "health").then(|| {
            HEALTH_FLOORS
                .iter()
                .position(|f| *f == m[1])
                .unwrap_or_else(|| panic!("{} is on no floor", show(m)))
        })
    };
    let mut wrong = Vec::new();
    for (m, ds) in deps {
        let Some(fm) = floor(m) else { continue };
        for d in ds.iter().filter(|d| floor(d).is_some_and(|fd| fd > fm)) {
            wrong.push(format!("{} imports {}", show(m), show(d)));
        }
    }
    wrong
}

/// The circles of `deps` (Tarjan's strongly connected components of more than one module).
fn circles(deps: &Deps) -> Vec<Vec<String>> {
    struct State<'a> {
        deps: &'a Deps,
        index: BTreeMap<&'a Vec<String>, usize>,
        low: BTreeMap<&'a Vec<String>, usize>,
        stack: Vec<&'a Vec<String>>,
        on: BTreeSet<&'a Vec<String>>,
        circles: Vec<Vec<String>>,
    }
    fn visit<'a>(s: &mut State<'a>, v: &'a Vec<String>) {
        let n = s.index.len();
        s.index.insert(v, n);
        s.low.insert(v, n);
        s.stack.push(v);
        s.on.insert(v);
        for w in s.deps.get(v).into_iter().flatten() {
            if !s.index.contains_key(w) {
                visit(s, w);
                let lw = s.low[w];
                let lv = s.low.get_mut(v).unwrap();
                *lv = (*lv).min(lw);
            } else if s.on.contains(w) {
                let iw = s.index[w];
                let lv = s.low.get_mut(v).unwrap();
                *lv = (*lv).min(iw);
            }
        }
        if s.low[v] == s.index[v] {
            let mut comp = Vec::new();
            while let Some(w) = s.stack.pop() {
                s.on.remove(w);
                comp.push(show(w));
                if w == v {
                    break;
                }
            }
            if comp.len() > 1 {
                comp.sort();
                s.circles.push(comp);
            }
        }
    }
    let mut s = State {
        deps,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        circles: Vec::new(),
    };
    for v in deps.keys() {
        if !s.index.contains_key(v) {
            visit(&mut s, v);
        }
    }
    s.circles
}

#[test]
fn no_module_imports_a_later_layer() {
    let (_, deps) = graph();
    let wrong = arrows_back_up(&deps);
    assert!(wrong.is_empty(), "arrows back up:\n{}", wrong.join("\n"));
    // The reader sees imports at all: the run loop imports the drive's alarms, the command
    // line the scenarios, a file its sibling through `super`.
    let m = |p: &str| p.split("::").map(str::to_string).collect::<Vec<_>>();
    assert!(deps[&m("twin::run")].contains(&m("twin::alarms")));
    assert!(deps[&m("cli::run")].contains(&m("scenario")));
    assert!(deps[&m("dashboard::shown")].contains(&m("dashboard::history")));
}

#[test]
fn health_is_in_floors_that_import_only_downwards() {
    let (all, deps) = graph();
    // health/ holds its mod.rs and its floors: no module of its own beside them.
    let loose: Vec<String> = all
        .keys()
        .filter(|m| m.len() == 2 && m[0] == "health" && !HEALTH_FLOORS.contains(&m[1].as_str()))
        .map(|m| show(m))
        .collect();
    assert!(loose.is_empty(), "modules directly in health/: {loose:?}");
    for f in HEALTH_FLOORS {
        assert!(all.contains_key(&vec!["health".to_string(), f.to_string()]), "no floor health/{f}");
    }
    let wrong = floors_back_up(&deps);
    assert!(wrong.is_empty(), "floors of health imported upwards:\n{}", wrong.join("\n"));
    // The reader sees the floors' imports: the monitor's verdict fuses the k-NN's prediction.
    let m = |p: &str| p.split("::").map(str::to_string).collect::<Vec<_>>();
    assert!(deps[&m("health::monitor::verdict")].contains(&m("health::classify::knn")));
    // Planted: the classes importing the unit model's fit, the one arrow flagged.
    let planted: Deps = [
        (m("health::features::class"), vec![m("health::unit::fit"), m("model::params")]),
        (m("health::unit::fit"), vec![m("health::features::class"), m("health::unit::model")]),
    ]
    .into_iter()
    .collect();
    assert_eq!(floors_back_up(&planted), ["health::features::class imports health::unit::fit"]);
}

#[test]
fn no_files_import_each_other_round_a_circle() {
    let (_, deps) = graph();
    let text: Vec<String> = circles(&deps).iter().map(|c| c.join(" <-> ")).collect();
    assert!(text.is_empty(), "files importing each other round a circle:\n{}", text.join("\n"));
}

#[test]
fn the_checks_catch_an_arrow_back_up_and_a_circle() {
    let m = |p: &str| p.split("::").map(str::to_string).collect::<Vec<_>>();
    let deps: Deps = [
        (m("twin::run"), vec![m("twin::alarms"), m("cli::trace")]),
        (m("twin::alarms"), vec![m("twin::sample")]),
        (m("twin::sample"), vec![m("twin::run")]),
        (m("cli::trace"), vec![m("twin::sample")]),
    ]
    .into_iter()
    .collect();
    assert_eq!(arrows_back_up(&deps), ["twin::run imports cli::trace"]);
    assert_eq!(circles(&deps), [vec!["cli::trace", "twin::alarms", "twin::run", "twin::sample"]]);
}

#[test]
fn the_reader_expands_use_trees_and_skips_comments_and_strings() {
    assert_eq!(
        expand("crate::a::{b, c::{d, e as f}, self}"),
        ["crate::a::b", "crate::a::c::d", "crate::a::c::e", "crate::a"]
    );
    let (own, inner) = inline_modules("use x;\nmod tests {\n use super::*; fn f() { g() }\n}\nmod y;");
    assert_eq!(own, "use x;\n\nmod y;");
    assert_eq!(inner, [("tests".to_string(), "\n use super::*; fn f() { g() }\n".to_string())]);
    let c = code("let x = \"crate::cli::y\"; // crate::dashboard::z\nlet q = '\"'; crate::twin::run");
    assert!(!c.contains("cli") && !c.contains("dashboard") && c.contains("crate::twin::run"), "{c}");
}

#[test]
fn a_glob_import_and_a_raw_string_hide_no_arrow() {
    // Planted in a module of the twin's layer: each names the command line, and the checks see it.
    let (all, _) = graph();
    let m = |p: &str| p.split("::").map(str::to_string).collect::<Vec<_>>();
    let planted = m("twin::run");
    let names_cli = |text: &str| named_paths(&planted, text, &all).iter().any(|p| p[0] == "cli");
    assert!(names_cli("use crate::*;\nfn f() { cli::trace::header(); }\n"));
    assert!(names_cli("use crate::*;\nfn f() -> cli::trace::TraceCsv { todo!() }\n"));
    assert!(names_cli("const A: &str = r#\"a \" b\"#;\nuse crate::cli::trace;\n"));
    assert!(names_cli("const A: &str = r\"\\\";\nuse crate::cli::trace;\n"));
    assert!(names_cli("const A: &[u8] = br##\"\"# \"##;\nfn f() { crate::cli::trace::header(); }\n"));
    // The same code without the arrow passes, and a glob of a sibling is only that sibling's.
    assert!(!names_cli("use crate::*;\nfn f() { twin::alarms::x(); }\n"));
    assert!(!names_cli("const A: &str = r#\"crate::cli::trace \" \"#;\n"));
    assert!(!names_cli("use super::*;\nfn f() { let r = 1; let s = r; }\n"));
    let deps: Deps =
        [(planted.clone(), named_paths(&planted, "use crate::*;\nfn f() { cli::run(); }", &all))]
            .into_iter()
            .collect();
    assert_eq!(arrows_back_up(&deps), ["twin::run imports cli::run"]);
}

#[test]
fn no_code_prints_with_the_macros_that_panic_on_a_failed_write() {
    // `println!` and `eprintln!` panic when their stream is full or gone; every message goes
    // through a write whose failure is handled (the CLI's `say!` for stderr).
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut found = Vec::new();
    for path in modules(&src).values().chain([&src.join("main.rs"), &src.join("lib.rs")]) {
        let text = code(&std::fs::read_to_string(path).unwrap());
        for mac in ["println!", "print!", "eprintln!", "eprint!", "dbg!"] {
            if text
                .match_indices(mac)
                .any(|(i, _)| !text[..i].ends_with(|c: char| c.is_alphanumeric() || c == '_'))
            {
                found.push(format!("{}: {mac}", path.display()));
            }
        }
    }
    assert!(found.is_empty(), "{found:#?}");
}
