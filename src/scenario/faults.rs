//! The `[[faults]]` and `[[actions]]` tables: faults scheduled at their times, and operator
//! actions scripted as the dashboard's keys would apply them, both checked in one place.

use super::error::FieldError;
use super::validate;
use crate::twin::actions::{Action, FaultFamily, TimedAction};
use crate::twin::faults::{Contact, Fault, FaultKind};
use serde::Deserialize;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
enum ActionName {
    ContactAngle,
    EfficiencyDrop,
    Jam,
    Gust,
    AxialForce,
    Stribeck,
    Coulomb,
    Seizure,
    Clear,
    ClearAll,
}

/// A timed operator action: the dashboard's keys, scripted. Its fault values repeat
/// [`FaultFile`]'s because serde cannot `flatten` a shared struct under `deny_unknown_fields`;
/// [`build_action`] hands them to [`build_fault`] so that both are checked in one place.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ActionFile {
    #[serde(alias = "at")]
    at_s: f64,
    action: ActionName,
    #[serde(default)]
    ramp_s: Option<f64>,
    #[serde(default)]
    duration_s: Option<f64>,
    #[serde(default)]
    contact: Option<ContactName>,
    #[serde(default)]
    shift_deg: Option<f64>,
    #[serde(default)]
    drop_pct: Option<f64>,
    #[serde(default)]
    severity: Option<f64>,
    #[serde(default)]
    factor: Option<f64>,
    #[serde(default)]
    force_n: Option<f64>,
    /// For `clear`: which family.
    #[serde(default)]
    fault: Option<FaultName>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
enum FaultName {
    ContactAngle,
    EfficiencyDrop,
    Jam,
    Gust,
    AxialForce,
    Stribeck,
    Coulomb,
    Seizure,
}

impl FaultName {
    /// Its name in files.
    fn file_name(self) -> &'static str {
        match self {
            FaultName::ContactAngle => "contact_angle",
            FaultName::EfficiencyDrop => "efficiency_drop",
            FaultName::Jam => "jam",
            FaultName::Gust => "gust",
            FaultName::AxialForce => "axial_force",
            FaultName::Stribeck => "stribeck",
            FaultName::Coulomb => "coulomb",
            FaultName::Seizure => "seizure",
        }
    }

    /// The value fields this kind takes.
    fn fields(self) -> &'static [&'static str] {
        match self {
            FaultName::ContactAngle => &["contact", "shift_deg"],
            FaultName::EfficiencyDrop => &["drop_pct"],
            FaultName::Jam => &["contact", "severity"],
            FaultName::Gust | FaultName::Stribeck | FaultName::Coulomb => &["factor"],
            FaultName::AxialForce => &["force_n"],
            FaultName::Seizure => &[],
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
enum ContactName {
    Nut,
    Screw,
    Both,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FaultFile {
    kind: FaultName,
    at_s: f64,
    #[serde(default)]
    ramp_s: f64,
    #[serde(default)]
    until_s: Option<f64>,
    #[serde(default)]
    contact: Option<ContactName>,
    #[serde(default)]
    shift_deg: Option<f64>,
    #[serde(default)]
    drop_pct: Option<f64>,
    #[serde(default)]
    severity: Option<f64>,
    #[serde(default)]
    factor: Option<f64>,
    #[serde(default)]
    force_n: Option<f64>,
}

pub(super) fn build_fault(f: &FaultFile, duration_s: f64) -> Result<Fault, FieldError> {
    use validate::range;
    range("at_s", f.at_s, 0.0, duration_s, "s (within the run)")?;
    range("ramp_s", f.ramp_s, 0.0, duration_s, "s")?;
    if let Some(u) = f.until_s {
        range("until_s", u, f.at_s, duration_s, "s (after at_s, within the run)")?;
    }
    // A value the kind does not take is a mistake (a contact on an efficiency drop), not noise.
    let given = [
        ("contact", f.contact.is_some()),
        ("shift_deg", f.shift_deg.is_some()),
        ("drop_pct", f.drop_pct.is_some()),
        ("severity", f.severity.is_some()),
        ("factor", f.factor.is_some()),
        ("force_n", f.force_n.is_some()),
    ];
    let takes = f.kind.fields();
    if let Some((name, _)) = given.iter().find(|(n, set)| *set && !takes.contains(n)) {
        let what = if takes.is_empty() { "no value".to_string() } else { takes.join(", ") };
        return Err((
            name.to_string(),
            format!("does not apply to kind = \"{}\" (it takes {what})", f.kind.file_name()),
        ));
    }
    let need = |name: &str, v: Option<f64>| {
        v.ok_or_else(|| (name.to_string(), format!("missing; a {} fault needs it", f.kind.file_name())))
    };
    let contact = |default: Option<Contact>| match (f.contact, default) {
        (Some(ContactName::Nut), _) => Ok(Contact::Nut),
        (Some(ContactName::Screw), _) => Ok(Contact::Screw),
        (Some(ContactName::Both), _) => Ok(Contact::Both),
        (None, Some(c)) => Ok(c),
        (None, None) => {
            Err(("contact".to_string(), "missing; one of \"nut\", \"screw\", \"both\"".to_string()))
        }
    };
    let kind = match f.kind {
        FaultName::ContactAngle => {
            let shift = need("shift_deg", f.shift_deg)?;
            range("shift_deg", shift, -20.0, 20.0, "deg")?;
            FaultKind::ContactAngle { contact: contact(None)?, shift_rad: shift.to_radians() }
        }
        FaultName::EfficiencyDrop => {
            let d = need("drop_pct", f.drop_pct)?;
            range("drop_pct", d, 0.0, 99.0, "percentage points")?;
            FaultKind::EfficiencyDrop { drop: crate::units::pct_to_fraction(d) }
        }
        FaultName::Jam => {
            let s = need("severity", f.severity)?;
            range("severity", s, 0.0, 1.0, "(0 onset, 1 full jam)")?;
            FaultKind::Jam { contact: contact(Some(Contact::Both))?, severity: s }
        }
        FaultName::Gust => {
            let k = f.factor.unwrap_or(1.2);
            range("factor", k, 0.0, 10.0, "(load factor)")?;
            FaultKind::LoadFactor { factor: k }
        }
        FaultName::AxialForce => {
            let n = need("force_n", f.force_n)?;
            range("force_n", n, -1e6, 1e6, "N")?;
            FaultKind::AxialForce { force_n: n }
        }
        FaultName::Stribeck => {
            let k = need("factor", f.factor)?;
            range("factor", k, 0.0, 100.0, "(multiplier on Fs)")?;
            FaultKind::Stribeck { factor: k }
        }
        FaultName::Coulomb => {
            let k = need("factor", f.factor)?;
            // A rise: below 1 the Coulomb level Fc - Fs of the calibration (0) would go negative.
            range("factor", k, 1.0, 100.0, "(multiplier on Fc, the friction at zero speed)")?;
            FaultKind::Coulomb { factor: k }
        }
        FaultName::Seizure => FaultKind::Seizure,
    };
    Ok(Fault { kind, at_s: f.at_s, ramp_s: f.ramp_s, until_s: f.until_s })
}

impl ActionName {
    /// Its name in files.
    fn file_name(self) -> &'static str {
        match self {
            ActionName::Clear => "clear",
            ActionName::ClearAll => "clear_all",
            ActionName::ContactAngle => "contact_angle",
            ActionName::EfficiencyDrop => "efficiency_drop",
            ActionName::Jam => "jam",
            ActionName::Gust => "gust",
            ActionName::AxialForce => "axial_force",
            ActionName::Stribeck => "stribeck",
            ActionName::Coulomb => "coulomb",
            ActionName::Seizure => "seizure",
        }
    }
}

impl ActionFile {
    /// The optional fields and whether each is given.
    fn given(&self) -> [(&'static str, bool); 9] {
        [
            ("ramp_s", self.ramp_s.is_some()),
            ("duration_s", self.duration_s.is_some()),
            ("contact", self.contact.is_some()),
            ("shift_deg", self.shift_deg.is_some()),
            ("drop_pct", self.drop_pct.is_some()),
            ("severity", self.severity.is_some()),
            ("factor", self.factor.is_some()),
            ("force_n", self.force_n.is_some()),
            ("fault", self.fault.is_some()),
        ]
    }
}

pub(super) fn build_action(a: &ActionFile, duration_s: f64) -> Result<TimedAction, FieldError> {
    use validate::range;
    range("at_s", a.at_s, 0.0, duration_s, "s (within the run)")?;
    // A clearing takes no fault values, and only `clear` names a family: a value given where it
    // is never used is a mistake, not noise.
    let takes: &[&str] = match a.action {
        ActionName::Clear => &["fault"],
        ActionName::ClearAll => &[],
        _ => &["ramp_s", "duration_s", "contact", "shift_deg", "drop_pct", "severity", "factor", "force_n"],
    };
    if let Some((name, _)) = a.given().iter().find(|(n, set)| *set && !takes.contains(n)) {
        let why = match a.action {
            ActionName::Clear => "it takes only fault, the family to clear".to_string(),
            ActionName::ClearAll => "it takes no value".to_string(),
            _ => "fault names the family of a clear action only".to_string(),
        };
        return Err((
            name.to_string(),
            format!("does not apply to action = \"{}\" ({why})", a.action.file_name()),
        ));
    }
    let kind = match a.action {
        ActionName::Clear => {
            let f = a
                .fault
                .ok_or_else(|| ("fault".to_string(), "missing; the fault family to clear".to_string()))?;
            let class = match f {
                FaultName::ContactAngle => FaultFamily::ContactAngle,
                FaultName::EfficiencyDrop => FaultFamily::EfficiencyDrop,
                FaultName::Jam | FaultName::Seizure => FaultFamily::Jam,
                FaultName::Gust => FaultFamily::LoadFactor,
                FaultName::AxialForce => FaultFamily::AxialForce,
                FaultName::Stribeck => FaultFamily::Stribeck,
                FaultName::Coulomb => FaultFamily::Coulomb,
            };
            return Ok(TimedAction { at_s: a.at_s, action: Action::Clear(Some(class)) });
        }
        ActionName::ClearAll => return Ok(TimedAction { at_s: a.at_s, action: Action::Clear(None) }),
        ActionName::ContactAngle => FaultName::ContactAngle,
        ActionName::EfficiencyDrop => FaultName::EfficiencyDrop,
        ActionName::Jam => FaultName::Jam,
        ActionName::Gust => FaultName::Gust,
        ActionName::AxialForce => FaultName::AxialForce,
        ActionName::Stribeck => FaultName::Stribeck,
        ActionName::Coulomb => FaultName::Coulomb,
        ActionName::Seizure => FaultName::Seizure,
    };
    if let Some(d) = a.duration_s {
        range("duration_s", d, 0.0, duration_s, "s")?;
    }
    // The same checks as a scheduled fault's.
    let as_fault = FaultFile {
        kind,
        at_s: a.at_s,
        ramp_s: a.ramp_s.unwrap_or(0.0),
        until_s: None,
        contact: a.contact,
        shift_deg: a.shift_deg,
        drop_pct: a.drop_pct,
        severity: a.severity,
        factor: a.factor,
        force_n: a.force_n,
    };
    let f = build_fault(&as_fault, duration_s)?;
    Ok(TimedAction {
        at_s: a.at_s,
        action: Action::Inject { kind: f.kind, ramp_s: f.ramp_s, duration_s: a.duration_s },
    })
}
