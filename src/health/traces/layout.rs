//! The columns of a trace as test stands and drives log them (docs/traces.md): which current
//! and which motion a header gives, the bounds each value must keep, and the error that names
//! the line and column at fault.

use crate::twin::signals::{IQ, PHASES, POSITION, SPEED, SPEED_DEMAND, SPEED_MEAS, TIME};
use serde::{Deserialize, Serialize};

/// Electrical-angle columns a trace with phase currents may give, rad or deg.
pub const THETA_RAD: &str = "theta_e_rad";
/// See [`THETA_RAD`].
pub const THETA_DEG: &str = "theta_e_deg";
/// The optional current-limit flag column, 0 or 1.
pub const LIMITED: &str = "current_limited";
/// One drive current of a drive that gives no torque current, A.
pub const DRIVE_CURRENT: &str = "current_a";
/// The nut's position demand, m.
pub const POSITION_DEMAND: &str = "position_demand_m";
/// The axial load on the screw, N (positive pushes the nut back along retraction; sign as the
/// stand logs it: a fitted unit model only needs it consistent).
pub const AXIAL_LOAD: &str = "axial_load_n";
/// Largest current a row may carry, A (a kiloampere servo is far beyond any EMA).
pub(super) const MAX_A: f64 = 1e5;
/// Largest speed a row may carry, rpm.
pub(super) const MAX_RPM: f64 = 1e6;
/// Largest position a row may carry, m.
pub(super) const MAX_M: f64 = 1e3;
/// Largest axial load a row may carry, N.
pub(super) const MAX_N: f64 = 1e8;
/// Sample times may differ from the sample period by this fraction, or by what the time
/// column's printed decimals round away, whichever is larger.
pub(super) const STEP_TOLERANCE: f64 = 0.01;
/// The sample period is taken over as many first rows as make the time column's rounding at
/// most this fraction of it (one row when the times are printed finely enough)...
pub(super) const PERIOD_ROUNDING: f64 = 1e-4;
/// ... but over this many rows at most.
pub(super) const PERIOD_ROWS: usize = 4096;
/// Longest sample period a trace may have, s.
pub const MAX_STEP_S: f64 = 1.0;
/// Half-width of the slope fits that derive speed and acceleration, s.
pub const SLOPE_HALF_S: f64 = 0.02;

/// What kind of current a drive gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DriveKind {
    /// Field-oriented: the torque current Iq, so Kt Iq is the motor torque.
    Foc,
    /// One drive current with no known relation to torque (a stepper, a supply current).
    Current,
}

impl DriveKind {
    /// The name used in files.
    pub fn name(self) -> &'static str {
        match self {
            DriveKind::Foc => "foc",
            DriveKind::Current => "current",
        }
    }
}

/// Where a trace's speed comes from, and so its unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpeedFrom {
    /// The motor's speed column: rad/s.
    Motor,
    /// Derived from the nut's position: m/s.
    Position,
}

impl SpeedFrom {
    /// The SI unit of speeds of this kind.
    pub fn unit(self) -> &'static str {
        match self {
            SpeedFrom::Motor => "rad/s",
            SpeedFrom::Position => "m/s",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Current {
    Dq(usize),
    /// ia, ib, optional ic, angle column, angle in degrees.
    Phases(usize, usize, Option<usize>, usize, bool),
    Drive(usize),
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Motion {
    Speed(usize),
    Position(usize),
}

/// Which columns a trace has, read from its header.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layout {
    pub(super) time: usize,
    pub(super) motion: Motion,
    pub(super) demand: Option<Motion>,
    pub(super) position: Option<usize>,
    pub(super) position_demand: Option<usize>,
    pub(super) load: Option<usize>,
    pub(super) limited: Option<usize>,
    pub(super) current: Current,
}

impl Layout {
    /// The layout of a trace with `header`, or what is missing.
    pub fn read(header: &[String]) -> Result<Self, TraceError> {
        // A column the reader knows, given twice, is ambiguous: which one is meant cannot be told.
        let known = [
            TIME,
            SPEED_MEAS.name,
            SPEED.name,
            SPEED_DEMAND.name,
            POSITION.name,
            POSITION_DEMAND,
            IQ.name,
            DRIVE_CURRENT,
            PHASES[0].name,
            PHASES[1].name,
            PHASES[2].name,
            THETA_RAD,
            THETA_DEG,
            AXIAL_LOAD,
            LIMITED,
        ];
        for name in known {
            let at: Vec<usize> =
                (0..header.len()).filter(|&i| header[i].trim() == name).map(|i| i + 1).collect();
            if at.len() > 1 {
                return Err(TraceError::whole(format!(
                    "column {name} appears {} times (columns {}): which one is meant is ambiguous",
                    at.len(),
                    at.iter().map(usize::to_string).collect::<Vec<_>>().join(", ")
                )));
            }
        }
        if find(header, THETA_RAD).is_some() && find(header, THETA_DEG).is_some() {
            return Err(TraceError::whole(format!(
                "both {THETA_RAD} and {THETA_DEG}: give the rotor angle once, in radians or in degrees"
            )));
        }
        let time = find(header, TIME).ok_or_else(|| TraceError::whole(missing_time(header)))?;
        let position = find(header, POSITION.name);
        let motion = match find(header, SPEED_MEAS.name).or_else(|| find(header, SPEED.name)) {
            Some(i) => Motion::Speed(i),
            None => Motion::Position(position.ok_or_else(|| {
                TraceError::whole(format!(
                    "missing column {} (or {}): the measured speed, {}; or {}: the nut's position, m",
                    SPEED_MEAS.name, SPEED.name, SPEED.unit, POSITION.name
                ))
            })?),
        };
        let position_demand = find(header, POSITION_DEMAND);
        let demand = match (find(header, SPEED_DEMAND.name), position_demand) {
            (Some(i), _) => Some(Motion::Speed(i)),
            (None, Some(i)) => Some(Motion::Position(i)),
            (None, None) => None,
        };
        if let (Motion::Speed(_), Some(Motion::Position(_))) | (Motion::Position(_), Some(Motion::Speed(_))) =
            (motion, demand)
        {
            return Err(TraceError::whole(format!(
                "the measured motion and its demand must be of one kind: {} with {}, or {} with {}",
                SPEED_MEAS.name, SPEED_DEMAND.name, POSITION.name, POSITION_DEMAND
            )));
        }
        let [ia, ib, ic] = PHASES.map(|p| find(header, p.name));
        let current = match (find(header, IQ.name), find(header, DRIVE_CURRENT)) {
            (Some(_), Some(_)) => {
                return Err(TraceError::whole(format!(
                    "both {} and {DRIVE_CURRENT}: give the torque current of a field-oriented drive or one drive current, not both",
                    IQ.name
                )));
            }
            (Some(i), None) => Current::Dq(i),
            (None, Some(i)) => Current::Drive(i),
            (None, None) => {
                let angle = find(header, THETA_RAD)
                    .map(|i| (i, false))
                    .or_else(|| find(header, THETA_DEG).map(|i| (i, true)));
                match (ia, ib, angle) {
                    (Some(a), Some(b), Some((t, deg))) => Current::Phases(a, b, ic, t, deg),
                    _ => {
                        return Err(TraceError::whole(format!(
                            "missing current: column {}, or {} and {} with {THETA_RAD} (or {THETA_DEG}), or {DRIVE_CURRENT} (a drive that gives no torque current)",
                            IQ.name, PHASES[0].name, PHASES[1].name
                        )));
                    }
                }
            }
        };
        Ok(Self {
            time,
            motion,
            demand,
            position,
            position_demand,
            load: find(header, AXIAL_LOAD),
            limited: find(header, LIMITED),
            current,
        })
    }

    /// The drive kind the current column says.
    pub fn drive(&self) -> DriveKind {
        match self.current {
            Current::Drive(_) => DriveKind::Current,
            _ => DriveKind::Foc,
        }
    }

    /// Where the speed comes from.
    pub fn speed_from(&self) -> SpeedFrom {
        match self.motion {
            Motion::Speed(_) => SpeedFrom::Motor,
            Motion::Position(_) => SpeedFrom::Position,
        }
    }

    /// Whether the trace logs the axial load.
    pub fn has_load(&self) -> bool {
        self.load.is_some()
    }

    /// Whether the trace gives a demand (speed or position).
    pub fn has_demand(&self) -> bool {
        self.demand.is_some()
    }
}

/// A trace that cannot be analysed: what and where (1-based line of the CSV).
#[derive(Debug, Clone, PartialEq)]
pub struct TraceError {
    /// Line, when a row is at fault.
    pub line: Option<u64>,
    /// What is wrong, naming the column.
    pub message: String,
}

impl std::fmt::Display for TraceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.line {
            Some(l) => write!(f, "line {l}: {}", self.message),
            None => f.write_str(&self.message),
        }
    }
}

/// Why a header without [`TIME`] has none: another separator, a comment line first, or simply
/// not there (with the columns it does have).
fn missing_time(header: &[String]) -> String {
    let first = header.first().map_or("", |h| h.trim());
    // Control characters from the file are shown escaped, never sent to the terminal.
    let shown = |s: &str| -> String {
        s.chars()
            .take(60)
            .flat_map(|c| if c.is_control() { c.escape_unicode().collect() } else { vec![c] })
            .collect()
    };
    if first.starts_with('#') {
        return format!(
            "missing column {TIME}: the first line, \"{}\", is a comment; the header row must be the first line",
            shown(first)
        );
    }
    if header.len() == 1
        && let Some(sep) = [';', '\t', '|'].into_iter().find(|&c| first.contains(c))
        && first.split(sep).any(|h| h.trim() == TIME)
    {
        let name = if sep == '\t' { "tabs".to_string() } else { format!("'{sep}'") };
        return format!(
            "missing column {TIME}: the header \"{}\" is separated by {name}; traces are comma-separated",
            shown(first)
        );
    }
    let names: Vec<String> = header.iter().take(8).map(|h| shown(h.trim())).collect();
    let more = if header.len() > 8 { ", ..." } else { "" };
    format!("missing column {TIME} (the header has {}{more})", names.join(", "))
}

pub(super) fn find(header: &[String], name: &str) -> Option<usize> {
    header.iter().position(|h| h.trim() == name)
}

impl TraceError {
    /// An error of the whole trace (its header, its length), not of one row.
    pub fn whole(message: String) -> Self {
        TraceError { line: None, message }
    }
}
