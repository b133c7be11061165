//! Rerun recordings read back with the rrd decoder: entity paths, row counts, values and event
//! times against the run's own samples.
#![cfg(all(feature = "dashboard", feature = "recording"))]

use ema_twin::recording::{RecordOptions, Recorder, TIMELINE, layout};
use ema_twin::scenario::Scenario;
use ema_twin::twin::Twin;
use ema_twin::twin::actions::Action;
use ema_twin::twin::alarms::AlarmMonitor;
use ema_twin::twin::faults::{Contact, FaultKind};
use re_chunk::Chunk;
use re_log_encoding::DecoderApp;
use re_log_types::{LogMsg, StoreKind};
use std::collections::BTreeMap;
use std::path::Path;

mod common;
use common::silent_viewer;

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

/// The chunks of one store kind in an .rrd file; panics if the file does not decode to its end.
fn chunks_of(path: &Path, kind: StoreKind) -> Vec<Chunk> {
    let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut chunks = Vec::new();
    for msg in DecoderApp::decode_eager(file).unwrap() {
        if let LogMsg::ArrowMsg(store, arrow) = msg.expect("every message decodes")
            && store.kind() == kind
        {
            chunks.push(Chunk::from_arrow_msg(&arrow).unwrap());
        }
    }
    chunks
}

/// Recording-store chunks of an .rrd file.
fn read(path: &Path) -> Vec<Chunk> {
    chunks_of(path, StoreKind::Recording)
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

/// Field `name` of the signals struct in `row` of `chunk`.
fn field(chunk: &Chunk, row: usize, name: &str) -> f64 {
    let id = re_sdk::ComponentIdentifier::from(layout::SIGNALS_COMPONENT);
    chunk.iter_slices_from_struct_field::<f64>(id, name).nth(row).unwrap()[0]
}

fn texts(chunks: &[Chunk], entity: &str) -> Vec<(f64, String)> {
    let id = re_sdk_types::archetypes::TextLog::descriptor_text().component;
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
    let opts = RecordOptions { file: Some(path.clone()), connect: None, every: 10, ..Default::default() };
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
    let closed = rec.finish().unwrap();
    assert!(!path.exists(), "and only when committed");
    assert_eq!(closed.commit().unwrap(), Some(path.clone()));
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
    assert_eq!(
        by_entity.get(&format!("/{}", layout::SIGNALS_ENTITY)),
        Some(&3000),
        "one row every 10 periods of 30000"
    );
    // Values and times are the run's own, every field by name.
    let signals = rows(&chunks, layout::SIGNALS_ENTITY);
    let rpm = ema_twin::units::RPM_PER_RAD_S;
    for i in [0, 1, 150, 1999, 2999] {
        let s = &samples[i * 10];
        let (t, c, row) = signals[i];
        assert!((t - s.t_s).abs() < 1e-9);
        let p = s.phase_currents();
        for (name, value) in [
            ("iq_a", s.i_dq_meas.y),
            ("id_a", s.i_dq_meas.x),
            ("iq_ref_a", s.iq_ref_a),
            ("ia_a", p.x),
            ("ib_a", p.y),
            ("ic_a", p.z),
            ("speed_demand_rpm", s.speed_ref_rad_s * rpm),
            ("speed_rpm", s.speed_rad_s * rpm),
            ("vq_v", s.v_dq.y),
            ("friction_torque_nm", s.friction_torque_nm),
            ("position_m", s.position_m),
        ] {
            assert_eq!(field(c, row, name), value, "{name} at row {i}");
        }
        let all: Vec<f64> = layout::fields().map(|f| field(c, row, f.name)).collect();
        assert_eq!(all, layout::signal_values(s).to_vec());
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
fn the_blueprint_plots_every_recorded_field_and_nothing_else() {
    use re_sdk::external::arrow::array::{Array, AsArray};
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bp.rrd");
    record(&path, 100, Some(0));
    // The struct's fields, as recorded.
    let chunks = read(&path);
    let (_, c, _) = rows(&chunks, layout::SIGNALS_ENTITY)[0];
    let list = c.raw_component_array(layout::SIGNALS_COMPONENT.into()).expect("the signals component");
    let recorded: Vec<String> = list.as_struct().column_names().iter().map(|n| n.to_string()).collect();
    assert_eq!(recorded.len(), layout::SIGNAL_VALUES);
    // Every mapping of every view: (source component, selector).
    let map_id =
        re_sdk_types::blueprint::archetypes::VisualizerInstruction::descriptor_component_map().component;
    let mut selectors = Vec::new();
    for c in chunks_of(&path, StoreKind::Blueprint) {
        let Some(maps) = c.raw_component_array(map_id) else { continue };
        let maps = maps.as_struct();
        let source = maps.column_by_name("source_component").unwrap().as_string::<i32>();
        let selector = maps.column_by_name("selector").unwrap().as_string::<i32>();
        for k in 0..maps.len() {
            assert_eq!(source.value(k), layout::SIGNALS_COMPONENT);
            assert!(selector.is_valid(k));
            selectors.push(selector.value(k).to_string());
        }
    }
    selectors.sort();
    let mut expected: Vec<String> = recorded.iter().map(|n| format!(".{n}")).collect();
    expected.sort();
    assert_eq!(selectors, expected, "one line per recorded field");
}

#[test]
fn an_unwritable_path_is_a_clear_error() {
    let opts = RecordOptions {
        file: Some("/nonexistent-dir/x.rrd".into()),
        connect: None,
        every: 10,
        ..Default::default()
    };
    let e = Recorder::start(&opts, "x", &[], &[]).err().expect("cannot record there");
    assert!(e.to_string().starts_with("cannot record to /nonexistent-dir/x.rrd"), "{e}");
}

#[test]
fn the_dashboard_records_its_session() {
    use ema_twin::dashboard::app::App;
    use ema_twin::dashboard::command::Command;
    use ema_twin::health::classify::dataset::envelope_dataset;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("session.rrd");
    let sc = Scenario::builtin_default();
    let opts = RecordOptions { file: Some(path.clone()), connect: None, every: 100, ..Default::default() };
    let rec = Recorder::start(&opts, "session", &sc.config.faults, &sc.config.actions).unwrap();
    let mut app = App::new(sc, &envelope_dataset());
    app.set_recorder(rec, "session.rrd".into());
    app.advance(4.0);
    app.handle(Command::Act(Action::step(FaultKind::LoadFactor { factor: 1.2 })));
    app.advance(1.0);
    app.handle(Command::Act(Action::Clear(None)));
    app.advance(1.0);
    assert_eq!(app.finish_recording().unwrap().unwrap().commit().unwrap(), Some(path.clone()));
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
    assert_eq!(rows(&chunks, layout::SIGNALS_ENTITY).len(), 600, "6 s at every 100th period");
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
        let opts = RecordOptions { file: Some(p), connect: None, every: 10, ..Default::default() };
        let mut rec = Recorder::start(&opts, "panic", &[], &[]).unwrap();
        let mut twin = Twin::new(sc.config);
        for _ in 0..5_000 {
            let s = twin.step();
            rec.sample(s.t_s, &s, &[false; ema_twin::twin::alarms::ALARMS], None);
        }
        panic!("simulated failure with the recording open");
    });
    assert!(worker.join().is_err());
    // Unwinding dropped the recorder: the file is complete and holds every logged row.
    let chunks = read(&path);
    assert_eq!(rows(&chunks, layout::SIGNALS_ENTITY).len(), 500);
}

#[test]
fn a_missing_viewer_is_a_clear_error_not_a_hang() {
    // Port 1 on loopback: nothing listens there.
    let opts = RecordOptions {
        file: None,
        connect: Some("rerun+http://127.0.0.1:1/proxy".into()),
        every: 10,
        ..Default::default()
    };
    let e = Recorder::start(&opts, "x", &[], &[]).err().expect("no viewer");
    let text = e.to_string();
    assert!(text.contains("127.0.0.1:1") && text.contains("no Rerun viewer is listening"), "{text}");
}

#[test]
fn a_flickering_alarm_is_recorded_once_per_episode_as_the_dashboard_holds_it() {
    use ema_twin::twin::alarm_hold::HOLD_S;
    use ema_twin::twin::alarms::AlarmKind;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.rrd");
    // Start-up and a growing jam hold the drive at its current limit, which the speed loop
    // enters and leaves period by period.
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/fault_jam_current_limited.toml");
    let sc = Scenario::load(&file).unwrap();
    let opts = RecordOptions { file: Some(path.clone()), every: 10, ..Default::default() };
    let mut rec = Recorder::start(&opts, "rec", &[], &[]).unwrap();
    let mut twin = Twin::new(sc.config.clone());
    let mut monitor = AlarmMonitor::new(twin.sample_time_s());
    // Raw rises and falls of each alarm, and when it fired.
    let mut raw_edges = [0usize; ema_twin::twin::alarms::ALARMS];
    let mut fired: Vec<Vec<f64>> = vec![Vec::new(); ema_twin::twin::alarms::ALARMS];
    let mut before = [false; ema_twin::twin::alarms::ALARMS];
    for _ in 0..200_000u64 {
        let s = twin.step();
        let flags = monitor.push(&s);
        for k in 0..flags.len() {
            raw_edges[k] += usize::from(flags[k] != before[k]);
            if flags[k] {
                fired[k].push(s.t_s);
            }
        }
        before = flags;
        rec.sample(s.t_s, &s, &flags, None);
    }
    rec.finish().unwrap().commit().unwrap();
    let log = texts(&read(&path), "alarms");
    let k = AlarmKind::CurrentLimit;
    let label = k.label();
    let mine: Vec<&(f64, String)> = log.iter().filter(|(_, m)| m.starts_with(label)).collect();
    assert!(raw_edges[k.index()] > 6, "the flag flickers: {} edges", raw_edges[k.index()]);
    assert!(mine.len() >= 2 && mine.len() < raw_edges[k.index()], "{mine:?}");
    // Raise, clear, raise, ...: each raise when the flag first fired after a quiet hold, each
    // clear more than the hold after it last fired, with no firing in between.
    let times = &fired[k.index()];
    for (n, (t, m)) in mine.iter().enumerate() {
        if n % 2 == 0 {
            assert!(m.ends_with("raised"), "{m}");
            let i = times.iter().position(|f| (f - t).abs() < 1e-9).expect("raised when it fired");
            assert!(i == 0 || t - times[i - 1] > HOLD_S, "{t}: it fired {} s before", t - times[i - 1]);
        } else {
            assert!(m.contains("cleared (up "), "{m}");
            let last = times.iter().rev().find(|f| *f < t).unwrap();
            assert!(t - last > HOLD_S && t - last < HOLD_S + 2e-4, "{t} after {last}");
        }
    }
}

/// Records `SCENARIO` for `periods` control periods at every 10th to `path`, starting at
/// `start_time_s` (s since the epoch).
fn record(path: &Path, periods: u64, start_time_s: Option<i64>) -> Vec<ema_twin::twin::Sample> {
    let sc = Scenario::parse(SCENARIO, Path::new("rec.toml")).unwrap();
    let opts =
        RecordOptions { file: Some(path.to_path_buf()), every: 10, start_time_s, ..Default::default() };
    let mut rec = Recorder::start(&opts, "rec", &sc.config.faults, &sc.config.actions).unwrap();
    let mut twin = Twin::new(sc.config.clone());
    let mut alarms = AlarmMonitor::new(twin.sample_time_s());
    let mut samples = Vec::new();
    for _ in 0..periods {
        let s = twin.step();
        rec.sample(s.t_s, &s, &alarms.push(&s), None);
        samples.push(s);
    }
    rec.finish().unwrap().commit().unwrap();
    samples
}

/// The recording store's chunks as `rerun rrd compare` sees them: loaded into a chunk store
/// without compaction, in chunk-id order.
fn store_chunks(path: &Path) -> Vec<std::sync::Arc<Chunk>> {
    let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut db: Option<re_entity_db::EntityDb> = None;
    for msg in DecoderApp::decode_lazy(file) {
        let msg = msg.unwrap();
        if msg.store_id().kind() != StoreKind::Recording {
            continue;
        }
        db.get_or_insert_with(|| {
            re_entity_db::EntityDb::with_store_config(
                msg.store_id().clone(),
                false,
                re_chunk_store::ChunkStoreConfig::ALL_DISABLED,
            )
        })
        .add_log_msg(&msg)
        .unwrap();
    }
    let db = db.expect("a recording store");
    let engine = db.storage_engine();
    engine.store().iter_physical_chunks().cloned().collect()
}

#[test]
fn two_recordings_of_one_run_compare_equal_as_rrd_compare_does() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b, c) = (dir.path().join("a.rrd"), dir.path().join("b.rrd"), dir.path().join("c.rrd"));
    // Long enough for several chunks per entity (4096 rows each).
    record(&a, 100_000, Some(1_765_000_000));
    record(&b, 100_000, Some(1_765_000_000));
    record(&c, 100_000, Some(1_765_000_001));
    let (ca, cb, cc) = (store_chunks(&a), store_chunks(&b), store_chunks(&c));
    let signal_chunks =
        ca.iter().filter(|c| c.entity_path().to_string() == format!("/{}", layout::SIGNALS_ENTITY)).count();
    assert!(signal_chunks >= 3, "{signal_chunks} chunks of signals");
    assert_eq!(ca.len(), cb.len());
    for (x, y) in ca.iter().zip(&cb) {
        Chunk::ensure_similar(x, y).unwrap_or_else(|e| panic!("{}: {e:#}", x.entity_path()));
    }
    // Another start time differs in the properties chunk only.
    let differing: Vec<String> = ca
        .iter()
        .zip(&cc)
        .filter(|(x, y)| Chunk::ensure_similar(x, y).is_err())
        .map(|(x, _)| x.entity_path().to_string())
        .collect();
    assert_eq!(differing, vec!["/__properties".to_string()]);
}

#[test]
fn the_file_carries_the_recording_name_and_start_time() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("named.rrd");
    record(&path, 100, Some(1_765_000_000));
    let chunks = read(&path);
    let props =
        chunks.iter().find(|c| c.entity_path().to_string() == "/__properties").expect("a properties chunk");
    let name_id = re_sdk_types::archetypes::RecordingInfo::descriptor_name().component;
    let name = props.iter_slices::<String>(name_id).next().unwrap()[0].to_string();
    assert_eq!(name, "rec 2025-12-06T05:46:40Z");
    let start_id = re_sdk_types::archetypes::RecordingInfo::descriptor_start_time().component;
    let start = props.iter_slices::<i64>(start_id).next().unwrap()[0];
    assert_eq!(start, 1_765_000_000_000_000_000);
}

/// Bytes per recorded value of the paper's 1500 rpm cycle at 1 kHz, with ideal or realistic
/// sensors; checks that every row is in the file.
fn bytes_per_value(realistic: bool) -> f64 {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("size.rrd");
    let mut sc = Scenario::load(Path::new("scenarios/paper_1500rpm.toml")).unwrap();
    let ts = sc.config.params.drive.sample_time_s();
    if realistic {
        sc.config.sensors = ema_twin::twin::sensors::SensorConfig::realistic(ts);
    }
    let opts = RecordOptions { file: Some(path.clone()), every: 10, ..Default::default() };
    let mut rec = Recorder::start(&opts, &sc.name, &sc.config.faults, &sc.config.actions).unwrap();
    let mut twin = Twin::new(sc.config.clone());
    let mut alarms = AlarmMonitor::new(twin.sample_time_s());
    let periods = (sc.duration_s / twin.sample_time_s()).round() as u64;
    for _ in 0..periods {
        let s = twin.step();
        rec.sample(s.t_s, &s, &alarms.push(&s), None);
    }
    rec.finish().unwrap().commit().unwrap();
    let bytes = std::fs::metadata(&path).unwrap().len() as f64;
    let n = periods / 10;
    assert_eq!(rows(&read(&path), layout::SIGNALS_ENTITY).len(), n as usize, "every row is there");
    bytes / (n as f64 * layout::SIGNAL_VALUES as f64)
}

#[test]
fn the_paper_cycle_costs_at_most_10_bytes_per_recorded_value() {
    // Ideal sensors: the signals settle, and compress below their 8 bytes.
    let ideal = bytes_per_value(false);
    assert!(ideal <= 5.0, "{ideal:.2} bytes per value, ideal sensors");
    // Realistic sensors: noise in every measured bit, so about 8 bytes per value plus the row id
    // and time shared by the row's 18 values.
    let noisy = bytes_per_value(true);
    assert!(noisy <= 10.0, "{noisy:.2} bytes per value, realistic sensors");
    assert!(noisy > ideal);
}

#[test]
fn an_uncommitted_recording_replaces_nothing_and_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("kept.rrd");
    std::fs::write(&path, "the previous recording").unwrap();
    let sc = Scenario::parse(SCENARIO, Path::new("rec.toml")).unwrap();
    let opts = RecordOptions { file: Some(path.clone()), every: 10, ..Default::default() };
    let mut rec = Recorder::start(&opts, "rec", &sc.config.faults, &sc.config.actions).unwrap();
    let mut twin = Twin::new(sc.config.clone());
    for _ in 0..1000 {
        let s = twin.step();
        rec.sample(s.t_s, &s, &[false; ema_twin::twin::alarms::ALARMS], None);
    }
    // As `run` does when a later output fails: closed, never committed.
    drop(rec.finish().unwrap());
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "the previous recording");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary file left");
}

#[test]
fn a_viewer_that_fails_costs_the_report_not_the_file() {
    // Something that accepts connections and closes them at once: the probe passes, the gRPC
    // stream never delivers.
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    std::thread::spawn(move || {
        for conn in listener.incoming() {
            drop(conn);
        }
    });
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("both.rrd");
    let sc = Scenario::parse(SCENARIO, Path::new("rec.toml")).unwrap();
    let opts = RecordOptions {
        file: Some(path.clone()),
        connect: Some(format!("rerun+http://127.0.0.1:{port}/proxy")),
        every: 10,
        ..Default::default()
    };
    let mut rec = Recorder::start(&opts, "rec", &sc.config.faults, &sc.config.actions).unwrap();
    let mut twin = Twin::new(sc.config.clone());
    for _ in 0..20_000 {
        let s = twin.step();
        rec.sample(s.t_s, &s, &[false; ema_twin::twin::alarms::ALARMS], None);
    }
    let closed = rec.finish().unwrap();
    let report = closed.viewer_error.clone().expect("the viewer's failure is reported");
    assert!(report.contains(&format!("127.0.0.1:{port}")), "{report}");
    assert_eq!(closed.commit().unwrap(), Some(path.clone()));
    assert_eq!(rows(&read(&path), layout::SIGNALS_ENTITY).len(), 2000);
}

#[test]
fn a_dashboard_restart_logs_the_faults_it_reapplies() {
    use ema_twin::dashboard::app::App;
    use ema_twin::dashboard::command::Command;
    use ema_twin::health::classify::dataset::envelope_dataset;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("restart.rrd");
    let sc = Scenario::parse(SCENARIO, Path::new("rec.toml")).unwrap();
    let opts = RecordOptions { file: Some(path.clone()), every: 100, ..Default::default() };
    let rec = Recorder::start(&opts, "rec", &sc.config.faults, &sc.config.actions).unwrap();
    let mut app = App::new(sc, &envelope_dataset());
    app.set_recorder(rec, "restart.rrd".into());
    app.advance(0.5);
    let restart_s = app.sim_time_s();
    app.handle(Command::Restart);
    app.advance(0.1);
    app.finish_recording().unwrap().unwrap().commit().unwrap();
    let faults = texts(&read(&path), "faults");
    let at = |t: f64, needle: &str| faults.iter().any(|(ft, s)| (ft - t).abs() < 1e-6 && s.contains(needle));
    // At their scenario times, once from the start and once from the restart.
    assert!(at(1.75, "efficiency -10 points") && at(restart_s + 1.75, "efficiency -10 points"), "{faults:?}");
    assert!(at(restart_s + 2.0, "jam onset ball-screw"), "{faults:?}");
}

#[test]
fn recording_starts_and_stops_from_the_keyboard_with_the_faults_in_force() {
    use ema_twin::dashboard::app::App;
    use ema_twin::dashboard::command::Command;
    use ema_twin::health::classify::dataset::envelope_dataset;
    let dir = tempfile::tempdir().unwrap();
    let mut app = App::new(Scenario::builtin_default(), &envelope_dataset());
    app.set_output_dir(dir.path().to_path_buf());
    app.advance(1.0);
    app.handle(Command::Act(Action::step(FaultKind::LoadFactor { factor: 1.2 })));
    app.advance(1.0);
    app.handle(Command::ToggleRecording);
    assert_eq!(app.recording.as_deref(), Some("session-0002.000s.rrd"));
    app.advance(1.5);
    app.handle(Command::ToggleRecording);
    assert!(app.recording.is_none());
    let path = dir.path().join("session-0002.000s.rrd");
    assert!(app.events().any(|e| e.contains("recording saved")), "{:?}", app.events().collect::<Vec<_>>());
    let chunks = read(&path);
    // 1.5 s at every 10th period of 10 kHz, from 2 s of session time.
    let dq = rows(&chunks, layout::SIGNALS_ENTITY);
    assert_eq!(dq.len(), 1500);
    assert!((dq[0].0 - 2.0).abs() < 2e-4, "{}", dq[0].0);
    // The gust in force when the recording began is in it, at its time.
    let faults = texts(&chunks, "faults");
    assert!(
        faults.iter().any(|(t, s)| (t - 1.0).abs() < 1e-6 && s.contains("load factor x1.2")),
        "{faults:?}"
    );
    // Twice at one time: the second gets a new name, and the first file stays as it was.
    app.handle(Command::ToggleRecording);
    assert_eq!(app.recording.as_deref(), Some("session-0003.500s.rrd"));
    app.handle(Command::ToggleRecording);
    let first = std::fs::read(dir.path().join("session-0003.500s.rrd")).unwrap();
    app.handle(Command::ToggleRecording);
    assert_eq!(app.recording.as_deref(), Some("session-0003.500s-2.rrd"));
    app.handle(Command::ToggleRecording);
    assert_eq!(std::fs::read(dir.path().join("session-0003.500s.rrd")).unwrap(), first);
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 3, "no temporary file left");
}

/// `ema-twin run SCENARIO --record F --connect URL` in `dir`, started.
fn run_to(dir: &Path, scenario: &Path, url: &str) -> std::process::Child {
    std::process::Command::new(env!("CARGO_BIN_EXE_ema-twin"))
        .arg("run")
        .arg(scenario)
        .args(["--record", "out.rrd", "--connect", url])
        .current_dir(dir)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits for `child` at most `limit`; kills it and fails if it is still running then.
fn wait_within(child: &mut std::process::Child, limit: std::time::Duration) -> std::process::ExitStatus {
    let t0 = std::time::Instant::now();
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return s;
        }
        if t0.elapsed() > limit {
            let _ = child.kill();
            panic!("still running after {limit:?}");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

#[test]
fn a_viewer_that_stops_reading_never_hangs_a_run_or_costs_its_file() {
    use std::io::Read;
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper_3000rpm.toml");
    for accept in [true, false] {
        let dir = tempfile::tempdir().unwrap();
        let mut child = run_to(dir.path(), &scenario, &silent_viewer(accept));
        let status = wait_within(&mut child, std::time::Duration::from_secs(10));
        let mut err = String::new();
        child.stderr.take().unwrap().read_to_string(&mut err).unwrap();
        assert_eq!(status.code(), Some(1), "accept {accept}: {err}");
        assert!(err.contains("did not take all data") && err.contains("127.0.0.1"), "accept {accept}: {err}");
        // The file is whole: it decodes to its end with every row of the 20 s cycle.
        let path = dir.path().join("out.rrd");
        assert_eq!(rows(&read(&path), layout::SIGNALS_ENTITY).len(), 20_000, "accept {accept}");
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names, ["out.rrd"], "accept {accept}: temporary files left");
    }
}

#[test]
fn sigterm_ends_a_run_streaming_to_a_stalled_viewer_with_its_file_committed() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("long.toml");
    std::fs::write(&scenario, "[profile]\nkind = \"trapezoid\"\nspeed_rpm = 1500\nduration_s = 3600\n")
        .unwrap();
    let mut child = run_to(dir.path(), &scenario, &silent_viewer(true));
    std::thread::sleep(std::time::Duration::from_millis(1500));
    assert!(child.try_wait().unwrap().is_none(), "the hour-long run ended early");
    let t0 = std::time::Instant::now();
    // SAFETY: a signal to the child we spawned.
    unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
    let status = wait_within(&mut child, std::time::Duration::from_secs(10));
    assert!(t0.elapsed() < std::time::Duration::from_secs(7), "ended {:?} after SIGTERM", t0.elapsed());
    assert_eq!(status.code(), Some(143), "{status:?}");
    let path = dir.path().join("out.rrd");
    assert!(!rows(&read(&path), layout::SIGNALS_ENTITY).is_empty());
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names.len(), 2, "temporary files left: {names:?}");
}

/// A Python with `rerun-sdk` 0.36.3: `EMA_TWIN_PYTHON`, else `python3` if it has it.
fn python_with_rerun() -> Option<std::ffi::OsString> {
    let python = std::env::var_os("EMA_TWIN_PYTHON").unwrap_or_else(|| "python3".into());
    let probe = std::process::Command::new(&python)
        .args(["-c", "import rerun, pyarrow; print(rerun.__version__)"])
        .output()
        .ok()?;
    let version = String::from_utf8_lossy(&probe.stdout).trim().to_string();
    if std::env::var_os("EMA_TWIN_PYTHON").is_some() {
        assert!(probe.status.success(), "EMA_TWIN_PYTHON cannot import rerun and pyarrow");
        assert_eq!(version, "0.36.3", "EMA_TWIN_PYTHON has another rerun-sdk");
    }
    (probe.status.success() && version == "0.36.3").then_some(python)
}

#[test]
fn the_python_example_reads_a_recording_back_as_the_csv_has_it() {
    let Some(python) = python_with_rerun() else {
        eprintln!(
            "SKIPPED: no Python with rerun-sdk==0.36.3 (set EMA_TWIN_PYTHON to one), \
             so docs/read_recording.py was not run"
        );
        return;
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scenario = root.join("scenarios/fault_jam_current_limited.toml");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_ema-twin"))
        .arg("run")
        .arg(&scenario)
        .args(["--record", "r.rrd", "--csv", "r.csv"])
        .current_dir(d)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let out = std::process::Command::new(&python)
        .arg(root.join("docs/read_recording.py"))
        .args(["r.rrd", "py.csv"])
        .current_dir(d)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}{}", String::from_utf8_lossy(&out.stderr));
    // The events, with the values injected and the alarms as held.
    assert!(text.contains("2.0000 s  /faults") && text.contains("inject gust: load factor x1.2"), "{text}");
    let raised = text.lines().filter(|l| l.contains("/alarms") && l.contains("current limit raised")).count();
    assert_eq!(raised, 2, "{text}");
    // Two alarms of one instant both come back (a dataframe query keeps one row per time).
    let at = |t: &str, what: &str| text.lines().any(|l| l.trim_start().starts_with(t) && l.ends_with(what));
    assert!(at("9.0585 s", "speed tracking raised") && at("9.0585 s", "jam detected raised"), "{text}");
    // The signals: every recorded column of the run's CSV, row for row, to the CSV's rounding.
    let table = |name: &str| -> (Vec<String>, Vec<Vec<f64>>) {
        let body = std::fs::read_to_string(d.join(name)).unwrap();
        let mut lines = body.lines();
        let head = lines.next().unwrap().split(',').map(|h| h.trim_matches('"').to_string()).collect();
        let rows = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
        (head, rows)
    };
    let (csv_head, csv_rows) = table("r.csv");
    let (py_head, py_rows) = table("py.csv");
    assert_eq!(py_rows.len(), csv_rows.len());
    assert_eq!(py_head[0], "time_s");
    let fields: Vec<String> = layout::fields().map(|f| f.name.to_string()).collect();
    assert_eq!(py_head[1..], fields[..], "the CSV's names, in the recording's order");
    for (k, name) in py_head.iter().enumerate() {
        let c = csv_head.iter().position(|h| h == name).unwrap_or_else(|| panic!("{name} not in the CSV"));
        for (py, csv) in py_rows.iter().zip(&csv_rows) {
            // The CSV rounds to at most 7 decimals of the file unit.
            assert!(
                (py[k] - csv[c]).abs() <= 0.5e-4 + 1e-9 * csv[c].abs(),
                "{name}: {} vs {}",
                py[k],
                csv[c]
            );
        }
    }
}
