//! The dashboard without a terminal: update logic, rendering on ratatui's TestBackend
//! (snapshots), and an operator session end to end through the key path.
#![cfg(feature = "dashboard")]

use ema_twin::dashboard::app::{App, Pace, SPEEDS};
use ema_twin::dashboard::command::{Command, ProfileChoice};
use ema_twin::dashboard::{keys, view};
use ema_twin::health::classify::dataset::envelope_dataset;
use ema_twin::health::features::class::HealthClass;
use ema_twin::scenario::Scenario;
use ema_twin::twin::alarms::AlarmKind;
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use std::time::Duration;

fn app() -> App {
    App::new(Scenario::builtin_default(), &envelope_dataset())
}

fn press(app: &mut App, c: char) {
    let cmd = keys::command(KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE), app.key_mode(false))
        .expect("bound key");
    app.handle(cmd);
}

/// The dashboard drawn on a `w` x `h` test terminal.
fn buffer(app: &App, w: u16, h: u16) -> ratatui::buffer::Buffer {
    let mut t = Terminal::new(TestBackend::new(w, h)).unwrap();
    t.draw(|f| view::draw(f, app)).unwrap();
    t.backend().buffer().clone()
}

fn screen(app: &App, w: u16, h: u16) -> String {
    let buf = buffer(app, w, h);
    (0..h).map(|y| (0..w).map(|x| buf[(x, y)].symbol().to_string()).collect::<String>() + "\n").collect()
}

#[test]
fn pacing_follows_the_multiplier_and_pause() {
    let mut a = app();
    assert_eq!(a.pace(), Pace::Times(3));
    assert_eq!(a.sim_step_for(Duration::from_millis(100)), 0.1);
    for _ in 0..20 {
        a.handle(Command::Faster);
    }
    assert_eq!(a.pace(), Pace::Times(SPEEDS.len() - 1));
    assert!((a.sim_step_for(Duration::from_millis(100)) - 10.0).abs() < 1e-12);
    for _ in 0..20 {
        a.handle(Command::Slower);
    }
    assert!((a.sim_step_for(Duration::from_secs(1)) - 0.1).abs() < 1e-12);
    a.handle(Command::ToggleMax);
    assert!(a.sim_step_for(Duration::from_millis(1)).is_infinite());
    a.handle(Command::ToggleMax);
    assert_eq!(a.pace(), Pace::Times(0));
    press(&mut a, ' ');
    assert!(a.paused() && a.sim_step_for(Duration::from_secs(1)) == 0.0);
    // Single steps advance 10 ms at a time, exactly.
    press(&mut a, '.');
    press(&mut a, '.');
    assert!((a.sim_time_s() - 0.02).abs() < 1e-9, "{}", a.sim_time_s());
}

#[test]
fn advancing_in_frames_equals_one_batch() {
    let (mut a, mut b) = (app(), app());
    for _ in 0..90 {
        a.advance(1.0 / 30.0);
    }
    b.advance(3.0);
    // Frames of 1/30 s are 333.33 control periods: the fractions are carried, so the two agree to
    // the period.
    assert!((a.sim_time_s() - b.sim_time_s()).abs() <= 1e-4 + 1e-9, "{} {}", a.sim_time_s(), b.sim_time_s());
    let ta = a.twin().time_s();
    let mut c = app();
    c.advance(ta);
    assert_eq!(a.last(), c.last(), "frame batching does not change the physics");
}

#[test]
fn cycles_end_restart_and_run_continuously() {
    let mut a = app();
    a.handle(Command::Profile(ProfileChoice::Paper(500.0)));
    a.advance(25.0);
    assert!(a.paused(), "a single cycle pauses at its end");
    assert!((a.cycle_time_s() - 20.0).abs() < 1e-9);
    press(&mut a, 'l');
    press(&mut a, ' ');
    a.advance(12.0);
    assert_eq!(a.cycle(), 2);
    assert!(!a.extending(), "the second cycle retracts");
    assert!(a.last().speed_rad_s < -0.9 * ema_twin::units::rpm_to_rad_s(500.0), "{}", a.last().speed_rad_s);
    assert!((a.sim_time_s() - 32.0).abs() < 1e-6);
    press(&mut a, 'r');
    assert!(a.cycle_time_s() == 0.0 && a.cycle() == 2);
}

#[test]
fn every_fault_key_injects_and_logs_and_clear_removes() {
    let mut a = app();
    a.advance(3.0);
    let before = *a.twin().condition();
    for c in ['n', 'S', 'e', 'j', 'k', 'b', 'g', 'a', 'f'] {
        press(&mut a, c);
    }
    a.advance(0.5);
    let c = a.twin().condition();
    assert!((c.contact_angle_nut_rad - before.contact_angle_nut_rad + 1f64.to_radians()).abs() < 1e-12);
    assert!((c.contact_angle_screw_rad - before.contact_angle_screw_rad - 1f64.to_radians()).abs() < 1e-12);
    assert!((c.efficiency - (before.efficiency - 0.05)).abs() < 1e-12);
    assert!((c.jam_nut - 2.0 / 3.0).abs() < 1e-12 && (c.jam_screw - 2.0 / 3.0).abs() < 1e-12);
    assert!((c.load_factor - 1.2).abs() < 1e-12 && c.external_force_n > 2999.0 && c.stribeck_factor == 1.5);
    let log: Vec<&String> = a.events().collect();
    assert!(log.iter().any(|e| e.contains("inject jam onset both contacts severity 0.33")), "{log:?}");
    assert!(log.iter().any(|e| e.contains("   3.000 s  inject contact angle ball-nut -1.0 deg")), "{log:?}");
    press(&mut a, 'c'); // the last family injected was Stribeck friction
    a.advance(0.01);
    assert_eq!(a.twin().condition().stribeck_factor, 1.0);
    assert_eq!(a.twin().condition().load_factor, 1.2);
    press(&mut a, 'C');
    a.advance(0.3); // the axial-force gust ramps out over 0.2 s
    assert_eq!(*a.twin().condition(), before);
    assert!(a.events().last().unwrap().contains("clear all faults"));
}

#[test]
fn a_jam_mid_cycle_turns_the_health_panel_faulty_and_raises_the_current_alarm() {
    let mut a = app();
    a.advance(6.0);
    assert!(matches!(a.health().class(), Some(HealthClass::Healthy | HealthClass::Degrading)));
    assert!(!a.alarm(AlarmKind::CurrentLimit));
    // The operator wears the screw down and jams it, by key, at 6 s.
    for c in "eeeeeeeebbbb".chars() {
        press(&mut a, c);
    }
    a.advance(4.0);
    assert_eq!(a.health().class(), Some(HealthClass::Faulty), "{:?}", a.health());
    assert!(a.alarm(AlarmKind::CurrentLimit));
    // The limit flag flickers period by period while the drive fights the jam; the log shows
    // the alarm as the operator sees it, one raise (and a clear only after it stays down).
    let raised = a.events().filter(|e| e.contains("ALARM current limit raised")).count();
    let cleared = a.events().filter(|e| e.contains("alarm current limit cleared")).count();
    assert!(raised >= 1 && raised <= cleared + 1 && raised <= 3, "{raised} raised, {cleared} cleared");
    let s = screen(&a, 120, 40);
    assert!(s.contains("FAULTY") && s.contains("CURRENT LIMIT"), "{s}");
}

#[test]
fn main_layout_snapshot() {
    let mut a = app();
    a.advance(3.0);
    insta::assert_snapshot!("main_layout", screen(&a, 120, 40));
}

#[test]
fn help_overlay_snapshot() {
    let mut a = app();
    a.advance(1.0);
    press(&mut a, '?');
    // Every key and what it does, whole, at the smallest terminal too (two columns there).
    for (w, h) in [(80, 24), (120, 40), (200, 50)] {
        let s = screen(&a, w, h);
        // Every row of the key table, and the keys that act everywhere, with what they do.
        for b in keys::MAIN.iter().flat_map(|g| g.rows.iter()).chain(keys::ALWAYS) {
            let k = keys::label(b);
            assert!(s.contains(&k) && s.contains(b.does), "{w}x{h} help lacks {k}: {}\n{s}", b.does);
        }
        assert!(s.contains("?/Esc/q close this help"), "{s}");
    }
    insta::assert_snapshot!("help_overlay", screen(&a, 120, 40));
}

#[test]
fn small_terminal_snapshot() {
    let a = app();
    let s = screen(&a, 60, 15);
    assert!(s.contains("Terminal too small: 60x15"));
    insta::assert_snapshot!("small_terminal", s);
}

#[test]
fn restart_resumes_a_finished_cycle_and_paste_is_never_typed() {
    let mut a = app();
    a.advance(25.0); // past the end of the 20 s cycle: paused there
    assert!(a.paused());
    press(&mut a, 'r');
    assert!(!a.paused(), "r runs the cycle again");
    // A paste arrives whole (bracketed paste) and is only logged, even with a q in it.
    a.pasted(1024);
    assert!(!a.quitting());
    assert!(a.events().last().unwrap().contains("paste ignored (1024 characters)"));
}

#[test]
fn layouts_from_80x24_to_200x50_keep_the_essentials() {
    let mut a = app();
    a.advance(3.0);
    press(&mut a, 'j');
    a.advance(1.0);
    for (w, h) in [(80, 24), (120, 40), (160, 45), (200, 50)] {
        let s = screen(&a, w, h);
        let last_two: Vec<&str> = s.lines().rev().take(2).collect();
        let (footer, status) = (last_two[0], last_two[1]);
        // Help and quit hints, the time, the speed factor and the recording state, whatever the size.
        assert!(footer.contains("? help") && footer.contains("q quit"), "{w}x{h}: {footer}");
        assert!(
            status.contains("t ") && status.contains("x1") && status.contains("rec off"),
            "{w}x{h}: {status}"
        );
        // From 30 rows every alarm is named; below, the panel names those up ("none up").
        for k in ema_twin::twin::alarms::AlarmKind::ALL {
            let named = s.contains(k.label()) || s.contains(k.short_label());
            assert!(named || (h < 30 && s.contains("none up")), "{w}x{h}: {} missing", k.label());
        }
        // The Iq chart has at least a third of the left column's rows.
        let iq_rows = s.lines().position(|l| l.starts_with('\u{2514}')).unwrap() + 1;
        assert!(3 * iq_rows >= usize::from(h) - 2, "{w}x{h}: Iq chart {iq_rows} rows");
        // Keys are styled apart from what they do: the footer's are its only cyan cells.
        let buf = buffer(&a, w, h);
        let cyan: String = (0..w)
            .filter_map(|x| buf.cell((x, h - 1)))
            .filter(|c| c.fg == ratatui::style::Color::Cyan)
            .map(|c| c.symbol().to_string())
            .collect();
        assert!(cyan.contains('?') && cyan.contains('q') && !cyan.contains("help"), "{w}x{h}: {cyan}");
        assert!(s.contains("eta 80 %") && s.contains("jam 0.33/0.00"), "{w}x{h}:\n{s}");
        assert!(s.contains("inject jam onset"), "{w}x{h}: the operator's action is in the log");
    }
    insta::assert_snapshot!("layout_80x24", screen(&a, 80, 24));
    insta::assert_snapshot!("layout_160x45", screen(&a, 160, 45));
}

#[test]
fn the_faults_panel_lists_what_is_in_force_with_its_times() {
    let mut a = app();
    a.advance(3.0);
    for c in "jea".chars() {
        press(&mut a, c);
    }
    a.advance(0.5);
    let s = screen(&a, 120, 40);
    // The state per kind, read from the screw's condition, with when it last changed.
    assert!(s.contains("jam nut 0.33  since 3.0 s"), "{s}");
    assert!(s.contains("eta 75 % (-5 pts)  since 3.0 s"), "{s}");
    // The axial gust is injected for 2 s: its end is known.
    assert!(s.contains("axial 3000 N  3.0-5.0 s"), "{s}");
    a.advance(2.0);
    assert!(!screen(&a, 120, 40).contains("axial 3000 N"), "gone once it has ramped out");
    // Two more jam presses: one row, the resulting severity, the time of the last press.
    for c in "jj".chars() {
        press(&mut a, c);
        a.advance(0.5);
    }
    let s = screen(&a, 120, 40);
    assert!(s.contains("jam nut 1.00  since 6.0 s") && !s.contains("jam nut 0.33"), "{s}");
    press(&mut a, 'C');
    a.advance(0.1);
    let s = screen(&a, 120, 40);
    assert!(!s.contains("jam nut") && !s.contains("Faults"), "no fault in force, no panel: {s}");
}

#[test]
fn the_alarm_banner_calls_until_acknowledged_and_the_bell_rings_once_per_rise() {
    let mut a = app();
    a.set_bell(true);
    a.advance(3.0);
    assert!(!a.bell_due());
    for c in "jjjj".chars() {
        press(&mut a, c); // up to a seizure
    }
    a.advance(1.0);
    assert!(a.take_bell(), "an alarm rose: the bell is due");
    let status = |a: &App| screen(a, 160, 45).lines().rev().nth(1).unwrap().to_string();
    let s = status(&a);
    assert!(s.contains("ALARM: CURRENT LIMIT") && s.contains("(x ack)"), "{s}");
    press(&mut a, 'x');
    assert!(a.events().last().unwrap().contains("acknowledged: current limit"), "{:?}", a.events().last());
    let s = status(&a);
    assert!(s.contains("alarm (ack): current limit") && !s.contains("(x ack)"), "{s}");
    a.advance(0.5);
    assert!(!a.bell_due(), "no new alarm, no bell");
    // Cleared, the banner goes; a new rise calls again.
    press(&mut a, 'C');
    a.advance(2.0);
    assert!(!status(&a).contains("alarm"), "{}", status(&a));
}

#[test]
fn the_event_log_scrolls_back_and_follows_again() {
    let mut a = app();
    a.advance(3.0);
    for c in "n".repeat(40).chars() {
        press(&mut a, c);
        a.advance(0.01); // each line its own time
    }
    let key = |a: &mut App, k: KeyCode| {
        let cmd = keys::command(KeyEvent::new(k, KeyModifiers::NONE), a.key_mode(false)).unwrap();
        a.handle(cmd);
    };
    let newest = a.events().last().unwrap().trim_start().to_string();
    assert!(screen(&a, 160, 45).contains(&newest));
    key(&mut a, KeyCode::PageUp);
    let s = screen(&a, 160, 45);
    assert!(s.contains("5 newer below; End follows") && !s.contains(&newest), "{s}");
    // New events while scrolled back do not move the view.
    press(&mut a, 'N');
    assert!(screen(&a, 160, 45).contains("6 newer below"));
    key(&mut a, KeyCode::End);
    let s = screen(&a, 160, 45);
    assert!(!s.contains("newer below") && s.contains("contact angle ball-nut +1.0 deg"), "{s}");
    assert!(s.contains(&newest));
}

#[test]
fn an_armed_freeze_holds_the_plots_at_the_alarm_while_the_twin_runs_on() {
    let mut a = app();
    a.advance(6.0);
    press(&mut a, 'z');
    assert!(a.freeze_armed() && a.frozen_at_s().is_none());
    assert!(screen(&a, 80, 24).contains("frz") || screen(&a, 160, 45).contains("freeze on alarm"));
    // A seizure at 6 s: the drive runs into its current limit.
    for c in "bbbb".chars() {
        press(&mut a, c);
    }
    a.advance(2.0);
    let t = a.frozen_at_s().expect("an alarm froze the plots");
    assert!((6.0..7.0).contains(&t), "frozen at {t}");
    assert!(a.events().any(|e| e.contains("plots frozen on the alarm")));
    // The charts end at the alarm; the live history and the clock have moved on.
    let frozen_end = a.plots().iq.last().unwrap().0;
    assert!((frozen_end - t).abs() < 0.011, "{frozen_end} vs {t}");
    assert!(a.history().iq.last().unwrap().0 > t + 1.5);
    assert!(a.sim_time_s() > 7.9);
    assert!(screen(&a, 160, 45).contains(&format!("PLOTS FROZEN @ {t:.3} s (z)")));
    // z releases; freezing stays armed.
    press(&mut a, 'z');
    assert!(a.frozen_at_s().is_none() && a.freeze_armed());
    assert_eq!(a.plots().iq.last(), a.history().iq.last());
    press(&mut a, 'z');
    assert!(!a.freeze_armed());
}

#[test]
fn a_snapshot_holds_the_plotted_window_and_the_screen() {
    let mut a = app();
    a.advance(3.0);
    press(&mut a, 'p');
    assert!(a.take_snapshot_request() && !a.take_snapshot_request(), "one request per press");
    let csv = a.snapshot_csv();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "time_s,iq_a,iq_ref_a,id_a,speed_demand_rpm,speed_rpm,friction_torque_nm,load_torque_nm,position_m"
    );
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), a.plots().iq.len());
    let last = rows.last().unwrap();
    let (t, iq) = *a.plots().iq.last().unwrap();
    assert_eq!((last[0], last[1]), (t, iq));
    assert_eq!(last[5], a.plots().speed.last().unwrap().1);
    // The screen as text is what a terminal of that size shows.
    let mut term = Terminal::new(TestBackend::new(80, 24)).unwrap();
    let frame = term.draw(|f| view::draw(f, &a)).unwrap();
    let text = view::buffer_text(frame.buffer);
    assert_eq!(text.lines().count(), 24);
    let shown = screen(&a, 80, 24);
    for (l, s) in text.lines().zip(shown.lines()) {
        assert_eq!(l, s.trim_end());
    }
}

#[test]
fn the_picker_loads_a_shipped_scenario_and_reports_a_bad_one() {
    let mut a = app();
    a.advance(2.0);
    // `o` opens the picker on the shipped library (tests run in the package folder).
    press(&mut a, 'o');
    let p = a.picker().expect("the picker is open").clone();
    let i = p.entries.iter().position(|e| e.ends_with("paper_500rpm.toml")).expect("a shipped scenario");
    // Keys are modal while it is open: a fault key does nothing.
    let j = KeyEvent::new(KeyCode::Char('e'), KeyModifiers::NONE);
    assert_eq!(keys::command(j, keys::Mode::Picker), None);
    a.handle(Command::PickerStep(i as i32));
    let s = screen(&a, 80, 24);
    assert!(s.contains("paper_500rpm.toml"), "{s}");
    // Its key line, from its own table, is whole.
    assert!(s.contains("Enter load") && s.contains("Esc/q/o close"), "{s}");
    a.handle(Command::PickerChoose);
    assert!(a.picker().is_none());
    assert_eq!(a.scenario_name(), "paper_500rpm");
    assert!(a.events().any(|e| e.contains("loaded paper_500rpm")));
    // The session clock goes on; the new cycle starts at its own zero.
    assert!(a.sim_time_s() >= 2.0 && a.cycle_time_s() == 0.0);
    a.advance(10.0);
    let iq = a.history().iq.last().unwrap().1;
    assert!((iq - 1.61).abs() < 0.3, "500 rpm steady Iq {iq}");
    // A malformed file: the message names it and the line, the scenario stays.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bad.toml"), "[profile]\nkind = \"trapezoid\"\nspeed_rpm = \"fast\"\n")
        .unwrap();
    a.set_scenario_dir(dir.path().to_path_buf());
    press(&mut a, 'o');
    a.handle(Command::PickerChoose);
    assert_eq!(a.scenario_name(), "paper_500rpm");
    assert!(
        a.events().any(|e| e.contains("not loaded") && e.contains("bad.toml:3")),
        "{:?}",
        a.events().last()
    );
    // Esc closes without loading.
    press(&mut a, 'o');
    a.handle(keys::command(KeyEvent::new(KeyCode::Esc, KeyModifiers::NONE), keys::Mode::Picker).unwrap());
    assert!(a.picker().is_none());
}

#[test]
fn at_80x24_the_faults_panel_never_squeezes_out_the_health_strip() {
    let mut a = app();
    a.advance(3.0);
    for c in "egf".chars() {
        press(&mut a, c);
    }
    a.advance(1.0);
    let s = screen(&a, 80, 24);
    assert!(s.contains("| all"), "{s}");
    assert!(s.contains("eta 75 %") && s.contains("load factor x1.20") && s.contains("Stribeck x1.50"), "{s}");
}

#[test]
fn the_readme_picture_is_the_dashboard_as_drawn() {
    // The README shows docs/dashboard.svg: the dashboard at 120x36 on the default scenario,
    // 4 s after a jam onset at the ball-nut. Drawn from the test backend, so that it cannot
    // fall behind the code; EMA_TWIN_UPDATE_PICTURE=1 rewrites it after a deliberate change.
    let mut a = app();
    a.advance(8.0);
    press(&mut a, 'j');
    a.advance(4.0);
    a.stats = ema_twin::dashboard::app::Stats { fps: 30.0, realtime_factor: 1.0 };
    let svg = view::buffer_svg(&buffer(&a, 120, 36));
    assert!(svg.starts_with("<svg") && svg.contains("Currents") && svg.contains("jam nut 0.33"), "{svg}");
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/dashboard.svg");
    if std::env::var_os("EMA_TWIN_UPDATE_PICTURE").is_some() {
        std::fs::write(&path, &svg).unwrap();
    }
    let shipped = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        shipped == svg,
        "docs/dashboard.svg is not the dashboard as drawn now: rerun with EMA_TWIN_UPDATE_PICTURE=1"
    );
    let readme =
        std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    assert!(readme.contains("](docs/dashboard.svg)"), "the README shows the picture");
}

#[test]
fn an_ambiguous_verdict_is_amber_and_the_trend_keeps_it_as_a_set() {
    // The paper's x1.2 gust on a healthy actuator mid-plateau: at one speed the change is what a
    // jam would add, so the verdict is a set. It is drawn amber (never red), and the session
    // trend stores the set, not a Faulty period.
    let mut a = app();
    a.advance(8.0);
    press(&mut a, 'g');
    a.advance(4.0);
    let v = a.verdict();
    assert!(v.classes.single().is_none() && v.classes.contains(HealthClass::Healthy), "{v:?}");
    for (w, h) in [(80, 24), (120, 40), (200, 50)] {
        let buf = buffer(&a, w, h);
        let badge = (0..w)
            .filter_map(|x| buf.cell((x, 1)))
            .find(|c| c.bg != ratatui::style::Color::Reset)
            .expect("the verdict badge");
        assert_eq!(badge.bg, ratatui::style::Color::Indexed(214), "{w}x{h}: amber, not {:?}", badge.bg);
        // Nothing on the screen is red while no alarm is up and the verdict is a set.
        let red = (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).any(|(x, y)| {
            buf.cell((x, y)).is_some_and(|c| c.bg == ratatui::style::Color::Red && c.symbol() != " ")
        });
        assert!(!red || a.alarms_up().next().is_some(), "{w}x{h}: a red badge on an ambiguity");
    }
    let trend = a.session_trend().cells(64);
    assert!(trend.iter().any(|c| c.single().is_none() && !c.is_empty()), "{trend:?}");
    assert!(!trend.iter().any(|c| c.single() == Some(HealthClass::Faulty)), "{trend:?}");
}

#[test]
fn the_achieved_speed_shows_whenever_it_falls_short() {
    let mut a = app();
    a.advance(1.0);
    for _ in 0..6 {
        press(&mut a, '+'); // x100
    }
    a.stats = ema_twin::dashboard::app::Stats { fps: 30.0, realtime_factor: 85.0 };
    for w in [80, 120, 160] {
        let s = screen(&a, w, 30);
        let status = s.lines().rev().nth(1).unwrap();
        assert!(status.contains("running x100 (achieved 85.0x)"), "{w}: {status}");
    }
    a.stats = ema_twin::dashboard::app::Stats { fps: 30.0, realtime_factor: 99.0 };
    let status = screen(&a, 80, 30).lines().rev().nth(1).unwrap().to_string();
    assert!(status.contains("running x100") && !status.contains("(achieved"), "{status}");
}

#[test]
fn a_fault_pressed_while_paused_shows_in_its_state_at_once() {
    let mut a = app();
    a.advance(3.0);
    press(&mut a, ' ');
    assert!(a.paused());
    press(&mut a, 'j');
    press(&mut a, 'g');
    let s = screen(&a, 120, 40);
    assert!(s.contains("jam nut 0.33  since 3.0 s") && s.contains("load factor x1.20"), "{s}");
    assert!(s.contains("jam 0.33/0.00"), "the mechanics line too: {s}");
    // Two angle steps that cancel leave no row: the state is nominal again.
    press(&mut a, 'n');
    press(&mut a, 'N');
    let s = screen(&a, 120, 40);
    assert!(!s.contains("nut angle"), "{s}");
}

/// The text inside the Events panel, its lines joined and runs of spaces collapsed.
fn events_panel(app: &App, w: u16, h: u16) -> String {
    let s = screen(app, w, h);
    let rows: Vec<Vec<char>> = s.lines().map(|l| l.chars().collect()).collect();
    let (top, left) = rows
        .iter()
        .enumerate()
        .find_map(|(y, r)| {
            let line: String = r.iter().collect();
            line.find("\u{250c} Events").map(|b| (y, line[..b].chars().count()))
        })
        .unwrap_or_else(|| panic!("{w}x{h}: no Events panel:\n{s}"));
    let right = (left + 1..rows[top].len()).find(|&x| rows[top][x] == '\u{2510}').unwrap();
    let text: Vec<String> = rows[top + 1..]
        .iter()
        .take_while(|r| r[left] != '\u{2514}')
        .map(|r| r[left + 1..right].iter().collect())
        .collect();
    text.join(" ").split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Asserts that `event` reads whole at `w` x `h`: in the Events panel, or, where it is taller than
/// the panel, on the full-screen log that the panel's title offers.
fn reads_in_full(a: &mut App, w: u16, h: u16, event: &str) {
    if events_panel(a, w, h).contains(event) {
        return;
    }
    let s = screen(a, w, h);
    assert!(s.contains("Events (L shows all)"), "{w}x{h}: {event} cut, and no way to read it:\n{s}");
    assert!(events_panel(a, w, h).ends_with('\u{2026}'), "{w}x{h}: the cut is not marked:\n{s}");
    press(a, 'L');
    assert!(events_panel(a, w, h).contains(event), "{w}x{h}: {event} cut on the full-screen log");
    press(a, 'L');
    assert!(!a.log_full());
}

#[test]
fn every_injection_and_file_written_reads_in_full_in_the_event_log() {
    let dir = tempfile::tempdir().unwrap();
    let mut a = app();
    a.set_output_dir(dir.path().to_path_buf());
    a.advance(3.0);
    let newest = |a: &App| a.events().last().unwrap().split_whitespace().collect::<Vec<_>>().join(" ");
    let sizes = [(80, 24), (120, 40), (200, 50)];
    for (key, words) in [('g', "x1.2"), ('j', "severity 0.33"), ('e', "efficiency")] {
        press(&mut a, key);
        let event = newest(&a);
        assert!(event.contains(words), "{key}: {event}");
        for (w, h) in sizes {
            reads_in_full(&mut a, w, h, &event);
        }
    }
    press(&mut a, 'p');
    assert!(a.take_snapshot_request());
    a.save_snapshot("screen");
    let event = newest(&a);
    let written: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into())
        .collect();
    assert_eq!(written.len(), 2, "{written:?}");
    for f in &written {
        let stem = f.rsplit_once('.').unwrap().0;
        assert!(event.contains(&format!("saved {stem}.csv and .txt")), "{event} does not name {f}");
    }
    for (w, h) in sizes {
        reads_in_full(&mut a, w, h, &event);
    }
    // A scenario the picker refuses: the whole reason, file and field, reads in the log.
    std::fs::write(dir.path().join("bad.toml"), "[profile]\nspeed_rpm = -5\n").unwrap();
    a.set_scenario_dir(dir.path().to_path_buf());
    press(&mut a, 'o');
    assert_eq!(a.picker().unwrap().chosen(), Some(dir.path().join("bad.toml").as_path()));
    a.handle(Command::PickerChoose);
    let event = newest(&a);
    assert!(event.contains("bad.toml"), "{event}");
    for (w, h) in sizes {
        reads_in_full(&mut a, w, h, &event);
    }
}

#[test]
fn esc_twice_from_an_overlay_leaves_the_dashboard_running_and_a_small_screen_takes_no_keys() {
    let mut a = app();
    a.advance(1.0);
    let esc = |a: &mut App, too_small: bool| {
        let mode = a.key_mode(too_small);
        if let Some(cmd) = keys::command(KeyEvent::new(KeyCode::Esc, KeyModifiers::NONE), mode) {
            a.handle(cmd);
        }
    };
    for open in ['?', 'o'] {
        press(&mut a, open);
        assert!(a.help() || a.picker().is_some());
        esc(&mut a, false);
        assert!(!a.help() && a.picker().is_none(), "{open}: Esc closes the overlay");
        esc(&mut a, false);
        esc(&mut a, false);
        assert!(!a.quitting(), "{open}: Esc Esc quit the dashboard");
    }
    // Too small: what is drawn says so, and no key of the main table acts.
    let s = screen(&a, 40, 10);
    assert!(s.contains("too small"), "{s}");
    let before = a.twin().fault_states().len();
    // (q still quits: the screen says so.)
    for c in "jgeEb ".chars() {
        let mode = a.key_mode(true);
        if let Some(cmd) = keys::command(KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE), mode) {
            a.handle(cmd);
        }
    }
    assert_eq!(a.twin().fault_states().len(), before, "a fault was injected unseen");
    assert!(!a.quitting() && !a.paused());
}
