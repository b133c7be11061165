//! Operator actions: what the dashboard's keys do and what a scenario's `[[actions]]` script,
//! applied through the same path at the current simulated time.

use super::faults::FaultKind;

/// A family of faults, for clearing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultFamily {
    /// Contact-angle shifts.
    ContactAngle,
    /// Efficiency drops.
    EfficiencyDrop,
    /// Jams.
    Jam,
    /// Load-factor gusts.
    LoadFactor,
    /// Axial-force gusts.
    AxialForce,
    /// Raised Stribeck friction.
    Stribeck,
    /// Raised Coulomb friction.
    Coulomb,
}

impl FaultFamily {
    /// The family of a fault.
    pub fn of(kind: &FaultKind) -> Self {
        match kind {
            FaultKind::ContactAngle { .. } => FaultFamily::ContactAngle,
            FaultKind::EfficiencyDrop { .. } => FaultFamily::EfficiencyDrop,
            FaultKind::Jam { .. } | FaultKind::Seizure => FaultFamily::Jam,
            FaultKind::LoadFactor { .. } => FaultFamily::LoadFactor,
            FaultKind::AxialForce { .. } => FaultFamily::AxialForce,
            FaultKind::Stribeck { .. } => FaultFamily::Stribeck,
            FaultKind::Coulomb { .. } => FaultFamily::Coulomb,
        }
    }
}

impl FaultFamily {
    /// The family in words, for logs.
    pub fn label(self) -> &'static str {
        match self {
            FaultFamily::ContactAngle => "contact-angle",
            FaultFamily::EfficiencyDrop => "efficiency",
            FaultFamily::Jam => "jam and seizure",
            FaultFamily::LoadFactor => "gust (load factor)",
            FaultFamily::AxialForce => "axial-force",
            FaultFamily::Stribeck => "Stribeck",
            FaultFamily::Coulomb => "Coulomb",
        }
    }
}

/// One operator action.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Action {
    /// Inject a fault now, ramping in over `ramp_s` (s), lasting `duration_s` (s) if given.
    Inject {
        /// The fault.
        kind: FaultKind,
        /// Ramp, s (0 = step).
        ramp_s: f64,
        /// How long it lasts, s (for good if `None`).
        duration_s: Option<f64>,
    },
    /// Remove every active fault of a family (all families if `None`).
    Clear(Option<FaultFamily>),
}

impl Action {
    /// A step fault injected for good.
    pub fn step(kind: FaultKind) -> Self {
        Action::Inject { kind, ramp_s: 0.0, duration_s: None }
    }

    /// One line for event logs, in display units (deg, %, N).
    pub fn describe(&self) -> String {
        match self {
            Action::Inject { kind, ramp_s, duration_s } => {
                let ramp = if *ramp_s > 0.0 { format!(", ramp {ramp_s} s") } else { String::new() };
                let dur = duration_s.map(|d| format!(", for {d} s")).unwrap_or_default();
                format!("inject {}{ramp}{dur}", kind.describe())
            }
            Action::Clear(None) => "clear all faults".to_string(),
            Action::Clear(Some(c)) => format!("clear {} faults", c.label()),
        }
    }
}

/// An action scheduled at a simulated time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimedAction {
    /// When, s.
    pub at_s: f64,
    /// What.
    pub action: Action,
}
