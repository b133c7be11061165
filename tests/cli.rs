//! The binary end to end: exit codes, JSON shapes, atomic CSV output.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ema-twin"))
}

#[test]
fn run_json_has_the_summary_fields() {
    let out = bin().args(["run", "scenarios/paper_500rpm.toml", "--json"]).output().unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for k in ["peak_iq_steady_a", "peak_iq_start_a", "peak_phase_current_a", "final_speed_rpm"] {
        assert!(v[k].is_number(), "{k} in {v}");
    }
    assert!(v["alarms"].is_array());
    // Table 4 case 7: 1.61 A at 500 rpm, 40/40 deg, 80 %.
    assert!((v["peak_iq_steady_a"].as_f64().unwrap() - 1.61).abs() < 0.03);
    // The friction identified from the drive's measurements, each value valid or null with why.
    let id = &v["identification"];
    assert!(id["friction"]["viscous_nm_s_per_rad"].as_f64().unwrap() > 0.0, "{id}");
    assert!(id["friction_reason"].is_null() && id["efficiency_reason"].is_null(), "{id}");
    assert!((id["efficiency_est_pct"].as_f64().unwrap() - 80.0).abs() < 2.0, "{id}");
}

#[test]
fn run_json_says_why_nothing_was_identified() {
    // A drive that is never asked to move identifies no friction, and says so.
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("still.toml");
    std::fs::write(&sc, "[profile]\nkind = \"points\"\npoints = [[0.0, 0.0], [5.0, 0.0]]\n").unwrap();
    let out = bin().arg("run").arg(&sc).arg("--json").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let id = &v["identification"];
    assert!(id["friction"].is_null() && id["efficiency_est_pct"].is_null(), "{id}");
    assert_eq!(id["friction_reason"]["reason"], "too_few_samples");
    let text = bin().arg("run").arg(&sc).output().unwrap().stdout;
    assert!(String::from_utf8_lossy(&text).contains("friction            - (shaft turning in only 0 ms"));
}

#[test]
fn run_and_the_analysis_of_its_trace_print_the_same_identification() {
    // One rule decides whether a friction term is identified and one renderer prints it: the
    // run and the analysis of its CSV say the same, up to the digits (the analysis reads the
    // CSV's rounded values, from the last start). On the paper's 1500 rpm cycle the Coulomb
    // level is within its standard error of zero, and both say it is not identified.
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("p.csv");
    let run = bin().args(["run", "scenarios/paper_1500rpm.toml", "--csv"]).arg(&csv).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let analysed = bin().arg("analyse").arg(&csv).output().unwrap();
    assert!(analysed.status.success(), "{}", String::from_utf8_lossy(&analysed.stderr));
    let lines = |out: &[u8]| -> Vec<String> {
        String::from_utf8_lossy(out)
            .lines()
            .filter(|l| l.starts_with("friction ") || l.starts_with("efficiency "))
            .map(|l| l.chars().map(|c| if c.is_ascii_digit() { '#' } else { c }).collect())
            .collect()
    };
    let (r, a) = (lines(&run.stdout), lines(&analysed.stdout));
    assert_eq!(r.len(), 2, "{r:?}");
    assert_eq!(r, a);
    assert!(
        r[0].contains("Coulomb not identified (standard error") && r[0].contains("viscous #.##### +- "),
        "{r:?}"
    );
}

#[test]
fn a_position_run_reports_its_largest_position_error_and_a_speed_run_none() {
    // Holding 150 mm against a 10 kN pulse: the loop holds within 0.02 mm (the scenario's
    // comment: 17.5 um measured), and the summary says so.
    let out = bin().args(["run", "scenarios/position_hold_axial_load.toml", "--json"]).output().unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let e = v["max_position_error_mm"].as_f64().unwrap();
    assert!(e > 0.005 && e < 0.02, "{e} mm");
    let text = String::from_utf8(
        bin().args(["run", "scenarios/position_hold_axial_load.toml"]).output().unwrap().stdout,
    )
    .unwrap();
    assert!(text.contains("max position error  0.0"), "{text}");
    let speed = bin().args(["run", "scenarios/paper_500rpm.toml", "--json"]).output().unwrap();
    let v: serde_json::Value = serde_json::from_slice(&speed.stdout).unwrap();
    assert!(v["max_position_error_mm"].is_null(), "{v}");
}

#[test]
fn no_arguments_runs_the_default_scenario() {
    let out = bin().output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("paper_3000rpm") && text.contains("peak Iq, steady"), "{text}");
}

#[test]
fn csv_is_complete_and_decimated() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("trace.csv");
    let out = bin()
        .args(["run", "scenarios/fault_contact_angle_10s.toml", "--every", "100", "--csv"])
        .arg(&csv)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), 24);
    assert_eq!((header[11], header[12]), ("position_m", "position_demand_m"));
    assert_eq!((header[13], header[14]), ("position_error_mm", "end_stop_force_n"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 200_000 / 100, "20 s at 10 kHz, one row in 100");
    assert!((rows[1][0] - 0.01).abs() < 1e-9);
    // Phase currents sum to zero; the ideal sensors measure the true speed.
    for r in &rows {
        // A speed profile's position demand is its position.
        assert_eq!(r[11], r[12]);
        assert_eq!((r[13], r[14]), (0.0, 0.0), "no position error, no end stops");
        assert!((r[6] + r[7] + r[8]).abs() < 1e-3);
        assert_eq!(r[2], r[3]);
        // On the plateau the power columns balance row by row: input = copper loss +
        // mechanical (the stored magnetic energy only changes in transients, where
        // tests/physics.rs checks the integrated balance).
        let (p_in, p_cu, p_mech) = (r[20], r[21], r[22]);
        if (3.0..9.9).contains(&r[0]) || (12.0..18.9).contains(&r[0]) {
            assert!((p_in - p_cu - p_mech).abs() < 1e-3 * p_in.abs() + 0.01, "{r:?}");
        }
        // Te = Kt Iq with Ld = Lq.
        assert!((r[18] - 1.6 * r[5]).abs() < 1e-3 + 1e-4 * r[18].abs(), "{r:?}");
    }
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary file left");
}

#[test]
fn bad_input_exits_non_zero_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("never.csv");
    let out =
        bin().args(["run", "tests/bad_scenarios/jam_severity.toml", "--csv"]).arg(&csv).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("tests/bad_scenarios/jam_severity.toml:7: field `faults[0].severity`"), "{err}");
    assert!(!csv.exists());
    // An out-of-range unit spread names the option and its range, and writes nothing.
    for bad in ["51", "-1", "nan", "x"] {
        let flag = format!("--unit-spread-pct={bad}");
        let out = bin().args(["dataset", flag.as_str(), "--out"]).arg(&csv).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{bad}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("--unit-spread-pct") && err.contains("0 to 50 %"), "{bad}: {err}");
        assert!(!csv.exists());
    }
    // A dataset of one row cannot be cross-validated: said so, not as a range of 2 to 1.
    let one = dir.path().join("one.csv");
    let shipped = std::fs::read_to_string("assets/dataset.csv").unwrap();
    std::fs::write(&one, shipped.lines().take(2).collect::<Vec<_>>().join("\n")).unwrap();
    let out = bin().args(["classify", "--data"]).arg(&one).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("has 1 row(s)") && err.contains("needs at least 2"), "{err}");
    let out = bin().args(["run", "nope.toml"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    // An unwritable target is an error, not a panic.
    let out = bin().args(["run", "--csv", "/nonexistent-dir/x.csv"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot write /nonexistent-dir/x.csv"));
}

#[test]
fn reproduce_and_bench_json() {
    let out = bin().args(["reproduce", "--json"]).output().unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["pass"], true);
    let cell = &v["cells"][0];
    for k in ["table", "paper", "twin", "error_pct", "pass"] {
        assert!(!cell[k].is_null(), "{k}");
    }
    let out = bin().args(["bench", "--repeat", "1", "--json"]).output().unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["steps_per_second"].as_f64().unwrap() > 0.0 && v["realtime_factor"].as_f64().unwrap() > 0.0);
    assert_eq!(v["steps"], 200_000);
}

#[test]
fn dataset_and_classify_end_to_end() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("d.csv");
    let out = bin().args(["dataset", "--runs", "36", "--jobs", "2", "--out"]).arg(&csv).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 37, "header + 36 rows");
    let out = bin().args(["classify", "--folds", "3", "--json", "--data"]).arg(&csv).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // Both protocols report the mean and spread over fold seeds and leave-one-out, whose
    // confusion counts every row once.
    for p in [&v, &v["improved"]] {
        let (acc, sd, loo) = (
            p["accuracy"].as_f64().unwrap(),
            p["accuracy_sd"].as_f64().unwrap(),
            p["loo_accuracy"].as_f64().unwrap(),
        );
        assert!((0.0..=1.0).contains(&acc) && (0.0..=0.5).contains(&sd) && (0.0..=1.0).contains(&loo), "{p}");
        assert_eq!(p["seeds"], 20);
        let confusion: Vec<Vec<u64>> = serde_json::from_value(p["confusion"].clone()).unwrap();
        assert_eq!(confusion.iter().flatten().sum::<u64>(), 36);
        let diagonal: u64 = (0..3).map(|i| confusion[i][i]).sum();
        assert!((loo - diagonal as f64 / 36.0).abs() < 1e-12);
    }
    assert_eq!((v["k"].clone(), v["improved"]["k"].clone()), (1.into(), 31.into()));
    assert_eq!(v["protocol"], "paper");
    assert_eq!(v["improved"]["protocol"], "improved");
    let out = bin()
        .args(["classify", "--folds", "3", "--seeds", "4", "--json", "--data"])
        .arg(&csv)
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["seeds"], 4);
    // Plots are written on request: a confusion chart per protocol that says what it shows.
    let plots = dir.path().join("plots");
    let out = bin().args(["classify", "--plots"]).arg(&plots).output().unwrap();
    assert!(out.status.success());
    for f in ["confusion_paper.svg", "confusion_improved.svg", "scatter.svg", "scatter.csv"] {
        assert!(std::fs::read_to_string(plots.join(f)).unwrap().len() > 100, "{f}");
    }
    let paper = std::fs::read_to_string(plots.join("confusion_paper.svg")).unwrap();
    for text in [
        "Paper protocol",
        "k = 1",
        "10-fold",
        "20 seeds",
        "leave-one-out",
        "predicted class",
        "true class",
        "recall",
        "precision",
    ] {
        assert!(paper.contains(text), "confusion chart lacks {text:?}");
    }
    let scatter = std::fs::read_to_string(plots.join("scatter.svg")).unwrap();
    for text in ["side by side", "Healthy (223)", "Degrading (222)", "Faulty (222)", "x1.2 load"] {
        assert!(scatter.contains(text), "scatter lacks {text:?}");
    }
    let out = bin().args(["classify", "--queries", "--json"]).output().unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["total"], 55);
    assert_eq!(v["rows"][0]["paper"].as_array().unwrap().len(), 5);
    assert_eq!(v["rows"][0]["twin"].as_array().unwrap().len(), 5);
    let out = bin().args(["classify", "--data", "missing.csv"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot read missing.csv"));
}

#[test]
fn figures_are_written_with_their_data() {
    let dir = tempfile::tempdir().unwrap();
    let out = bin().arg("figures").arg(dir.path()).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for f in [
        "fig12_iq_three_speeds",
        "fig14_stribeck_spike",
        "fig15_speed_sweep",
        "fig19_viscous_friction",
        "fig20_contact_angle_fault",
        "fig21_scatter",
        "fig22_confusion",
    ] {
        let svg = std::fs::read_to_string(dir.path().join(format!("{f}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("</svg>"), "{f}");
        let csv = std::fs::read_to_string(dir.path().join(format!("{f}.csv"))).unwrap();
        assert!(csv.lines().count() > 3, "{f}");
    }
    // Figure 19's data: peak Iq rises with viscous friction at every speed, by about the factor.
    let csv = std::fs::read_to_string(dir.path().join("fig19_viscous_friction.csv")).unwrap();
    let at = |series: &str, rpm: &str| -> f64 {
        csv.lines()
            .find(|l| l.starts_with(&format!("{series},{rpm},")))
            .unwrap()
            .rsplit(',')
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    let ratio = at("viscous x3", "3000") / at("viscous x1", "3000");
    assert!(ratio > 2.9 && ratio < 3.0, "{ratio}");
}

#[cfg(feature = "recording")]
#[test]
fn sigterm_mid_run_leaves_a_complete_recording_and_no_csv() {
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("long.toml");
    std::fs::write(&sc, "[profile]\nkind = \"trapezoid\"\nspeed_rpm = 1500\nduration_s = 600.0\n").unwrap();
    let rrd = dir.path().join("long.rrd");
    let csv = dir.path().join("long.csv");
    let mut child =
        bin().arg("run").arg(&sc).arg("--record").arg(&rrd).arg("--csv").arg(&csv).spawn().unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let pid = child.id().to_string();
    assert!(Command::new("kill").args(["-TERM", &pid]).status().unwrap().success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(143), "a run ended by SIGTERM exits 128 + 15");
    assert!(!csv.exists(), "no partial CSV");
    // The recording is closed: it decodes to its end (the footer is there) with rows in it.
    let bytes = std::fs::read(&rrd).unwrap();
    assert!(bytes.len() > 10_000);
    let mut n = 0;
    for msg in re_log_encoding::DecoderApp::decode_eager(bytes.as_slice()).unwrap() {
        let _msg = msg.expect("every message decodes");
        n += 1;
    }
    assert!(n > 3);
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names.len(), 2, "scenario and recording only: {names:?}");
}

/// Runs `ema-twin ARGS`, sends it SIGTERM after `ms` milliseconds and collects its output.
fn terminate_after(args: &[&std::ffi::OsStr], ms: u64) -> std::process::Output {
    use std::process::Stdio;
    let child = bin().args(args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    std::thread::sleep(std::time::Duration::from_millis(ms));
    let pid = child.id().to_string();
    assert!(Command::new("kill").args(["-TERM", &pid]).status().unwrap().success());
    child.wait_with_output().unwrap()
}

fn listing(dir: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Interrupted commands leave no half-written output: no JUnit file from `check`, no dataset,
/// no JSON summary on stdout from `run`, and no temporary files beside the targets.
#[test]
fn interrupted_commands_write_no_partial_output() {
    let dir = tempfile::tempdir().unwrap();
    let long = "[profile]\nkind = \"trapezoid\"\nspeed_rpm = 1500\nduration_s = 3000.0\n\n\
                [[expect]]\nsignal = \"iq_a\"\nwindow_s = \"steady\"\nstat = \"max\"\nmax = 10.0\n";
    let sc = dir.path().join("long.toml");
    std::fs::write(&sc, long).unwrap();
    let os = |s: &'static str| std::ffi::OsStr::new(s);
    let xml = dir.path().join("check.xml");
    let out = terminate_after(&[os("check"), sc.as_os_str(), os("--junit"), xml.as_os_str()], 800);
    assert_eq!(out.status.code(), Some(143));
    assert!(out.stdout.is_empty(), "no table from an interrupted check");
    assert!(String::from_utf8_lossy(&out.stderr).contains("no JUnit file written"));
    assert_eq!(listing(dir.path()), ["long.toml"]);

    let out = terminate_after(&[os("run"), os("--json"), sc.as_os_str()], 800);
    assert_eq!(out.status.code(), Some(143));
    assert!(out.stdout.is_empty(), "no JSON summary of a partial run");

    let csv = dir.path().join("data.csv");
    let out = terminate_after(&[os("dataset"), os("--runs"), os("5000"), os("--out"), csv.as_os_str()], 800);
    assert!(!out.status.success());
    assert_eq!(listing(dir.path()), ["long.toml"], "no dataset, no temporary file");
}

#[test]
fn unwritable_outputs_are_errors_and_leave_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    // A folder that is a file, a dataset into a missing folder.
    let out = bin().arg("figures").arg(&file).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    let out =
        bin().args(["dataset", "--runs", "3", "--out"]).arg(dir.path().join("no/such.csv")).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot write"), "{out:?}");
    assert_eq!(listing(dir.path()), ["a-file"]);
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "x");
}

/// Every signal a run ends on (hang-up from a closed SSH session, quit, the user signals, as
/// well as interrupt and terminate) ends it cleanly: exit status 128 + the signal, no CSV, no
/// temporary file beside it.
#[test]
fn each_handled_signal_ends_a_run_cleanly_with_its_own_status() {
    use std::process::Stdio;
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("long.toml");
    std::fs::write(&sc, "[profile]\nkind = \"trapezoid\"\nspeed_rpm = 1500\nduration_s = 3000.0\n").unwrap();
    for (name, number) in [("HUP", 1), ("INT", 2), ("QUIT", 3), ("USR1", 10), ("USR2", 12), ("TERM", 15)] {
        let csv = dir.path().join("out.csv");
        let child = bin()
            .arg("run")
            .arg(&sc)
            .arg("--csv")
            .arg(&csv)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(400));
        let pid = child.id().to_string();
        assert!(Command::new("kill").args([&format!("-{name}"), &pid]).status().unwrap().success());
        let out = child.wait_with_output().unwrap();
        assert_eq!(out.status.code(), Some(128 + number), "SIG{name}: {out:?}");
        assert!(String::from_utf8_lossy(&out.stderr).contains("no CSV written"), "SIG{name}");
        assert_eq!(listing(dir.path()), ["long.toml"], "SIG{name} left a file");
    }
}

/// The commands that do not poll for signals (dataset, monitor, classify, figures) run under a
/// watchdog: every handled signal ends them within a second with 128 + its number, and leaves
/// neither an output nor a temporary file.
#[test]
fn signals_end_the_batch_commands_with_their_status_and_leave_nothing() {
    use std::process::Stdio;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let commands: [&[&str]; 3] = [
        &["dataset", "--runs", "5000", "--out", "data.csv"],
        &["monitor", "--runs", "5000"],
        &["classify", "--seeds", "1000", "--forest", "--plots", "plots"],
    ];
    for args in commands {
        for (name, number) in [("HUP", 1), ("QUIT", 3), ("USR1", 10), ("TERM", 15)] {
            let child = bin()
                .args(args)
                .current_dir(d)
                .stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap();
            std::thread::sleep(std::time::Duration::from_millis(300));
            let pid = child.id().to_string();
            assert!(Command::new("kill").args([&format!("-{name}"), &pid]).status().unwrap().success());
            let t0 = std::time::Instant::now();
            let out = child.wait_with_output().unwrap();
            assert!(
                t0.elapsed() < std::time::Duration::from_secs(1),
                "{args:?} SIG{name}: {:?}",
                t0.elapsed()
            );
            assert_eq!(out.status.code(), Some(128 + number), "{args:?} SIG{name}: {out:?}");
            let left = listing(d);
            assert!(left.iter().all(|f| f == "plots"), "{args:?} SIG{name} left {left:?}");
            if d.join("plots").exists() {
                assert_eq!(listing(&d.join("plots")), Vec::<String>::new(), "{args:?} SIG{name}");
            }
        }
    }
}

/// A plotting command whose last output fails replaces none of the files of its previous run:
/// all are renamed into place together at the end.
#[test]
fn a_plot_set_that_fails_at_its_last_file_replaces_none_of_the_previous_set() {
    use std::os::unix::fs::MetadataExt;
    let dir = tempfile::tempdir().unwrap();
    for (args, last) in [
        (&["figures", "out"][..], "fig22_confusion.csv"),
        (&["classify", "--seeds", "2", "--plots", "out"][..], "scatter.csv"),
    ] {
        let out_dir = dir.path().join("out");
        let _ = std::fs::remove_dir_all(&out_dir);
        let ok = bin().args(args).current_dir(dir.path()).output().unwrap();
        assert!(ok.status.success(), "{args:?}: {ok:?}");
        // The last file the command writes becomes a folder, which it refuses to replace.
        std::fs::remove_file(out_dir.join(last)).unwrap();
        std::fs::create_dir(out_dir.join(last)).unwrap();
        let inodes = |d: &std::path::Path| -> Vec<(String, u64)> {
            listing(d)
                .into_iter()
                .map(|f| (f.clone(), std::fs::metadata(d.join(&f)).unwrap().ino()))
                .collect()
        };
        let before = inodes(&out_dir);
        assert!(before.len() > 3, "{before:?}");
        let failed = bin().args(args).current_dir(dir.path()).output().unwrap();
        assert_eq!(failed.status.code(), Some(2), "{args:?}: {failed:?}");
        let err = String::from_utf8_lossy(&failed.stderr);
        assert!(err.contains(last) && err.contains("a folder"), "{err}");
        assert_eq!(inodes(&out_dir), before, "{args:?}: files replaced or left behind");
    }
    // `classify --plots` checks its files before cross-validating: nothing is computed or
    // printed for a target it would refuse.
    let refused = bin()
        .args(["classify", "--forest", "--seeds", "1000", "--plots", "out"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(refused.status.code(), Some(2), "{refused:?}");
    assert!(refused.stdout.is_empty(), "{}", String::from_utf8_lossy(&refused.stdout));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("--plots: refusing to write"), "{refused:?}");
}

#[test]
fn analyse_reads_every_sample_of_a_fast_drive_at_its_own_rate() {
    // Above 20 kHz a row interval is no whole number of microseconds; the CSV then prints
    // nanoseconds, and a trace whose times were rounded to microseconds reads evenly spaced too.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for rate in [30_000u32, 70_000, 300_000] {
        let scenario = format!(
            "[profile]\nkind = \"trapezoid\"\nspeed_rpm = 1500\nstart_s = 0.1\nduration_s = 0.6\ndecel_start_s = 0.5\n\n[params.drive]\nsample_rate_hz = {rate}\n"
        );
        std::fs::write(d.join("fast.toml"), scenario).unwrap();
        let out = bin()
            .args(["run", "fast.toml", "--csv", "fast.csv", "--every", "1"])
            .current_dir(d)
            .output()
            .unwrap();
        assert!(out.status.success(), "{rate}: {}", String::from_utf8_lossy(&out.stderr));
        let csv = std::fs::read_to_string(d.join("fast.csv")).unwrap();
        let t1 = csv.lines().nth(2).unwrap().split(',').next().unwrap().to_string();
        assert_eq!(t1.split_once('.').unwrap().1.len(), 9, "{rate}: {t1}");
        // The same trace with its times rounded to microseconds, as another tool may write it.
        let coarse: String = csv
            .lines()
            .enumerate()
            .map(|(i, l)| match (i, l.split_once(',')) {
                (0, _) | (_, None) => format!("{l}\n"),
                (_, Some((t, rest))) => format!("{:.6},{rest}\n", t.parse::<f64>().unwrap()),
            })
            .collect();
        std::fs::write(d.join("coarse.csv"), coarse).unwrap();
        for file in ["fast.csv", "coarse.csv"] {
            let out = bin().args(["analyse", file]).current_dir(d).output().unwrap();
            let text = String::from_utf8_lossy(&out.stdout);
            assert!(out.status.success(), "{rate} {file}: {}", String::from_utf8_lossy(&out.stderr));
            let hz: f64 =
                text.split(" s apart: ").nth(1).unwrap().split(" Hz").next().unwrap().parse().unwrap();
            assert!((hz / f64::from(rate) - 1.0).abs() < 1e-3, "{rate} {file}: read at {hz} Hz");
            assert!(text.contains("verdict             Healthy"), "{rate} {file}: {text}");
        }
    }
}
