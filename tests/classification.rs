//! The health-state dataset, k-NN classification and friction identification: Table 3's
//! classes, the paper's ~74 % reported over fold seeds and leave-one-out, Tables 11-13, and
//! identification that is physically valid or says why not.

use ema_twin::analysis::reproduce::cases;
use ema_twin::health::classify::crossval::{KnnSpec, leave_one_out};
use ema_twin::health::classify::dataset::{
    self, DEFAULT_RUNS, Design, JamSite, Measurement, Row, RunCondition, Speeds, Subtype, UNIT_SPREAD,
    UnitFriction, conditions, default_dataset, simulate,
};
use ema_twin::health::classify::knn::{FeatureMap, TieRule};
use ema_twin::health::classify::protocol::Protocol;
use ema_twin::health::classify::queries;
use ema_twin::health::features::class::HealthClass;
use ema_twin::health::features::extractor::FeatureExtractor;
use ema_twin::health::features::identify::NotIdentified;
use ema_twin::model::ballscrew::{Ballscrew, Condition as ScrewCondition};
use ema_twin::model::mechanics::total_inertia_kg_m2;
use ema_twin::model::params::Params;
use ema_twin::twin::Twin;
use ema_twin::twin::faults::{Contact, Fault, FaultKind};
use ema_twin::twin::paper::paper_cycle;
use ema_twin::twin::sensors::SensorConfig;

/// Plain 1-NN, the nearest neighbour's class on a tie.
const ONE_NN: KnnSpec = KnnSpec { k: 1, tie: TieRule::Nearest, map: FeatureMap::Raw };

/// The paper's accuracy and the band the reproduction must keep around it.
const PAPER: f64 = 0.736;
const BAND: f64 = 0.03;

fn shipped_conditions() -> Vec<RunCondition> {
    conditions(&Design::SHIPPED)
}

#[test]
fn shipped_dataset_is_regenerated_exactly() {
    let shipped = default_dataset();
    let conds = shipped_conditions();
    assert_eq!(shipped.len(), DEFAULT_RUNS);
    for i in [0, 7, 19, 50, 333, 500, 666] {
        assert_eq!(simulate(&conds[i]), shipped[i], "row {i}");
    }
}

#[test]
fn generation_does_not_depend_on_the_thread_count() {
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| dataset::generate(&Design { runs: 30, seed: 99, ..Design::SHIPPED }, || {}))
    };
    let one = run(1);
    assert_eq!(one, run(2));
    // And through CSV: the text round-trips every float and every empty cell exactly.
    let mut buf = Vec::new();
    dataset::write_csv(&one, &mut buf).unwrap();
    assert_eq!(dataset::read_csv(buf.as_slice()).unwrap(), one);
}

#[test]
fn composition_follows_table_3() {
    let rows = default_dataset();
    let n = |f: &dyn Fn(&Row) -> bool| rows.iter().filter(|r| f(r)).count();
    assert_eq!(
        (
            n(&|r| r.class == HealthClass::Healthy),
            n(&|r| r.class == HealthClass::Degrading),
            n(&|r| r.class == HealthClass::Faulty)
        ),
        (223, 222, 222)
    );
    // A third of the Degrading runs are angle offsets, half the Faulty runs jam onsets: the
    // design's cells j (class j mod 3) with (j div 18) mod 3 = 0, and odd (j div 18).
    let cells = |class: usize, pick: &dyn Fn(usize) -> bool| {
        (0..667).filter(|j| j % 3 == class && pick(j / 18)).count()
    };
    assert_eq!(n(&|r| r.subtype == Subtype::AngleOffset), cells(1, &|r| r % 3 == 0));
    assert_eq!(n(&|r| r.subtype == Subtype::JamOnset), cells(2, &|r| r % 2 == 1));
    assert!((70..=80).contains(&n(&|r| r.subtype == Subtype::AngleOffset)));
    assert!((105..=117).contains(&n(&|r| r.subtype == Subtype::JamOnset)));
    for r in &rows {
        assert_eq!(r.subtype.class(), r.class, "run {}", r.run);
        let (e0, e1) = r.subtype.efficiency_range_pct();
        assert!(r.efficiency_pct >= e0 && r.efficiency_pct <= e1, "run {}", r.run);
        let (a0, a1) = r.subtype.angle_range_deg();
        assert!([r.bn_deg, r.bs_deg].iter().all(|a| (a0..=a1).contains(a)), "run {}", r.run);
        if r.subtype == Subtype::AngleOffset {
            assert!(!(38.0..=40.0).contains(&r.bn_deg) || !(38.0..=40.0).contains(&r.bs_deg));
        }
        let jammed = r.subtype == Subtype::JamOnset;
        assert_eq!(jammed, r.jam_site != JamSite::None, "run {}", r.run);
        assert_eq!(jammed, (0.3..=1.0).contains(&r.jam_severity), "run {}", r.run);
        assert!([500.0, 1500.0, 3000.0].contains(&r.demand_rpm) && [1.0, 1.2].contains(&r.load_factor));
        let u = r.condition().unit;
        for f in
            [u.viscous_nut, u.viscous_screw, u.breakaway_nut, u.breakaway_screw, u.preload, u.stribeck_speed]
        {
            assert!((f - 1.0).abs() <= UNIT_SPREAD + 1e-9, "run {}: unit factor {f}", r.run);
        }
        assert_eq!(r.measurement, Measurement::Realistic);
    }
    // Every class is run at every speed, with and without the load, in equal shares (+-1).
    for c in HealthClass::ALL {
        for rpm in [500.0, 1500.0, 3000.0] {
            for lf in [1.0, 1.2] {
                let k = n(&|r| r.class == c && r.demand_rpm == rpm && r.load_factor == lf);
                assert!((36..=38).contains(&k), "{c} at {rpm} rpm, load {lf}: {k}");
            }
        }
    }
}

#[test]
fn the_papers_faulty_tables_are_faulty_class_conditions() {
    // Table 8 (efficiency loss) and Table 9 (relative velocities near zero) are the two Faulty
    // subtypes at particular values, and reproduce there.
    let (e0, e1) = Subtype::EfficiencyLoss.efficiency_range_pct();
    let (a0, a1) = Subtype::EfficiencyLoss.angle_range_deg();
    let (j0, j1) = dataset::JAM_SEVERITY;
    let mut seen = (0, 0);
    for (table, _, case, paper, _) in cases() {
        let in_range = (e0..=e1).contains(&case.efficiency_pct)
            && (a0..=a1).contains(&case.angles_deg.0)
            && (a0..=a1).contains(&case.angles_deg.1);
        match table {
            8 => {
                assert!(in_range && case.jam.is_none() && case.load_factor == 1.0, "{case:?}");
                seen.0 += 1;
            }
            9 => {
                // Full severity (1.0) is the top of the jam-onset range.
                assert!(in_range && case.jam.is_some() && (j0..=j1).contains(&1.0), "{case:?}");
                seen.1 += 1;
            }
            _ => continue,
        }
        let twin = case.run().peak_iq_steady_a;
        let tol = if table == 9 { 0.10 } else { 0.03 };
        assert!(((twin - paper) / paper).abs() <= tol, "table {table}: {twin} vs {paper}");
    }
    assert_eq!(seen, (9, 3));
}

#[test]
fn the_run_index_and_the_unit_spread_carry_no_class() {
    // Leave-one-out 1-NN on one column alone: the run index (which regenerates a row) and each
    // unit-friction factor (drawn independently of the class) stay at chance, 1/3; 0.40 is
    // four standard deviations above it for 667 rows.
    let rows = default_dataset();
    let y: Vec<HealthClass> = rows.iter().map(|r| r.class).collect();
    type Column = (&'static str, fn(&Row) -> f64);
    let columns: [Column; 7] = [
        ("run", |r| r.run as f64),
        ("unit_viscous_nut_factor", |r| r.unit_viscous_nut_factor),
        ("unit_viscous_screw_factor", |r| r.unit_viscous_screw_factor),
        ("unit_breakaway_nut_factor", |r| r.unit_breakaway_nut_factor),
        ("unit_breakaway_screw_factor", |r| r.unit_breakaway_screw_factor),
        ("unit_preload_factor", |r| r.unit_preload_factor),
        ("unit_stribeck_speed_factor", |r| r.unit_stribeck_speed_factor),
    ];
    for (name, f) in columns {
        let x: Vec<Vec<f64>> = rows.iter().map(|r| vec![f(r)]).collect();
        let e = leave_one_out(&x, &y, ONE_NN);
        assert!(e.accuracy < 0.40, "{name} predicts the class: {:.3}", e.accuracy);
    }
    // The class itself, as a control, is found by the same test.
    let x: Vec<Vec<f64>> = y.iter().map(|c| vec![c.index() as f64]).collect();
    assert_eq!(leave_one_out(&x, &y, ONE_NN).accuracy, 1.0);
}

#[test]
fn every_column_says_its_unit() {
    let header = dataset::DEFAULT_DATASET_CSV.lines().next().unwrap();
    // Names that hold a number end in their unit; the rest are labels, counts or fractions.
    let unit_suffixes = ["_rpm", "_deg", "_pct", "_a", "_nm", "_nm_s_per_rad", "_rad_s", "_factor", "_se_nm"];
    let unitless = [
        "run",
        "class",
        "subtype",
        "jam_site",
        "jam_severity",
        "measurement",
        "coulomb_fraction",
        "friction_reason",
        "efficiency_reason",
        "alarm_count",
    ];
    for col in header.split(',') {
        assert!(
            unitless.contains(&col) || unit_suffixes.iter().any(|u| col.ends_with(u)),
            "column `{col}` does not say its unit"
        );
    }
    // docs/dataset.md lists every column.
    let docs = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/dataset.md")).unwrap();
    for col in header.split(',') {
        assert!(docs.contains(&format!("`{col}`")), "docs/dataset.md does not describe `{col}`");
    }
}

#[test]
fn paper_protocol_is_the_papers_accuracy_over_seeds_and_leave_one_out() {
    let rows = default_dataset();
    let a = Protocol::Paper.assess(&rows, 1, TieRule::Smallest, 10, 20);
    assert!((a.accuracy - PAPER).abs() <= BAND, "mean over seeds {:.3}", a.accuracy);
    assert!((a.loo_accuracy - PAPER).abs() <= BAND, "leave-one-out {:.3}", a.loo_accuracy);
    assert!(a.accuracy_sd > 0.0 && a.accuracy_sd < 0.02, "sd {}", a.accuracy_sd);
    assert_eq!(a.seeds, 20);
    // The paper's confusion structure: no Healthy<->Faulty, some Degrading<->Faulty.
    assert_eq!(a.healthy_faulty_confusions(), 0);
    assert!(a.degrading_faulty_confusions() > 0);
    assert_eq!(a.confusion.iter().flatten().sum::<usize>(), rows.len());
    // Deterministic: same folds, same answer.
    assert_eq!(a, Protocol::Paper.assess(&rows, 1, TieRule::Smallest, 10, 20));
}

#[test]
fn improved_protocol_beats_the_paper_on_the_same_folds() {
    let rows = default_dataset();
    assert_eq!(Protocol::Improved.design(&rows).left_out, 0, "every shipped row has every feature");
    // k chosen inside every fold, over fold seeds 1-20: at least 82 %, never Healthy<->Faulty.
    let nested = Protocol::Improved.assess_nested(&rows, TieRule::Smallest, 10, 20);
    assert!(nested.accuracy >= 0.82, "{nested:?}");
    assert_eq!(nested.healthy_faulty, 0);
    assert_eq!(nested.k_chosen.len(), 200);
    // At the same k the speed-normalised score beats the paper's raw features by 2 points
    // (most of the gain over the paper's k = 1 is the wider vote).
    let paper = Protocol::Paper.assess(&rows, 31, TieRule::Smallest, 10, 20);
    let improved = Protocol::Improved.assess(&rows, 31, TieRule::Smallest, 10, 20);
    assert!(improved.accuracy > paper.accuracy + 0.015, "{} vs {}", improved.accuracy, paper.accuracy);
    assert!(improved.loo_accuracy > paper.loo_accuracy + 0.015);
    assert_eq!(improved.healthy_faulty_confusions(), 0);
    // It comes within 2 points of the ceiling no current-based classifier can pass (a
    // classifier told each run's efficiency / load factor and jam exactly), and stays below it.
    let ceiling = ema_twin::health::classify::ceiling::bayes_accuracy(&rows).unwrap();
    assert!((0.80..0.87).contains(&ceiling), "{ceiling}");
    for acc in [nested.accuracy, improved.accuracy] {
        assert!(acc < ceiling && acc > ceiling - 0.02, "{acc} vs {ceiling}");
    }
}

#[test]
fn the_improved_protocol_holds_on_other_draws_of_the_design() {
    // Datasets drawn like the shipped one with seeds 1-5: at least 81 % on average with k by
    // nested cross-validation, never Healthy<->Faulty.
    let accs: Vec<f64> = (1..=5)
        .map(|seed| {
            let rows = dataset::generate(&Design { seed, ..Design::SHIPPED }, || {});
            let n = Protocol::Improved.assess_nested(&rows, TieRule::Smallest, 10, 20);
            assert_eq!(n.healthy_faulty, 0, "dataset seed {seed}");
            assert!(n.accuracy > 0.79, "dataset seed {seed}: {}", n.accuracy);
            n.accuracy
        })
        .collect();
    let mean = accs.iter().sum::<f64>() / accs.len() as f64;
    assert!(mean >= 0.81, "{accs:?}");
}

#[test]
fn the_angle_offsets_hold_both_protocols_down_together() {
    // Table 3's angle offsets at 70-80 % draw what healthy units draw (test
    // `an_angle_offset_hides_inside_the_unit_to_unit_spread`), so no current feature sees them.
    // Without them both protocols rise together: the paper protocol far above the paper's band
    // of 73.6 +- 3 %, the improved one to about 92 %. A share of angle offsets that brings the
    // paper protocol into its band holds the improved one near 82 % (docs/dataset.md).
    let rows: Vec<Row> =
        default_dataset().into_iter().filter(|r| r.subtype != Subtype::AngleOffset).collect();
    assert_eq!(rows.len(), DEFAULT_RUNS - 78);
    let paper = Protocol::Paper.assess(&rows, 1, TieRule::Smallest, 10, 10);
    let improved = Protocol::Improved.assess(&rows, 31, TieRule::Smallest, 10, 10);
    assert!(paper.accuracy > PAPER + BAND + 0.05, "paper protocol {}", paper.accuracy);
    assert!(improved.accuracy > 0.90, "improved {}", improved.accuracy);
    assert_eq!(improved.healthy_faulty_confusions(), 0);
}

#[test]
fn a_design_draws_its_units_within_its_own_spread_and_nothing_else_changes() {
    let shipped = shipped_conditions();
    for spread in [0.0, 0.05, 0.5] {
        let conds = conditions(&Design { unit_spread: spread, ..Design::SHIPPED });
        let mut widest = 0.0_f64;
        for (c, s) in conds.iter().zip(&shipped) {
            let u = c.unit;
            for f in [
                u.viscous_nut,
                u.viscous_screw,
                u.breakaway_nut,
                u.breakaway_screw,
                u.preload,
                u.stribeck_speed,
            ] {
                assert!((f - 1.0).abs() <= spread + 1e-9, "run {}: factor {f} at spread {spread}", c.run);
                widest = widest.max((f - 1.0).abs());
            }
            // The same stream draws the same condition: only the unit's factors differ.
            let same = RunCondition { unit: s.unit, ..*c };
            assert_eq!(same, *s, "run {}", c.run);
        }
        // The spread is used, not just bounded: 4002 uniform draws reach its last 2 %.
        assert!(widest >= 0.98 * spread, "{widest} at spread {spread}");
    }
}

#[test]
fn paper_queries_are_classified_like_the_paper_where_the_data_decide() {
    let q = queries::compare(&default_dataset(), TieRule::Smallest).unwrap();
    assert_eq!((q.total, q.rows.len(), q.k.clone()), (55, 11, vec![1, 2, 3, 5, 10]));
    // Queries outside every overlap, for every k as in the paper's Table 13: 2 (500 rpm,
    // 2.8 A) Degrading, 4 (1500 rpm, 5.1 A) and 11 (2600 rpm, 9 A) Healthy, 10 (1850 rpm,
    // 21 A) Faulty.
    let all = |i: usize, c: HealthClass| q.rows[i].twin.iter().all(|&t| t == c);
    assert!(all(1, HealthClass::Degrading) && all(3, HealthClass::Healthy));
    assert!(all(9, HealthClass::Faulty) && all(10, HealthClass::Healthy));
    // The rest lie in the overlaps the paper calls inconclusive (docs/dataset.md).
    assert!(q.agree >= 30, "{} of {}", q.agree, q.total);
    assert!(q.faulty_agreement().0 >= 5, "{:?}", q.faulty_agreement());
    // What the paper's own published cells say: at k = 1, the class of the nearest cell of
    // Tables 4-10 in raw (rpm, A), found here by brute force.
    let cells = ema_twin::analysis::reproduce::published_cells();
    assert_eq!(cells.len(), 47);
    for r in &q.rows {
        let nearest = cells
            .iter()
            .min_by(|a, b| {
                let d = |c: &(u32, f64, f64, Option<String>)| (c.1 - r.rpm).powi(2) + (c.2 - r.iq).powi(2);
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        let hand = match (nearest.0, nearest.3.as_deref()) {
            (_, Some("Healthy")) | (4 | 5, None) => HealthClass::Healthy,
            (_, Some("Degrading")) | (6 | 7, None) => HealthClass::Degrading,
            _ => HealthClass::Faulty,
        };
        assert_eq!(
            r.tables[0], hand,
            "query {} ({} rpm, {} A): nearest cell {nearest:?}",
            r.query, r.rpm, r.iq
        );
    }
    let count = |f: fn(&queries::QueryResult) -> &Vec<HealthClass>| {
        q.rows.iter().map(|r| f(r).iter().zip(&r.tables).filter(|(a, b)| a == b).count()).sum::<usize>()
    };
    assert_eq!((q.paper_supported, q.twin_supported), (count(|r| &r.paper), count(|r| &r.twin)));
}

#[test]
fn identified_values_are_physical_or_say_why_not() {
    for rows in [default_dataset(), dataset::envelope_dataset()] {
        for r in &rows {
            let f = [
                r.coulomb_nm,
                r.viscous_nm_s_per_rad,
                r.stribeck_nm,
                r.coulomb_se_nm,
                r.viscous_se_nm_s_per_rad,
            ];
            match r.friction_reason {
                None => {
                    assert!(f.iter().all(|v| v.is_some_and(|v| v.is_finite() && v >= 0.0)), "run {}", r.run)
                }
                Some(_) => assert!(f.iter().all(Option::is_none), "run {}", r.run),
            }
            assert!(r.coulomb_fraction.is_none_or(|c| (0.0..=1.0).contains(&c)), "run {}", r.run);
            match (r.efficiency_est_pct, r.efficiency_est_se_pct, &r.efficiency_reason) {
                (Some(e), Some(se), None) => assert!(e > 0.0 && e <= 100.0 && se >= 0.0, "run {}", r.run),
                (None, None, Some(_)) => {}
                other => panic!("run {}: {other:?}", r.run),
            }
        }
    }
}

/// Features of the paper's cycle at `rpm` with the current limit on, measured realistically.
fn measured_run(
    rpm: f64,
    edit: impl FnOnce(&mut ema_twin::twin::TwinConfig),
) -> ema_twin::health::features::extractor::Features {
    let (mut cfg, duration, windows) = paper_cycle(rpm);
    cfg.sensors = SensorConfig::realistic(cfg.params.drive.sample_time_s());
    edit(&mut cfg);
    let p = cfg.params.clone();
    let ts = p.drive.sample_time_s();
    let mut twin = Twin::new(cfg);
    let mut fx = FeatureExtractor::new(
        windows,
        ts,
        p.motor.torque_constant_nm_per_a(),
        total_inertia_kg_m2(&p.motor, &p.ballscrew),
    );
    for _ in 0..(duration / ts) as u64 {
        let s = twin.step();
        fx.push(s.t_s, s.speed_ref_rad_s, s.speed_meas_rad_s, s.i_dq_meas.y);
    }
    fx.finish()
}

#[test]
fn standstill_stalled_and_seized_runs_are_not_identified() {
    // Standstill: no demand at all.
    let still = measured_run(0.0, |_| {});
    assert!(
        matches!(still.friction, Err(NotIdentified::TooFewSamples { blocks: 0 })),
        "{:?}",
        still.friction
    );
    // A Faulty actuator (20 %) under the 28.7 A limit cannot break away: it stalls at start.
    let stalled = measured_run(1500.0, |c| c.params.ballscrew.efficiency = 0.2);
    assert!(matches!(stalled.friction, Err(NotIdentified::TooFewSamples { .. })), "{:?}", stalled.friction);
    // Both contacts held at breakaway (a full jam) from the start: at 40 % that is 31 A of
    // friction, above the limit, so the screw never turns.
    let full_jam = |c: &mut ema_twin::twin::TwinConfig| {
        c.faults.push(Fault {
            kind: FaultKind::Jam { contact: Contact::Both, severity: 1.0 },
            at_s: 0.0,
            ramp_s: 0.0,
            until_s: None,
        })
    };
    let seized = measured_run(1500.0, |c| {
        c.params.ballscrew.efficiency = 0.4;
        full_jam(c);
    });
    assert!(matches!(seized.friction, Err(NotIdentified::TooFewSamples { .. })), "{:?}", seized.friction);
    // At 80 % the same jam is 16 A: the motor drags the screw round, the friction identified
    // is flat (all Coulomb), and no efficiency follows from a viscous part that is not there.
    let dragged = measured_run(1500.0, full_jam).friction.unwrap();
    assert!(dragged.coulomb_fraction() > 0.95, "{dragged:?}");
    assert!(
        dragged.efficiency(ema_twin::health::features::identify::reference_viscous_nm_s_per_rad()).is_err()
    );
    // And the healthy actuator is identified, with a valid efficiency.
    let healthy = measured_run(1500.0, |_| {});
    let f = healthy.friction.unwrap();
    let eta = f.efficiency(ema_twin::health::features::identify::reference_viscous_nm_s_per_rad()).unwrap();
    assert!((eta.efficiency - 0.8).abs() < 0.03, "{eta:?}");
}

#[test]
fn friction_identification_recovers_the_true_law_from_measured_signals() {
    let p = Params::default();
    let conds = shipped_conditions();
    let healthy: Vec<&RunCondition> =
        conds.iter().filter(|c| c.class == HealthClass::Healthy && c.rpm >= 1500.0).take(6).collect();
    for c in healthy {
        let r = simulate(&RunCondition { unit: UnitFriction::NOMINAL, ..*c });
        let truth = Ballscrew::new(
            &p.ballscrew,
            &p.friction,
            &ScrewCondition {
                contact_angle_nut_rad: c.bn_deg.to_radians(),
                contact_angle_screw_rad: c.bs_deg.to_radians(),
                efficiency: c.efficiency_pct / 100.0,
                load_factor: c.load_factor,
                ..ScrewCondition::from_params(&p.ballscrew)
            },
        )
        .motor_friction_law();
        let rel = |a: f64, b: f64| (a - b).abs() / b;
        let viscous = r.viscous_nm_s_per_rad.unwrap();
        assert!(rel(viscous, truth.viscous_nm_s_per_rad) < 0.02, "run {}: viscous {viscous}", c.run);
        // eta / load factor within 2 points.
        let eta = r.efficiency_est_pct.unwrap();
        assert!((eta - c.efficiency_pct / c.load_factor).abs() < 2.0, "run {}: efficiency {eta}", c.run);
        // A free screw's friction is viscous: its Coulomb share is small.
        assert!(r.coulomb_fraction.unwrap() < 0.05, "run {}", c.run);
    }
}

#[test]
fn a_jam_onset_shows_in_the_coulomb_fraction_whatever_the_efficiency() {
    // The same Faulty actuator (30 %, 1500 rpm) with its contacts sliding and with the nut
    // contact at severity 0.3: the jam adds friction that barely grows with speed.
    let conds = shipped_conditions();
    let base = *conds.iter().find(|c| c.subtype == Subtype::EfficiencyLoss && c.rpm == 1500.0).unwrap();
    let free = RunCondition { efficiency_pct: 30.0, load_factor: 1.0, ..base };
    let jam = RunCondition { subtype: Subtype::JamOnset, jam: JamSite::Nut, jam_severity: 0.3, ..free };
    let (a, b) = (simulate(&free), simulate(&jam));
    let (fa, fb) = (a.coulomb_fraction.unwrap(), b.coulomb_fraction.unwrap());
    assert!(fa < 0.05 && fb > 0.3, "{fa} {fb}");
}

#[test]
fn envelope_set_covers_the_operating_range() {
    let rows = dataset::envelope_dataset();
    assert_eq!(rows.len(), dataset::ENVELOPE_RUNS);
    let (lo, hi) = dataset::ENVELOPE_RPM;
    assert!(rows.iter().all(|r| r.demand_rpm >= lo && r.demand_rpm <= hi));
    // Every 250 rpm band holds training points of all three classes.
    for band in 0..11 {
        let (a, b) = (lo + 250.0 * band as f64, lo + 250.0 * (band + 1) as f64);
        for c in HealthClass::ALL {
            assert!(
                rows.iter().any(|r| r.class == c && r.demand_rpm >= a && r.demand_rpm < b),
                "{c} in {a}-{b} rpm"
            );
        }
    }
    let conds =
        conditions(&Design { runs: dataset::ENVELOPE_RUNS, speeds: Speeds::Envelope, ..Design::SHIPPED });
    assert_eq!(simulate(&conds[17]), rows[17]);
}

#[test]
fn live_classifier_turns_faulty_when_jam_onset_is_injected() {
    use ema_twin::health::classify::stream::LiveClassifier;
    let (mut cfg, _, _) = paper_cycle(1500.0);
    cfg.sensors = SensorConfig::realistic(cfg.params.drive.sample_time_s());
    let mut twin = Twin::new(cfg);
    let mut live =
        LiveClassifier::for_drive(&dataset::envelope_dataset(), twin.params(), twin.sample_time_s());
    let mut before = None;
    for k in 0..180_000u32 {
        if k == 80_000 {
            before = live.state().class();
            // The healthy 80 % actuator's efficiency is identified within 3 points.
            let eta = live.state().identification.efficiency_est_pct.unwrap();
            assert!((eta - 80.0).abs() < 3.0, "{eta}");
            assert!(live.state().steady && !live.state().outside_training, "{:?}", live.state());
            // Table 3's Faulty state: efficiency down to 30 % and a contact near seizure.
            let now = twin.time_s();
            for kind in [
                FaultKind::EfficiencyDrop { drop: 0.5 },
                FaultKind::Jam { contact: Contact::Both, severity: 0.9 },
            ] {
                twin.inject(Fault { kind, at_s: now, ramp_s: 0.0, until_s: None });
            }
        }
        let s = twin.step();
        live.push(s.speed_ref_rad_s, s.speed_meas_rad_s, s.i_dq_meas.y);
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
    use ema_twin::health::classify::stream::LiveClassifier;
    let ts = 1e-4;
    let mut live = LiveClassifier::new(&dataset::envelope_dataset(), 3, TieRule::Smallest, ts, 1.6, 0.0138);
    let feed = |live: &mut LiveClassifier, rpm: f64, iq: f64, secs: f64| {
        let w = ema_twin::units::rpm_to_rad_s(rpm);
        for _ in 0..(secs / ts) as usize {
            live.push(w, w, iq);
        }
    };
    feed(&mut live, 1500.0, 4.8, 0.5);
    assert!(!live.state().steady && live.state().class().is_none(), "not settled yet");
    feed(&mut live, 1500.0, 4.8, 1.5);
    assert!(live.state().steady && !live.state().outside_training);
    // A constant speed alone does not determine the friction law: not identified, with why.
    assert!(live.state().identification.friction.is_none());
    assert!(matches!(
        live.state().identification.friction_reason,
        Some(NotIdentified::NarrowSpeedRange { .. })
    ));
    feed(&mut live, 6000.0, 5.0, 2.0);
    assert!(live.state().outside_training, "{:?}", live.state());
}

/// `c` measured ideally, so that two conditions can be compared to rounding.
fn ideal(c: RunCondition) -> Row {
    simulate(&RunCondition { measurement: Measurement::Ideal, ..c })
}

#[test]
fn a_gust_on_a_healthy_actuator_is_indistinguishable_from_lower_efficiency() {
    // Healthy at 70 % under the x1.2 load against Degrading at 70 / 1.2 = 58.3 % without it:
    // every torque the motor sees is divided by eta and multiplied by the load factor, so the
    // two draw the same current in every phase of the cycle and no current feature separates them.
    let base =
        *shipped_conditions().iter().find(|c| c.class == HealthClass::Healthy && c.rpm == 1500.0).unwrap();
    let gust = RunCondition { efficiency_pct: 70.0, load_factor: 1.2, ..base };
    let worn = RunCondition {
        efficiency_pct: 70.0 / 1.2,
        load_factor: 1.0,
        class: HealthClass::Degrading,
        subtype: Subtype::LowEfficiency,
        ..base
    };
    let (a, b) = (ideal(gust), ideal(worn));
    let rel = |x: Option<f64>, y: Option<f64>| (x.unwrap() - y.unwrap()).abs() / y.unwrap().abs();
    assert!(rel(a.peak_iq_steady_a, b.peak_iq_steady_a) < 1e-3);
    assert!(rel(a.peak_iq_start_a, b.peak_iq_start_a) < 1e-3);
    assert!(rel(a.efficiency_est_pct, b.efficiency_est_pct) < 1e-3);
    assert!((a.coulomb_fraction.unwrap() - b.coulomb_fraction.unwrap()).abs() < 1e-3);
}

#[test]
fn an_angle_offset_hides_inside_the_unit_to_unit_spread() {
    // A healthy unit (39/39 deg) against an angle-offset Degrading one at the contacts' least
    // friction (36/38.75 deg), both 80 %: the offset changes the friction by a few percent,
    // and a healthy unit whose friction coefficients lie that much below nominal (well inside
    // the +-15 % spread) draws the same steady and start-up currents at every speed.
    let base = *shipped_conditions().iter().find(|c| c.class == HealthClass::Healthy).unwrap();
    let healthy = RunCondition {
        rpm: 1500.0,
        bn_deg: 39.0,
        bs_deg: 39.0,
        efficiency_pct: 80.0,
        load_factor: 1.0,
        unit: UnitFriction::NOMINAL,
        ..base
    };
    let offset = RunCondition {
        bn_deg: 36.0,
        bs_deg: 38.75,
        class: HealthClass::Degrading,
        subtype: Subtype::AngleOffset,
        ..healthy
    };
    let ratio = |f: fn(&Row) -> Option<f64>| f(&ideal(offset)).unwrap() / f(&ideal(healthy)).unwrap();
    let (steady, start) = (ratio(|r| r.peak_iq_steady_a), ratio(|r| r.peak_iq_start_a));
    assert!(steady < 0.99 && steady > 1.0 - UNIT_SPREAD, "{steady}");
    let low = UnitFriction {
        viscous_nut: steady,
        viscous_screw: steady,
        breakaway_nut: start,
        breakaway_screw: start,
        ..UnitFriction::NOMINAL
    };
    for rpm in [500.0, 1500.0, 3000.0] {
        let (a, b) =
            (ideal(RunCondition { rpm, unit: low, ..healthy }), ideal(RunCondition { rpm, ..offset }));
        let close = |x: Option<f64>, y: Option<f64>| ((x.unwrap() - y.unwrap()) / y.unwrap()).abs() < 0.01;
        assert!(close(a.peak_iq_steady_a, b.peak_iq_steady_a), "{rpm} rpm: {a:?} vs {b:?}");
        assert!(close(a.peak_iq_start_a, b.peak_iq_start_a), "{rpm} rpm start");
    }
}
