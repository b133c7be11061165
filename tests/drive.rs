//! Drive options: the 2DOF speed PI and the computation delay, against hand
//! calculations (the shipped motulator comparison scenarios hold the peer's numbers).

use std::path::Path;

use ema_twin::scenario::Scenario;
use ema_twin::twin::{Sample, Twin, TwinConfig};

fn run(cfg: TwinConfig, duration_s: f64) -> Vec<Sample> {
    let mut twin = Twin::new(cfg);
    let n = (duration_s / twin.sample_time_s()).round() as usize;
    (0..n).map(|_| twin.step()).collect()
}

fn motulator_case() -> Scenario {
    Scenario::load(Path::new("scenarios/drive_motulator_viscous_1500rpm.toml")).unwrap()
}

/// The speed loop with an ideal torque source, J w' = u - B w, under the PI
/// u = kp (b r - w) + ki \u222b(r - w), integrated by RK4 in 10 us steps: returns the largest
/// torque over the run, N m.
fn ideal_loop_peak_torque(
    j: f64,
    b_visc: f64,
    kp: f64,
    ki: f64,
    b: f64,
    r: impl Fn(f64) -> f64,
    t_end: f64,
) -> f64 {
    let f = |t: f64, w: f64, x: f64| {
        let u = kp * (b * r(t) - w) + ki * x;
        ((u - b_visc * w) / j, r(t) - w, u)
    };
    let (h, mut t, mut w, mut x, mut peak) = (1e-5, 0.0, 0.0, 0.0, 0.0f64);
    while t < t_end {
        let (k1w, k1x, u) = f(t, w, x);
        peak = peak.max(u);
        let (k2w, k2x, _) = f(t + h / 2.0, w + h / 2.0 * k1w, x + h / 2.0 * k1x);
        let (k3w, k3x, _) = f(t + h / 2.0, w + h / 2.0 * k2w, x + h / 2.0 * k2x);
        let (k4w, k4x, _) = f(t + h, w + h * k3w, x + h * k3x);
        w += h / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w);
        x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        t += h;
    }
    peak
}

#[test]
fn the_2dof_speed_pi_follows_the_ideal_loop_and_does_not_overshoot_a_ramp() {
    let sc = motulator_case();
    let p = &sc.config.params;
    let j = ema_twin::model::mechanics::total_inertia_kg_m2(&p.motor, &p.ballscrew);
    let kt = 1.5 * f64::from(p.motor.pole_pairs) * p.motor.flux_linkage_wb;
    let ws = p.drive.speed_bandwidth_rad_s;
    let (kp, ki) = (j * ws, j * ws * ws * p.drive.speed_pi_zero_ratio);
    let w_end = ema_twin::units::rpm_to_rad_s(1500.0);
    let ramp = |t: f64| w_end * t.min(1.0);
    let peak_of = |b: f64| {
        let mut cfg = sc.config.clone();
        cfg.params.drive.speed_reference_weight = b;
        let s = run(cfg, 3.0);
        let iq = s.iter().map(|x| x.i_dq.y).fold(f64::NEG_INFINITY, f64::max);
        let over = s.iter().map(|x| x.speed_rad_s).fold(f64::NEG_INFINITY, f64::max) - w_end;
        (iq, over)
    };
    for b in [0.5, 1.0] {
        let hand = ideal_loop_peak_torque(j, p.motor.viscous_nm_s_per_rad, kp, ki, b, ramp, 3.0) / kt;
        let (twin, _) = peak_of(b);
        // The current loop (1257 rad/s) and the delay are the only differences.
        assert!((twin / hand - 1.0).abs() < 0.005, "b = {b}: twin {twin} A, ideal loop {hand} A");
    }
    // With b = 0.5 the reference sees the first-order closed loop alpha / (s + alpha) with
    // alpha = ws / 2: a ramp is followed with a constant lag and no overshoot; the 1DOF PI's
    // extra zero overshoots (by 1 %, 15 rpm).
    let (_, over_2dof) = peak_of(0.5);
    let (_, over_1dof) = peak_of(1.0);
    assert!(over_2dof < 0.01, "2DOF overshoot {over_2dof} rad/s");
    assert!(over_1dof > 1.0, "1DOF overshoot {over_1dof} rad/s");
}

#[test]
fn the_computation_delay_applies_each_voltage_one_period_late() {
    // Both drives see the same plant state and samples at t = 0, so they compute the same first
    // voltage; the delayed one applies nothing over the first period and that voltage over the
    // second.
    let mut cfg = motulator_case().config;
    cfg.profile = ema_twin::model::profile::SpeedProfile::new(vec![(0.0, 50.0), (1.0, 50.0)]).unwrap();
    cfg.params.drive.computation_delay = false;
    let prompt = run(cfg.clone(), 0.01);
    cfg.params.drive.computation_delay = true;
    let late = run(cfg, 0.01);
    assert!(prompt[0].v_dq.norm() > 1.0, "{:?}", prompt[0].v_dq);
    assert_eq!(late[0].v_dq.norm(), 0.0);
    assert_eq!(late[1].v_dq, prompt[0].v_dq);
    // And the delay changes what follows (it is not a relabelled sample).
    assert!((late[20].i_dq - prompt[20].i_dq).norm() > 1e-6);
}

#[test]
fn field_weakening_leaves_a_stalled_motor_alone_and_its_current_settles_on_the_limit() {
    // A salient 32-pole-pair motor (Lq = 35.8 mH) with its screw seized from the start, asked
    // for 1500 rpm: the speed loop asks for the 6.7 A limit, and the q loop, with
    // Kp = Lq wc = 226 V/A, commands far more than the 356 V there are. A rotor that does not
    // turn has no back-EMF to weaken: id stays 0 and the current settles on the limit. Taking
    // the rotational voltage from the unsaturated command instead read the saturation as
    // back-EMF and drove id* to the limit at standstill, into a limit cycle between the
    // current and voltage limits (|i| 6.25 to 6.73 A, id to -6.7 A) whose peak no step size
    // settled (found by the convergence property test in tests/robustness.rs).
    let src = "[params.motor]\nresistance_ohm = 0.394\ninductance_d_h = 0.0083\ninductance_q_h = 0.0358\n\
               pole_pairs = 32\nflux_linkage_wb = 0.455\ninertia_kg_m2 = 87.8\n\
               [params.drive]\ncurrent_bandwidth_rad_s = 6300\ncurrent_limit_a = 6.7\ndc_link_v = 616\n\
               sample_rate_hz = 26000\n[profile]\nkind = \"trapezoid\"\nspeed_rpm = 1500\nstart_s = 0\n\
               [[faults]]\nkind = \"seizure\"\nat_s = 0.0\n";
    let sc = Scenario::parse(src, Path::new("stall.toml")).unwrap();
    let limit = sc.config.params.drive.effective_current_limit_a();
    let s = run(sc.config, 1.0);
    let late: Vec<&Sample> = s.iter().filter(|x| x.t_s >= 0.5).collect();
    assert!(late.iter().all(|x| x.speed_rad_s.abs() < 0.05), "the seizure holds the rotor");
    let id = late.iter().map(|x| x.i_dq.x.abs()).fold(0.0, f64::max);
    assert!(id < 1e-3, "|id| up to {id} A at standstill");
    let (lo, hi) = late
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), x| (lo.min(x.i_dq.norm()), hi.max(x.i_dq.norm())));
    assert!(
        hi - lo < 1e-3 * limit && (hi - limit).abs() < 0.01 * limit,
        "|i| from {lo} to {hi} A, limit {limit} A"
    );
}

/// The alarms a scenario written as `src` raises over its run, by name.
fn alarms_of(src: &str) -> Vec<&'static str> {
    let sc = Scenario::parse(src, Path::new("alarms.toml")).unwrap();
    let mut twin = Twin::new(sc.config.clone());
    let s = ema_twin::analysis::summary::run(&mut twin, sc.duration_s, sc.windows, |_| {});
    s.alarms.iter().map(|a| a.kind.name()).collect()
}

#[test]
fn drive_alarms_name_the_cause_and_jam_only_a_motor_held_back() {
    // A 100 kN load aiding the motion drives the motor far past its 1500 rpm demand, braking at
    // the current limit: a runaway, not a jam.
    let runaway = alarms_of(
        "[profile]\nkind = \"trapezoid\"\nspeed_rpm = 1500\n[[faults]]\nkind = \"axial_force\"\n\
         force_n = -100000.0\nat_s = 5.0\nramp_s = 0.1\n",
    );
    assert!(runaway.contains(&"over_speed") && !runaway.contains(&"jam"), "{runaway:?}");
    // 6000 rpm asked of the paper's motor on 600 V: field weakening takes the current circle
    // (id -24 A, iq 15 A at 4761 rpm), so the supply's voltage is the limit, and is named.
    let ceiling =
        alarms_of("[params.drive]\ndc_link_v = 600\n[profile]\nkind = \"trapezoid\"\nspeed_rpm = 6000\n");
    assert!(ceiling.contains(&"voltage_saturation") && !ceiling.contains(&"jam"), "{ceiling:?}");
    // The same demand with field weakening at 3000 rpm, where it takes 4.4 A: nothing.
    let healthy =
        alarms_of("[params.drive]\ndc_link_v = 600\n[profile]\nkind = \"trapezoid\"\nspeed_rpm = 3000\n");
    assert!(healthy.is_empty(), "{healthy:?}");
    // A seized screw at speed is a jam, with field weakening in use too.
    let seized = alarms_of(
        "[params.drive]\ndc_link_v = 600\n[profile]\nkind = \"trapezoid\"\nspeed_rpm = 3000\n\
         [[faults]]\nkind = \"seizure\"\nat_s = 10.0\n",
    );
    assert!(seized.contains(&"jam"), "{seized:?}");
}

#[test]
fn the_tracking_band_allows_the_2dof_speed_loops_designed_lag() {
    // b = 0.5, zero at 0.25 ws, ws = 100 rad/s: behind the 6000 rpm/s ramp by design by
    // (1 - b) a / (z ws) = 0.5 x 628.3 / 25 = 12.6 rad/s (120 rpm), beyond the 200 rpm band's
    // share at the ramp's low speeds; the band widens by the design's lag on ramps.
    let lag = alarms_of(
        "[params.drive]\nspeed_reference_weight = 0.5\n[profile]\nkind = \"trapezoid\"\nspeed_rpm = 3000\n",
    );
    assert!(lag.is_empty(), "{lag:?}");
    // A real loss of tracking still alarms: a seizure stalls the same loop.
    let lost = alarms_of(
        "[params.drive]\nspeed_reference_weight = 0.5\n[profile]\nkind = \"trapezoid\"\nspeed_rpm = 3000\n\
         [[faults]]\nkind = \"seizure\"\nat_s = 10.0\n",
    );
    assert!(lost.contains(&"speed_tracking") && lost.contains(&"jam"), "{lost:?}");
}
