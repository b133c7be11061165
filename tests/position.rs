//! Position control and end stops, on the shipped scenario files.

use std::path::Path;

use ema_twin::scenario::Scenario;
use ema_twin::twin::{Sample, Twin};

use ema_twin::units::{rad_s_to_rpm, rpm_to_rad_s};

fn run(file: &str) -> (Scenario, Vec<Sample>) {
    let sc = Scenario::load(Path::new(file)).unwrap();
    let mut twin = Twin::new(sc.config.clone());
    let n = (sc.duration_s / twin.sample_time_s()).round() as usize;
    let s = (0..n).map(|_| twin.step()).collect();
    (sc, s)
}

#[test]
fn a_position_step_is_a_speed_trapezoid_within_the_limits_that_stops_on_the_target() {
    let (sc, s) = run("scenarios/position_steps.toml");
    let ts = 1.0 / sc.config.params.drive.sample_rate_hz;
    // The loop's limits as the file sets them by default: 3000 rpm, 15 000 rpm/s.
    let (vmax, amax) = (rpm_to_rad_s(3000.0), rpm_to_rad_s(15_000.0));
    for w in s.windows(2) {
        assert!(w[1].speed_ref_rad_s.abs() <= vmax + 1e-9);
        let rate = (w[1].speed_ref_rad_s - w[0].speed_ref_rad_s).abs() / ts;
        assert!(rate <= amax * (1.0 + 1e-9), "demand changes at {rate} rad/s^2 at {} s", w[1].t_s);
    }
    // Both steps reach the speed limit's neighbourhood (they are long enough to cruise) ...
    let fastest = s.iter().map(|x| x.speed_rad_s.abs()).fold(0.0, f64::max);
    assert!(fastest > 0.9 * vmax, "{} rpm", rad_s_to_rpm(fastest));
    // ... and stop on the target: 200 mm with under 0.1 mm of overshoot, then 100 mm.
    let over = s.iter().map(|x| x.position_m).fold(0.0, f64::max);
    assert!(over > 0.2 && over < 0.2001, "{over}");
    let end = s.last().unwrap();
    assert!((end.position_m - 0.1).abs() < 2e-5, "{}", end.position_m);
    assert!(end.speed_rad_s.abs() < 1.0);
}

#[test]
fn the_end_stop_holds_the_nut_with_the_whole_thrust_and_raises_its_alarm() {
    use ema_twin::twin::alarms::{AlarmKind, AlarmMonitor};
    let (sc, s) = run("scenarios/end_stop_overrun.toml");
    let p = &sc.config.params;
    // Stalled at the current limit against the stop: the stop carries Kt I_max / (L / 2 pi),
    // friction at rest being zero, so the nut sits F / K into it.
    let kt = 1.5 * f64::from(p.motor.pole_pairs) * p.motor.flux_linkage_wb;
    let lead = p.ballscrew.lead_m / std::f64::consts::TAU;
    let force = kt * p.drive.current_limit_a / lead;
    let hand = p.ballscrew.length_m + force / ema_twin::model::ballscrew::END_STOP_STIFFNESS_N_PER_M;
    let held: Vec<&Sample> = s.iter().filter(|x| x.t_s > 5.0 && x.t_s < 18.0).collect();
    let mean = held.iter().map(|x| x.position_m).sum::<f64>() / held.len() as f64;
    assert!((mean - hand).abs() < 0.02 * (hand - p.ballscrew.length_m), "{mean} m, by hand {hand} m");
    // Not a teleport: the nut never moves further in a period than its speed allows.
    let ts = 1.0 / p.drive.sample_rate_hz;
    for w in s.windows(2) {
        let step = (w[1].position_m - w[0].position_m).abs();
        let allowed = lead * ts * w[0].speed_rad_s.abs().max(w[1].speed_rad_s.abs()) * 1.01 + 1e-12;
        assert!(step <= allowed, "jump of {step} m at {} s", w[1].t_s);
    }
    // The alarm rises when the nut reaches 300 mm and not before.
    let mut m = AlarmMonitor::new(ts);
    let first = s.iter().find(|x| m.push(x)[AlarmKind::EndStop.index()]).unwrap();
    assert!(first.position_m > p.ballscrew.length_m && first.position_m < p.ballscrew.length_m + 1e-3);
    assert!(s.iter().take_while(|x| x.t_s < first.t_s).all(|x| x.position_m <= p.ballscrew.length_m));
}

#[test]
fn end_stops_are_off_by_default_so_the_paper_cycles_travel_as_published() {
    use ema_twin::twin::paper::paper_cycle;
    let (cfg, duration, _) = paper_cycle(3000.0);
    assert!(!cfg.params.ballscrew.end_stops);
    let mut twin = Twin::new(cfg);
    let n = (duration / twin.sample_time_s()).round() as usize;
    let last = (0..n).map(|_| twin.step()).last().unwrap();
    // 3000 rpm for about 18.5 s at 5 mm a turn: 4.6 m on a 0.3 m screw.
    assert!(last.position_m > 4.0, "{}", last.position_m);
}

#[test]
fn a_position_outside_the_stroke_is_refused_with_the_range() {
    let src = "[profile]\nkind = \"position\"\npoints = [[0.0, 0.0], [1.0, 350.0]]\n";
    let e = Scenario::parse(src, Path::new("p.toml")).unwrap_err();
    assert_eq!(e.field.as_deref(), Some("profile.points[1]"), "{e}");
    assert!(e.message.contains("0 to 300 mm"), "{e}");
    let src = "[profile]\nkind = \"position_sine\"\noffset_mm = 280\namplitude_mm = 30\nfrequency_hz = 1\ncycles = 1\n";
    let e = Scenario::parse(src, Path::new("p.toml")).unwrap_err();
    assert_eq!(e.field.as_deref(), Some("profile.amplitude_mm"), "{e}");
    assert!(e.message.contains("0 to 20 mm"), "{e}");
    // 100 000 periods of 64 chords each would be 6.4 million points.
    let src = "[profile]\nkind = \"position_sine\"\noffset_mm = 150\namplitude_mm = 1\nfrequency_hz = 100\ncycles = 100000\n";
    let e = Scenario::parse(src, Path::new("p.toml")).unwrap_err();
    assert!(e.message.contains("profile points in all"), "{e}");
}

/// Amplitude of `f`'s component at `hz` over the samples in [a, b) s (a one-bin DFT over whole
/// periods of the sine), A for a current.
fn amplitude_at(s: &[Sample], hz: f64, (a, b): (f64, f64), f: impl Fn(&Sample) -> f64) -> f64 {
    let w: Vec<&Sample> = s.iter().filter(|x| x.t_s >= a && x.t_s < b).collect();
    let arg = |x: &Sample| std::f64::consts::TAU * hz * x.t_s;
    let re: f64 = w.iter().map(|x| f(x) * arg(x).cos()).sum();
    let im: f64 = w.iter().map(|x| f(x) * arg(x).sin()).sum();
    2.0 * re.hypot(im) / w.len() as f64
}

#[test]
fn the_position_sine_is_followed_from_its_formula_with_no_ripple_at_a_chord_rate() {
    // 150 +- 20 mm at 1 Hz. Drawn as 64 chords a period, the demand's speed was a staircase and
    // Iq carried 1.2 A at 64 +- 1 Hz (the chords' rate, beating with the sine); the formula's
    // own rate as feed-forward leaves friction's reversal harmonics only.
    let (_, s) = run("scenarios/position_sine.toml");
    let window = (2.0, 5.0);
    let iq = |x: &Sample| x.i_dq_meas.y;
    let fundamental = amplitude_at(&s, 1.0, window, iq);
    assert!(fundamental > 5.0, "{fundamental} A at 1 Hz");
    for hz in [63.0, 64.0, 65.0] {
        let a = amplitude_at(&s, hz, window, iq);
        assert!(a < 0.05, "{a} A at {hz} Hz");
    }
    // The demand is the sine itself, sample by sample.
    for x in s.iter().filter(|x| x.t_s >= 1.0 && x.t_s < 6.0) {
        let hand = 0.15 + 0.02 * (std::f64::consts::TAU * (x.t_s - 1.0)).sin();
        assert!((x.position_demand_m - hand).abs() < 1e-12, "{} s: {} m", x.t_s, x.position_demand_m);
    }
    // Only the speed loop's lag is left to the position loop: 0.18 mm at most (0.36 mm with
    // chords), 0.08 mm rms, once the start has settled.
    let err: Vec<f64> = s
        .iter()
        .filter(|x| x.t_s >= 1.5 && x.t_s < 5.9)
        .map(|x| (x.position_demand_m - x.position_m).abs())
        .collect();
    let max = err.iter().cloned().fold(0.0, f64::max);
    let rms = (err.iter().map(|e| e * e).sum::<f64>() / err.len() as f64).sqrt();
    assert!(max < 0.25e-3 && rms < 0.12e-3, "max {max} m, rms {rms} m");
}
