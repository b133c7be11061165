//! Faults: changes to the screw's operating condition, each switched in at a time as a step or
//! a ramp and optionally removed again.

use crate::model::ballscrew::Condition;
use crate::units::fraction_to_pct;

/// Which contact a fault acts on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Contact {
    /// Ball-nut contact.
    Nut,
    /// Ball-screw contact.
    Screw,
    /// Both contacts.
    Both,
}

impl Contact {
    /// Its name in words ("ball-nut").
    pub fn label(self) -> &'static str {
        match self {
            Contact::Nut => "ball-nut",
            Contact::Screw => "ball-screw",
            Contact::Both => "both contacts",
        }
    }
}

/// What a fault does, at full strength.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FaultKind {
    /// Contact angle shifted by `shift_rad` (rad).
    ContactAngle {
        /// Contact(s) affected.
        contact: Contact,
        /// Shift, rad.
        shift_rad: f64,
    },
    /// Efficiency lowered by `drop` (fraction, e.g. 0.1 for 10 points).
    EfficiencyDrop {
        /// Drop, fraction.
        drop: f64,
    },
    /// Relative velocity at the contact(s) driven towards zero, so friction rises towards its
    /// breakaway value: `severity` 0 (onset) to 1 (full jam).
    Jam {
        /// Contact(s) affected.
        contact: Contact,
        /// Severity, 0-1.
        severity: f64,
    },
    /// Load factor multiplied onto the reflected load (the paper's gust, x1.2).
    LoadFactor {
        /// Factor, dimensionless.
        factor: f64,
    },
    /// External axial force added on the nut, N.
    AxialForce {
        /// Force, N (positive opposes positive speed).
        force_n: f64,
    },
    /// Stribeck fall Fs of both contacts multiplied by `factor`.
    Stribeck {
        /// Factor, dimensionless.
        factor: f64,
    },
    /// The Coulomb coefficient Fc of equation (1), the friction at zero sliding speed, of both
    /// contacts multiplied by `factor` with the Stribeck fall Fs kept: the friction rises by
    /// (factor - 1) Fc at every sliding speed.
    Coulomb {
        /// Factor, dimensionless.
        factor: f64,
    },
    /// The screw locked mechanically (balls wedged, a broken return): it holds far more torque
    /// than the motor makes, beyond the paper's onset of jamming.
    Seizure,
}

impl FaultKind {
    /// In a few words with its size, for displays and logs ("jam ball-nut 0.33").
    pub fn describe(&self) -> String {
        match self {
            FaultKind::ContactAngle { contact, shift_rad } => {
                format!("contact angle {} {:+.1} deg", contact.label(), shift_rad.to_degrees())
            }
            FaultKind::EfficiencyDrop { drop } => format!("efficiency -{:.0} points", fraction_to_pct(*drop)),
            FaultKind::Jam { contact, severity } => {
                format!("jam onset {} severity {severity:.2}", contact.label())
            }
            FaultKind::LoadFactor { factor } => format!("gust: load factor x{factor}"),
            FaultKind::AxialForce { force_n } => format!("axial-force gust {force_n:.0} N"),
            FaultKind::Stribeck { factor } => format!("Stribeck friction x{factor}"),
            FaultKind::Coulomb { factor } => format!("Coulomb friction x{factor}"),
            FaultKind::Seizure => "seizure: screw locked".to_string(),
        }
    }

    /// At most about 20 characters, for narrow panels ("jam nut 0.33").
    pub fn short(&self) -> String {
        let c = |c: &Contact| match c {
            Contact::Nut => "nut",
            Contact::Screw => "screw",
            Contact::Both => "both",
        };
        match self {
            FaultKind::ContactAngle { contact, shift_rad } => {
                format!("angle {} {:+.1} deg", c(contact), shift_rad.to_degrees())
            }
            FaultKind::EfficiencyDrop { drop } => format!("eff. -{:.0} pts", fraction_to_pct(*drop)),
            FaultKind::Jam { contact, severity } => format!("jam {} {severity:.2}", c(contact)),
            FaultKind::LoadFactor { factor } => format!("gust x{factor}"),
            FaultKind::AxialForce { force_n } => format!("axial {force_n:.0} N"),
            FaultKind::Stribeck { factor } => format!("Stribeck x{factor}"),
            FaultKind::Coulomb { factor } => format!("Coulomb x{factor}"),
            FaultKind::Seizure => "seizure".to_string(),
        }
    }
}

/// One scheduled fault.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fault {
    /// What it does.
    pub kind: FaultKind,
    /// When it starts, s.
    pub at_s: f64,
    /// Ramp time to full strength (and back on removal), s; 0 for a step.
    pub ramp_s: f64,
    /// When it is removed, s (never if `None`).
    pub until_s: Option<f64>,
}

impl Fault {
    /// Strength at time `t_s`, 0-1.
    pub fn weight(&self, t_s: f64) -> f64 {
        let ramp = |t0: f64| {
            if self.ramp_s > 0.0 {
                ((t_s - t0) / self.ramp_s).clamp(0.0, 1.0)
            } else if t_s >= t0 {
                1.0
            } else {
                0.0
            }
        };
        let on = ramp(self.at_s);
        match self.until_s {
            Some(u) => on * (1.0 - ramp(u)),
            None => on,
        }
    }

    /// Whether `t_s` falls inside its ramp in or its ramp out.
    fn in_ramp(&self, t_s: f64) -> bool {
        let inside = |t0: f64| t_s >= t0 && t_s < t0 + self.ramp_s;
        self.ramp_s > 0.0 && (inside(self.at_s) || self.until_s.is_some_and(inside))
    }

    /// Adds this fault at strength `w` onto condition `c`.
    fn apply(&self, c: &mut Condition, w: f64) {
        let hits = |contact: Contact| (contact != Contact::Screw, contact != Contact::Nut);
        match self.kind {
            FaultKind::ContactAngle { contact, shift_rad } => {
                let (n, s) = hits(contact);
                if n {
                    c.contact_angle_nut_rad += w * shift_rad;
                }
                if s {
                    c.contact_angle_screw_rad += w * shift_rad;
                }
            }
            FaultKind::EfficiencyDrop { drop } => c.efficiency -= w * drop,
            FaultKind::Jam { contact, severity } => {
                let (n, s) = hits(contact);
                if n {
                    c.jam_nut += w * severity;
                }
                if s {
                    c.jam_screw += w * severity;
                }
            }
            FaultKind::LoadFactor { factor } => c.load_factor *= 1.0 + w * (factor - 1.0),
            FaultKind::AxialForce { force_n } => c.external_force_n += w * force_n,
            FaultKind::Stribeck { factor } => c.stribeck_factor *= 1.0 + w * (factor - 1.0),
            FaultKind::Coulomb { factor } => c.coulomb_factor *= 1.0 + w * (factor - 1.0),
            FaultKind::Seizure => c.seized += w,
        }
    }

    /// Times at which the weight starts or stops changing, s.
    fn breakpoints(&self) -> impl Iterator<Item = f64> {
        let on = [self.at_s, self.at_s + self.ramp_s];
        let off = self.until_s.map(|u| [u, u + self.ramp_s]);
        on.into_iter().chain(off.into_iter().flatten())
    }
}

/// Sets the removal time of every fault in `faults` that `which` selects and that has not been
/// removed by `now_s` to `now_s`; returns how many. Shared by live clearing and by scenario
/// actions, which are resolved the same way ahead of the run.
pub fn clear_from(faults: &mut [Fault], now_s: f64, which: impl Fn(&FaultKind) -> bool) -> usize {
    let mut n = 0;
    for f in faults.iter_mut().filter(|f| which(&f.kind)) {
        if f.until_s.is_none_or(|u| u > now_s) {
            f.until_s = Some(now_s.max(f.at_s));
            n += 1;
        }
    }
    n
}

/// The faults of a run, evaluated lazily: the condition is recomputed only at a breakpoint or
/// during a ramp, so a fault-free step costs one comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultSchedule {
    faults: Vec<Fault>,
    breakpoints: Vec<f64>,
    next: usize,
    ramping: bool,
}

impl FaultSchedule {
    /// A schedule of `faults`.
    pub fn new(faults: Vec<Fault>) -> Self {
        let mut s = Self { faults, breakpoints: Vec::new(), next: 0, ramping: false };
        s.rebuild(f64::NEG_INFINITY);
        s
    }

    /// Recomputes the breakpoints after the faults changed at `now_s`, and forces a
    /// re-evaluation at the next step.
    fn rebuild(&mut self, now_s: f64) {
        self.breakpoints = self.faults.iter().flat_map(Fault::breakpoints).collect();
        self.breakpoints.sort_by(f64::total_cmp);
        self.breakpoints.dedup();
        self.next = self.breakpoints.partition_point(|&b| b < now_s);
        self.ramping = now_s.is_finite();
    }

    /// The faults, in the order given.
    pub fn faults(&self) -> &[Fault] {
        &self.faults
    }

    /// Adds a fault during a run (the dashboard's injections).
    pub fn push(&mut self, fault: Fault, now_s: f64) {
        self.faults.push(fault);
        self.rebuild(now_s);
    }

    /// Removes, from `now_s` on (ramping out with their own ramps), every fault that `which`
    /// selects and that is active or still to come; returns how many.
    pub fn clear(&mut self, now_s: f64, which: impl Fn(&FaultKind) -> bool) -> usize {
        let n = clear_from(&mut self.faults, now_s, which);
        self.rebuild(now_s);
        n
    }
    /// The jam severities scheduled at `t_s` (s), (ball-nut, ball-screw): every jam fault at
    /// its strength then, summed per contact before the condition's clamp to 1.
    pub fn jam_severity(&self, t_s: f64) -> (f64, f64) {
        let (mut nut, mut screw) = (0.0, 0.0);
        for f in &self.faults {
            if let FaultKind::Jam { contact, severity } = f.kind {
                let w = f.weight(t_s) * severity;
                nut += if contact != Contact::Screw { w } else { 0.0 };
                screw += if contact != Contact::Nut { w } else { 0.0 };
            }
        }
        (nut, screw)
    }

    /// The condition at `t_s` if it may have changed since the last call, else `None`.
    #[inline]
    pub fn update(&mut self, t_s: f64, base: &Condition) -> Option<Condition> {
        let crossed = self.next < self.breakpoints.len() && t_s >= self.breakpoints[self.next];
        if !crossed && !self.ramping {
            return None;
        }
        while self.next < self.breakpoints.len() && t_s >= self.breakpoints[self.next] {
            self.next += 1;
        }
        Some(self.condition_at(t_s, base))
    }

    /// The condition at `t_s`: `base` with every fault added at its strength.
    pub fn condition_at(&mut self, t_s: f64, base: &Condition) -> Condition {
        // Inside a ramp, endpoints included: at a ramp's first instant the weight is still 0
        // (or 1 when ramping out), but it changes at the next step.
        self.ramping = self.faults.iter().any(|f| f.in_ramp(t_s));
        self.condition_of(t_s, base)
    }

    /// The condition at `t_s`, the schedule left as it is (for displays between steps).
    pub fn condition_of(&self, t_s: f64, base: &Condition) -> Condition {
        let mut c = *base;
        for f in &self.faults {
            let w = f.weight(t_s);
            if w > 0.0 {
                f.apply(&mut c, w);
            }
        }
        c.clamped()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::Params;

    fn base() -> Condition {
        Condition::from_params(&Params::default().ballscrew)
    }

    #[test]
    fn step_ramp_and_removal_weights() {
        let f = Fault {
            kind: FaultKind::EfficiencyDrop { drop: 0.1 },
            at_s: 2.0,
            ramp_s: 1.0,
            until_s: Some(5.0),
        };
        assert_eq!(f.weight(1.9), 0.0);
        assert!((f.weight(2.5) - 0.5).abs() < 1e-12);
        assert_eq!(f.weight(4.0), 1.0);
        assert!((f.weight(5.25) - 0.75).abs() < 1e-12);
        assert_eq!(f.weight(7.0), 0.0);
        let step = Fault { ramp_s: 0.0, until_s: None, ..f };
        assert_eq!(step.weight(1.999), 0.0);
        assert_eq!(step.weight(2.0), 1.0);
    }

    #[test]
    fn schedule_updates_only_when_needed() {
        let b = base();
        let f = Fault {
            kind: FaultKind::Jam { contact: Contact::Both, severity: 0.8 },
            at_s: 1.0,
            ramp_s: 0.5,
            until_s: None,
        };
        let mut s = FaultSchedule::new(vec![f]);
        assert!(s.update(0.5, &b).is_none());
        let c = s.update(1.25, &b).unwrap();
        assert!((c.jam_nut - 0.4).abs() < 1e-12 && (c.jam_screw - 0.4).abs() < 1e-12);
        assert!(s.update(1.3, &b).is_some(), "ramping: re-evaluated every step");
        let c = s.update(1.6, &b).unwrap();
        assert!((c.jam_nut - 0.8).abs() < 1e-12);
        assert!(s.update(1.7, &b).is_none(), "ramp over: nothing to do");
    }

    #[test]
    fn each_kind_moves_its_field() {
        let b = base();
        let deg = 1f64.to_radians();
        let kinds = [
            FaultKind::ContactAngle { contact: Contact::Nut, shift_rad: -3.0 * deg },
            FaultKind::EfficiencyDrop { drop: 0.2 },
            FaultKind::LoadFactor { factor: 1.2 },
            FaultKind::AxialForce { force_n: 500.0 },
            FaultKind::Stribeck { factor: 3.0 },
        ];
        let faults =
            kinds.iter().map(|&kind| Fault { kind, at_s: 0.0, ramp_s: 0.0, until_s: None }).collect();
        let c = FaultSchedule::new(faults).condition_at(1.0, &b);
        assert!((c.contact_angle_nut_rad - 37.0 * deg).abs() < 1e-12);
        assert_eq!(c.contact_angle_screw_rad, b.contact_angle_screw_rad);
        assert!((c.efficiency - 0.6).abs() < 1e-12);
        assert!((c.load_factor - 1.2).abs() < 1e-12);
        assert_eq!(c.external_force_n, 500.0);
        assert_eq!(c.stribeck_factor, 3.0);
    }

    #[test]
    fn a_ramp_starting_exactly_on_a_step_is_followed_through() {
        // The step that lands exactly on a ramp's start sees weight 0; the ramp must still be
        // evaluated at the following steps, not only at its end.
        let b = base();
        let f = Fault {
            kind: FaultKind::AxialForce { force_n: 1000.0 },
            at_s: 1.0,
            ramp_s: 1.0,
            until_s: Some(3.0),
        };
        let mut s = FaultSchedule::new(vec![f]);
        assert_eq!(s.update(1.0, &b).unwrap().external_force_n, 0.0);
        assert!((s.update(1.5, &b).unwrap().external_force_n - 500.0).abs() < 1e-9);
        assert_eq!(s.update(2.5, &b).unwrap().external_force_n, 1000.0);
        assert!(s.update(2.6, &b).is_none(), "held: nothing to recompute");
        assert_eq!(s.update(3.0, &b).unwrap().external_force_n, 1000.0);
        assert!((s.update(3.25, &b).unwrap().external_force_n - 750.0).abs() < 1e-9);
        // Cleared mid-hold: it ramps out from the clearing time.
        let mut s = FaultSchedule::new(vec![Fault { until_s: None, ..f }]);
        s.update(2.5, &b);
        assert_eq!(s.clear(2.5, |_| true), 1);
        assert_eq!(s.update(2.5, &b).unwrap().external_force_n, 1000.0);
        assert!((s.update(3.0, &b).unwrap().external_force_n - 500.0).abs() < 1e-9);
        assert_eq!(s.update(3.5, &b).unwrap().external_force_n, 0.0);
    }
}
