//! The model-based monitor against what was done to the actuator: no false alarm on the
//! realistic healthy units, every jam onset and efficiency loss of the grid detected within
//! 1 s and classed by Table 3, every Stribeck rise at the next start, a seizure alarmed within 100 ms at any speed, and recorded
//! traces analysed to the same verdict as the live run, whichever simulator made them.

use ema_twin::health::features::class::HealthClass;
use ema_twin::health::monitor::detectors::{Detector, HealthMonitor, JAM_FAULTY};
use ema_twin::health::monitor::trials;
use ema_twin::health::traces::analyser::TraceAnalyser;
use ema_twin::twin::alarms::{AlarmKind, AlarmMonitor};
use ema_twin::twin::faults::{Fault, FaultKind};
use ema_twin::twin::paper::paper_cycle;
use ema_twin::twin::sensors::SensorConfig;
use ema_twin::twin::{Sample, Twin};
use std::process::Command;

#[test]
fn healthy_units_raise_no_detector() {
    // A third of 150 runs: 50 units with their own friction spread, noise and gusts.
    let healthy = trials::healthy(150, 2018, || {});
    assert!(healthy.len() >= 45, "{}", healthy.len());
    for o in &healthy {
        let raised: Vec<&str> = Detector::ALL
            .iter()
            .enumerate()
            .filter(|(k, _)| o.early[*k] > 0 || o.first_s[*k].is_some())
            .map(|(_, d)| d.name())
            .collect();
        assert!(raised.is_empty(), "{}: {raised:?}", o.case);
        // Within the thresholds with a margin, so the zero is not luck.
        assert!(o.max_z < 0.8 * ema_twin::health::monitor::detectors::Z_EXCESS, "{}: z {}", o.case, o.max_z);
        // Each unit starts twice: the second start calibrates the breakaway detector.
        let ratio = o.breakaway_ratio.expect("two starts judged");
        assert!(
            (0.95..1.0 + 0.8 * ema_twin::health::monitor::detectors::BREAKAWAY_RISE).contains(&ratio),
            "{}: breakaway ratio {ratio}",
            o.case
        );
        assert!(!o.end.verdict.classes.contains(HealthClass::Faulty), "{}", o.case);
    }
}

#[test]
fn the_fault_grid_is_detected_within_a_second_and_classed_by_table_3() {
    let grid = trials::grid();
    let outcomes: Vec<_> =
        grid.iter().enumerate().map(|(i, c)| (c, trials::fault(c, i as u64 + 1))).collect();
    let mut wrong = Vec::new();
    for (c, o) in &outcomes {
        let end = o.end.verdict.classes;
        let label = format!("{} at {} rpm, {} %", o.case, c.rpm, c.efficiency_pct);
        if o.early.iter().any(|&n| n > 0) {
            wrong.push(format!("{label}: a detector rose before the fault"));
        }
        match c.kind {
            FaultKind::Jam { severity, .. } => {
                assert!(severity >= JAM_FAULTY);
                if o.delay_s().is_none_or(|d| d > 1.0) {
                    wrong.push(format!("{label}: detected after {:?} s", o.delay_s()));
                }
                if end.single() != Some(HealthClass::Faulty) {
                    wrong.push(format!("{label}: ends {}", end.label()));
                }
                if o.plateau.verdict.classes.worst() != Some(HealthClass::Faulty) {
                    wrong.push(format!(
                        "{label}: plateau verdict {} leaves Faulty out",
                        o.plateau.verdict.classes.label()
                    ));
                }
            }
            FaultKind::EfficiencyDrop { drop } => {
                if o.delay_s().is_none_or(|d| d > 1.0) {
                    wrong.push(format!("{label}: detected after {:?} s", o.delay_s()));
                }
                // Table 3 for the efficiency now: 15-35 % Faulty, 35-65 % Degrading, 70-80 % Healthy.
                let now = c.efficiency_pct - 100.0 * drop;
                let ok = match now {
                    e if e < 35.0 => end.single() == Some(HealthClass::Faulty),
                    e if e <= 65.0 => end.single() == Some(HealthClass::Degrading),
                    _ => end.contains(HealthClass::Healthy) && !end.contains(HealthClass::Faulty),
                };
                if !ok || o.end.detector(Detector::Jam) {
                    wrong.push(format!(
                        "{label}: ends {} (jam {})",
                        end.label(),
                        o.end.detector(Detector::Jam)
                    ));
                }
            }
            FaultKind::LoadFactor { .. } => {
                // A gust is an efficiency loss to current: never a jam once the ramp down has
                // shown the excess at other speeds.
                if o.end.detector(Detector::Jam) || o.first_s[Detector::Jam as usize].is_some() {
                    wrong.push(format!("{label}: gust taken for a jam"));
                }
            }
            FaultKind::Coulomb { .. } => {
                // Fc x1.5 lifts friction by half its breakaway force at every speed, as a jam
                // onset does (friction towards breakaway), more than the healthy load: seen
                // at once, and Faulty by the time the ramp down has shown it at other speeds.
                if o.delay_s().is_none_or(|d| d > 1.0) {
                    wrong.push(format!("{label}: detected after {:?} s", o.delay_s()));
                }
                if end.single() != Some(HealthClass::Faulty) {
                    wrong.push(format!("{label}: ends {}", end.label()));
                }
            }
            FaultKind::Stribeck { .. } => {
                // Switched in at standstill: the next start, 1 s later, shows it once its
                // breakaway window has passed. Friction degrading at the contacts is Degrading
                // (Faulty where the efficiency already was), never a jam.
                let next_start = ema_twin::model::profile::paper_cycle::START_S;
                let brk = o.first_s[Detector::Breakaway as usize];
                if brk.is_none_or(|t| !(next_start..next_start + 0.6).contains(&t)) {
                    wrong.push(format!("{label}: breakaway detector at {brk:?} s"));
                }
                if end.contains(HealthClass::Healthy) || o.end.detector(Detector::Jam) {
                    wrong.push(format!(
                        "{label}: ends {} (jam {})",
                        end.label(),
                        o.end.detector(Detector::Jam)
                    ));
                }
            }
            _ => unreachable!(),
        }
    }
    assert!(wrong.is_empty(), "{} of {} cases:\n{}", wrong.len(), outcomes.len(), wrong.join("\n"));
}

#[test]
fn a_seizure_raises_the_jam_alarm_within_100_ms_at_any_speed() {
    for rpm in [250.0, 1000.0, 2000.0, 3000.0] {
        let (mut cfg, _, _) = paper_cycle(rpm);
        cfg.sensors = SensorConfig::realistic(cfg.params.drive.sample_time_s());
        cfg.faults.push(Fault { kind: FaultKind::Seizure, at_s: 10.0, ramp_s: 0.0, until_s: None });
        let ts = cfg.params.drive.sample_time_s();
        let mut twin = Twin::new(cfg);
        let mut alarms = AlarmMonitor::new(ts);
        let mut monitor = HealthMonitor::new(twin.params(), ts);
        let (mut alarm_s, mut detector_s) = (None, None);
        while twin.time_s() < 12.0 {
            let s = twin.step();
            let flags = alarms.push(&s);
            monitor.push(s.speed_ref_rad_s, s.speed_meas_rad_s, s.i_dq_meas.y, s.current_limited);
            if flags[AlarmKind::Jam.index()] {
                assert!(s.t_s >= 10.0, "{rpm} rpm: jam alarm before the seizure at {} s", s.t_s);
                alarm_s.get_or_insert(s.t_s - 10.0);
            }
            if monitor.state().detector(Detector::Seizure) {
                detector_s.get_or_insert(s.t_s - 10.0);
            }
        }
        assert!(alarm_s.is_some_and(|t| t <= 0.1), "{rpm} rpm: {alarm_s:?}");
        assert!(detector_s.is_some_and(|t| t <= 0.1), "{rpm} rpm: {detector_s:?}");
        assert_eq!(monitor.state().verdict.classes.single(), Some(HealthClass::Faulty));
        // The motor is held: it turns no more than a few mrad/s.
        let s = twin.step();
        assert!(s.speed_rad_s.abs() < 0.05, "{rpm} rpm: {} rad/s", s.speed_rad_s);
    }
}

/// Writes `samples` as a CSV with phase currents and the electrical angle (what a test stand
/// logs), every `every`-th sample.
fn phase_csv(samples: &[Sample], every: usize) -> String {
    let mut s = String::from("time_s,theta_e_rad,ia_a,ib_a,ic_a,speed_rpm,speed_demand_rpm\n");
    for x in samples.iter().step_by(every) {
        let p = x.phase_currents();
        let rpm = ema_twin::units::RPM_PER_RAD_S;
        s += &format!(
            "{:.6},{:.9},{:.5},{:.5},{:.5},{:.4},{:.4}\n",
            x.t_s,
            x.theta_e_rad,
            p.x,
            p.y,
            p.z,
            x.speed_meas_rad_s * rpm,
            x.speed_ref_rad_s * rpm
        );
    }
    s
}

/// A trace's analysis that the paper model's monitor judged: its rows, and what it made of
/// them (`a.verdict`, `a.report`).
#[derive(Debug)]
struct Judged {
    rows: u64,
    monitored: ema_twin::health::traces::analyser::Monitored,
}

impl std::ops::Deref for Judged {
    type Target = ema_twin::health::traces::analyser::Monitored;
    fn deref(&self) -> &Self::Target {
        &self.monitored
    }
}

fn analyse(csv: &str) -> Result<Judged, String> {
    let mut r = csv::ReaderBuilder::new().flexible(true).from_reader(csv.as_bytes());
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
    let rows = ema_twin::health::classify::dataset::envelope_dataset();
    let mut a = TraceAnalyser::new(&header, ema_twin::model::params::Params::default(), &rows)
        .map_err(|e| e.to_string())?;
    for rec in r.records() {
        let rec = rec.unwrap();
        a.push(rec.position().unwrap().line(), &rec).map_err(|e| e.to_string())?;
    }
    let a = a.finish().map_err(|e| e.to_string())?;
    Ok(Judged { rows: a.rows, monitored: a.monitored.expect("a torque current is judged") })
}

#[test]
fn a_recorded_phase_current_trace_gives_the_live_verdict() {
    // A noisy 1500 rpm cycle with a screw jam onset at 10 s, logged as phase currents and
    // angle at the control rate: the offline verdict is the live one.
    let (mut cfg, duration, _) = paper_cycle(1500.0);
    cfg.sensors = SensorConfig::realistic(cfg.params.drive.sample_time_s());
    cfg.seed = 7;
    cfg.faults.push(Fault {
        kind: FaultKind::Jam { contact: ema_twin::twin::faults::Contact::Screw, severity: 0.4 },
        at_s: 10.0,
        ramp_s: 0.0,
        until_s: None,
    });
    let ts = cfg.params.drive.sample_time_s();
    let mut twin = Twin::new(cfg);
    let mut live = HealthMonitor::new(twin.params(), ts);
    let mut samples = Vec::new();
    while twin.time_s() < duration {
        let s = twin.step();
        live.push(s.speed_ref_rad_s, s.speed_meas_rad_s, s.i_dq_meas.y, s.current_limited);
        samples.push(s);
    }
    let a = analyse(&phase_csv(&samples, 1)).unwrap();
    assert_eq!(a.rows as usize, samples.len());
    assert_eq!(a.verdict.classes, live.state().verdict.classes);
    assert_eq!(a.verdict.classes.single(), Some(HealthClass::Faulty));
    let first = a.report.first_s[Detector::Change as usize].expect("change seen");
    assert!((10.0..10.5).contains(&first), "{first}");
    // Logged ten times slower (1 kHz), the trace still tells the same story.
    let slow = analyse(&phase_csv(&samples, 10)).unwrap();
    assert_eq!(slow.verdict.classes.single(), Some(HealthClass::Faulty));
}

#[test]
fn garbled_traces_are_refused_with_the_line() {
    let good = "time_s,iq_a,speed_rpm\n0.000,0.0,0\n0.001,0.1,1\n";
    assert!(analyse(good).is_ok());
    let e = analyse("time_s,iq_a,speed_rpm\n0.000,0.0,0\n0.001,x,1\n").unwrap_err();
    assert!(e.contains("line 3") && e.contains("iq_a") && e.contains("not a number"), "{e}");
    let e = analyse("time_s,iq_a,speed_rpm\n0.000,0.0,0\n0.001,0.1,1\n0.005,0.1,1\n").unwrap_err();
    assert!(e.contains("line 4") && e.contains("evenly spaced"), "{e}");
    let e = analyse("time_s,iq_a,speed_rpm\n0.000,0.0,0\n0.001,0.1\n").unwrap_err();
    assert!(e.contains("line 3") && e.contains("speed_rpm"), "{e}");
    let e = analyse("time_s,speed_rpm\n0,0\n").unwrap_err();
    assert!(e.contains("missing current"), "{e}");
    let e = analyse("time_s,iq_a,speed_rpm\n0.000,0.0,0\n").unwrap_err();
    assert!(e.contains("at least two"), "{e}");
    let e = analyse("time_s,iq_a,speed_rpm\n0.000,0.0,0\n0.001,inf,1\n").unwrap_err();
    assert!(e.contains("not finite"), "{e}");
    let e = analyse("time_s,iq_a,speed_rpm\n0.000,0.0,0\n0.001,1e300,1\n").unwrap_err();
    assert!(e.contains("line 3") && e.contains("iq_a") && e.contains("allowed range"), "{e}");
}

#[test]
fn analyse_accepts_run_csv_as_it_is() {
    let dir = std::env::temp_dir().join(format!("ema-twin-analyse-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("trace.csv");
    let bin = env!("CARGO_BIN_EXE_ema-twin");
    let run = Command::new(bin)
        .args(["run", "scenarios/monitor/seizure_500rpm.toml", "--csv"])
        .arg(&csv)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let out = Command::new(bin).arg("analyse").arg(&csv).arg("--json").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["health"]["classes"], serde_json::json!(["faulty"]), "{v}");
    assert_eq!(v["health"]["reason"], "seized");
    let first = v["health"]["detectors"]["seizure"]["first_s"].as_f64().unwrap();
    assert!((10.0..10.1).contains(&first), "{first}");
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "time_s,iq_a,speed_rpm\n0,0,0\n0.001,zz,0\n").unwrap();
    let out = Command::new(bin).arg("analyse").arg(&bad).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.csv: line 3: field iq_a: not a number"), "{err}");
    // Devices are refused before they are read: /dev/zero would be one endless row.
    for dev in ["/dev/zero", "/dev/null"] {
        let out = Command::new(bin).args(["analyse", dev]).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{dev}");
        assert!(String::from_utf8_lossy(&out.stderr).contains("not a regular file"), "{dev}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_nominal_air_load_does_not_read_as_a_risen_breakaway_in_either_direction() {
    // Without the load's share taken out, the retraction's start read 1.17 (-3 kN) and 0.84
    // (+3 kN) of the extension's: a false "Stribeck risen" one way, a masked rise the other.
    for name in ["minus", "plus"] {
        let path = format!(
            "{}/scenarios/monitor/air_load_{name}_3kn_extend_retract.toml",
            env!("CARGO_MANIFEST_DIR")
        );
        let out =
            Command::new(env!("CARGO_BIN_EXE_ema-twin")).args(["run", &path, "--json"]).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let h = &v["health"];
        let ratio = h["breakaway_ratio"].as_f64().unwrap();
        assert!((ratio - 1.0).abs() < 0.05, "{name} 3 kN: breakaway ratio {ratio}");
        let verdicts = h["verdicts"].as_array().unwrap();
        assert!(
            verdicts.iter().all(|v| v[1] != "Degrading" && v[1] != "Faulty"),
            "{name} 3 kN: {verdicts:?}"
        );
    }
}

/// The classes a run of the scenario `src` ends on: (best, worst) of its verdict's set, 0
/// Healthy to 2 Faulty (-1: not judged), through the binary's own path.
fn verdict_span(src: &str, name: &str) -> (i32, i32) {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("sweep");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, src).unwrap();
    let out =
        Command::new(env!("CARGO_BIN_EXE_ema-twin")).arg("run").arg(&path).arg("--json").output().unwrap();
    assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rank = |c: &serde_json::Value| match c.as_str().unwrap() {
        "healthy" => 0,
        "degrading" => 1,
        _ => 2,
    };
    let classes: Vec<i32> =
        v["health"]["classes"].as_array().map(|a| a.iter().map(rank).collect()).unwrap_or_default();
    (classes.iter().copied().min().unwrap_or(-1), classes.iter().copied().max().unwrap_or(-1))
}

#[test]
fn the_verdict_never_improves_as_a_fault_grows() {
    // Each kind switched in mid-plateau (the Stribeck rise between extend and retract, where a
    // start shows it) in small steps; neither end of the verdict's set may fall as the fault
    // grows. A Stribeck rise of x1.75-x1.95 made the next start touch the current limit, which
    // the breakaway check skipped: Healthy between Degrading and Faulty.
    let cycle = |rpm: f64| format!("[profile]\nkind = \"trapezoid\"\nspeed_rpm = {rpm}\n");
    let reversal = |rpm: f64| {
        format!(
            "[profile]\nkind = \"points\"\npoints = [[0.0, 0.0], [1.0, 0.0], [1.1, {rpm}], [9.0, {rpm}], \
             [9.1, 0.0], [11.0, 0.0], [11.1, -{rpm}], [19.0, -{rpm}], [19.1, 0.0], [20.0, 0.0]]\n"
        )
    };
    let kinds: [(&str, &str, &[f64]); 9] = [
        ("efficiency_drop", "drop_pct", &[0.0, 5.0, 10.0, 15.0, 20.0, 30.0, 40.0, 50.0, 60.0]),
        ("jam", "contact = \"nut\"\nseverity", &[0.0, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0]),
        ("jam", "contact = \"screw\"\nseverity", &[0.0, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0]),
        ("jam", "contact = \"both\"\nseverity", &[0.0, 0.05, 0.1, 0.2, 0.3, 0.5, 1.0]),
        ("gust", "factor", &[1.0, 1.05, 1.1, 1.2, 1.3, 1.5, 2.0]),
        ("coulomb", "factor", &[1.0, 1.05, 1.1, 1.2, 1.5, 2.0, 3.0]),
        ("axial_force", "force_n", &[0.0, 500.0, 1000.0, 2000.0, 3000.0, 8000.0, 20000.0]),
        ("contact_angle", "contact = \"both\"\nshift_deg", &[0.0, 1.0, 2.0, 3.0, 4.0, 6.0, 8.0]),
        ("stribeck", "factor", &[1.0, 1.3, 1.5, 1.7, 1.75, 1.8, 1.85, 1.9, 1.95, 2.0, 2.2]),
    ];
    for rpm in [1000.0, 3000.0] {
        for (i, (kind, field, sizes)) in kinds.iter().enumerate() {
            let (profile, at) = if *kind == "stribeck" { (reversal(rpm), 10.0) } else { (cycle(rpm), 10.0) };
            let mut last = (-1, -1);
            for (j, size) in sizes.iter().enumerate() {
                let fault = format!("[[faults]]\nkind = \"{kind}\"\n{field} = {size}\nat_s = {at}\n");
                let span = verdict_span(&format!("{profile}{fault}"), &format!("{rpm}_{i}_{j}"));
                assert!(span.0 >= 0, "{kind} {field} {size} at {rpm} rpm: not judged");
                assert!(
                    span.0 >= last.0 && span.1 >= last.1,
                    "{kind} {field} = {size} at {rpm} rpm: verdict span {span:?} after {last:?}"
                );
                last = span;
            }
            // The largest of each kind is not Healthy alone.
            assert!(last.1 >= 1, "{kind} at {rpm} rpm: {last:?} at its largest");
        }
    }
}

/// A trace of the 3000, 1500 or 500 rpm cycle as `iq_a` and measured speed, with the actuator
/// edited by `edit` and the logged current passed through `sensor` (A to A).
fn iq_csv(
    rpm: f64,
    edit: impl FnOnce(&mut ema_twin::twin::TwinConfig),
    sensor: impl Fn(f64) -> f64,
) -> String {
    let (mut cfg, duration, _) = paper_cycle(rpm);
    edit(&mut cfg);
    let mut twin = Twin::new(cfg);
    let mut s = String::from("time_s,iq_a,speed_meas_rpm,speed_demand_rpm\n");
    let rpm_per = ema_twin::units::RPM_PER_RAD_S;
    while twin.time_s() < duration {
        let x = twin.step();
        s += &format!(
            "{:.6},{:.5},{:.4},{:.4}\n",
            x.t_s,
            sensor(x.i_dq_meas.y),
            x.speed_meas_rad_s * rpm_per,
            x.speed_ref_rad_s * rpm_per
        );
    }
    s
}

#[test]
fn an_inertia_off_nominal_and_a_current_sensor_out_of_calibration_end_healthy_without_a_detector() {
    // Against the paper's nominal model: the load inertia is rarely known better than 0.7 to
    // 1.5 times, and current sensors carry a gain error of a few per cent and an offset. Taken
    // as exact, 1.18 times the inertia read Faulty on every ramp-up (z 6.3), and a 2 % gain
    // error or a -0.2 A offset raised `change` on the ramp down.
    let nominal = 0.0138;
    let mut cases: Vec<(String, String)> = Vec::new();
    for rpm in [500.0, 1500.0, 3000.0] {
        for k in [0.7, 1.5] {
            let csv = iq_csv(rpm, |c| c.params.motor.inertia_kg_m2 = k * nominal - 1.5e-5, |i| i);
            cases.push((format!("{rpm} rpm, inertia x{k}"), csv));
        }
    }
    for (name, f) in [
        ("gain +2 %", (|i: f64| 1.02 * i) as fn(f64) -> f64),
        ("gain -2 %", |i| 0.98 * i),
        ("offset +0.2 A", |i| i + 0.2),
        ("offset -0.2 A", |i| i - 0.2),
    ] {
        cases.push((format!("1500 rpm, {name}"), iq_csv(1500.0, |_| {}, f)));
    }
    for (name, csv) in cases {
        let a = analyse(&csv).unwrap();
        assert_eq!(a.verdict.classes.single(), Some(HealthClass::Healthy), "{name}: {:?}", a.verdict);
        let raised: Vec<_> = a.report.first_s.iter().enumerate().filter(|(_, t)| t.is_some()).collect();
        assert!(raised.is_empty(), "{name}: detectors raised {raised:?}");
    }
}

/// The paper's cycle at `rpm` from a second simulator of the same actuator, written apart from
/// the twin as a system-level model would be: the current loop ideal (Iq follows its demand
/// through a first-order lag at the current bandwidth, no PWM, no voltage limit), the speed
/// loop a textbook PI at 4 kHz (gain J wb / Kt, integral zero at a quarter of the bandwidth,
/// clamped integrator, no feed-forward), the mechanics integrated by classical Runge-Kutta in
/// 20 us steps, ideal sensors. Only the parameters and the ballscrew's load law are shared.
fn second_simulator_csv(rpm: f64) -> String {
    use ema_twin::model::ballscrew::{Ballscrew, Condition};
    use ema_twin::model::mechanics::total_inertia_kg_m2;
    use ema_twin::model::profile::SpeedProfile;
    let p = ema_twin::model::params::Params::default();
    let screw = Ballscrew::new(&p.ballscrew, &p.friction, &Condition::from_params(&p.ballscrew));
    let j = total_inertia_kg_m2(&p.motor, &p.ballscrew);
    let kt = 1.5 * f64::from(p.motor.pole_pairs) * p.motor.flux_linkage_wb;
    let b = p.motor.viscous_nm_s_per_rad;
    let wb = p.drive.speed_bandwidth_rad_s;
    let (kp, ki) = (j * wb / kt, j * wb * wb / (4.0 * kt));
    let limit = p.drive.current_limit_a;
    let (dt, sub) = (2.5e-4, 12);
    let h = dt / sub as f64;
    let lag = 1.0 - (-h * p.drive.current_bandwidth_rad_s).exp();
    let accel = |w: f64, iq: f64| {
        let l = screw.torque(w);
        (kt * iq - b * w - l.friction_nm - l.external_nm) / j
    };
    let mut profile = SpeedProfile::paper_cycle(ema_twin::units::rpm_to_rad_s(rpm));
    let (mut w, mut iq, mut integral) = (0.0f64, 0.0f64, 0.0f64);
    let rpm_per = ema_twin::units::RPM_PER_RAD_S;
    let mut s = String::from("time_s,iq_a,speed_meas_rpm,speed_demand_rpm\n");
    let steps = (profile.end_s() / dt).round() as usize;
    for n in 0..=steps {
        let t = n as f64 * dt;
        let demand = profile.at(t);
        s += &format!("{t:.6},{iq:.5},{:.4},{:.4}\n", w * rpm_per, demand * rpm_per);
        let e = demand - w;
        let unclamped = kp * e + integral + ki * e * dt;
        let iq_star = unclamped.clamp(-limit, limit);
        if unclamped == iq_star {
            integral += ki * e * dt;
        }
        for _ in 0..sub {
            iq += (iq_star - iq) * lag;
            let k1 = accel(w, iq);
            let k2 = accel(w + 0.5 * h * k1, iq);
            let k3 = accel(w + 0.5 * h * k2, iq);
            let k4 = accel(w + h * k3, iq);
            w += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
    }
    s
}

#[test]
fn healthy_traces_from_a_second_simulator_end_healthy_without_a_detector() {
    // What another tool makes of the same actuator differs from the twin where the twin models
    // the drive (current loop, PWM, speed-loop tuning and rate), not where it models the
    // actuator: the monitor must judge the actuator, not the simulator.
    for rpm in [500.0, 1500.0, 3000.0] {
        let csv = second_simulator_csv(rpm);
        let a = analyse(&csv).unwrap();
        // Same actuator: the plateau's current agrees with the twin's to 1 %.
        let (second, twin) = (plateau_iq_a(&csv), plateau_iq_a(&iq_csv(rpm, |_| {}, |i| i)));
        assert!((second / twin - 1.0).abs() < 0.01, "{rpm} rpm: {second} A against the twin's {twin} A");
        assert_eq!(a.verdict.classes.single(), Some(HealthClass::Healthy), "{rpm} rpm: {:?}", a.verdict);
        let raised: Vec<_> = a.report.first_s.iter().enumerate().filter(|(_, t)| t.is_some()).collect();
        assert!(raised.is_empty(), "{rpm} rpm: detectors raised {raised:?}");
    }
}

/// Mean `iq_a` of a trace CSV from 5 s to 15 s (the plateau of the paper's cycle), A.
fn plateau_iq_a(csv: &str) -> f64 {
    let (sum, n) = csv
        .lines()
        .skip(1)
        .filter_map(|l| {
            let mut f = l.split(',').map(|v| v.parse::<f64>().unwrap());
            let (t, iq) = (f.next()?, f.next()?);
            (5.0..15.0).contains(&t).then_some(iq)
        })
        .fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    sum / n as f64
}
