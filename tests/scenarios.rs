//! Scenario files: every shipped one is valid; each malformed one gives its clear error.

use ema_twin::analysis::reproduce::paper_cycle;
use ema_twin::scenario::Scenario;
use std::path::Path;

#[test]
fn shipped_scenarios_are_valid_and_the_default_is_the_paper_cycle() {
    let mut n = 0;
    for e in std::fs::read_dir("scenarios").unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            Scenario::load(&p).unwrap_or_else(|e| panic!("{e}"));
            n += 1;
        }
    }
    assert!(n >= 10, "paper cases and one scenario per fault type: {n}");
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
        &["params.motor.resistance_ohm", "invalid type: string \"one\", expected f64"],
    ),
    (
        "fault_outside_run.toml",
        Some(8),
        &["faults[0].at_s", "25 is outside the allowed range 0 to 20 s (within the run)"],
    ),
    ("jam_severity.toml", Some(7), &["faults[0].severity", "1.5 is outside the allowed range 0 to 1"]),
    ("unknown_param.toml", Some(2), &["params.motor.winding", "unknown field `winding`"]),
    ("missing_contact.toml", None, &["faults[0].contact", "missing; one of \"nut\", \"screw\", \"both\""]),
    ("syntax.toml", Some(1), &["unclosed table"]),
    (
        "points_not_increasing.toml",
        Some(3),
        &["profile.points", "point 2: time 1 s is not after the previous point's"],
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
fn missing_file_is_named() {
    let e = Scenario::load(Path::new("scenarios/nope.toml")).unwrap_err();
    assert!(e.to_string().starts_with("scenarios/nope.toml: cannot read the file"), "{e}");
}

/// Shipped scenarios of the paper's cases: (file, table, case).
const PAPER_SCENARIOS: &[(&str, u32, usize)] = &[
    ("paper_3000rpm.toml", 4, 1),
    ("paper_1500rpm.toml", 4, 4),
    ("paper_500rpm.toml", 4, 7),
    ("table5_70pct_3000rpm.toml", 5, 1),
    ("table6_degrading_35_43.toml", 6, 1),
    ("table7_degrading_35pct.toml", 7, 1),
    ("table8_faulty_25pct.toml", 8, 3),
    ("table9_jam_both.toml", 9, 1),
    ("table9_jam_screw.toml", 9, 2),
    ("table9_jam_nut.toml", 9, 3),
    ("table10_gust_masks_degradation.toml", 10, 1),
    ("table10_degrading_65pct.toml", 10, 2),
];

#[test]
fn paper_scenarios_give_the_paper_values() {
    use ema_twin::analysis::reproduce::{JAM_TOLERANCE_PCT, TOLERANCE_PCT, cases};
    use ema_twin::analysis::summary::run;
    let all = cases();
    for &(file, table, case) in PAPER_SCENARIOS {
        let sc = Scenario::load(&Path::new("scenarios").join(file)).unwrap();
        let paper = all.iter().find(|c| c.0 == table && c.1 == case).unwrap().3;
        let mut twin = ema_twin::twin::Twin::new(sc.config.clone());
        let got = run(&mut twin, sc.duration_s, sc.windows, |_| {}).peak_iq_steady_a;
        let tol = if table == 9 { JAM_TOLERANCE_PCT } else { TOLERANCE_PCT };
        let err = (got - paper) / paper * 100.0;
        assert!(
            err.abs() <= tol,
            "{file}: paper {paper} A (table {table} case {case}), twin {got:.3} A ({err:+.2} %)"
        );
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
    use ema_twin::twin::actions::{Action, FaultClass};
    use ema_twin::twin::faults::{Contact, FaultKind};
    let sc = Scenario::load(Path::new("scenarios/operator_session.toml")).unwrap();
    assert_eq!(sc.config.actions.len(), 5);
    let mut scripted = Twin::new(sc.config.clone());
    let mut by_hand = Twin::new(ema_twin::twin::TwinConfig { actions: vec![], ..sc.config.clone() });
    let keys: [(u64, Action); 5] = [
        (50_000, Action::step(FaultKind::Jam { contact: Contact::Nut, severity: 0.5 })),
        (80_000, Action::step(FaultKind::LoadFactor { factor: 1.2 })),
        (120_000, Action::Clear(Some(FaultClass::Jam))),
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
