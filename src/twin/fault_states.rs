//! The faults in force as an operator reads them: which quantity of the screw's condition each
//! moves, to what, and since when. The dashboard's Faults panel shows these rows.

use super::Twin;
use super::faults::{Contact, FaultKind};
use crate::model::ballscrew::Condition;

/// The state one kind of fault leaves the screw in, not the presses that made it: a row of the
/// dashboard's Faults panel.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultState {
    /// What is changed and to what ("jam nut 1.00", "eta 70 % (-10 pts)").
    pub what: String,
    /// When it last changed, the twin's time, s (the latest fault of its kind to start or be
    /// scheduled).
    pub changed_s: f64,
    /// When its last timed fault ends, the twin's time, s.
    pub until_s: Option<f64>,
    /// Not in force yet: scheduled for `changed_s`.
    pub scheduled: bool,
}

/// The quantities faults move, each read from the screw's condition.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Quantity {
    AngleNut,
    AngleScrew,
    Efficiency,
    JamNut,
    JamScrew,
    LoadFactor,
    Axial,
    Stribeck,
    Coulomb,
    Seizure,
}

impl Quantity {
    const ALL: [Quantity; 10] = [
        Quantity::AngleNut,
        Quantity::AngleScrew,
        Quantity::Efficiency,
        Quantity::JamNut,
        Quantity::JamScrew,
        Quantity::LoadFactor,
        Quantity::Axial,
        Quantity::Stribeck,
        Quantity::Coulomb,
        Quantity::Seizure,
    ];

    /// Whether a fault of `kind` changes this quantity.
    fn moved_by(self, kind: &FaultKind) -> bool {
        use FaultKind as K;
        let at = |c: &Contact, nut: bool| matches!(c, Contact::Both) || matches!(c, Contact::Nut) == nut;
        match (self, kind) {
            (Quantity::AngleNut, K::ContactAngle { contact, .. }) => at(contact, true),
            (Quantity::AngleScrew, K::ContactAngle { contact, .. }) => at(contact, false),
            (Quantity::JamNut, K::Jam { contact, .. }) => at(contact, true),
            (Quantity::JamScrew, K::Jam { contact, .. }) => at(contact, false),
            (Quantity::Efficiency, K::EfficiencyDrop { .. })
            | (Quantity::LoadFactor, K::LoadFactor { .. })
            | (Quantity::Axial, K::AxialForce { .. })
            | (Quantity::Stribeck, K::Stribeck { .. })
            | (Quantity::Coulomb, K::Coulomb { .. })
            | (Quantity::Seizure, K::Seizure) => true,
            _ => false,
        }
    }

    /// Whether it is back at its nominal value in `c` (faults that cancel out: `n` then `N`).
    fn at_nominal(self, c: &Condition, base: &Condition) -> bool {
        let same = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1.0);
        match self {
            Quantity::AngleNut => same(c.contact_angle_nut_rad, base.contact_angle_nut_rad),
            Quantity::AngleScrew => same(c.contact_angle_screw_rad, base.contact_angle_screw_rad),
            Quantity::Efficiency => same(c.efficiency, base.efficiency),
            Quantity::JamNut => same(c.jam_nut, base.jam_nut),
            Quantity::JamScrew => same(c.jam_screw, base.jam_screw),
            Quantity::LoadFactor => same(c.load_factor, base.load_factor),
            Quantity::Axial => same(c.external_force_n, base.external_force_n),
            Quantity::Stribeck => same(c.stribeck_factor, base.stribeck_factor),
            Quantity::Coulomb => same(c.coulomb_factor, base.coulomb_factor),
            Quantity::Seizure => same(c.seized, base.seized),
        }
    }

    /// Its value now, against the nominal condition `base`.
    fn describe(self, c: &Condition, base: &Condition) -> String {
        let deg = |now: f64, nominal: f64| (now - nominal).to_degrees();
        match self {
            Quantity::AngleNut => {
                format!("nut angle {:+.1} deg", deg(c.contact_angle_nut_rad, base.contact_angle_nut_rad))
            }
            Quantity::AngleScrew => {
                format!(
                    "screw angle {:+.1} deg",
                    deg(c.contact_angle_screw_rad, base.contact_angle_screw_rad)
                )
            }
            Quantity::Efficiency => format!(
                "eta {:.0} % ({:+.0} pts)",
                100.0 * c.efficiency,
                100.0 * (c.efficiency - base.efficiency)
            ),
            Quantity::JamNut => format!("jam nut {:.2}", c.jam_nut),
            Quantity::JamScrew => format!("jam screw {:.2}", c.jam_screw),
            Quantity::LoadFactor => format!("load factor x{:.2}", c.load_factor),
            Quantity::Axial => format!("axial {:.0} N", c.external_force_n),
            Quantity::Stribeck => format!("Stribeck x{:.2}", c.stribeck_factor),
            Quantity::Coulomb => format!("Coulomb x{:.2}", c.coulomb_factor),
            Quantity::Seizure => format!("seized {:.0} %", 100.0 * c.seized),
        }
    }
}

impl Twin {
    /// The faults as an operator reads them: per quantity a fault in force moves, its
    /// resulting state and when it last changed; then faults scheduled for later.
    pub fn fault_states(&self) -> Vec<FaultState> {
        let t = self.time_s();
        // What the next step runs on, so that a press while paused shows at once.
        let c = &self.scheduled_condition();
        let base = Condition::from_params(&self.params().ballscrew);
        let live: Vec<_> =
            self.faults().iter().filter(|f| f.until_s.is_none_or(|u| u + f.ramp_s > t)).collect();
        let mut rows = Vec::new();
        for q in Quantity::ALL {
            let mine: Vec<_> = live.iter().filter(|f| f.at_s <= t && q.moved_by(&f.kind)).collect();
            let Some(changed_s) = mine.iter().map(|f| f.at_s).reduce(f64::max) else { continue };
            // Faults that cancel out leave nothing to show; a ramp still under way does.
            if q.at_nominal(c, &base) && mine.iter().all(|f| f.ramp_s == 0.0) {
                continue;
            }
            let until_s = mine.iter().filter_map(|f| f.until_s).reduce(f64::max);
            rows.push(FaultState { what: q.describe(c, &base), changed_s, until_s, scheduled: false });
        }
        for f in live.iter().filter(|f| f.at_s > t) {
            rows.push(FaultState {
                what: f.kind.short(),
                changed_s: f.at_s,
                until_s: f.until_s,
                scheduled: true,
            });
        }
        rows
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::twin::faults::Fault;
    use crate::twin::paper::paper_cycle;

    #[test]
    fn a_fault_in_force_shows_what_it_moved_and_one_scheduled_shows_as_such() {
        let (cfg, _, _) = paper_cycle(1500.0);
        let mut twin = Twin::new(cfg);
        assert!(twin.fault_states().is_empty());
        for _ in 0..100 {
            twin.step();
        }
        let now = twin.time_s();
        twin.inject(Fault {
            kind: FaultKind::Jam { contact: Contact::Nut, severity: 0.5 },
            at_s: now,
            ramp_s: 0.0,
            until_s: None,
        });
        twin.inject(Fault {
            kind: FaultKind::EfficiencyDrop { drop: 0.1 },
            at_s: 5.0,
            ramp_s: 0.0,
            until_s: Some(6.0),
        });
        // Read before the next step: the schedule, not the condition last stepped on.
        let rows = twin.fault_states();
        assert_eq!(rows.len(), 2, "{rows:?}");
        assert_eq!(
            rows[0],
            FaultState { what: "jam nut 0.50".into(), changed_s: now, until_s: None, scheduled: false }
        );
        assert!(rows[1].scheduled && rows[1].changed_s == 5.0 && rows[1].until_s == Some(6.0), "{rows:?}");
        // Cancelled by the opposite jam, the row goes; the scheduled one stays.
        twin.inject(Fault {
            kind: FaultKind::Jam { contact: Contact::Nut, severity: -0.5 },
            at_s: now,
            ramp_s: 0.0,
            until_s: None,
        });
        let rows = twin.fault_states();
        assert!(rows.iter().all(|r| r.scheduled), "{rows:?}");
    }
}
