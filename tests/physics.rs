//! The twin against physics: torque balance, convergence, determinism, friction at standstill
//! and reversal, and the direction each fault moves Iq.

mod common;

use common::{max, mean, run_cycle};
use ema_twin::model::profile::SpeedProfile;
use ema_twin::twin::faults::{Contact, Fault, FaultKind};
use ema_twin::units::rpm_to_rad_s;

fn fault(kind: FaultKind, at_s: f64) -> Fault {
    Fault { kind, at_s, ramp_s: 0.0, until_s: None }
}

#[test]
fn steady_state_torque_balance() {
    for rpm in [500.0, 1500.0, 3000.0] {
        let (_, s) = run_cycle(rpm, vec![], |_| {});
        let x = s.iter().find(|x| x.t_s >= 10.0).unwrap();
        let kt = 1.5 * 3.0 * 0.355556;
        let load = x.friction_torque_nm + x.load_torque_nm;
        let err = (kt * x.i_dq.y - load).abs() / load;
        assert!(err < 0.005, "{rpm} rpm: Kt Iq = {} N m, load {load} N m", kt * x.i_dq.y);
        assert!((x.speed_rad_s - rpm_to_rad_s(rpm)).abs() < 1e-3 * rpm_to_rad_s(rpm));
        assert!(x.i_dq.x.abs() < 1e-3, "id* = 0 is held: id = {}", x.i_dq.x);
    }
}

#[test]
fn halving_the_step_moves_peak_iq_by_less_than_a_tenth_of_a_percent() {
    let peak = |substeps: u32, rate: f64| {
        run_cycle(3000.0, vec![], |c| {
            c.params.drive.substeps = substeps;
            c.params.drive.sample_rate_hz = rate;
        })
        .0
        .peak_iq_steady_a
    };
    let base = peak(1, 10_000.0);
    for (name, other) in
        [("integration step", peak(2, 10_000.0)), ("control and integration step", peak(1, 20_000.0))]
    {
        let rel = (other - base).abs() / base;
        assert!(rel < 1e-3, "halving the {name}: {base} -> {other} A ({:.4} %)", rel * 100.0);
    }
}

/// The integration is of second order through the start-up spike: the back-EMF is taken at the
/// mid-step speed and the load slope, the Stribeck fall's included, in a trapezoidal step. So
/// each halving of the step divides the peak current's error by about four (it halved it when
/// the speed was frozen over a step and the Stribeck fall explicit: 0.22 % at one substep).
#[test]
fn the_start_up_spike_converges_at_second_order_in_the_step() {
    let sc =
        ema_twin::scenario::Scenario::load(std::path::Path::new("scenarios/paper_1500rpm.toml")).unwrap();
    // The first 1.5 s: standstill, breakaway and the start of the ramp.
    let peak = |substeps: u32| {
        let mut cfg = sc.config.clone();
        cfg.params.drive.substeps = substeps;
        let mut twin = ema_twin::twin::Twin::new(cfg);
        (0..15_000).map(|_| twin.step().i_dq.norm()).fold(0.0, f64::max)
    };
    let reference = peak(64);
    let err: Vec<f64> = [1, 2, 4].iter().map(|&n| (peak(n) - reference).abs() / reference).collect();
    assert!(err[0] < 1e-4, "{:.2e} at one substep", err[0]);
    for w in err.windows(2) {
        let ratio = w[0] / w[1];
        assert!((3.0..6.0).contains(&ratio), "error ratio {ratio:.2} per halving: {err:?}");
    }
}

#[test]
fn a_rotor_back_driven_from_rest_converges_in_its_first_periods() {
    // The paper's actuator at rest with 50 or 100 kN suddenly on the nut, over its breakaway:
    // the screw back-drives the rotor from the first microseconds, far faster than one 100 us
    // step can follow, and the back-EMF of that jump drives the current. A step that assumed
    // the speed at its start was 7 % off at one substep, and halving the step took it to
    // 2 % and 0.4 %; refining only the steps whose assumed back-EMF departs from their own
    // mean speed brings every step count within 0.05 % of 256 substeps.
    for force in [-5e4, -1e5] {
        let src = format!(
            "[params.ballscrew]\nexternal_force_n = {force}\nload_mass_kg = 0\n[profile]\nkind = \"trapezoid\"\nspeed_rpm = 500\n"
        );
        let sc = ema_twin::scenario::Scenario::parse(&src, std::path::Path::new("x.toml")).unwrap();
        let peak = |substeps: u32| {
            let mut cfg = sc.config.clone();
            cfg.params.drive.substeps = substeps;
            let mut twin = ema_twin::twin::Twin::new(cfg);
            (0..20).map(|_| twin.step().i_dq.norm()).fold(0.0, f64::max)
        };
        let reference = peak(256);
        assert!(reference > 0.5, "{force} N back-drives the rotor: {reference} A");
        for n in [1, 2, 4] {
            let err = (peak(n) - reference).abs() / reference;
            assert!(err < 5e-4, "{force} N, {n} substeps: {err:.2e}");
        }
    }
}

#[test]
fn same_input_same_output() {
    let noisy = |seed| {
        run_cycle(1500.0, vec![fault(FaultKind::EfficiencyDrop { drop: 0.2 }, 5.0)], |c| {
            c.sensors.current_noise_a = 0.1;
            c.sensors.speed_noise_rad_s = 0.2;
            c.seed = seed;
        })
    };
    let (a, sa) = noisy(3);
    let (b, sb) = noisy(3);
    assert_eq!(a, b);
    assert!(sa == sb, "sample streams differ");
    let (c, _) = noisy(4);
    assert_ne!(a.peak_iq_steady_a, c.peak_iq_steady_a, "a different seed gives different noise");
}

#[test]
fn friction_at_standstill_and_reversal_is_finite_and_opposes_motion() {
    let pts = vec![
        (0.0, 0.0),
        (0.5, 0.0),
        (1.0, rpm_to_rad_s(1000.0)),
        (3.0, rpm_to_rad_s(1000.0)),
        (3.5, rpm_to_rad_s(-1000.0)),
        (6.0, rpm_to_rad_s(-1000.0)),
        (6.5, 0.0),
        (8.0, 0.0),
    ];
    let (_, s) = run_cycle(1000.0, vec![], |c| c.profile = SpeedProfile::new(pts).unwrap());
    let s: Vec<_> = s.into_iter().filter(|x| x.t_s < 8.0).collect();
    for x in &s {
        assert!(x.i_dq.norm().is_finite() && x.friction_torque_nm.is_finite() && x.speed_rad_s.is_finite());
        if x.speed_rad_s.abs() > 1.0 {
            assert!(x.friction_torque_nm * x.speed_rad_s > 0.0, "friction must oppose motion at t={}", x.t_s);
        }
    }
    // At standstill before the start friction is zero, not chattering.
    assert!(s.iter().filter(|x| x.t_s < 0.5).all(|x| x.friction_torque_nm.abs() < 1e-9));
    // It reverses: retract speed reached, Iq negative while retracting.
    assert!(mean(&s, 4.5, 5.5, |x| x.speed_rad_s) < -0.99 * rpm_to_rad_s(1000.0));
    assert!(mean(&s, 4.5, 5.5, |x| x.i_dq.y) < -0.5);
    // After the stop the motor rests: no limit cycle, speed within 1 rpm of zero.
    assert!(max(&s, 7.5, 8.0, |x| x.speed_rad_s.abs()) < rpm_to_rad_s(1.0));
}

#[test]
fn stribeck_spike_at_start_grows_with_the_stribeck_coefficient() {
    let spike = |factor: f64| {
        let (sum, _) = run_cycle(500.0, vec![fault(FaultKind::Stribeck { factor }, 0.0)], |_| {});
        sum
    };
    let (base, raised) = (spike(1.0), spike(1.5));
    // The spike stands far above the steady current and the acceleration current
    // (J dw/dt / Kt = 0.0138 x 628 / 1.6 = 5.4 A).
    assert!(base.peak_iq_start_a > 3.0 * 5.4, "{}", base.peak_iq_start_a);
    assert!(raised.peak_iq_start_a > base.peak_iq_start_a * 1.3);
    assert!((raised.peak_iq_steady_a - base.peak_iq_steady_a).abs() < 0.01);
}

#[test]
fn contact_angle_shift_at_ten_seconds_gives_a_transient_and_a_new_level() {
    let faults = vec![
        fault(FaultKind::ContactAngle { contact: Contact::Nut, shift_rad: -5f64.to_radians() }, 10.0),
        fault(FaultKind::ContactAngle { contact: Contact::Screw, shift_rad: 3f64.to_radians() }, 10.0),
    ];
    let (_, s) = run_cycle(500.0, faults, |_| {});
    let before = mean(&s, 8.0, 10.0, |x| x.i_dq.y);
    let after = mean(&s, 14.0, 18.0, |x| x.i_dq.y);
    let peak = max(&s, 10.0, 10.5, |x| x.i_dq.y);
    assert!(after > before * 1.02, "{before} -> {after}");
    // The step in friction dips the speed; the speed loop answers with an Iq overshoot above
    // the new level before it settles (the transient of Figure 20).
    assert!(peak > after + 0.05 * (after - before), "transient {peak} over new level {after}");
    assert!(
        mean(&s, 10.02, 10.05, |x| x.i_dq.y) > before + 0.8 * (after - before),
        "Iq answers within 20 ms"
    );
}

#[test]
fn each_fault_moves_iq_the_expected_way() {
    let (_, base) = run_cycle(1500.0, vec![], |_| {});
    let level = |s: &[ema_twin::twin::Sample]| mean(s, 12.0, 18.0, |x| x.i_dq.y);
    let b = level(&base);
    let cases: Vec<(&str, FaultKind, f64, f64)> = vec![
        // (name, fault, expected ratio low, high): efficiency 80 -> 60 % is x 4/3.
        ("efficiency drop", FaultKind::EfficiencyDrop { drop: 0.2 }, 1.32, 1.35),
        ("gust x1.2", FaultKind::LoadFactor { factor: 1.2 }, 1.19, 1.21),
        ("jam, nut", FaultKind::Jam { contact: Contact::Nut, severity: 1.0 }, 1.05, 3.0),
        ("jam, screw", FaultKind::Jam { contact: Contact::Screw, severity: 1.0 }, 1.05, 3.0),
        ("axial force 2 kN", FaultKind::AxialForce { force_n: 2000.0 }, 1.2, 1.3),
        ("raised Stribeck, steady", FaultKind::Stribeck { factor: 2.0 }, 0.99, 1.01),
    ];
    for (name, kind, lo, hi) in cases {
        let (_, s) = run_cycle(1500.0, vec![fault(kind, 10.0)], |_| {});
        let before = mean(&s, 8.0, 10.0, |x| x.i_dq.y);
        assert!((before - b).abs() < 1e-9, "{name}: nothing changes before the fault");
        let r = level(&s) / b;
        assert!(r > lo && r < hi, "{name}: Iq x{r:.3}, expected {lo}..{hi}");
    }
    // 2 kN opposing extension at 80 %: 2000 x 0.005 / (2 pi 0.8) / 1.6 = 1.24 A more.
    let (_, s) = run_cycle(1500.0, vec![fault(FaultKind::AxialForce { force_n: 2000.0 }, 10.0)], |_| {});
    assert!((level(&s) - b - 2000.0 * 0.005 / (2.0 * std::f64::consts::PI * 0.8) / 1.6).abs() < 0.01);
    // Both jams together draw more than either.
    let jam = |c| {
        run_cycle(3000.0, vec![fault(FaultKind::Jam { contact: c, severity: 1.0 }, 10.0)], |_| {})
            .0
            .peak_iq_steady_a
    };
    let (n, sc, both) = (jam(Contact::Nut), jam(Contact::Screw), jam(Contact::Both));
    assert!(both > sc && sc > n, "{both} {sc} {n}");
}

#[test]
fn removed_fault_returns_to_the_healthy_level() {
    let f =
        Fault { kind: FaultKind::EfficiencyDrop { drop: 0.3 }, at_s: 6.0, ramp_s: 1.0, until_s: Some(10.0) };
    let (_, s) = run_cycle(1500.0, vec![f], |_| {});
    let before = mean(&s, 4.0, 6.0, |x| x.i_dq.y);
    let during = mean(&s, 8.0, 10.0, |x| x.i_dq.y);
    let after = mean(&s, 14.0, 18.0, |x| x.i_dq.y);
    assert!((during / before - 0.8 / 0.5).abs() < 0.01, "{before} {during}");
    assert!((after - before).abs() < 1e-3 * before);
}

#[test]
fn jam_with_current_limit_collapses_speed_and_raises_alarms() {
    use ema_twin::twin::alarms::AlarmKind;
    let faults = vec![
        fault(FaultKind::LoadFactor { factor: 1.2 }, 2.0),
        Fault {
            kind: FaultKind::Jam { contact: Contact::Both, severity: 1.0 },
            at_s: 6.0,
            ramp_s: 4.0,
            until_s: None,
        },
    ];
    let (sum, s) = run_cycle(3000.0, faults, |c| c.params.ballscrew.efficiency = 0.45);
    assert!(max(&s, 0.0, 20.0, |x| x.i_dq.norm()) <= 28.7 * 1.02, "the limit holds");
    assert!(mean(&s, 15.0, 18.0, |x| x.speed_rad_s) < 0.1 * rpm_to_rad_s(3000.0), "speed collapses");
    let kinds: Vec<_> = sum.alarms.iter().map(|a| a.kind).collect();
    assert!(kinds.contains(&AlarmKind::CurrentLimit) && kinds.contains(&AlarmKind::SpeedTracking));
    let track = sum.alarms.iter().find(|a| a.kind == AlarmKind::SpeedTracking).unwrap();
    assert!(track.first_s > 6.0, "tracking is lost after the jam starts, at {}", track.first_s);
}

#[test]
fn voltage_saturation_is_reported_on_a_small_dc_link() {
    use ema_twin::twin::alarms::AlarmKind;
    // Without field weakening 540 V cannot reach 3000 rpm: saturation, but no current-limit
    // alarm, since the current never gets near its limit (the speed integrator holds).
    let (sum, s) = run_cycle(3000.0, vec![], |c| {
        c.params.drive.dc_link_v = 540.0;
        c.params.drive.field_weakening = false;
    });
    assert!(sum.alarms.iter().any(|a| a.kind == AlarmKind::VoltageSaturation));
    assert!(!sum.alarms.iter().any(|a| a.kind == AlarmKind::CurrentLimit), "{:?}", sum.alarms);
    assert!(max(&s, 2.0, 19.0, |x| x.i_dq.norm()) < 20.0);
    assert!(mean(&s, 10.0, 18.0, |x| x.speed_rad_s) < 0.95 * rpm_to_rad_s(3000.0));
    // With it (the default) the same link holds 3000 rpm with a negative d-current.
    let (sum, s) = run_cycle(3000.0, vec![], |c| c.params.drive.dc_link_v = 540.0);
    assert!(sum.alarms.is_empty(), "{:?}", sum.alarms);
    assert!((mean(&s, 10.0, 18.0, |x| x.speed_rad_s) - rpm_to_rad_s(3000.0)).abs() < 0.01);
    assert!(mean(&s, 10.0, 18.0, |x| x.i_dq.x) < -5.0);
    let (sum, _) = run_cycle(3000.0, vec![], |_| {});
    assert!(sum.alarms.is_empty(), "{:?}", sum.alarms);
}

#[test]
fn field_weakening_settles_on_the_voltage_ellipse() {
    // The paper motor on 600 V at a steady 3000 rpm: field weakening must hold the rotational
    // voltage we |psi| at the margin, 0.9 x 600 / sqrt(3) = 311.8 V, so the flux is
    // |psi| = 311.8 V / we. With psi = (psi_f + L id, L iq), the d-current it must settle at
    // follows by hand at the twin's own iq; motulator 0.18 (k_u = 0.9) gives -4.39 A.
    let (sum, s) = run_cycle(3000.0, vec![], |c| c.params.drive.dc_link_v = 600.0);
    assert!(sum.alarms.is_empty(), "{:?}", sum.alarms);
    let id = mean(&s, 10.0, 18.0, |x| x.i_dq.x);
    let iq = mean(&s, 10.0, 18.0, |x| x.i_dq.y);
    let (l, psi, we) = (7.4e-3, 0.355556, 3.0 * rpm_to_rad_s(3000.0));
    let psi_max = 0.9 * 600.0 / 3f64.sqrt() / we;
    let hand = (((psi_max * psi_max) - (l * iq) * (l * iq)).sqrt() - psi) / l;
    assert!((id - hand).abs() < 0.01 * hand.abs(), "id {id} A, by hand {hand} A");
    assert!((-4.6..-4.2).contains(&id), "{id}");
    // The whole voltage, resistive drop included, stays inside the limit with room to spare.
    let v = max(&s, 10.0, 18.0, |x| x.v_dq.norm());
    assert!(v < 0.95 * 600.0 / 3f64.sqrt(), "|v| {v} V");
    // The speed and the torque are the 1100 V run's: field weakening costs no tracking.
    let (_, base) = run_cycle(3000.0, vec![], |_| {});
    assert!((iq - mean(&base, 10.0, 18.0, |x| x.i_dq.y)).abs() < 1e-3);
    let speed_diff =
        s.iter().zip(&base).map(|(a, b)| (a.speed_rad_s - b.speed_rad_s).abs()).fold(0.0, f64::max);
    assert!(speed_diff < 0.01, "{speed_diff} rad/s");
}

#[test]
fn injecting_mid_run_equals_scheduling() {
    use ema_twin::twin::Twin;
    use ema_twin::twin::paper::paper_cycle;
    let f = Fault {
        kind: FaultKind::Jam { contact: Contact::Nut, severity: 0.7 },
        at_s: 10.0,
        ramp_s: 0.5,
        until_s: Some(14.0),
    };
    let (_, scheduled) = run_cycle(1500.0, vec![f], |_| {});
    let (cfg, _, _) = paper_cycle(1500.0);
    let mut twin = Twin::new(cfg);
    let mut injected = Vec::new();
    for k in 0..200_000 {
        if k == 90_000 {
            twin.inject(f);
        }
        injected.push(twin.step());
    }
    assert!(injected == scheduled, "an injection at 9 s of a fault starting at 10 s changes nothing else");
    let (cfg, _, _) = paper_cycle(1500.0);
    let mut twin = Twin::new(cfg);
    let mut late = Vec::new();
    for k in 0..200_000 {
        if k == 100_000 {
            twin.inject(Fault { at_s: twin.time_s(), ..f });
        }
        late.push(twin.step());
    }
    assert!(late == scheduled, "an injection at the current time acts at once");
}

#[test]
fn electrical_input_is_copper_loss_plus_mechanical_power_plus_stored_energy() {
    // Over the start-up ramp (currents and speed changing fast) and over the plateau: the
    // energy into the windings, integrated sample by sample, equals the copper loss plus the
    // shaft work plus the change of magnetic energy within 0.5 %.
    let (_, s) = run_cycle(3000.0, vec![], |c| c.params.drive.dc_link_v = 600.0);
    let ts = s[1].t_s - s[0].t_s;
    for (a, b) in [(0.9, 2.5), (5.0, 15.0), (18.9, 20.0)] {
        let w: Vec<_> = s.iter().filter(|x| x.t_s >= a && x.t_s < b).collect();
        let e_in: f64 = w.iter().map(|x| x.input_power_w * ts).sum();
        let e_out: f64 = w.iter().map(|x| (x.copper_loss_w + x.mech_power_w) * ts).sum();
        let stored = w.last().unwrap().stored_energy_j - w[0].stored_energy_j;
        let err = (e_in - e_out - stored).abs() / e_in.abs().max(e_out.abs());
        println!("{a}-{b} s: in {e_in:.3} J, out {e_out:.3} J, stored {stored:.5} J, error {err:.2e}");
        assert!(err < 0.005, "{a}-{b} s: in {e_in} J, out {e_out} J, stored {stored} J: {err}");
    }
}

#[test]
fn the_stick_model_holds_the_screw_at_rest_and_breaks_away_at_the_breakaway_torque() {
    use ema_twin::model::params::Standstill;
    let (_, stick) = run_cycle(1500.0, vec![], |c| c.params.friction.standstill = Standstill::Stick);
    let (_, smooth) = run_cycle(1500.0, vec![], |_| {});
    // After the ramp down (19.25 s) the drive holds what its speed integrator kept.
    let rest = |s: &[ema_twin::twin::Sample], f: fn(&ema_twin::twin::Sample) -> f64| {
        let v: Vec<f64> = s.iter().filter(|x| x.t_s > 19.5).map(f).collect();
        v.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - v.iter().cloned().fold(f64::INFINITY, f64::min)
    };
    assert_eq!(max(&stick, 19.5, 20.0, |x| x.speed_rad_s.abs()), 0.0);
    assert_eq!(rest(&stick, |x| x.position_m), 0.0);
    assert!(rest(&stick, |x| x.i_dq.y) < 1e-9, "the standstill current settles");
    assert!(max(&stick, 19.5, 20.0, |x| x.i_dq.y.abs()) > 1.0, "under a torque, not at zero current");
    // Held, friction takes up the motor's torque exactly, and the column says so (the smooth
    // law's value at rest would read 0 while the screw holds several N m).
    for x in stick.iter().filter(|x| x.t_s > 19.5) {
        let balance = x.torque_nm - x.friction_torque_nm - x.load_torque_nm - x.motor_viscous_nm;
        assert!(
            balance.abs() < 1e-9,
            "{} s: Te {} N m, friction {} N m",
            x.t_s,
            x.torque_nm,
            x.friction_torque_nm
        );
    }
    assert!(max(&stick, 19.5, 20.0, |x| x.friction_torque_nm.abs()) > 1.0);
    // The smooth law creeps under the same torque.
    assert!(max(&smooth, 19.5, 20.0, |x| x.speed_rad_s.abs()) > 1e-3);
    assert!(rest(&smooth, |x| x.position_m) > 1e-7);
    // Breakaway by hand: every contact at its breakaway force with its conformity factor at
    // 40 deg, plus the pre-load drag, reflected through L / (2 pi eta) at 80 %.
    let force = 0.01 * 941.0 + 14850.0 * (1.0 + 0.02340 * 4.0) + 8727.0 * (1.0 + 0.02583 * 1.25);
    let breakaway = 0.005 / (2.0 * std::f64::consts::PI * 0.8) * force;
    // A sample's speed is the one its period starts with: the screw broke away in the period
    // before the first sample that moves, and held in every one before that.
    let first = stick.iter().position(|x| x.speed_rad_s != 0.0).unwrap() - 1;
    let held = stick[..first].iter().map(|x| x.torque_nm).fold(f64::NEG_INFINITY, f64::max);
    assert!(held <= breakaway, "held {held} N m against a breakaway of {breakaway} N m");
    let at = stick[first].torque_nm;
    assert!(at >= 0.97 * breakaway, "moved at {at} N m, breakaway {breakaway} N m");
    // Where the smooth law starts creeping at once.
    let creep = smooth.iter().position(|x| x.speed_rad_s != 0.0).unwrap();
    assert!(smooth[creep].torque_nm < 0.1 * breakaway);
}

/// The drive holds 0 rpm on the stick model while an axial force of `force_n` (N) is ramped on
/// at 1 s over 0.1 s and taken off at 3 s; every sample of the first 3.5 s.
fn stick_under_force(force_n: f64) -> Vec<ema_twin::twin::Sample> {
    let src = format!(
        "[params.friction]\nstandstill = \"stick\"\n[profile]\nkind = \"points\"\n\
         points = [[0.0, 0.0], [4.0, 0.0]]\n[[faults]]\nkind = \"axial_force\"\n\
         force_n = {force_n}\nat_s = 1.0\nramp_s = 0.1\nuntil_s = 3.0\n"
    );
    let sc = ema_twin::scenario::Scenario::parse(&src, std::path::Path::new("stick.toml")).unwrap();
    let mut twin = ema_twin::twin::Twin::new(sc.config);
    (0..35_000).map(|_| twin.step()).collect()
}

#[test]
fn a_creeping_screw_re_sticks_once_the_net_torque_is_below_breakaway() {
    // Breakaway by hand (as above): 25.12 N m. A force back-drives the screw through eta, so
    // at rest with the drive giving nothing it moves above 25.12 / (L / 2 pi x 0.8) = 39.46 kN.
    let breakaway = 25.12;
    let critical_n = breakaway / (0.005 / (2.0 * std::f64::consts::PI) * 0.8);
    assert!((critical_n - 39_460.0).abs() < 10.0);
    for force in [37_000.0, 38_500.0] {
        let s = stick_under_force(force);
        assert!(s.iter().all(|x| x.speed_rad_s == 0.0), "{force} N is under the breakaway force: held");
    }
    for force in [41_000.0, 45_000.0, 55_000.0] {
        let s = stick_under_force(force);
        let travel = s.iter().map(|x| x.position_m.abs()).fold(0.0, f64::max);
        assert!(travel > 1e-4, "{force} N: broke away and moved {travel} m");
        // The drive's speed loop brakes it; once the net torque is under breakaway it holds
        // still: no creep at the smooth law's tens of um/s, the position frozen.
        let held: Vec<_> = s.iter().filter(|x| x.t_s >= 1.6 && x.t_s < 3.0).collect();
        assert!(held.iter().all(|x| x.speed_rad_s == 0.0), "{force} N: creeping after the breakaway");
        assert_eq!(held[0].position_m, held[held.len() - 1].position_m);
        for x in &held {
            // Held at 20-50 % of breakaway (the drive's integrator carries the rest of the
            // load), and the columns balance at rest.
            let share = x.friction_torque_nm.abs() / breakaway;
            assert!((0.2..0.5).contains(&share), "{force} N at {} s: held at {share:.2} of breakaway", x.t_s);
            let balance = x.torque_nm - x.friction_torque_nm - x.load_torque_nm - x.motor_viscous_nm;
            assert!(balance.abs() < 1e-9, "{force} N at {} s: columns off by {balance} N m", x.t_s);
        }
    }
}
