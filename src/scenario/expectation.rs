//! Expectations about a run: a signal within bounds at a time or over a window, the live health
//! class, the fused verdict, a detector or an alarm raised or not. Scenario files state them
//! (`[[expect]]`, read by [`super::expect_tables`]); [`super::checker`] checks them as the run goes.
//! Values are SI here; reports give them back in the units a scenario file uses (rpm, percent).

use crate::health::classify::stream::LiveState;
use crate::health::features::class::HealthClass;
use crate::health::monitor::detectors::Detector;
use crate::twin::Sample;
use crate::twin::alarms::AlarmKind;
use crate::twin::signals::{SIGNALS, Signal};
use crate::units::PCT_PER_UNIT;

/// An estimate of the live friction identification an expectation can bound.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Estimate {
    /// Friction torque the identification predicts at the present speed, N m.
    Friction,
    /// Identified Coulomb friction, N m.
    Coulomb,
    /// Identified viscous coefficient, N m s/rad.
    Viscous,
    /// Efficiency implied by the identified friction, fraction (percent in files).
    Efficiency,
}

impl Estimate {
    /// Every estimate, in the order the docs list them.
    pub const ALL: [Estimate; 4] =
        [Estimate::Friction, Estimate::Coulomb, Estimate::Viscous, Estimate::Efficiency];

    /// Its name in scenario files, unit included.
    pub fn name(self) -> &'static str {
        match self {
            Estimate::Friction => "friction_estimate_nm",
            Estimate::Coulomb => "coulomb_estimate_nm",
            Estimate::Viscous => "viscous_estimate_nm_s_per_rad",
            Estimate::Efficiency => "efficiency_estimate_pct",
        }
    }

    /// Unit in files.
    pub fn unit(self) -> &'static str {
        match self {
            Estimate::Friction | Estimate::Coulomb => "N m",
            Estimate::Viscous => "N m s/rad",
            Estimate::Efficiency => "%",
        }
    }

    /// File units per SI unit.
    pub fn scale(self) -> f64 {
        match self {
            Estimate::Efficiency => PCT_PER_UNIT,
            _ => 1.0,
        }
    }

    /// Its SI value at sample `s`, or `None` while the identification has no estimate.
    #[inline]
    pub fn value(self, s: &Sample, live: &LiveState) -> Option<f64> {
        let friction = live.identification.friction;
        match self {
            Estimate::Friction => friction.map(|f| f.torque_nm(s.speed_meas_rad_s.abs())),
            Estimate::Coulomb => friction.map(|f| f.coulomb_nm),
            Estimate::Viscous => friction.map(|f| f.viscous_nm_s_per_rad),
            Estimate::Efficiency => live.identification.efficiency_est_pct.map(|p| p / PCT_PER_UNIT),
        }
    }
}

/// What a bounds expectation reads: a signal of the run, or an estimate.
#[derive(Debug, Clone, Copy)]
pub enum Quantity {
    /// A signal of [`SIGNALS`].
    Signal(&'static Signal),
    /// An estimate of the live identification.
    Estimate(Estimate),
}

impl PartialEq for Quantity {
    fn eq(&self, other: &Self) -> bool {
        self.name() == other.name()
    }
}

impl Quantity {
    /// Every quantity, signals first in the table's order, then the estimates.
    pub fn all() -> impl Iterator<Item = Quantity> {
        SIGNALS.iter().map(Quantity::Signal).chain(Estimate::ALL.into_iter().map(Quantity::Estimate))
    }

    /// The quantity a scenario file names `name`.
    pub fn named(name: &str) -> Option<Self> {
        Self::all().find(|q| q.name() == name)
    }

    /// Its name in scenario files, unit included.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Signal(s) => s.name,
            Quantity::Estimate(e) => e.name(),
        }
    }

    /// Unit label in files and reports.
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::Signal(s) => s.unit,
            Quantity::Estimate(e) => e.unit(),
        }
    }

    /// File units per SI unit.
    pub fn scale(self) -> f64 {
        match self {
            Quantity::Signal(s) => s.scale,
            Quantity::Estimate(e) => e.scale(),
        }
    }

    /// A file value in SI units, as the signal table converts it.
    pub fn to_si(self, file_value: f64) -> f64 {
        match self {
            Quantity::Signal(s) => s.to_si(file_value),
            Quantity::Estimate(e) => file_value * (1.0 / e.scale()),
        }
    }

    /// Whether the live classifier must run to give it.
    pub fn needs_live(self) -> bool {
        matches!(self, Quantity::Estimate(_))
    }

    /// Its SI value at sample `s`, or `None` when the live identification has no estimate yet.
    #[inline]
    pub fn value(self, s: &Sample, live: Option<&LiveState>) -> Option<f64> {
        match self {
            Quantity::Signal(sig) => Some((sig.value)(s)),
            Quantity::Estimate(e) => live.and_then(|l| e.value(s, l)),
        }
    }
}

/// When an expectation applies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum When {
    /// At the sample nearest this time, s.
    At(f64),
    /// Over every sample from the first time to the second, s (both included).
    Window(f64, f64),
}

/// What a window reduces a signal to before the bounds apply.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stat {
    /// Every sample within the bounds.
    All,
    /// The largest value.
    Max,
    /// The smallest value.
    Min,
    /// The mean value.
    Mean,
}

/// What must hold.
#[derive(Debug, Clone, PartialEq)]
pub enum Check {
    /// A quantity (or its window statistic) between `min` and `max` (SI; either may be open).
    Bounds {
        /// The quantity.
        signal: Quantity,
        /// The window statistic (`All` at a single time).
        stat: Stat,
        /// Lower bound, SI.
        min: Option<f64>,
        /// Upper bound, SI.
        max: Option<f64>,
    },
    /// The live class is one of these, at the time or at every classified sample of the window.
    Health {
        /// The allowed classes.
        any_of: Vec<HealthClass>,
    },
    /// The fused verdict (monitor and k-NN) is judged and every class it names is one of
    /// these, at the time or at every judged sample of the window.
    Verdict {
        /// The allowed classes.
        within: Vec<HealthClass>,
    },
    /// A detector of the model-based monitor is (or is not) up at the time, or at some (no)
    /// sample of the window.
    Detector {
        /// The detector.
        detector: Detector,
        /// Whether it must be raised (`true`) or must stay down.
        raised: bool,
    },
    /// An alarm is (or is not) up at the time, or at some (no) sample of the window.
    Alarm {
        /// The alarm.
        kind: AlarmKind,
        /// Whether it must be raised (`true`) or must stay down.
        raised: bool,
    },
}

/// One expectation.
#[derive(Debug, Clone, PartialEq)]
pub struct Expectation {
    /// Where it applies.
    pub when: When,
    /// What must hold.
    pub check: Check,
}

impl Expectation {
    /// Whether checking it needs the live classifier.
    pub fn needs_live(&self) -> bool {
        match &self.check {
            Check::Bounds { signal, .. } => signal.needs_live(),
            Check::Health { .. } | Check::Verdict { .. } => true,
            Check::Alarm { .. } | Check::Detector { .. } => false,
        }
    }

    /// Whether checking it needs the model-based monitor.
    pub fn needs_monitor(&self) -> bool {
        matches!(self.check, Check::Verdict { .. } | Check::Detector { .. })
    }

    /// One line in file units: `iq_a max over 2-19 s in [9.4, 9.8] A`.
    pub fn describe(&self) -> String {
        let when = match self.when {
            When::At(t) => format!("at {t} s"),
            When::Window(a, b) => format!("over {a}-{b} s"),
        };
        match &self.check {
            Check::Bounds { signal, stat, min, max } => {
                let k = signal.scale();
                let bound = |b: Option<f64>| b.map_or(String::new(), |v| fmt_num(v * k));
                let stat = match (self.when, stat) {
                    (When::At(_), _) | (_, Stat::All) => "",
                    (_, Stat::Max) => " max",
                    (_, Stat::Min) => " min",
                    (_, Stat::Mean) => " mean",
                };
                let range = match (min, max) {
                    (Some(_), Some(_)) => format!("in [{}, {}]", bound(*min), bound(*max)),
                    (Some(_), None) => format!(">= {}", bound(*min)),
                    (None, _) => format!("<= {}", bound(*max)),
                };
                format!("{}{stat} {when} {range} {}", signal.name(), signal.unit())
            }
            Check::Health { any_of } => {
                let names: Vec<String> = any_of.iter().map(|c| format!("{c:?}")).collect();
                format!("health {when} {}", names.join(" or "))
            }
            Check::Verdict { within } => {
                let names: Vec<String> = within.iter().map(|c| format!("{c:?}")).collect();
                format!("verdict {when} within {}", names.join(", "))
            }
            Check::Alarm { kind, raised } => {
                format!("alarm {} {} {when}", kind.name(), verb(self.when, *raised))
            }
            Check::Detector { detector, raised } => {
                format!("detector {} {} {when}", detector.name(), verb(self.when, *raised))
            }
        }
    }
}

fn verb(when: When, raised: bool) -> &'static str {
    match (when, raised) {
        (When::At(_), true) => "up",
        (When::At(_), false) => "down",
        (_, true) => "raised",
        (_, false) => "never raised",
    }
}

/// Numbers in reports: five significant digits, no float noise.
pub fn fmt_num(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    if v.abs() < 1e-3 {
        return format!("{v:.3e}");
    }
    let decimals = (4.0 - v.abs().log10().floor()).clamp(0.0, 6.0) as usize;
    let s = format!("{v:.decimals$}");
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.') } else { &s };
    s.to_string()
}
