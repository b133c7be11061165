//! A soak through the dashboard's own code path: one simulated hour of back-to-back extend and
//! retract cycles as fast as the machine allows, with an operator injecting and clearing a fault
//! every ten seconds and the screen redrawn every simulated second. Memory must stay bounded
//! (the plots and the event log are rings) and the twin must not drift.
//!
//! Alone in its test binary: the allocator counts every thread's allocations.
#![cfg(feature = "dashboard")]

use ema_twin::dashboard::app::App;
use ema_twin::dashboard::command::Command;
use ema_twin::dashboard::log::EVENTS;
use ema_twin::dashboard::view;
use ema_twin::health::classify::dataset::envelope_dataset;
use ema_twin::scenario::Scenario;
use ema_twin::twin::actions::Action;
use ema_twin::twin::faults::FaultKind;
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicI64, Ordering};

struct Counting;

/// Bytes allocated and not yet freed.
static LIVE: AtomicI64 = AtomicI64::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LIVE.fetch_add(layout.size() as i64, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size() as i64, Ordering::Relaxed);
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LIVE.fetch_add(new_size as i64 - layout.size() as i64, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn one_simulated_hour_through_the_dashboard_keeps_memory_bounded() {
    let mut app = App::new(Scenario::builtin_default(), &envelope_dataset());
    app.handle(Command::ToggleMax);
    app.handle(Command::ToggleContinuous);
    let mut term = Terminal::new(TestBackend::new(160, 45)).unwrap();
    // What the dashboard does per frame when running flat out: a batch of steps, then a draw.
    let frame_s = 1.0;
    let minutes = 60;
    let mut live_per_minute = Vec::with_capacity(minutes);
    let mut peak_iq = Vec::with_capacity(minutes);
    let mut frames = 0u64;
    for _minute in 0..minutes {
        let mut peak = 0.0f64;
        for second in 0..60 {
            let fault = match second {
                0 => Some(FaultKind::LoadFactor { factor: 1.2 }),
                20 => Some(FaultKind::AxialForce { force_n: 3000.0 }),
                40 => Some(FaultKind::Stribeck { factor: 1.5 }),
                _ => None,
            };
            if let Some(kind) = fault {
                app.handle(Command::Act(Action::step(kind)));
            } else if second % 20 == 10 {
                app.handle(Command::ClearLast);
            }
            app.advance(frame_s);
            peak = peak.max(app.last().i_dq_meas.y.abs());
            term.draw(|f| view::draw(f, &app)).unwrap();
            frames += 1;
        }
        peak_iq.push(peak);
        live_per_minute.push(LIVE.load(Ordering::Relaxed));
    }
    let t = app.sim_time_s();
    assert!((t - 3600.0).abs() < 1e-6, "simulated {t} s");
    assert_eq!(app.cycle(), 180, "180 cycles of 20 s, the last just ended");
    assert_eq!(frames, 3600);
    // Nine events a minute (six operator actions, three cycles) fill the event log in 23
    // minutes; from then on every ring is full and the rest of the hour adds nothing.
    assert_eq!(app.events().count(), EVENTS);
    let settled = &live_per_minute[25..];
    let (lo, hi) = settled.iter().fold((i64::MAX, i64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    let (plo, phi) = peak_iq.iter().fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    eprintln!("live heap over minutes 25-60: {lo} to {hi} bytes; peak |Iq| per minute {plo} to {phi} A");
    assert!(hi - lo < 4096, "live heap varied by {} bytes over 35 minutes: {live_per_minute:?}", hi - lo);
    assert!(hi < 16 * 1024 * 1024, "live heap {hi} bytes");
    // Two minutes are six cycles, extend and retract alternating, under the same operator
    // pattern: the currents an hour in are those of the first minutes.
    for m in 2..minutes {
        let (a, b) = (peak_iq[m % 2], peak_iq[m]);
        assert!(b.is_finite() && (b - a).abs() < 0.01 * a, "minute {m}: peak |Iq| {b} A, at the start {a} A");
    }
}
