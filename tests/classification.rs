//! The health-state dataset, k-NN classification and friction identification (issue: Table 3,
//! Tables 11-13, the paper's ~74 %).

use ema_twin::analysis::dataset::{self, DEFAULT_SEED, Subtype, condition, default_dataset, simulate};
use ema_twin::analysis::health::HealthClass;
use ema_twin::analysis::knn::TieRule;
use ema_twin::analysis::protocol::Protocol;
use ema_twin::analysis::queries;
use ema_twin::model::ballscrew::{Ballscrew, Condition};
use ema_twin::model::params::Params;

#[test]
fn shipped_dataset_is_regenerated_exactly() {
    let shipped = default_dataset();
    assert_eq!(shipped.len(), dataset::DEFAULT_RUNS);
    for i in [0, 7, 19, 50, 333, 500, 666] {
        let again = simulate(&condition(i, DEFAULT_SEED));
        assert_eq!(again, shipped[i], "row {i}");
    }
}

#[test]
fn generation_does_not_depend_on_the_thread_count() {
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| dataset::generate(30, 99, dataset::Speeds::Paper, || {}))
    };
    let one = run(1);
    assert_eq!(one, run(2));
    // And through CSV: the text round-trips every float exactly.
    let mut buf = Vec::new();
    dataset::write_csv(&one, &mut buf).unwrap();
    assert_eq!(dataset::read_csv(buf.as_slice()).unwrap(), one);
}

#[test]
fn composition_follows_table_3() {
    let rows = default_dataset();
    let n = |c| rows.iter().filter(|r| r.class == c).count();
    assert_eq!((n(HealthClass::Healthy), n(HealthClass::Degrading), n(HealthClass::Faulty)), (223, 222, 222));
    for r in &rows {
        let (lo, hi) = match r.subtype {
            Subtype::Healthy => (70.0, 80.0),
            Subtype::AngleOffset => (70.0, 80.0),
            Subtype::LowEfficiency => (35.0, 65.0),
            Subtype::JamOnset => (15.0, 35.0),
        };
        assert!(r.efficiency_pct >= lo && r.efficiency_pct <= hi, "run {}", r.run);
        let band = if r.subtype == Subtype::Healthy { 38.0..=40.0 } else { 35.0..=43.0 };
        assert!(band.contains(&r.bn_deg) && band.contains(&r.bs_deg), "run {}", r.run);
        if r.subtype == Subtype::AngleOffset {
            assert!(!(38.0..=40.0).contains(&r.bn_deg) || !(38.0..=40.0).contains(&r.bs_deg));
        }
        assert_eq!(r.subtype == Subtype::JamOnset, r.jam_severity >= 0.8);
        assert!([500.0, 1500.0, 3000.0].contains(&r.rpm) && [1.0, 1.2].contains(&r.load_factor));
    }
}

#[test]
fn paper_protocol_lands_in_the_papers_band_without_healthy_faulty_confusion() {
    let rows = default_dataset();
    let e = Protocol::Paper.evaluate(&rows, 1, TieRule::Smallest, 10, 1);
    assert!((0.66..=0.82).contains(&e.accuracy), "accuracy {}", e.accuracy);
    assert_eq!(e.healthy_faulty_confusions(), 0);
    assert_eq!(e.confusion.iter().flatten().sum::<usize>(), rows.len());
    // Same seed, same folds, same answer; the cross-validation is deterministic.
    assert_eq!(e, Protocol::Paper.evaluate(&rows, 1, TieRule::Smallest, 10, 1));
}

#[test]
fn improved_protocol_beats_the_paper_on_the_same_folds() {
    let rows = default_dataset();
    let paper = Protocol::Paper.evaluate(&rows, 3, TieRule::Smallest, 10, 1);
    let improved = Protocol::Improved.evaluate(&rows, 3, TieRule::Smallest, 10, 1);
    assert!(improved.accuracy >= 0.90, "improved {}", improved.accuracy);
    assert!(improved.accuracy > paper.accuracy + 0.1);
    assert_eq!(improved.healthy_faulty_confusions(), 0);
}

#[test]
fn paper_queries_are_classified_like_the_paper_where_it_is_unambiguous() {
    let q = queries::compare(&default_dataset(), TieRule::Smallest);
    assert_eq!((q.total, q.rows.len(), q.k), (55, 11, vec![1, 2, 3, 5, 10]));
    // Query 10 (1850 rpm, 21 A) is Faulty and query 6 (1500 rpm, 12.7 A) Degrading for every k,
    // as in the paper's Table 13.
    assert!(q.rows[9].twin.iter().all(|&c| c == HealthClass::Faulty));
    assert!(q.rows[5].twin.iter().all(|&c| c == HealthClass::Degrading));
    assert!(q.agree * 10 >= q.total * 7, "{} of {}", q.agree, q.total);
}

#[test]
fn friction_identification_recovers_the_true_law() {
    let p = Params::default();
    for i in [1, 2, 19, 20, 38, 41] {
        let c = condition(i, DEFAULT_SEED);
        assert_eq!(c.class, HealthClass::Healthy);
        let r = simulate(&c);
        let truth = Ballscrew::new(
            &p.ballscrew,
            &p.friction,
            &Condition {
                contact_angle_nut_rad: c.bn_deg.to_radians(),
                contact_angle_screw_rad: c.bs_deg.to_radians(),
                efficiency: c.efficiency_pct / 100.0,
                load_factor: c.load_factor,
                ..Condition::from_params(&p.ballscrew)
            },
        )
        .motor_friction_law();
        let rel = |a: f64, b: f64| (a - b).abs() / b;
        assert!(rel(r.viscous_nm_s_per_rad, truth.viscous_nm_s_per_rad) < 0.01, "run {i} viscous");
        assert!(rel(r.stribeck_nm, truth.stribeck_nm) < 0.10, "run {i} Stribeck");
        assert!((r.coulomb_nm - truth.coulomb_nm).abs() < 0.05, "run {i} Coulomb");
        // eta / load factor within 1.5 points.
        assert!((r.efficiency_est_pct - c.efficiency_pct / c.load_factor).abs() < 1.5, "run {i} efficiency");
    }
}

#[test]
fn envelope_set_covers_the_operating_range() {
    let rows = dataset::envelope_dataset();
    assert_eq!(rows.len(), dataset::ENVELOPE_RUNS);
    let (lo, hi) = dataset::ENVELOPE_RPM;
    assert!(rows.iter().all(|r| r.rpm >= lo && r.rpm <= hi));
    // Every 250 rpm band holds training points of all three classes.
    for band in 0..11 {
        let (a, b) = (lo + 250.0 * band as f64, lo + 250.0 * (band + 1) as f64);
        for c in HealthClass::ALL {
            assert!(rows.iter().any(|r| r.class == c && r.rpm >= a && r.rpm < b), "{c} in {a}-{b} rpm");
        }
    }
    assert_eq!(simulate(&dataset::condition_in(17, DEFAULT_SEED, dataset::Speeds::Envelope)), rows[17]);
}

#[test]
fn live_classifier_turns_faulty_when_jam_onset_is_injected() {
    use ema_twin::analysis::reproduce::paper_cycle;
    use ema_twin::analysis::stream::LiveClassifier;
    use ema_twin::twin::Twin;
    use ema_twin::twin::faults::{Contact, Fault, FaultKind};
    let (cfg, _, _) = paper_cycle(1500.0);
    let mut twin = Twin::new(cfg);
    let p = twin.params().clone();
    let inertia = ema_twin::model::mechanics::total_inertia_kg_m2(&p.motor, &p.ballscrew);
    let kt = p.motor.torque_constant_nm_per_a();
    let mut live = LiveClassifier::new(
        &dataset::envelope_dataset(),
        5,
        TieRule::Smallest,
        twin.sample_time_s(),
        kt,
        inertia,
    );
    let mut before = None;
    for k in 0..180_000u32 {
        if k == 80_000 {
            before = live.state().class();
            // The healthy 80 % actuator's efficiency is identified within 2 points.
            let eta = live.state().efficiency_est_pct.unwrap();
            assert!((eta - 80.0).abs() < 2.0, "{eta}");
            assert!(live.state().steady && !live.state().outside_training, "{:?}", live.state());
            // Table 3's Faulty state: efficiency down to 30 % and the contacts near seizure.
            let now = twin.time_s();
            twin.inject(Fault {
                kind: FaultKind::EfficiencyDrop { drop: 0.5 },
                at_s: now,
                ramp_s: 0.0,
                until_s: None,
            });
            twin.inject(Fault {
                kind: FaultKind::Jam { contact: Contact::Both, severity: 0.9 },
                at_s: now,
                ramp_s: 0.0,
                until_s: None,
            });
        }
        let s = twin.step();
        live.push(s.speed_ref_rad_s, s.speed_rad_s, s.i_dq_meas.y);
    }
    assert!(matches!(before, Some(HealthClass::Healthy | HealthClass::Degrading)), "{before:?}");
    let now = live.state();
    assert_eq!(now.class(), Some(HealthClass::Faulty), "{now:?}");
    assert!((now.rpm - 1500.0).abs() < 1e-6);
    let shares = now.prediction.unwrap().shares();
    assert!((shares.iter().sum::<f64>() - 1.0).abs() < 1e-12);
}

#[test]
fn live_classifier_flags_points_outside_the_training_data_and_ramps() {
    use ema_twin::analysis::stream::LiveClassifier;
    let ts = 1e-4;
    let mut live = LiveClassifier::new(&dataset::envelope_dataset(), 3, TieRule::Smallest, ts, 1.6, 0.0138);
    let feed = |live: &mut LiveClassifier, rpm: f64, iq: f64, secs: f64| {
        let w = rpm * std::f64::consts::PI / 30.0;
        for _ in 0..(secs / ts) as usize {
            live.push(w, w, iq);
        }
    };
    feed(&mut live, 1500.0, 4.8, 0.5);
    assert!(!live.state().steady && live.state().class().is_none(), "not settled yet");
    feed(&mut live, 1500.0, 4.8, 1.5);
    assert!(live.state().steady && !live.state().outside_training);
    feed(&mut live, 6000.0, 5.0, 2.0);
    assert!(live.state().outside_training, "{:?}", live.state());
}

#[test]
fn a_gust_on_a_healthy_actuator_is_indistinguishable_from_lower_efficiency() {
    // Healthy at 70 % under the x1.2 load against Degrading at 70 / 1.2 = 58.3 % without it:
    // every torque the motor sees is divided by eta and multiplied by the load factor, so the
    // two draw the same current in every phase of the cycle and no current feature separates them.
    let base = condition(1, DEFAULT_SEED);
    let gust = dataset::Condition { efficiency_pct: 70.0, load_factor: 1.2, ..base };
    let worn = dataset::Condition {
        efficiency_pct: 70.0 / 1.2,
        load_factor: 1.0,
        class: HealthClass::Degrading,
        subtype: Subtype::LowEfficiency,
        ..base
    };
    let (a, b) = (simulate(&gust), simulate(&worn));
    let rel = |x: f64, y: f64| (x - y).abs() / y.abs();
    println!(
        "gust: {:.4} A, signature {:.3} rad/s, eta_est {:.2} %; worn: {:.4} A, {:.3} rad/s, {:.2} %",
        a.peak_iq_steady_a,
        a.signature_rad_s,
        a.efficiency_est_pct,
        b.peak_iq_steady_a,
        b.signature_rad_s,
        b.efficiency_est_pct
    );
    assert!(rel(a.peak_iq_steady_a, b.peak_iq_steady_a) < 1e-3);
    assert!(rel(a.peak_iq_start_a, b.peak_iq_start_a) < 1e-3);
    assert!(rel(a.signature_rad_s, b.signature_rad_s) < 1e-3);
    assert!(rel(a.efficiency_est_pct, b.efficiency_est_pct) < 1e-3);
}
