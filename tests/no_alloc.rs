//! The step loop allocates nothing, with faults ramping, the realistic sensors on and the
//! live classifier and a run's feature extractor fed every sample.

use ema_twin::health::classify::knn::TieRule;
use ema_twin::health::classify::stream::LiveClassifier;
use ema_twin::twin::Twin;
use ema_twin::twin::faults::{Contact, Fault, FaultKind};
use ema_twin::twin::paper::paper_cycle;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn stepping_allocates_nothing() {
    let (mut cfg, _, _) = paper_cycle(1500.0);
    cfg.sensors = ema_twin::twin::sensors::SensorConfig::realistic(cfg.params.drive.sample_time_s());
    cfg.sensors.speed_noise_rad_s = 0.1;
    cfg.faults = vec![
        Fault {
            kind: FaultKind::Jam { contact: Contact::Screw, severity: 0.5 },
            at_s: 3.0,
            ramp_s: 2.0,
            until_s: Some(6.0),
        },
        Fault {
            kind: FaultKind::ContactAngle { contact: Contact::Nut, shift_rad: 0.05 },
            at_s: 4.0,
            ramp_s: 0.0,
            until_s: None,
        },
    ];
    let windows = ema_twin::model::profile::Windows::for_trapezoid(1.0, 0.25, 7.5);
    let mut features =
        ema_twin::health::features::extractor::FeatureExtractor::new(windows, 1e-4, 1.6, 0.0138);
    let mut twin = Twin::new(cfg);
    let rows = ema_twin::health::classify::dataset::envelope_dataset();
    let mut live = LiveClassifier::new(&rows, 5, TieRule::Smallest, twin.sample_time_s(), 1.6, 0.0138);
    let mut monitor =
        ema_twin::health::monitor::detectors::HealthMonitor::new(twin.params(), twin.sample_time_s());
    let before = ALLOCATIONS.with(Cell::get);
    let mut iq = 0.0;
    for _ in 0..80_000 {
        let s = twin.step();
        live.push(s.speed_ref_rad_s, s.speed_meas_rad_s, s.i_dq_meas.y);
        monitor.push(s.speed_ref_rad_s, s.speed_meas_rad_s, s.i_dq_meas.y, s.current_limited);
        features.push(s.t_s, s.speed_ref_rad_s, s.speed_meas_rad_s, s.i_dq_meas.y);
        iq += s.i_dq.y;
    }
    // Identification happens inside the count too (the live state refreshes ten times a second).
    assert!(
        live.state().identification.friction.is_some(),
        "{:?}",
        live.state().identification.friction_reason
    );
    assert!(features.finish().friction.is_ok());
    assert!(live.state().class().is_some(), "the classifier ran during the count");
    assert!(monitor.state().residual_a.is_some(), "the monitor judged during the count");
    let after = ALLOCATIONS.with(Cell::get);
    assert!(iq.is_finite());
    assert_eq!(after - before, 0, "allocations during 8 s of stepping");
}
