//! A twin of a unit unlike the paper's actuator: `fit` on its healthy runs recovers what makes
//! it different, `analyse` against the fitted file calls it Healthy where the paper's defaults
//! did not, and a fault on the same unit is still flagged; the same for a drive that logs one
//! unsigned current and positions only (the current-level mode). Through the binary, as a
//! user runs it.

use ema_twin::health::monitor::reference::Reference;
use ema_twin::health::unit::model::UnitModel;
use ema_twin::scenario::Scenario;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

/// Rotor inertia of the unit, kg m^2 (the paper's 0.0138 x 1.5).
const INERTIA: f64 = 0.0207;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ema-twin"))
}

fn ok(out: Output) -> String {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

/// The unit's scenario: rotor inertia x1.5, the contacts' breakaway (Coulomb level) x1.3,
/// realistic sensors, extend and retract at 1200, 2000 and 3000 rpm; a Coulomb rise x1.1
/// from 6 s when `fault`.
fn scenario(seed: u64, fault: bool) -> String {
    let faults = if fault { "[[faults]]\nkind = \"coulomb\"\nfactor = 1.1\nat_s = 6.0\n" } else { "" };
    format!(
        r#"description = "unit unlike the paper's"
seed = {seed}
[params.motor]
inertia_kg_m2 = {INERTIA}
[params.friction.nut]
breakaway_n = 19305.0
[params.friction.screw]
breakaway_n = 11345.1
[sensors]
model = "realistic"
[profile]
kind = "points"
points = [[0.0, 0.0], [0.5, 0.0], [0.8, 1200.0], [2.5, 1200.0], [2.8, 0.0], [3.3, 0.0], [3.6, -1200.0],
          [5.3, -1200.0], [5.6, 0.0], [6.1, 0.0], [6.5, 2000.0], [8.2, 2000.0], [8.6, 0.0], [9.1, 0.0],
          [9.5, -2000.0], [11.2, -2000.0], [11.6, 0.0], [12.1, 0.0], [12.7, 3000.0], [14.4, 3000.0],
          [15.0, 0.0], [15.5, 0.0], [16.1, -3000.0], [17.8, -3000.0], [18.4, 0.0], [19.0, 0.0]]
{faults}"#
    )
}

struct Runs {
    dir: PathBuf,
}

/// Traces of the unit: healthy seeds 1-4 and a faulty seed 5, as `run --csv` writes them, and
/// the same as a current-level drive would log them (`*_stand.csv`).
fn runs() -> &'static Runs {
    static RUNS: OnceLock<Runs> = OnceLock::new();
    RUNS.get_or_init(|| {
        // Under the build's own scratch folder (target/tmp), replaced on each run.
        let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("unit-model");
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        for (seed, fault) in [(1, false), (2, false), (3, false), (4, false), (5, true)] {
            let name = if fault { format!("faulty{seed}") } else { format!("healthy{seed}") };
            let toml = dir.join(format!("{name}.toml"));
            std::fs::write(&toml, scenario(seed, fault)).unwrap();
            let csv = dir.join(format!("{name}.csv"));
            ok(bin().arg("run").arg(&toml).arg("--csv").arg(&csv).output().unwrap());
            std::fs::write(
                dir.join(format!("{name}_stand.csv")),
                stand(&std::fs::read_to_string(&csv).unwrap()),
            )
            .unwrap();
        }
        Runs { dir }
    })
}

/// A `run --csv` trace as a drive that logs positions and one unsigned current: time_s,
/// position_m and current_a = |iq| only.
fn stand(csv: &str) -> String {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (t, x, iq) = (col("time_s"), col("position_m"), col("iq_a"));
    let mut out = String::from("time_s,position_m,current_a\n");
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        let i: f64 = f[iq].parse().unwrap();
        out.push_str(&format!("{},{},{}\n", f[t], f[x], i.abs()));
    }
    out
}

fn path(name: &str) -> PathBuf {
    runs().dir.join(name)
}

fn fit(names: &[&str], out: &str) -> (UnitModel, PathBuf) {
    let out = path(out);
    let mut c = bin();
    c.arg("fit");
    for n in names {
        c.arg(path(n));
    }
    ok(c.arg("--out").arg(&out).output().unwrap());
    (UnitModel::from_toml(&std::fs::read_to_string(&out).unwrap()).unwrap(), out)
}

fn analyse(trace: &str, nominal: Option<&Path>) -> serde_json::Value {
    let mut c = bin();
    c.arg("analyse").arg(path(trace)).arg("--json");
    if let Some(n) = nominal {
        c.arg("--nominal").arg(n);
    }
    serde_json::from_str(&ok(c.output().unwrap())).unwrap()
}

fn unit_params() -> ema_twin::model::params::Params {
    Scenario::parse(&scenario(1, false), Path::new("unit.toml")).unwrap().config.params
}

#[test]
fn fit_recovers_the_unit_and_judges_it_healthy_where_the_defaults_did_not() {
    let against_defaults = analyse("healthy4.csv", None);
    assert_ne!(against_defaults["health"]["classes"], serde_json::json!(["healthy"]), "{against_defaults}");

    let (m, file) = fit(&["healthy1.csv", "healthy2.csv", "healthy3.csv"], "unit.toml");
    let r = Reference::new(&unit_params());
    for d in [m.extend.unwrap(), m.retract.unwrap()] {
        // The acceleration term is the inertia at the motor over Kt: within 10 %.
        let j = d.a_per_accel.abs() * r.kt_nm_per_a;
        assert!((j / r.inertia_kg_m2 - 1.0).abs() < 0.10, "inertia {j} vs {}", r.inertia_kg_m2);
        assert!(r.inertia_kg_m2 > 1.4 * Reference::new(&Default::default()).inertia_kg_m2);
        // The steady current at 2000 rpm is the unit's friction over Kt: within 2 %.
        let w = 2000.0 * std::f64::consts::TAU / 60.0;
        let e = r.at(w);
        let expected = (e.screw_nm + e.motor_nm) / r.kt_nm_per_a;
        let fitted = d.current_sign * d.current_a(&[1.0, w, 0.0, 0.0, 0.0]);
        assert!(
            (fitted / expected - 1.0).abs() < 0.02,
            "2000 rpm: fitted {fitted} A, the unit's {expected} A"
        );
        assert!(d.r2 > 0.95 && d.motions == 9 && d.spread_a > 0.0, "{d:?}");
    }
    let held_out = analyse("healthy4.csv", Some(&file));
    assert_eq!(held_out["health"]["classes"], serde_json::json!(["healthy"]), "{held_out}");
    assert!(held_out["mismatch"].is_null());
    assert!(held_out["health"]["z"].as_f64().unwrap().abs() < 3.0);
    // A Coulomb rise on the same unit is flagged once it has moved under it.
    let faulty = analyse("faulty5.csv", Some(&file));
    assert_eq!(faulty["health"]["classes"], serde_json::json!(["degrading", "faulty"]), "{faulty}");
    let first_flag =
        faulty["health"]["verdicts"].as_array().unwrap().iter().find(|v| v[1] != "Healthy").unwrap();
    assert!(first_flag[0].as_f64().unwrap() > 6.0, "{faulty}");
}

#[test]
fn the_current_level_mode_fits_positions_and_one_drive_current() {
    // Against the paper's model a drive current cannot be judged, and analyse says so.
    let v = analyse("healthy4_stand.csv", None);
    assert!(v["health"]["verdict"].is_null() && v["health"]["classes"] == serde_json::json!([]), "{v}");
    assert_eq!(v["identification"]["friction_reason"]["reason"], "no_torque_current", "{v}");
    let why = v["mismatch"].as_str().unwrap();
    assert!(why.contains("does not match the nominal model") && why.contains("no torque current"), "{why}");

    let (m, file) = fit(&["healthy1_stand.csv", "healthy2_stand.csv", "healthy3_stand.csv"], "stand.toml");
    assert_eq!(m.drive.name(), "current");
    // Speeds are the nut's, derived from positions: the speed term is the motor model's
    // times the lead's rad/s per m/s, within 5 %.
    let (motor, _) = fit(&["healthy1.csv", "healthy2.csv", "healthy3.csv"], "unit_again.toml");
    let per = std::f64::consts::TAU / unit_params().ballscrew.lead_m;
    for (s, f) in [(m.extend.unwrap(), motor.extend.unwrap()), (m.retract.unwrap(), motor.retract.unwrap())] {
        // The unsigned current rises with speed in both directions.
        assert_eq!(s.current_sign, 1.0);
        let ratio = s.a_per_speed / (f.a_per_speed.abs() * per);
        assert!(
            (ratio - 1.0).abs() < 0.05,
            "speed term {} vs {} (ratio {ratio})",
            s.a_per_speed,
            f.a_per_speed
        );
        // 3000 rpm of the motor is 0.25 m/s of the nut (the top is the measured speed's, with its overshoot).
        assert!((s.speed_max / 0.25 - 1.0).abs() < 0.02, "{}", s.speed_max);
    }
    let held_out = analyse("healthy4_stand.csv", Some(&file));
    assert_eq!(held_out["health"]["classes"], serde_json::json!(["healthy"]), "{held_out}");
    // No Kt: nothing is identified, and the text says why.
    let text = ok(bin()
        .arg("analyse")
        .arg(path("healthy4_stand.csv"))
        .arg("--nominal")
        .arg(&file)
        .output()
        .unwrap());
    assert!(text.contains("friction            - (the drive gives no torque current)"), "{text}");
    assert!(text.contains("efficiency          - (the drive gives no torque current)"), "{text}");
    let faulty = analyse("faulty5_stand.csv", Some(&file));
    assert_eq!(faulty["health"]["classes"], serde_json::json!(["degrading", "faulty"]), "{faulty}");
    // A field-oriented trace against a current-level model is refused by kind.
    let out = bin().arg("analyse").arg(path("healthy4.csv")).arg("--nominal").arg(&file).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("does not match the nominal model"));
}

#[test]
fn fit_refuses_runs_it_cannot_fit_and_names_why() {
    let refuse = |names: &[&Path], expect: &str| {
        let mut c = bin();
        c.arg("fit").args(names).arg("--out").arg(path("refused.toml"));
        let out = c.output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr).to_string();
        assert!(!out.status.success() && err.contains(expect), "expected {expect:?}: {err}");
        assert!(!path("refused.toml").exists(), "no file on refusal");
    };
    // One run has three motions a direction: too few.
    refuse(&[&path("healthy1.csv")], "too few motions");
    // Standing still.
    let still = path("still.csv");
    std::fs::write(&still, "time_s,position_m,current_a\n0,0.1,0.3\n0.04,0.1,0.3\n0.08,0.1,0.3\n").unwrap();
    refuse(&[&still], "no motion");
    // One trace logs the load, the other does not.
    let loaded = path("loaded.csv");
    let text = std::fs::read_to_string(path("healthy2_stand.csv")).unwrap();
    let mut lines = text.lines();
    let mut s = format!("{},axial_load_n\n", lines.next().unwrap());
    for l in lines {
        s.push_str(l);
        s.push_str(",100\n");
    }
    std::fs::write(&loaded, s).unwrap();
    refuse(&[&path("healthy1_stand.csv"), &loaded], "inconsistent loads");
    // Two kinds of drive.
    refuse(&[&path("healthy1.csv"), &path("healthy2_stand.csv")], "one kind of drive");
}

#[test]
fn a_broken_unit_model_file_is_refused_with_its_name_and_field() {
    let (_, good) = fit(&["healthy1_stand.csv", "healthy2_stand.csv", "healthy3_stand.csv"], "stand2.toml");
    let text = std::fs::read_to_string(&good).unwrap();
    for (edit, expect) in [
        (text.replace("format = 1", "format = 7"), "format: 7"),
        (text.replacen("spread_a = ", "spread_a = -", 1), "extend.spread_a"),
        (text.replace("drive = \"current\"", "drive = \"hydraulic\""), "drive"),
        ("not toml at all [".to_string(), "bad.toml"),
    ] {
        let bad = path("bad.toml");
        std::fs::write(&bad, &edit).unwrap();
        let out =
            bin().arg("analyse").arg(path("healthy4_stand.csv")).arg("--nominal").arg(&bad).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr).to_string();
        assert!(!out.status.success() && err.contains(expect) && err.contains("bad.toml"), "{expect}: {err}");
        assert!(!err.contains("panicked"));
    }
}

/// The dashboard judges the twin against a loaded unit model through the same judge: its
/// own unit's scenario stays Healthy, and an efficiency drop by key (80 -> 70 %) mid-run is
/// flagged Degrading or Faulty at the next motions.
#[cfg(feature = "dashboard")]
#[test]
fn the_dashboard_loads_a_unit_model_and_flags_a_fault_injected_by_key() {
    use ema_twin::dashboard::app::App;
    use ema_twin::dashboard::keys;
    use ema_twin::health::classify::dataset::envelope_dataset;
    use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
    let (model, _) = fit(&["healthy1.csv", "healthy2.csv", "healthy3.csv"], "dash.toml");
    let run = |press: bool| {
        let sc = Scenario::load(&path("healthy4.toml")).unwrap();
        let mut app = App::new(sc, &envelope_dataset());
        app.set_unit_model(model.clone(), "dash.toml".into()).unwrap();
        app.advance(6.0);
        let before = app.unit().unwrap().0.verdict();
        if press {
            for _ in 0..2 {
                let cmd =
                    keys::command(KeyEvent::new(KeyCode::Char('e'), KeyModifiers::NONE), app.key_mode(false))
                        .unwrap();
                app.handle(cmd);
            }
        }
        while app.cycle_time_s() < 18.9 {
            app.advance(0.01);
        }
        (before, app.unit().unwrap().0.verdict(), app.unit().unwrap().0.motions().len())
    };
    let (before, after, motions) = run(false);
    assert_eq!(before.unwrap().classes.label(), "Healthy");
    assert_eq!(after.unwrap().classes.label(), "Healthy");
    assert_eq!(motions, 6);
    let (before, after, _) = run(true);
    assert_eq!(before.unwrap().classes.label(), "Healthy");
    assert_eq!(after.unwrap().classes.label(), "Degrading or Faulty");
    // A current-level model cannot judge the twin's Iq: refused with the reason.
    let (stand, _) =
        fit(&["healthy1_stand.csv", "healthy2_stand.csv", "healthy3_stand.csv"], "dash_stand.toml");
    let mut app = App::new(Scenario::load(&path("healthy4.toml")).unwrap(), &envelope_dataset());
    assert!(app.set_unit_model(stand, "dash_stand.toml".into()).unwrap_err().contains("drive current"));
}

/// Against the paper actuator's model, a trace it does not fit gets no verdict: a unit drawing
/// half the nominal current, an axial load the model does not have; a trace too slow for its
/// blocks is refused with its rate.
#[test]
fn analyse_says_when_the_paper_model_does_not_fit_the_trace() {
    // A healthy unit of the paper's own parameters, realistic sensors: Healthy as it is.
    let sc = format!("{}/scenarios/monitor/healthy_realistic_1500rpm.toml", env!("CARGO_MANIFEST_DIR"));
    ok(bin().args(["run", &sc, "--csv"]).arg(path("paper.csv")).output().unwrap());
    assert_eq!(analyse("paper.csv", None)["health"]["classes"], serde_json::json!(["healthy"]));
    let csv = std::fs::read_to_string(path("paper.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    let cols: Vec<&str> = header.split(',').collect();
    let iq = cols.iter().position(|c| *c == "iq_a").unwrap();
    let rows: Vec<Vec<String>> = lines.map(|l| l.split(',').map(str::to_string).collect()).collect();
    let write = |name: &str, header: String, rows: &mut dyn Iterator<Item = String>| {
        let mut s = header + "\n";
        for r in rows {
            s.push_str(&r);
            s.push('\n');
        }
        std::fs::write(path(name), s).unwrap();
    };
    // Half the current: the nominal model expects twice what this unit draws.
    write(
        "half.csv",
        header.to_string(),
        &mut rows.iter().map(|r| {
            let mut r = r.clone();
            r[iq] = (r[iq].parse::<f64>().unwrap() * 0.5).to_string();
            r.join(",")
        }),
    );
    let v = analyse("half.csv", None);
    assert!(v["health"]["verdict"].is_null(), "{v}");
    assert_eq!(v["health"]["reason"], "mismatch", "{v}");
    assert!(v["mismatch"].as_str().unwrap().contains("spreads below the model"), "{v}");
    assert!(v["residual_mean_z"].as_f64().unwrap() < -3.0);
    // A 3 kN axial load logged beside a model with none.
    write(
        "loaded_foc.csv",
        format!("{header},axial_load_n"),
        &mut rows.iter().map(|r| format!("{},3000", r.join(","))),
    );
    let v = analyse("loaded_foc.csv", None);
    assert!(v["mismatch"].as_str().unwrap().contains("axial load reaches 3000 N"), "{v}");
    // 25 Hz: refused, naming the rate.
    write("slow.csv", header.to_string(), &mut rows.iter().step_by(40).map(|r| r.join(",")));
    let out = bin().arg("analyse").arg(path("slow.csv")).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("25.0 Hz") && err.contains("--nominal"), "{err}");
}
