//! The real-rig benchmark on the Cranfield linear-actuator data (docs/real-data.md). The data
//! are never in the repository: these tests read them from the folder named by
//! `EMA_TWIN_CRANFIELD_DIR` (`.ci/run` sets it when the workplace has the data) and say on
//! stderr that they skipped when it is not set.

use std::path::PathBuf;
use std::process::{Command, Output};

fn data() -> Option<PathBuf> {
    match std::env::var_os("EMA_TWIN_CRANFIELD_DIR") {
        Some(d) => Some(PathBuf::from(d)),
        None => {
            eprintln!(
                "SKIPPED: EMA_TWIN_CRANFIELD_DIR is not set, so the Cranfield rig benchmark did not run"
            );
            None
        }
    }
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ema-twin"))
}

fn ok(out: Output) -> String {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn the_benchmark_meets_its_targets_at_plus_20_and_plus_40_kgf() {
    let Some(dir) = data() else { return };
    let v: serde_json::Value = serde_json::from_str(&ok(bin()
        .args(["validate", "cranfield"])
        .arg(&dir)
        .arg("--json")
        .output()
        .unwrap()))
    .unwrap();
    let states = v["states"].as_array().unwrap();
    let rate = |state: &str, load: f64| {
        let s = states.iter().find(|s| s["state"] == state && s["load_kgf"] == load).unwrap();
        // Every faulty cycle of the load is judged by each of the ten fits.
        assert_eq!(s["cycles"].as_u64().unwrap(), 10 * s["distinct_cycles"].as_u64().unwrap());
        assert!(s["flagged"].as_u64().unwrap() <= s["cycles"].as_u64().unwrap());
        s["rate"].as_f64().unwrap()
    };
    for load in [20.0, 40.0] {
        for state in ["lackLubrication1", "lackLubrication2", "backlash2"] {
            assert!(rate(state, load) >= 0.9, "{state} at {load} kgf: {}", rate(state, load));
        }
        let n = v["normal"].as_array().unwrap().iter().find(|n| n["load_kgf"] == load).unwrap();
        assert_eq!(n["held_out_cycles"], 50);
        assert!(n["rate"].as_f64().unwrap() <= 0.05, "normal at {load} kgf: {n}");
    }
    assert_eq!(v["targets_met"], true);
    // -40 kgf is reported on its own, and every state at every load.
    assert_eq!(states.len(), 3 * 12);
    let acc = v["diagnosis_accuracy"].as_f64().unwrap();
    let confusion = v["diagnosis_confusion"].as_array().unwrap();
    let total: u64 = confusion.iter().flat_map(|r| r.as_array().unwrap()).map(|x| x.as_u64().unwrap()).sum();
    assert_eq!(total, 1945, "every cycle is diagnosed once");
    // The family classifier does better than naming every cycle spalling (1200 of 1945).
    assert!(acc > 1200.0 / 1945.0 + 0.1, "{acc}");
}

#[test]
fn imported_cycles_go_through_fit_and_analyse_as_a_user_runs_them() {
    let Some(dir) = data() else { return };
    let out = std::env::temp_dir().join(format!("ema-twin-cranfield-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    ok(bin().args(["import", "cranfield"]).arg(&dir).arg("--out").arg(&out).output().unwrap());
    let index = std::fs::read_to_string(out.join("index.csv")).unwrap();
    assert_eq!(index.lines().count(), 1 + 1945);
    assert!(index.starts_with("file,state,family,stage,load_kgf,test,cycle,rows\n"));
    // A second import into the same folder replaces nothing.
    let again = bin().args(["import", "cranfield"]).arg(&dir).arg("--out").arg(&out).output().unwrap();
    assert!(!again.status.success() && String::from_utf8_lossy(&again.stderr).contains("exists already"));

    let cycle = |state: &str, test: u32, c: u32| out.join(format!("{state}_load20_test{test}_cycle{c}.csv"));
    // Against the paper actuator's model, a stepper's drive current is not judged.
    let v: serde_json::Value = serde_json::from_str(&ok(bin()
        .arg("analyse")
        .arg(cycle("normal", 10, 1))
        .arg("--json")
        .output()
        .unwrap()))
    .unwrap();
    assert!(
        v["health"]["verdict"].is_null() && v["mismatch"].as_str().unwrap().contains("ema-twin fit"),
        "{v}"
    );

    let mut fit = bin();
    fit.arg("fit");
    for t in 1..=9 {
        for c in 1..=5 {
            fit.arg(cycle("normal", t, c));
        }
    }
    let unit = out.join("unit20.toml");
    let text = ok(fit.arg("--out").arg(&unit).output().unwrap());
    assert!(text.contains("R^2") && text.contains("45 healthy traces"), "{text}");
    let judge = |trace: PathBuf| -> serde_json::Value {
        serde_json::from_str(&ok(bin()
            .arg("analyse")
            .arg(trace)
            .arg("--nominal")
            .arg(&unit)
            .arg("--json")
            .output()
            .unwrap()))
        .unwrap()
    };
    let healthy = (1..=5)
        .filter(|&c| judge(cycle("normal", 10, c))["health"]["classes"] == serde_json::json!(["healthy"]))
        .count();
    assert!(healthy >= 4, "{healthy} of 5 held-out normal cycles Healthy");
    let dry = judge(cycle("lackLubrication2", 10, 1));
    assert_eq!(dry["health"]["classes"], serde_json::json!(["degrading", "faulty"]), "{dry}");
    // The +40 kgf load is outside what a +20 kgf fit covers: said, not judged.
    let heavy = judge(out.join("normal_load40_test1_cycle1.csv"));
    assert!(
        heavy["health"]["verdict"].is_null() && heavy["mismatch"].as_str().unwrap().contains("outside"),
        "{heavy}"
    );
    let _ = std::fs::remove_dir_all(&out);
}
