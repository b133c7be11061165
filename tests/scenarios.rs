//! Scenario files: every shipped one is valid; each malformed one gives its clear error.

use ema_twin::scenario::Scenario;
use ema_twin::twin::paper::paper_cycle;
use std::path::Path;

#[test]
fn the_default_scenario_is_the_paper_cycle() {
    let d = Scenario::builtin_default();
    let (cfg, duration, windows) = paper_cycle(3000.0);
    assert_eq!(d.config.params, cfg.params);
    assert_eq!(d.config.profile, cfg.profile);
    assert_eq!((d.duration_s, d.windows), (duration, windows));
}

/// (file, expected line, text the message must contain)
const CATALOGUE: &[(&str, Option<usize>, &[&str])] = &[
    ("unknown_field.toml", Some(4), &["unknown field `speeed`"]),
    (
        "efficiency_out_of_range.toml",
        Some(2),
        &["params.ballscrew.efficiency_pct", "150 is outside the allowed range 1 to 100 %"],
    ),
    (
        "wrong_type.toml",
        Some(2),
        &["params.motor.resistance_ohm", "invalid type: string \"one\", expected a number"],
    ),
    (
        "fault_outside_run.toml",
        Some(8),
        &["faults[0].at_s", "25 is outside the allowed range 0 to 20 s (within the run)"],
    ),
    ("jam_severity.toml", Some(7), &["faults[0].severity", "1.5 is outside the allowed range 0 to 1"]),
    ("unknown_param.toml", Some(2), &["params.motor.winding", "unknown field `winding`"]),
    ("missing_contact.toml", Some(4), &["faults[0].contact", "missing; one of \"nut\", \"screw\", \"both\""]),
    ("syntax.toml", Some(1), &["unclosed table"]),
    (
        "points_not_increasing.toml",
        Some(3),
        &["profile.points", "point 2: time 1 s is not after the previous point's"],
    ),
    (
        "noise_out_of_range.toml",
        Some(6),
        &["noise.current_a", "-0.1 is outside the allowed range 0 to 10 A rms"],
    ),
    (
        "repeat_open_cycle.toml",
        Some(4),
        &["profile.repeat", "a repeated cycle must start at 0 s and end at its starting speed"],
    ),
    ("not_utf8.toml", None, &["cannot read the file: it is not UTF-8 text"]),
    (
        "expect_unknown_signal.toml",
        Some(6),
        &["expect[0].signal", "unknown signal \"iq_amps\"; one of \"iq_a\", \"id_a\""],
    ),
    (
        "expect_outside_run.toml",
        Some(7),
        &["expect[0].at_s", "30 is outside the allowed range 0 to 20 s (within the run)"],
    ),
    ("expect_min_above_max.toml", Some(9), &["expect[0].max", "1400 is below min 1600"]),
    (
        "expect_unknown_class.toml",
        Some(6),
        &["expect[0].health", "unknown class \"broken\"; one of \"healthy\", \"degrading\", \"faulty\""],
    ),
    (
        "expect_no_bounds.toml",
        Some(5),
        &["expect[0].min", "missing; a signal expectation needs min, max, or value with a tolerance"],
    ),
    ("clear_without_family.toml", Some(5), &["actions[0].fault", "missing; the fault family to clear"]),
    (
        "fault_unknown_kind.toml",
        Some(5),
        &["field `faults[0].kind`: \"jamm\" is not allowed here, expected one of `contact_angle`"],
    ),
    ("contact_unknown.toml", Some(8), &["field `faults[0].contact`: \"middle\" is not allowed here"]),
    ("action_unknown.toml", Some(6), &["field `actions[0].action`: \"jamm\" is not allowed here"]),
    ("speed_huge.toml", Some(3), &["field `profile.speed_rpm`: 1e308 is outside the allowed range"]),
    (
        "params_not_a_table.toml",
        Some(5),
        &["field `params.motor`: invalid type: integer `5`, expected a table of values"],
    ),
    (
        "clear_all_with_a_value.toml",
        Some(8),
        &["actions[0].severity", "does not apply to action = \"clear_all\" (it takes no value)"],
    ),
    (
        "clear_with_fault_values.toml",
        Some(9),
        &[
            "actions[0].ramp_s",
            "does not apply to action = \"clear\" (it takes only fault, the family to clear)",
        ],
    ),
    (
        "jam_action_naming_a_family.toml",
        Some(9),
        &[
            "actions[0].fault",
            "does not apply to action = \"jam\" (fault names the family of a clear action only)",
        ],
    ),
    ("expect_unknown_key.toml", Some(8), &["unknown field `maximum`, expected one of `signal`"]),
    (
        "sensors_unknown_model.toml",
        Some(6),
        &["sensors.model", "\"perfect\" is not a sensor model; one of \"ideal\", \"realistic\""],
    ),
    (
        "sensors_bits_without_range.toml",
        Some(6),
        &[
            "sensors.current_bits",
            "an ADC resolution needs a range: set sensors.current_range_a (1 to 10000 A)",
        ],
    ),
    (
        "sensors_resolver_bits.toml",
        Some(7),
        &["sensors.resolver_bits", "12.5 is not a whole number (8 to 24 bits per revolution)"],
    ),
];

#[test]
fn malformed_scenarios_give_their_errors() {
    for (file, line, needles) in CATALOGUE {
        let path = Path::new("tests/bad_scenarios").join(file);
        let e = Scenario::load(&path).expect_err(file);
        let text = e.to_string();
        assert!(text.starts_with(&path.display().to_string()), "{file}: {text}");
        assert_eq!(e.line, *line, "{file}: {text}");
        for n in *needles {
            assert!(text.contains(n), "{file}: `{text}` lacks `{n}`");
        }
    }
}

#[test]
fn the_sensors_table_sets_the_measurement() {
    use ema_twin::twin::sensors::SensorConfig;
    let base = "[profile]\nkind = \"trapezoid\"\nspeed_rpm = 1500\n";
    let load = |extra: &str| Scenario::parse(&format!("{base}{extra}"), Path::new("s.toml"));
    assert_eq!(load("").unwrap().config.sensors, SensorConfig::IDEAL);
    let real = load("[sensors]\nmodel = \"realistic\"\n").unwrap().config.sensors;
    assert_eq!(real, SensorConfig::realistic(1e-4));
    // Overrides: a 12-bit ADC over the preset's +-100 A is 48.8 mA per count; a range change
    // keeps the bits; [noise] adds speed noise on top.
    let c = load("[sensors]\nmodel = \"realistic\"\ncurrent_bits = 12\nresolver_bits = 14\nspeed_window = 20\n[noise]\nspeed_rpm = 3\n")
        .unwrap()
        .config
        .sensors;
    assert!((c.current_lsb_a - 200.0 / 4096.0).abs() < 1e-15, "{c:?}");
    assert_eq!((c.position_counts, c.speed_window), (1 << 14, 20));
    assert!((c.speed_noise_rad_s - ema_twin::units::rpm_to_rad_s(3.0)).abs() < 1e-12);
    let c = load("[sensors]\nmodel = \"realistic\"\ncurrent_range_a = 50\n").unwrap().config.sensors;
    assert!((c.current_lsb_a - 100.0 / 16384.0).abs() < 1e-15 && c.current_range_a == 50.0);
    let e = load("[sensors]\nspeed_window = 65\n").unwrap_err().to_string();
    assert!(
        e.contains("sensors.speed_window") && e.contains("65 is outside the allowed range 1 to 64"),
        "{e}"
    );
    let e = load("[noise]\ncurrent_a = 0.1\n[sensors]\ncurrent_noise_a = 0.2\n").unwrap_err().to_string();
    assert!(e.contains("noise.current_a") && e.contains("set twice"), "{e}");
}

#[test]
fn missing_and_unreadable_files_are_named() {
    let e = Scenario::load(Path::new("scenarios/nope.toml")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "scenarios/nope.toml: cannot read the file: No such file or directory (os error 2)"
    );
    let e = Scenario::load(Path::new("tests/bad_scenarios")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "tests/bad_scenarios: not a regular file (a folder, device or FIFO); scenario files are TOML text files"
    );
}

#[test]
fn every_catalogued_file_is_tested() {
    let on_disk = std::fs::read_dir("tests/bad_scenarios").unwrap().count();
    assert_eq!(on_disk, CATALOGUE.len(), "tests/bad_scenarios and CATALOGUE list the same files");
}

/// Every shipped scenario file, folders included.
fn shipped() -> Vec<std::path::PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "toml") {
                out.push(p);
            }
        }
    }
    let mut out = Vec::new();
    walk(Path::new("scenarios"), &mut out);
    out.sort();
    out
}

#[test]
fn every_shipped_scenario_states_expectations() {
    let files = shipped();
    assert!(files.len() >= 47 + 10, "{} files", files.len());
    for p in files {
        let sc = Scenario::load(&p).unwrap_or_else(|e| panic!("{e}"));
        assert!(sc.expectations.len() >= 3, "{}: {} expectations", p.display(), sc.expectations.len());
    }
}

/// scenarios/paper/ holds one file per published cell, kept in step with assets/paper_tables.toml:
/// the same configuration as the reproduction runs, and the published value as its first
/// expectation (peak steady Iq within the reproduction's tolerance). `ema-twin check` runs them.
#[test]
fn paper_library_matches_the_published_tables() {
    use ema_twin::analysis::reproduce::{JAM_TOLERANCE_PCT, TOLERANCE_PCT, cases};
    use ema_twin::scenario::expectation::{Check, Stat, When};
    let all = cases();
    let files = std::fs::read_dir("scenarios/paper").unwrap().count();
    assert_eq!(files, all.len(), "one file per published cell");
    for (table, case, c, paper, _) in all {
        let path = format!("scenarios/paper/table{table}_case{case}.toml");
        let sc = Scenario::load(Path::new(&path)).unwrap_or_else(|e| panic!("{e}"));
        let (config, duration, windows) = c.config();
        assert_eq!(sc.config.params, config.params, "{path}");
        assert_eq!(sc.config.faults, config.faults, "{path}");
        assert_eq!(
            (sc.config.profile.clone(), sc.duration_s, sc.windows),
            (config.profile, duration, windows)
        );
        let tol = paper * if table == 9 { JAM_TOLERANCE_PCT } else { TOLERANCE_PCT } / 100.0;
        let first = &sc.expectations[0];
        assert_eq!(first.when, When::Window(windows.steady_s.0, windows.steady_s.1), "{path}");
        match first.check {
            Check::Bounds { signal, stat: Stat::Max, min: Some(lo), max: Some(hi) }
                if signal.name() == "iq_a" =>
            {
                assert!((lo - (paper - tol)).abs() < 1e-9 && (hi - (paper + tol)).abs() < 1e-9, "{path}");
            }
            ref other => panic!("{path}: first expectation is {other:?}"),
        }
    }
}

#[test]
fn ramp_down_defaults_to_one_second_before_the_end() {
    let src = "[profile]\nkind = \"trapezoid\"\nspeed_rpm = 600\nduration_s = 8.0\n";
    let s = Scenario::parse(src, Path::new("short.toml")).unwrap();
    assert_eq!(s.duration_s, 8.0);
    assert_eq!(s.windows.steady_s, (2.0, 7.0));
}

#[test]
fn scripted_actions_are_an_operator_session() {
    use ema_twin::twin::Twin;
    use ema_twin::twin::actions::{Action, FaultFamily};
    use ema_twin::twin::faults::{Contact, FaultKind};
    let sc = Scenario::load(Path::new("scenarios/operator_session.toml")).unwrap();
    assert_eq!(sc.config.actions.len(), 5);
    let mut scripted = Twin::new(sc.config.clone());
    let mut by_hand = Twin::new(ema_twin::twin::TwinConfig { actions: vec![], ..sc.config.clone() });
    let keys: [(u64, Action); 5] = [
        (50_000, Action::step(FaultKind::Jam { contact: Contact::Nut, severity: 0.5 })),
        (80_000, Action::step(FaultKind::LoadFactor { factor: 1.2 })),
        (120_000, Action::Clear(Some(FaultFamily::Jam))),
        (
            140_000,
            Action::Inject {
                kind: FaultKind::AxialForce { force_n: 3000.0 },
                ramp_s: 0.0,
                duration_s: Some(2.0),
            },
        ),
        (170_000, Action::Clear(None)),
    ];
    let mut iq = Vec::new();
    for k in 0..200_000u64 {
        for (at, a) in &keys {
            if *at == k {
                by_hand.apply(a);
            }
        }
        let (a, b) = (scripted.step(), by_hand.step());
        assert_eq!(a, b, "step {k}");
        iq.push(a.i_dq.y);
    }
    // The session did something: jam and gust raise Iq, clearing all brings it back.
    let mean = |a: usize, b: usize| iq[a..b].iter().sum::<f64>() / (b - a) as f64;
    let base = mean(30_000, 50_000);
    assert!(mean(100_000, 120_000) > 1.3 * base);
    assert!((mean(180_000, 190_000) - base).abs() < 0.01 * base);
}

/// The shaft's energy from the columns alone, over a whole run: the motor's work equals what
/// friction, the external load, the motor's own viscosity and the end stops take, plus the
/// change of kinetic energy. The powers are integrated from the samples by the trapezoid rule
/// at the control rate (as one would from `run --csv --every 1`). Returns the imbalance as a
/// fraction of the motor's absolute work, and that work (J).
fn shaft_energy_imbalance(path: &Path) -> (f64, f64) {
    use ema_twin::model::mechanics::total_inertia_kg_m2;
    let sc = Scenario::load(path).unwrap_or_else(|e| panic!("{e}"));
    let p = &sc.config.params;
    let j = total_inertia_kg_m2(&p.motor, &p.ballscrew);
    let lead = p.ballscrew.lead_m / std::f64::consts::TAU;
    let mut twin = ema_twin::twin::Twin::new(sc.config.clone());
    let ts = twin.sample_time_s();
    // (net power into the rotor, motor power), W.
    let powers = |x: &ema_twin::twin::Sample| {
        let out = x.friction_torque_nm + x.load_torque_nm + x.motor_viscous_nm + x.end_stop_force_n * lead;
        ((x.torque_nm - out) * x.speed_rad_s, x.torque_nm * x.speed_rad_s)
    };
    let first = twin.step();
    let (mut last, mut net, mut scale) = (first, 0.0, 0.0);
    for _ in 1..twin.periods_before(sc.duration_s).max(2) {
        let x = twin.step();
        let (a, b) = (powers(&last), powers(&x));
        net += 0.5 * ts * (a.0 + b.0);
        scale += 0.5 * ts * (a.1.abs() + b.1.abs());
        last = x;
    }
    let kinetic = 0.5 * j * (last.speed_rad_s.powi(2) - first.speed_rad_s.powi(2));
    ((net - kinetic).abs() / scale.max(1e-12), scale)
}

#[test]
fn the_columns_close_the_shaft_energy_on_every_shipped_scenario() {
    let mut worst = (0.0, String::new());
    for p in shipped() {
        let (err, scale) = shaft_energy_imbalance(&p);
        println!("{:.2e} of {scale:.1} J  {}", err, p.display());
        if err > worst.0 {
            worst = (err, p.display().to_string());
        }
    }
    // The worst are the events that stop the rotor within about 2 ms (an end-stop impact, a
    // seizure at speed): sampled at 10 kHz they close to 2-3 % of their own energy.
    println!("worst {:.2e}: {}", worst.0, worst.1);
    assert!(worst.0 < 1e-2, "worst {:.2e}: {}", worst.0, worst.1);
}
