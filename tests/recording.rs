//! Rerun recordings read back with the rrd decoder: entity paths, row counts, values and event
//! times against the run's own samples.

use ema_twin::analysis::alarms::AlarmMonitor;
use ema_twin::recording::{RecordOptions, Recorder, TIMELINE};
use ema_twin::scenario::Scenario;
use ema_twin::twin::Twin;
use ema_twin::twin::actions::Action;
use ema_twin::twin::faults::{Contact, FaultKind};
use re_chunk::Chunk;
use re_log_encoding::DecoderApp;
use re_log_types::{LogMsg, StoreKind};
use std::collections::BTreeMap;
use std::path::Path;

const SCENARIO: &str = r#"
[profile]
kind = "trapezoid"
speed_rpm = 1500
duration_s = 3.0
decel_start_s = 2.5

[[faults]]
kind = "efficiency_drop"
drop_pct = 10
at_s = 1.75

[[actions]]
at_s = 2.0
action = "jam"
contact = "screw"
severity = 0.5
"#;

/// Recording-store chunks of an .rrd file; panics if the file does not decode to its end.
fn read(path: &Path) -> Vec<Chunk> {
    let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut chunks = Vec::new();
    for msg in DecoderApp::decode_eager(file).unwrap() {
        if let LogMsg::ArrowMsg(store, arrow) = msg.expect("every message decodes")
            && store.kind() == StoreKind::Recording
        {
            chunks.push(Chunk::from_arrow_msg(&arrow).unwrap());
        }
    }
    chunks
}

/// (time s, row) of every non-static row of `entity`, in time order.
fn rows<'a>(chunks: &'a [Chunk], entity: &str) -> Vec<(f64, &'a Chunk, usize)> {
    let mut out = Vec::new();
    for c in chunks.iter().filter(|c| c.entity_path().to_string() == format!("/{entity}") && !c.is_static()) {
        for (row, (t, _)) in c.iter_indices(&TIMELINE.into()).enumerate() {
            out.push((t.as_i64() as f64 * 1e-9, c, row));
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

fn scalars(chunk: &Chunk, row: usize) -> Vec<f64> {
    let id = rerun::Scalars::descriptor_scalars().component;
    chunk.iter_slices::<f64>(id).nth(row).unwrap().to_vec()
}

fn texts(chunks: &[Chunk], entity: &str) -> Vec<(f64, String)> {
    let id = rerun::TextLog::descriptor_text().component;
    rows(chunks, entity)
        .into_iter()
        .map(|(t, c, row)| (t, c.iter_slices::<String>(id).nth(row).unwrap()[0].to_string()))
        .collect()
}

#[test]
fn a_recorded_run_reads_back_with_its_own_values() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.rrd");
    let sc = Scenario::parse(SCENARIO, Path::new("rec.toml")).unwrap();
    let opts = RecordOptions { file: Some(path.clone()), connect: None, every: 10 };
    let mut rec = Recorder::start(&opts, "rec", &sc.config.faults, &sc.config.actions).unwrap();
    let mut twin = Twin::new(sc.config.clone());
    let mut alarms = AlarmMonitor::new(twin.sample_time_s());
    let mut samples = Vec::new();
    for k in 0..30_000u64 {
        if k == 25_000 {
            // An operator injection at 2.5 s, logged as the dashboard does.
            let a = Action::step(FaultKind::Jam { contact: Contact::Nut, severity: 0.3 });
            twin.apply(&a);
            rec.event(twin.time_s(), &a.describe());
        }
        let s = twin.step();
        let flags = alarms.push(&s);
        rec.sample(s.t_s, &s, &flags, None);
        samples.push(s);
    }
    assert!(!path.exists(), "the file appears only when complete");
    assert_eq!(rec.finish().unwrap(), Some(path.clone()));
    assert!(path.exists());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary file left");

    let chunks = read(&path);
    let mut by_entity: BTreeMap<String, usize> = BTreeMap::new();
    for c in chunks.iter().filter(|c| !c.is_static()) {
        *by_entity.entry(c.entity_path().to_string()).or_default() += c.num_rows();
        assert!(
            c.timelines().keys().all(|t| t.as_str() == TIMELINE),
            "only sim_time: {:?}",
            c.timelines().keys()
        );
    }
    for e in [
        "motor/current/iq",
        "motor/current/id",
        "motor/current/abc",
        "motor/speed/demand",
        "motor/speed/actual",
        "ballscrew/friction_torque",
        "ballscrew/load_torque",
        "ballscrew/position",
    ] {
        assert_eq!(by_entity.get(&format!("/{e}")), Some(&3000), "{e}: one row every 10 periods of 30000");
    }
    // Values and times are the run's own.
    let iq = rows(&chunks, "motor/current/iq");
    let abc = rows(&chunks, "motor/current/abc");
    for i in [0, 1, 150, 1999, 2999] {
        let s = &samples[i * 10];
        assert!((iq[i].0 - s.t_s).abs() < 1e-9);
        assert_eq!(scalars(iq[i].1, iq[i].2), vec![s.i_dq_meas.y]);
        let p = s.phase_currents();
        assert_eq!(scalars(abc[i].1, abc[i].2), vec![p.x, p.y, p.z]);
    }
    // Faults appear at their times: the scheduled one, the scripted action, the injection.
    let faults = texts(&chunks, "faults");
    let at =
        |t: f64, needle: &str| faults.iter().any(|(ft, text)| (ft - t).abs() < 1e-9 && text.contains(needle));
    assert!(at(1.75, "efficiency -10 points"), "{faults:?}");
    assert!(at(2.0, "jam onset ball-screw severity 0.50"), "{faults:?}");
    assert!(at(2.5, "jam onset ball-nut severity 0.30"), "{faults:?}");
}

#[test]
fn an_unwritable_path_is_a_clear_error() {
    let opts = RecordOptions { file: Some("/nonexistent-dir/x.rrd".into()), connect: None, every: 10 };
    let e = Recorder::start(&opts, "x", &[], &[]).err().expect("cannot record there");
    assert!(e.to_string().starts_with("cannot record to /nonexistent-dir/x.rrd"), "{e}");
}

#[test]
fn the_dashboard_records_its_session() {
    use ema_twin::dashboard::app::{App, Command};
    use ema_twin::health::dataset::envelope_dataset;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("session.rrd");
    let sc = Scenario::builtin_default();
    let opts = RecordOptions { file: Some(path.clone()), connect: None, every: 100 };
    let rec = Recorder::start(&opts, "session", &sc.config.faults, &sc.config.actions).unwrap();
    let mut app = App::new(sc, &envelope_dataset());
    app.set_recorder(rec, "session.rrd".into());
    app.advance(4.0);
    app.handle(Command::Act(Action::step(FaultKind::LoadFactor { factor: 1.2 })));
    app.advance(1.0);
    app.handle(Command::Act(Action::Clear(None)));
    app.advance(1.0);
    assert_eq!(app.finish_recording().unwrap(), Some(path.clone()));
    let chunks = read(&path);
    let faults = texts(&chunks, "faults");
    assert!(
        faults.iter().any(|(t, s)| (t - 4.0).abs() < 1e-9 && s.contains("gust: load factor x1.2")),
        "{faults:?}"
    );
    assert!(
        faults.iter().any(|(t, s)| (t - 5.0).abs() < 1e-9 && s.contains("clear all faults")),
        "{faults:?}"
    );
    // The live class is logged when it changes, from "no class" at standstill to a class.
    let classes = texts(&chunks, "health/class");
    assert!(classes.first().unwrap().1.contains("no class"), "{classes:?}");
    assert!(classes.iter().any(|(_, c)| c == "Healthy" || c == "Degrading"), "{classes:?}");
    assert_eq!(rows(&chunks, "motor/current/iq").len(), 600, "6 s at every 100th period");
    assert!(!rows(&chunks, "health/votes").is_empty());
    // The monitor's verdict: Healthy before the gust, a change when it arrives at 4 s.
    let verdicts = texts(&chunks, "health/verdict");
    assert!(verdicts.iter().any(|(t, v)| *t < 4.0 && v.starts_with("Healthy:")), "{verdicts:?}");
    let detectors = texts(&chunks, "health/detectors");
    assert!(
        detectors.iter().any(|(t, d)| (4.0..4.5).contains(t) && d == "detector change raised"),
        "{detectors:?}"
    );
    assert!(!rows(&chunks, "health/residual_z").is_empty());
}

#[test]
fn a_panic_still_closes_the_recording() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("panic.rrd");
    let p = path.clone();
    let worker = std::thread::spawn(move || {
        let sc = Scenario::parse(SCENARIO, Path::new("rec.toml")).unwrap();
        let opts = RecordOptions { file: Some(p), connect: None, every: 10 };
        let mut rec = Recorder::start(&opts, "panic", &[], &[]).unwrap();
        let mut twin = Twin::new(sc.config);
        for _ in 0..5_000 {
            let s = twin.step();
            rec.sample(s.t_s, &s, &[false; ema_twin::analysis::alarms::ALARMS], None);
        }
        panic!("simulated failure with the recording open");
    });
    assert!(worker.join().is_err());
    // Unwinding dropped the recorder: the file is complete and holds every logged row.
    let chunks = read(&path);
    assert_eq!(rows(&chunks, "motor/current/iq").len(), 500);
}

#[test]
fn a_missing_viewer_is_a_clear_error_not_a_hang() {
    // Port 1 on loopback: nothing listens there.
    let opts =
        RecordOptions { file: None, connect: Some("rerun+http://127.0.0.1:1/proxy".into()), every: 10 };
    let e = Recorder::start(&opts, "x", &[], &[]).err().expect("no viewer");
    let text = e.to_string();
    assert!(text.contains("127.0.0.1:1") && text.contains("no Rerun viewer is listening"), "{text}");
}
