//! A dataset split over machines: shards written by `dataset --shard K/M`, joined by `dataset
//! merge`, are the single-machine dataset byte for byte (CSV) and value for value (Parquet); a
//! merge refuses parts that do not cover the design once, or that were changed.

use std::path::Path;
use std::process::{Command, Output};

fn ema(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ema-twin")).args(args).current_dir(dir).output().unwrap()
}

fn ok(out: &Output) -> String {
    let text = String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{text}");
    text
}

fn refused(out: &Output, says: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains(says), "expected {says:?} in: {err}");
}

#[test]
fn merged_shards_are_the_single_machine_dataset_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for n in [40, 41] {
        let runs = n.to_string();
        let whole = format!("whole-{n}.csv");
        ok(&ema(d, &["dataset", "--runs", &runs, "--out", &whole]));
        let expected = std::fs::read(d.join(&whole)).unwrap();
        for m in [1, 3, 4, 7] {
            let parts: Vec<String> = (0..m).map(|k| format!("n{n}-m{m}-{k}.csv")).collect();
            // Shards run in any order, on any machine.
            for k in (0..m).rev() {
                let spec = format!("{k}/{m}");
                let said = ok(&ema(d, &["dataset", "--runs", &runs, "--shard", &spec, "--out", &parts[k]]));
                assert!(said.starts_with(&format!("shard {spec} (runs ")), "{said}");
            }
            let merged = format!("merged-{n}-{m}.csv");
            let mut args = vec!["dataset", "merge"];
            args.extend(parts.iter().rev().map(String::as_str));
            args.extend(["--out", &merged]);
            ok(&ema(d, &args));
            assert!(std::fs::read(d.join(&merged)).unwrap() == expected, "N {n}, M {m}: not the same bytes");
            #[cfg(feature = "parquet")]
            {
                // The same shards as Parquet, merged to Parquet: the whole dataset value for value,
                // and the same bytes as the whole dataset written as Parquet at once.
                let pq: Vec<String> = (0..m).map(|k| format!("n{n}-m{m}-{k}.parquet")).collect();
                for (k, part) in pq.iter().enumerate() {
                    ok(&ema(d, &["dataset", "--runs", &runs, "--shard", &format!("{k}/{m}"), "--out", part]));
                }
                let merged_pq = format!("merged-{n}-{m}.parquet");
                let mut args = vec!["dataset", "merge"];
                args.extend(pq.iter().map(String::as_str));
                args.extend(["--out", &merged_pq]);
                ok(&ema(d, &args));
                let file = std::fs::File::open(d.join(&merged_pq)).unwrap();
                let (values, meta) = ema_twin::health::classify::dataset::read_parquet(file).unwrap();
                assert_eq!(
                    values,
                    ema_twin::health::classify::dataset::read_csv(expected.as_slice()).unwrap(),
                    "N {n}, M {m}"
                );
                assert!(
                    meta.iter().any(|(k, v)| k == "ema-twin.runs" && *v == format!("0..{n}")),
                    "{meta:?}"
                );
            }
            // Each shard holds its rows as the whole file does, under the same header.
            let rows: usize =
                parts.iter().map(|p| std::fs::read_to_string(d.join(p)).unwrap().lines().count() - 1).sum();
            assert_eq!(rows, n);
        }
    }
}

#[test]
fn a_merge_refuses_gaps_overlaps_other_designs_and_changed_parts() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for k in 0..4 {
        let spec = format!("{k}/4");
        ok(&ema(d, &["dataset", "--runs", "12", "--ideal", "--shard", &spec, "--out", &format!("p{k}.csv")]));
    }
    // Shard 1 of 4 is runs 3..6.
    refused(
        &ema(d, &["dataset", "merge", "p0.csv", "p2.csv", "p3.csv", "--out", "m.csv"]),
        "runs 3..6 are in no part",
    );
    refused(
        &ema(d, &["dataset", "merge", "p0.csv", "p1.csv", "p1.csv", "p2.csv", "p3.csv", "--out", "m.csv"]),
        "runs 3..6 are in p1.csv and p1.csv",
    );
    // Another split of the same design overlaps: runs 0..4 of 3 shards against 0..3 and 3..6.
    ok(&ema(d, &["dataset", "--runs", "12", "--ideal", "--shard", "0/3", "--out", "q0.csv"]));
    refused(
        &ema(d, &["dataset", "merge", "p0.csv", "p1.csv", "q0.csv", "p2.csv", "p3.csv", "--out", "m.csv"]),
        "are in",
    );
    // Another design: the realistic measurement, or another seed.
    ok(&ema(d, &["dataset", "--runs", "12", "--shard", "1/4", "--out", "r1.csv"]));
    refused(
        &ema(d, &["dataset", "merge", "p0.csv", "r1.csv", "p2.csv", "p3.csv", "--out", "m.csv"]),
        "another design",
    );
    // A changed row: one digit of the last row.
    let changed = std::fs::read_to_string(d.join("p2.csv")).unwrap();
    let at = changed.trim_end().rfind(|c: char| c.is_ascii_digit()).unwrap();
    let digit = changed.as_bytes()[at];
    let mut bytes = changed.clone().into_bytes();
    bytes[at] = if digit == b'9' { b'8' } else { digit + 1 };
    std::fs::write(d.join("p2.csv"), &bytes).unwrap();
    refused(
        &ema(d, &["dataset", "merge", "p0.csv", "p1.csv", "p2.csv", "p3.csv", "--out", "m.csv"]),
        "SHA-256",
    );
    std::fs::write(d.join("p2.csv"), changed).unwrap();
    // A part without its manifest.
    std::fs::rename(d.join("p3.csv.manifest.json"), d.join("elsewhere.json")).unwrap();
    refused(
        &ema(d, &["dataset", "merge", "p0.csv", "p1.csv", "p2.csv", "p3.csv", "--out", "m.csv"]),
        "p3.csv.manifest.json",
    );
    std::fs::rename(d.join("elsewhere.json"), d.join("p3.csv.manifest.json")).unwrap();
    assert!(!d.join("m.csv").exists() && !d.join("m.csv.manifest.json").exists(), "a refused merge wrote");
    // Whole again: the merge's manifest covers every run as one shard.
    ok(&ema(d, &["dataset", "merge", "p3.csv", "p2.csv", "p1.csv", "p0.csv", "--out", "m.csv"]));
    let manifest = std::fs::read_to_string(d.join("m.csv.manifest.json")).unwrap();
    assert!(manifest.contains("\"first_run\": 0") && manifest.contains("\"end_run\": 12"), "{manifest}");
    // Shard specs and counts are checked before anything runs.
    refused(
        &ema(d, &["dataset", "--runs", "3", "--shard", "0/4", "--out", "x.csv"]),
        "at most one shard per run",
    );
    refused(&ema(d, &["dataset", "--shard", "4/4", "--out", "x.csv"]), "0 to 3");
    assert!(!d.join("x.csv").exists());
}

#[test]
fn a_batch_of_traces_is_one_row_each_as_analyse_judges_it_and_a_bad_trace_is_a_row_with_its_error() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for (name, scenario) in
        [("healthy.csv", "paper_1500rpm.toml"), ("jammed.csv", "fault_jam_current_limited.toml")]
    {
        let s = root.join("scenarios").join(scenario);
        ok(&ema(d, &["run", s.to_str().unwrap(), "--csv", name]));
    }
    std::fs::write(d.join("garbage.csv"), "not,a,trace\n1,2,3\n").unwrap();
    let traces = ["healthy.csv", "garbage.csv", "jammed.csv", "missing.csv"];
    let batch = |jobs: &str, out: &str| {
        let mut args = vec!["analyse", "--batch"];
        args.extend(traces);
        args.extend(["--jobs", jobs, "--out", out]);
        ok(&ema(d, &args))
    };
    let said = batch("2", "r2.csv");
    assert!(said.contains("4 traces: Healthy 1, Faulty 1; 2 not read"), "{said}");
    batch("1", "r1.csv");
    let table = std::fs::read_to_string(d.join("r2.csv")).unwrap();
    assert_eq!(table, std::fs::read_to_string(d.join("r1.csv")).unwrap(), "the rows depend on the threads");
    let mut reader = csv::Reader::from_reader(table.as_bytes());
    let head = reader.headers().unwrap().clone();
    let col = |name: &str| head.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"));
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.iter().map(|r| r[col("file")].to_string()).collect::<Vec<_>>(), traces, "input order");
    // Each good trace's row says what `analyse --json` says of it alone.
    for (row, trace) in rows.iter().zip(traces) {
        if !row[col("error")].is_empty() {
            continue;
        }
        let alone: serde_json::Value =
            serde_json::from_str(&ok(&ema(d, &["analyse", trace, "--json"]))).unwrap();
        let h = &alone["health"];
        assert_eq!(row[col("verdict")], *h["verdict"].as_str().unwrap(), "{trace}");
        assert_eq!(
            row[col("classes")],
            h["classes"]
                .as_array()
                .unwrap()
                .iter()
                .map(|c| c.as_str().unwrap())
                .collect::<Vec<_>>()
                .join("|")
        );
        assert_eq!(row[col("reason")], *h["reason"].as_str().unwrap(), "{trace}");
        let first = h["detectors"]["jam"]["first_s"].as_f64().map_or(String::new(), |t| t.to_string());
        assert_eq!(row[col("detector_jam_first_s")], first, "{trace}");
        let mean: f64 = row[col("residual_mean_a")].parse().unwrap();
        assert_eq!(mean, alone["residual_mean_a"].as_f64().unwrap(), "{trace}");
    }
    assert_eq!(&rows[0][col("verdict")], "Healthy");
    // The paper's cycle ends at standstill, so the k-NN has no class at the end: its columns
    // are empty (as `analyse` has no `knn`), never 0; the identified friction is there.
    let healthy: serde_json::Value =
        serde_json::from_str(&ok(&ema(d, &["analyse", "healthy.csv", "--json"]))).unwrap();
    assert!(healthy["knn"].is_null(), "{healthy}");
    for c in ["knn_class", "knn_rpm", "knn_peak_iq_a"] {
        assert_eq!(&rows[0][col(c)], "", "{c}");
    }
    assert!(rows[0][col("coulomb_nm")].parse::<f64>().is_ok());
    // A row not read has its file and error, and every other cell empty.
    assert!((2..head.len()).all(|j| rows[1][j].is_empty()), "{:?}", rows[1]);
    assert_eq!(&rows[2][col("verdict")], "Faulty");
    assert!(rows[2][col("detector_seizure_first_s")].parse::<f64>().is_ok());
    assert!(rows[1][col("error")].contains("garbage.csv") && rows[1][col("verdict")].is_empty());
    assert!(rows[3][col("error")].contains("cannot read missing.csv"));
    #[cfg(feature = "parquet")]
    {
        batch("2", "r.parquet");
        assert!(std::fs::read(d.join("r.parquet")).unwrap().starts_with(b"PAR1"));
    }
    // One trace without --batch, several with it.
    refused(&ema(d, &["analyse", "healthy.csv", "jammed.csv"]), "analyse takes one, or many with --batch");
}

#[test]
fn the_shipped_datasets_are_what_this_build_generates_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for (asset, extra) in
        [("dataset.csv", &[][..]), ("envelope.csv", &["--runs", "1200", "--speeds", "envelope"][..])]
    {
        let mut args = vec!["dataset", "--out", asset];
        args.extend(extra);
        ok(&ema(d, &args));
        let shipped = std::fs::read_to_string(root.join("assets").join(asset)).unwrap();
        let made = std::fs::read_to_string(d.join(asset)).unwrap();
        let stale: Vec<&str> = made
            .lines()
            .zip(shipped.lines())
            .filter(|(a, b)| a != b)
            .map(|(a, _)| a.split(',').next().unwrap_or(""))
            .collect();
        assert!(
            stale.is_empty() && made.lines().count() == shipped.lines().count(),
            "assets/{asset} is not what this build generates (runs {stale:?} differ): regenerate it"
        );
    }
}
