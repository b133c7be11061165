//! Every fault key of the dashboard, alone and in combinations, through the dashboard's own
//! command path: the verdict and alarms after a settling time (docs/health.md's table).
#![cfg(feature = "dashboard")]

use ema_twin::dashboard::app::App;
use ema_twin::dashboard::keys;
use ema_twin::health::classify::dataset::envelope_dataset;
use ema_twin::health::features::class::HealthClass::{self, *};
use ema_twin::health::monitor::detectors::{DETECTORS, Detector};
use ema_twin::health::monitor::verdict::Verdict;
use ema_twin::scenario::Scenario;
use ema_twin::twin::alarms::AlarmKind;
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

/// Keys are pressed at this cycle time, s: mid-plateau of the default 3000 rpm cycle.
const PRESS_S: f64 = 8.0;
/// The plateau verdict is read here, s ...
const PLATEAU_S: f64 = 18.9;

struct Seen {
    plateau: Verdict,
    end: Verdict,
    jam_alarm_after_s: Option<f64>,
    first_detection_s: Option<f64>,
    detectors: [bool; DETECTORS],
}

fn session(keys_pressed: &str) -> Seen {
    let mut app = App::new(Scenario::builtin_default(), &envelope_dataset());
    app.advance(PRESS_S);
    for c in keys_pressed.chars() {
        let cmd = keys::command(KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE), app.key_mode(false))
            .expect("bound key");
        app.handle(cmd);
    }
    let mut jam_alarm_after_s = None;
    let mut detectors = [false; DETECTORS];
    let mut first_detection_s = None;
    while app.cycle_time_s() < PLATEAU_S {
        app.advance(0.001);
        if first_detection_s.is_none() && app.monitor().detectors.iter().any(|&d| d) {
            first_detection_s = Some(app.cycle_time_s() - PRESS_S);
        }
        if jam_alarm_after_s.is_none() && app.alarm(AlarmKind::Jam) {
            jam_alarm_after_s = Some(app.cycle_time_s() - PRESS_S);
        }
        for (d, up) in detectors.iter_mut().zip(app.monitor().detectors) {
            *d |= up;
        }
    }
    let plateau = app.verdict();
    // To the end of the cycle: the ramp down shows the fault at other speeds.
    app.advance(30.0);
    Seen { plateau, end: app.verdict(), jam_alarm_after_s, first_detection_s, detectors }
}

fn set(v: &Verdict) -> Vec<HealthClass> {
    v.classes.classes().collect()
}

#[test]
fn fault_keys_lead_to_the_table_3_verdicts() {
    // (keys, what they do, classes allowed at the end of the cycle, Faulty required there)
    let cases: &[(&str, &str, &[HealthClass])] = &[
        ("", "nothing", &[Healthy]),
        ("n", "nut angle -1 deg", &[Healthy, Degrading]),
        ("NNN", "nut angle +3 deg", &[Healthy, Degrading]),
        ("sss", "screw angle -3 deg", &[Healthy, Degrading]),
        ("e", "efficiency 80 -> 75 %", &[Healthy, Degrading]),
        ("ee", "efficiency 80 -> 70 %", &[Healthy, Degrading]),
        ("eeee", "efficiency 80 -> 60 %", &[Degrading]),
        ("eeeeeeeeee", "efficiency 80 -> 30 %", &[Faulty]),
        ("j", "jam onset ball-nut 1/3", &[Faulty]),
        ("k", "jam onset ball-screw 1/3", &[Faulty]),
        ("b", "jam onset both 1/3", &[Faulty]),
        ("jjj", "full jam ball-nut", &[Faulty]),
        ("jjjj", "seizure", &[Faulty]),
        ("g", "gust x1.2", &[Healthy, Degrading]),
        ("a", "axial gust 3 kN for 2 s", &[Healthy, Degrading]),
        ("f", "Stribeck x1.5", &[Healthy, Degrading]),
        ("F", "Coulomb x1.5", &[Faulty]),
        ("ge", "gust and efficiency 75 %", &[Healthy, Degrading]),
        ("eej", "efficiency 70 % and a nut jam", &[Faulty]),
        ("gk", "gust and a screw jam", &[Faulty]),
        ("jC", "nut jam, then clear all", &[Healthy, Degrading]),
    ];
    let mut table = String::new();
    let mut wrong = Vec::new();
    for (k, what, allowed) in cases {
        let s = session(k);
        let det: Vec<&str> =
            Detector::ALL.iter().zip(s.detectors).filter(|(_, up)| *up).map(|(d, _)| d.name()).collect();
        table += &format!(
            "| `{k}` | {what} | {} | {} | {} | {} |\n",
            s.plateau.classes.label(),
            s.end.classes.label(),
            if det.is_empty() { "-".to_string() } else { det.join(", ") },
            s.jam_alarm_after_s.map_or("-".to_string(), |t| format!("{:.0} ms", 1000.0 * t)),
        );
        let end = set(&s.end);
        // A seizure raises the jam alarm within 100 ms; nothing else raises it.
        let seizure = k.contains("jjjj");
        match (seizure, s.jam_alarm_after_s) {
            (true, Some(t)) if t <= 0.1 => {}
            (false, None) => {}
            (_, t) => wrong.push(format!("{k:?} ({what}): jam alarm after {t:?} s")),
        }
        // The faults a monitor must see (jams, efficiency losses of 10 points or more, a Coulomb rise
        // of 50 %) are detected within 1 s; a healthy session raises nothing.
        let must_detect =
            !k.contains('C') && (k.contains(['j', 'k', 'b', 'F']) || k.matches('e').count() >= 2);
        match (must_detect, s.first_detection_s) {
            (true, Some(t)) if t <= 1.0 => {}
            (true, t) => wrong.push(format!("{k:?} ({what}): detected after {t:?} s")),
            _ => {}
        }
        if k.is_empty() && s.detectors.iter().any(|&d| d) {
            wrong.push("a healthy session raised a detector".to_string());
        }
        if end.is_empty() || !end.iter().all(|c| allowed.contains(c)) {
            wrong.push(format!("{k:?} ({what}): {}", s.end.classes.label()));
        }
    }
    println!("{table}");
    assert!(wrong.is_empty(), "verdicts off Table 3:\n{}\n{table}", wrong.join("\n"));
}
