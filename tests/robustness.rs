//! The scenario layer under hostile input, and the twin under every valid parameter set:
//! the parser never panics, every value outside its range is refused by name and range, and
//! random valid draws never produce NaN or infinity anywhere in a run.

use ema_twin::model::params::Params;
use ema_twin::scenario::{Scenario, param_ranges};
use ema_twin::twin::{Sample, Twin};
use proptest::prelude::*;
use proptest::test_runner::Config;
use std::path::Path;

const FILE: &str = "fuzz.toml";

/// Every f64 of a sample is finite.
fn finite(s: &Sample) -> bool {
    let v = [
        s.t_s,
        s.speed_ref_rad_s,
        s.speed_rad_s,
        s.i_dq.x,
        s.i_dq.y,
        s.i_dq_meas.x,
        s.i_dq_meas.y,
        s.theta_e_rad,
        s.v_dq.x,
        s.v_dq.y,
        s.iq_ref_a,
        s.torque_nm,
        s.friction_torque_nm,
        s.load_torque_nm,
        s.position_m,
    ];
    v.iter().all(|x| x.is_finite())
}

/// Runs at most `periods` control periods of `sc`; the first non-finite sample, if any.
fn first_non_finite(sc: &Scenario, periods: u64) -> Option<Sample> {
    let mut twin = Twin::new(sc.config.clone());
    let n = ((sc.duration_s / twin.sample_time_s()).round() as u64).min(periods);
    (0..n).map(|_| twin.step()).find(|s| !finite(s))
}

/// Parsing must return, never panic; an error names the file first.
fn parse_returns(src: &str) -> Result<Option<Scenario>, String> {
    match Scenario::parse(src, Path::new(FILE)) {
        Ok(sc) => Ok(Some(sc)),
        Err(e) => {
            let text = e.to_string();
            if text.starts_with(FILE) && !e.message.is_empty() { Ok(None) } else { Err(text) }
        }
    }
}

fn shipped_sources() -> Vec<String> {
    let mut out = Vec::new();
    for dir in ["scenarios", "scenarios/paper", "tests/bad_scenarios"] {
        for e in std::fs::read_dir(dir).unwrap() {
            if let Ok(text) = std::fs::read_to_string(e.unwrap().path()) {
                out.push(text);
            }
        }
    }
    out.sort();
    out
}

/// TOML values of every type, the awkward numbers included.
fn any_value() -> impl Strategy<Value = String> {
    let float = any::<f64>().prop_map(|x| {
        if x.is_nan() {
            "nan".to_string()
        } else if x.is_infinite() {
            if x > 0.0 { "inf".into() } else { "-inf".into() }
        } else {
            format!("{x:?}")
        }
    });
    prop_oneof![
        float,
        (-1e6..1e6f64).prop_map(|x| format!("{x:?}")),
        any::<i64>().prop_map(|x| x.to_string()),
        Just("0".to_string()),
        Just("-1".to_string()),
        Just("1e400".to_string()),
        Just("\"steady\"".to_string()),
        Just("\"\"".to_string()),
        Just("true".to_string()),
        Just("[]".to_string()),
        Just("[1.0, 2.0]".to_string()),
        Just("[[0.0, 0.0], [0.0, 1.0]]".to_string()),
        Just("{}".to_string()),
        Just("{ kind = \"jam\" }".to_string()),
    ]
}

#[derive(Debug, Clone)]
enum Mutation {
    /// Replace the value of the n-th `key = value` line.
    Value(usize, String),
    /// Delete the n-th line.
    Delete(usize),
    /// Duplicate the n-th line.
    Duplicate(usize),
    /// Insert a `key = value` line before the n-th line.
    Insert(usize, String, String),
    /// Cut the text at this fraction of its length (on a character boundary).
    Truncate(f64),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let keys = prop_oneof![
        Just("at_s"),
        Just("speed_rpm"),
        Just("severity"),
        Just("repeat"),
        Just("window_s"),
        Just("efficiency_pct"),
        Just("substeps"),
        Just("kind"),
        Just("signal"),
        Just("min"),
    ];
    prop_oneof![
        4 => (any::<usize>(), any_value()).prop_map(|(i, v)| Mutation::Value(i, v)),
        1 => any::<usize>().prop_map(Mutation::Delete),
        1 => any::<usize>().prop_map(Mutation::Duplicate),
        1 => (any::<usize>(), keys, any_value()).prop_map(|(i, k, v)| Mutation::Insert(i, k.to_string(), v)),
        1 => (0.0..1.0f64).prop_map(Mutation::Truncate),
    ]
}

fn mutate(src: &str, muts: &[Mutation]) -> String {
    let mut lines: Vec<String> = src.lines().map(str::to_string).collect();
    for m in muts {
        let n = lines.len().max(1);
        match m {
            Mutation::Value(i, v) => {
                let keyed: Vec<usize> = (0..lines.len()).filter(|&k| lines[k].contains(" = ")).collect();
                if !keyed.is_empty() {
                    let k = keyed[i % keyed.len()];
                    let key = lines[k].split(" = ").next().unwrap_or_default().to_string();
                    lines[k] = format!("{key} = {v}");
                }
            }
            Mutation::Delete(i) if !lines.is_empty() => {
                lines.remove(i % n);
            }
            Mutation::Duplicate(i) if !lines.is_empty() => {
                let l = lines[i % n].clone();
                lines.insert(i % n, l);
            }
            Mutation::Insert(i, k, v) => lines.insert(i % n, format!("{k} = {v}")),
            Mutation::Truncate(f) => {
                let text = lines.join("\n");
                let cut = text.char_indices().map(|(i, _)| i).nth((text.chars().count() as f64 * f) as usize);
                lines = text[..cut.unwrap_or(text.len())].lines().map(str::to_string).collect();
            }
            _ => {}
        }
    }
    lines.join("\n")
}

proptest! {
    #![proptest_config(Config { cases: 3000, failure_persistence: None, ..Config::default() })]

    /// Random text: an error (with the file's name) or a scenario, never a panic.
    #[test]
    fn arbitrary_text_never_panics(chars in prop::collection::vec(any::<char>(), 0..300)) {
        let src: String = chars.into_iter().collect();
        prop_assert!(parse_returns(&src).is_ok());
    }

    /// Shipped and catalogued files with values replaced, lines dropped, doubled, inserted, cut:
    /// an error naming the file, or a scenario whose first 2000 periods are finite.
    #[test]
    fn mutated_scenarios_are_refused_or_run(
        pick in any::<usize>(),
        muts in prop::collection::vec(mutation(), 1..4),
    ) {
        let sources = shipped_sources();
        let src = mutate(&sources[pick % sources.len()], &muts);
        match parse_returns(&src) {
            Err(text) => prop_assert!(false, "bad error `{text}` for\n{src}"),
            Ok(Some(sc)) => prop_assert!(first_non_finite(&sc, 2000).is_none(), "non-finite run of\n{src}"),
            Ok(None) => {}
        }
    }
}

/// A value drawn from [lo, hi] at fraction `u`: log-uniform over wide positive ranges.
fn draw(lo: f64, hi: f64, u: f64, integer: bool) -> f64 {
    let u = 0.001 + 0.998 * u;
    let v = if lo > 0.0 && hi / lo > 100.0 { lo * (hi / lo).powf(u) } else { lo + (hi - lo) * u };
    if integer { v.round().clamp(lo, hi) } else { v }
}

/// A scenario document with `params` and a start-up ramp at `accel` (rpm/s) to `speed` (rpm)
/// that lasts the whole run of `duration` (s).
fn start_up(params: toml::Table, speed: f64, accel: f64, duration: f64) -> toml::Table {
    let mut doc = toml::Table::new();
    doc.insert("params".into(), toml::Value::Table(params));
    let mut prof = toml::Table::new();
    prof.insert("kind".into(), "trapezoid".into());
    prof.insert("speed_rpm".into(), toml::Value::Float(speed));
    prof.insert("start_s".into(), toml::Value::Float(0.0));
    prof.insert("accel_rpm_per_s".into(), toml::Value::Float(accel));
    prof.insert("decel_start_s".into(), toml::Value::Float(duration));
    prof.insert("duration_s".into(), toml::Value::Float(duration));
    doc.insert("profile".into(), toml::Value::Table(prof));
    doc
}

/// The parameters of `table` with enough substeps for the validator's electromechanical rule,
/// or `None` when even 100 are too few.
fn fit_the_step(table: &mut toml::Table) -> Option<Params> {
    let p = Params::with_overrides(table).unwrap();
    let tem = ema_twin::scenario::validate::electromechanical_time_s(&p);
    let need = (ema_twin::scenario::validate::STEPS_PER_ELECTROMECHANICAL_TIME
        / (tem * p.drive.sample_rate_hz))
        .ceil();
    if need > 100.0 {
        return None;
    }
    let substeps = f64::from(p.drive.substeps).max(need);
    set(table, "drive.substeps", toml::Value::Integer(substeps as i64));
    Some(Params::with_overrides(table).unwrap())
}

/// The fastest profile speed the validator allows at `p`'s sample rate, rpm (just under it).
fn top_rpm(p: &Params) -> f64 {
    let max = ema_twin::scenario::validate::MAX_ELECTRICAL_ANGLE_PER_PERIOD_RAD;
    ema_twin::units::rad_s_to_rpm(0.999 * max * p.drive.sample_rate_hz / f64::from(p.motor.pole_pairs))
}

/// Sets dotted `path` (`motor.resistance_ohm`) in `table`.
fn set(table: &mut toml::Table, path: &str, v: toml::Value) {
    let (head, key) = path.rsplit_once('.').unwrap_or(("", path));
    let mut t = table;
    for part in head.split('.').filter(|p| !p.is_empty()) {
        t = t.entry(part).or_insert_with(|| toml::Value::Table(toml::Table::new())).as_table_mut().unwrap();
    }
    t.insert(key.to_string(), v);
}

fn number(v: f64, integer: bool) -> toml::Value {
    if integer { toml::Value::Integer(v as i64) } else { toml::Value::Float(v) }
}

/// A random fault of every kind the files know, with values inside their ranges.
fn fault(kind: usize, u: f64, at_s: f64) -> toml::Table {
    let mut f = toml::Table::new();
    let mut put = |k: &str, v: toml::Value| {
        f.insert(k.to_string(), v);
    };
    put("at_s", toml::Value::Float(at_s));
    match kind % 7 {
        0 => {
            put("kind", "contact_angle".into());
            put("contact", ["nut", "screw", "both"][(u * 3.0) as usize % 3].into());
            put("shift_deg", toml::Value::Float(-20.0 + 40.0 * u));
        }
        1 => {
            put("kind", "efficiency_drop".into());
            put("drop_pct", toml::Value::Float(99.0 * u));
        }
        2 => {
            put("kind", "jam".into());
            put("severity", toml::Value::Float(u));
        }
        3 => {
            put("kind", "gust".into());
            put("factor", toml::Value::Float(10.0 * u));
        }
        4 => {
            put("kind", "axial_force".into());
            put("force_n", toml::Value::Float(-1e6 + 2e6 * u));
        }
        5 => {
            put("kind", "stribeck".into());
            put("factor", toml::Value::Float(100.0 * u));
        }
        _ => {
            put("kind", "coulomb".into());
            put("factor", toml::Value::Float(1.0 + 99.0 * u));
        }
    }
    f
}

proptest! {
    #![proptest_config(Config { cases: 2000, failure_persistence: None, ..Config::default() })]

    /// Thousands of parameter sets drawn inside the validator's ranges (each range given the
    /// fields drawn before it), with a random fault, a random profile and sensor noise: the
    /// file is accepted and every signal of every period is finite.
    #[test]
    fn random_valid_parameters_never_give_nan_or_infinity(
        u in prop::collection::vec(0.0..1.0f64, 48),
        profile in (0.0..1.0f64, 0.0..1.0f64, 0.0..1.0f64),
        fault_kind in 0usize..7,
        fault_u in 0.0..1.0f64,
        noise in 0.0..1.0f64,
    ) {
        let mut table = toml::Table::new();
        let n = param_ranges(&Params::default()).len();
        prop_assert!(n <= u.len());
        for (i, &ui) in u.iter().enumerate().take(n) {
            let p = Params::with_overrides(&table).unwrap();
            let r = param_ranges(&p).swap_remove(i);
            let v = draw(r.lo, r.hi, ui, r.integer);
            set(&mut table, r.field.trim_start_matches("params."), number(v, r.integer));
        }
        let p = fit_the_step(&mut table);
        prop_assume!(p.is_some(), "no allowed step fits this motor");
        let p = p.unwrap();
        // A run of 2000 periods, the paper's shape squeezed into it.
        let ts = 1.0 / p.drive.sample_rate_hz;
        let duration = (2000.0 * ts).max(0.001);
        let speed = (-10_000.0 + 20_000.0 * profile.0).clamp(-top_rpm(&p), top_rpm(&p));
        let accel_min = (2.0 * speed.abs() / duration).max(1.0);
        let accel = if accel_min >= 1e6 { 1e6 } else { draw(accel_min, 1e6, profile.1, false) };
        let speed = speed.clamp(-0.5 * accel * duration, 0.5 * accel * duration);
        let mut doc = start_up(table, speed, accel, duration);
        let at = duration * profile.2;
        doc.insert("faults".into(), toml::Value::Array(vec![toml::Value::Table(fault(fault_kind, fault_u, at))]));
        let mut nz = toml::Table::new();
        nz.insert("current_a".into(), toml::Value::Float(noise));
        nz.insert("speed_rpm".into(), toml::Value::Float(10.0 * noise));
        doc.insert("noise".into(), toml::Value::Table(nz));
        let src = toml::to_string(&doc).unwrap();
        let sc = Scenario::parse(&src, Path::new(FILE));
        prop_assert!(sc.is_ok(), "a draw inside the ranges was refused: {}\n{src}", sc.unwrap_err());
        let bad = first_non_finite(&sc.unwrap(), u64::MAX);
        prop_assert!(bad.is_none(), "non-finite sample {bad:?} of\n{src}");
    }
}

/// Every ranged parameter, just below and just above its range and NaN: refused, naming the
/// field and its range with the unit.
#[test]
fn every_out_of_range_parameter_is_refused_by_name_and_range() {
    let ranges = param_ranges(&Params::default());
    assert!(ranges.len() >= 40, "{}", ranges.len());
    for r in &ranges {
        let step = if r.integer { 1.0 } else { 0.5 * r.lo.abs().max(r.hi.abs()).max(1.0) };
        let mut bad = vec![r.hi + step];
        if !(r.integer && r.lo - step < 0.0) {
            bad.push(r.lo - step);
        }
        if !r.integer {
            bad.push(f64::NAN);
        }
        for v in bad {
            let value = if r.integer {
                format!("{}", v as i64)
            } else if v.is_nan() {
                "nan".into()
            } else {
                format!("{v:?}")
            };
            let (table, key) = r.field.rsplit_once('.').unwrap();
            let src =
                format!("[{table}]\n{key} = {value}\n[profile]\nkind = \"trapezoid\"\nspeed_rpm = 1000\n");
            let e = Scenario::parse(&src, Path::new(FILE)).expect_err(&src);
            assert_eq!(e.field.as_deref(), Some(r.field.as_str()), "{src}\n{e}");
            let allowed = format!("is outside the allowed range {} to {} {}", r.lo, r.hi, r.unit);
            assert!(e.message.contains(allowed.trim_end()), "{src}\n{e}\nwants `{allowed}`");
            assert_eq!(e.line, Some(2), "{e}");
        }
    }
}

/// The same for the rest of a file: profile, noise, faults, actions, windows, expectations.
#[test]
fn out_of_range_values_outside_params_are_refused_by_name_and_range() {
    let profile = "[profile]\nkind = \"trapezoid\"\nspeed_rpm = 1000\n";
    let cases: &[(&str, &str, &str)] = &[
        ("[profile]\nkind = \"trapezoid\"\nspeed_rpm = 20000\n", "profile.speed_rpm", "-10000 to 10000 rpm"),
        (
            "[profile]\nkind = \"trapezoid\"\nspeed_rpm = 100\nduration_s = 0\n",
            "profile.duration_s",
            "0.001 to 86400 s",
        ),
        (
            "[profile]\nkind = \"trapezoid\"\nspeed_rpm = 100\naccel_rpm_per_s = 0.5\n",
            "profile.accel_rpm_per_s",
            "1 to 1000000 rpm/s",
        ),
        (
            "[profile]\nkind = \"points\"\npoints = [[0, 0], [1, 1e5]]\n",
            "profile.points[1]",
            "-10000 to 10000 rpm (speed)",
        ),
        ("[noise]\nspeed_rpm = 5000\n", "noise.speed_rpm", "0 to 1000 rpm rms"),
        ("[output]\ncsv_every = 0\n", "output.csv_every", "1 to 1000000 control periods"),
        ("[output]\ncsv_every = 2000000\n", "output.csv_every", "1 to 1000000 control periods"),
        (
            "[[faults]]\nkind = \"efficiency_drop\"\ndrop_pct = 100\nat_s = 1\n",
            "faults[0].drop_pct",
            "0 to 99 percentage points",
        ),
        (
            "[[faults]]\nkind = \"contact_angle\"\ncontact = \"nut\"\nshift_deg = 25\nat_s = 1\n",
            "faults[0].shift_deg",
            "-20 to 20 deg",
        ),
        (
            "[[faults]]\nkind = \"jam\"\nseverity = 1\nat_s = 5\nuntil_s = 4\n",
            "faults[0].until_s",
            "5 to 20 s (after at_s, within the run)",
        ),
        ("[[actions]]\nat_s = 21\naction = \"clear_all\"\n", "actions[0].at_s", "0 to 20 s (within the run)"),
        (
            "[[actions]]\nat_s = 2\naction = \"gust\"\nfactor = 11\n",
            "actions[0].factor",
            "0 to 10 (load factor)",
        ),
        ("[windows]\nstart_s = [0, 2]\nsteady_s = [2, 25]\n", "windows.steady_s", "2 to 20 s (window end"),
        (
            "[[expect]]\nsignal = \"iq_a\"\nwindow_s = [5, 30]\nmax = 1\n",
            "expect[0].window_s",
            "5 to 20 s (window end",
        ),
        (
            "[[expect]]\nsignal = \"iq_a\"\nat_s = 1\nvalue = 1\ntolerance_pct = 150\n",
            "expect[0].tolerance_pct",
            "0 to 100 % of value",
        ),
    ];
    for (body, field, range) in cases {
        let src = if body.starts_with("[profile]") { body.to_string() } else { format!("{profile}{body}") };
        let e = Scenario::parse(&src, Path::new(FILE)).expect_err(&src);
        assert_eq!(e.field.as_deref(), Some(*field), "{src}\n{e}");
        assert!(e.message.contains(&format!("is outside the allowed range {range}")), "{src}\n{e}");
        assert!(e.line.is_some(), "{e}");
    }
}

/// Halving the integration step moves a run's peak current by under 0.1 % (of the peak, or of
/// 1 % of the current limit where the run barely draws current) for every parameter set drawn
/// across the validator's ranges, each given the substeps the validator asks for and a profile
/// speed its sampling rule allows (`SEED` and `N` draw others, `VERBOSE` prints a failing set as
/// a scenario file). Before the electromechanical rule, 75 of 1500 draws failed; with it and a
/// first-order step, 53 of 4996 (SEED = 3, 5, 11, 99 with N = 1500); with the second-order
/// step, 10 of those 4996; with field weakening taken
/// from the flux and the refinement of steps that cannot follow the speed, none of 22 475
/// (those seeds and 1, 2, 4, 6, 7, 8, 13, 21, 100-105): docs/model.md, section 7.
#[test]
fn halving_the_step_converges_the_peak_current_for_every_accepted_parameter_set() {
    use rand_chacha::ChaCha8Rng;
    use rand_chacha::rand_core::{Rng, SeedableRng};
    let mut rng = ChaCha8Rng::seed_from_u64(std::env::var("SEED").map_or(7, |s| s.parse().unwrap()));
    let n = std::env::var("N").map_or(400, |s| s.parse().unwrap());
    let (mut checked, mut failed) = (0, Vec::new());
    for case in 0..n {
        let u: Vec<f64> = (0..48).map(|_| (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64).collect();
        let mut table = toml::Table::new();
        let nr = param_ranges(&Params::default()).len();
        for (i, &ui) in u.iter().enumerate().take(nr) {
            let p = Params::with_overrides(&table).unwrap();
            let r = param_ranges(&p).swap_remove(i);
            set(
                &mut table,
                r.field.trim_start_matches("params."),
                number(draw(r.lo, r.hi, ui, r.integer), r.integer),
            );
        }
        let Some(p) = fit_the_step(&mut table) else { continue };
        let ts = 1.0 / p.drive.sample_rate_hz;
        let duration = 2000.0 * ts;
        let accel = (2.0 * 3000.0 * u[47] / duration).clamp(1.0, 1e6);
        let speed = (3000.0 * u[47]).min(0.5 * accel * duration).min(top_rpm(&p));
        let doc = start_up(table, speed, accel, duration);
        let src = toml::to_string(&doc).unwrap();
        let sc = Scenario::parse(&src, Path::new(FILE))
            .unwrap_or_else(|e| panic!("case {case} refused: {e}\n{src}"));
        // The finer run may need more than the 100 substeps a file may ask for.
        let peak = |substeps: u32| {
            let mut cfg = sc.config.clone();
            cfg.params.drive.substeps = substeps;
            let mut twin = Twin::new(cfg);
            (0..2000).fold((0.0f64, false), |(m, lim), _| {
                let s = twin.step();
                (m.max(s.i_dq.norm()), lim || s.current_limited)
            })
        };
        let s = p.drive.substeps;
        let ((a, la), (b, lb)) = (peak(s), peak(2 * s));
        // Relative to the peak, or to 1 % of the current limit for a run that barely draws any.
        let rel = (a - b).abs() / a.max(1e-2 * p.drive.current_limit_a);
        checked += 1;
        if rel.is_nan() || rel >= 1e-3 {
            failed.push(format!(
                "case {case}{}: {a} -> {b} A",
                if la || lb { " (at the current limit)" } else { "" }
            ));
            if std::env::var_os("VERBOSE").is_some() {
                println!("# case {case}\n{src}");
            }
        }
    }
    println!("{checked} sets checked, {} not converged to 0.1 %: {failed:#?}", failed.len());
    assert!(failed.is_empty(), "{} of {checked} not converged: {failed:#?}", failed.len());
    assert!(checked > n / 2, "{checked} of {n} drawn sets could be simulated");
}

#[test]
fn steps_the_integration_cannot_follow_are_refused_with_the_fix() {
    // The paper motor at 1 kHz: tau_em = J R / (1.5 (p psi)^2) = 0.013815 x 1.1 / (1.5 x 1.0667^2)
    // = 8.90 ms spans 8.9 steps of 1 ms, not 50: 6 substeps make it 53.
    let src = |extra: &str| {
        format!(
            "[params.drive]\nsample_rate_hz = 1000\ncurrent_bandwidth_rad_s = 400\nspeed_bandwidth_rad_s = 50\n{extra}[profile]\nkind = \"trapezoid\"\nspeed_rpm = 100\n"
        )
    };
    let e = Scenario::parse(&src(""), Path::new(FILE)).unwrap_err();
    assert_eq!(e.field.as_deref(), Some("drive.substeps"), "{e}");
    assert!(e.message.contains("0.00890 s") && e.message.contains("substeps to 6 or more"), "{e}");
    assert!(Scenario::parse(&src("substeps = 5\n"), Path::new(FILE)).is_err());
    assert!(Scenario::parse(&src("substeps = 6\n"), Path::new(FILE)).is_ok());
    // 50 pole pairs at 3000 rpm turn 15 708 rad/s electrical: at 20 kHz that is 0.785 rad per
    // period, over 2 pi / 10; 25 kHz makes it 0.628.
    let fast = |hz: u32| {
        format!(
            "[params.motor]\npole_pairs = 50\n[params.drive]\nsample_rate_hz = {hz}\nsubsteps = 100\n[profile]\nkind = \"trapezoid\"\nspeed_rpm = 3000\n"
        )
    };
    let e = Scenario::parse(&fast(20_000), Path::new(FILE)).unwrap_err();
    assert_eq!(e.field.as_deref(), Some("drive.sample_rate_hz"), "{e}");
    assert!(e.message.contains("use 25000 Hz or more"), "{e}");
    assert!(Scenario::parse(&fast(25_000), Path::new(FILE)).is_ok());
}
