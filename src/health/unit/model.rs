//! A real unit's nominal model, fitted to its healthy runs by `ema-twin fit` (docs/real-data.md):
//! per direction of motion, the current a healthy unit draws as a linear function of speed,
//! acceleration, axial load and a breakaway term, with the unit's own run-to-run spread and
//! the range of conditions the fit has seen. Written and read as TOML.

use crate::health::traces::derive::StandSample;
use crate::health::traces::layout::{DriveKind, SpeedFrom};
use crate::health::traces::motion::Direction;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Version of the file format.
pub const FORMAT: u32 = 1;
/// The breakaway term's time constant, s: the start transient decays as exp(-t / tau).
pub const BREAKAWAY_TAU_S: f64 = 0.25;
/// Regressors, in coefficient order: 1, speed, acceleration (both along the motion), load,
/// breakaway.
pub const TERMS: usize = 5;

/// The regressors of a sample in direction `d`, `since_start_s` after its start.
#[inline]
pub fn regressors(s: &StandSample, d: Direction, since_start_s: f64) -> [f64; TERMS] {
    let sign = d.sign();
    [1.0, sign * s.speed, sign * s.accel, s.load_n, (-since_start_s / BREAKAWAY_TAU_S).exp()]
}

/// The fitted model of one direction of motion.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DirectionModel {
    /// Current at zero speed, acceleration and load, A.
    pub intercept_a: f64,
    /// Current per unit of speed along the motion, A per (m/s or rad/s, see `speed_from`).
    pub a_per_speed: f64,
    /// Current per unit of acceleration along the motion, A per (m/s^2 or rad/s^2).
    pub a_per_accel: f64,
    /// Current per newton of axial load, A/N (0 when the runs had one load).
    pub a_per_n: f64,
    /// The start transient's current at the start, A (0 when the data show none).
    pub breakaway_a: f64,
    /// +1 when the current is positive in this direction, -1 when negative: an excess load
    /// moves the current this way.
    pub current_sign: f64,
    /// Demand speeds judged from here, speed unit (a third of the runs' top speed).
    pub judged_from: f64,
    /// Highest demand speed the runs had, speed unit.
    pub speed_max: f64,
    /// Lowest axial load the runs had, N.
    pub load_min_n: f64,
    /// Highest axial load the runs had, N.
    pub load_max_n: f64,
    /// Spread (standard deviation) of a healthy motion's mean residual, A: what z-scores are
    /// counted in.
    pub spread_a: f64,
    /// Judged motions the fit saw.
    pub motions: usize,
    /// Judged samples the fit saw.
    pub samples: u64,
    /// Residual rms over those samples, A.
    pub rms_a: f64,
    /// Share of the current's variance the model explains.
    pub r2: f64,
}

impl DirectionModel {
    /// The healthy current at regressors `x`, A.
    #[inline]
    pub fn current_a(&self, x: &[f64; TERMS]) -> f64 {
        self.coefficients().iter().zip(x).map(|(c, v)| c * v).sum()
    }

    /// The coefficients in [`regressors`] order.
    pub fn coefficients(&self) -> [f64; TERMS] {
        [self.intercept_a, self.a_per_speed, self.a_per_accel, self.a_per_n, self.breakaway_a]
    }

    /// Loads outside the runs' range by more than this are outside what the model covers, N.
    pub fn load_tolerance_n(&self) -> f64 {
        (0.05 * self.load_min_n.abs().max(self.load_max_n.abs())).max(10.0)
    }
}

/// A unit's fitted nominal model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UnitModel {
    /// File format version ([`FORMAT`]).
    pub format: u32,
    /// What the current is: `foc` (torque current Iq) or `current` (one drive current).
    pub drive: DriveKind,
    /// Where the speed comes from: `motor` (rad/s) or `position` (the nut's, m/s).
    pub speed_from: SpeedFrom,
    /// Whether the runs logged the axial load.
    pub load_logged: bool,
    /// Healthy traces the model was fitted to.
    pub traces: usize,
    /// Sample period of the runs, s.
    pub sample_time_s: f64,
    /// The extending direction, when the runs had judged extensions.
    pub extend: Option<DirectionModel>,
    /// The retracting direction, likewise.
    pub retract: Option<DirectionModel>,
}

impl UnitModel {
    /// The model of direction `d`, if fitted.
    pub fn direction(&self, d: Direction) -> Option<&DirectionModel> {
        match d {
            Direction::Extend => self.extend.as_ref(),
            Direction::Retract => self.retract.as_ref(),
        }
    }

    /// Reads a unit model file, naming the file in every error.
    pub fn load(path: &Path) -> Result<Self, String> {
        let shown = path.display();
        let meta = std::fs::metadata(path).map_err(|e| format!("{shown}: {e}"))?;
        if !meta.is_file() {
            return Err(format!("{shown}: not a regular file; give a unit model written by `ema-twin fit`"));
        }
        if meta.len() > 1 << 20 {
            return Err(format!("{shown}: {} bytes is far larger than a unit model", meta.len()));
        }
        let text = std::fs::read_to_string(path).map_err(|e| format!("{shown}: {e}"))?;
        Self::from_toml(&text).map_err(|e| format!("{shown}: {}", e.trim_end()))
    }

    /// Reads a model from TOML text, checking every value.
    pub fn from_toml(text: &str) -> Result<Self, String> {
        let m: UnitModel = toml::from_str(text).map_err(|e| e.to_string())?;
        if m.format != FORMAT {
            return Err(format!(
                "format: {} is not a known unit-model format (this build reads {FORMAT})",
                m.format
            ));
        }
        if m.extend.is_none() && m.retract.is_none() {
            return Err("neither [extend] nor [retract]: the model covers no motion".into());
        }
        if !(m.sample_time_s.is_finite() && m.sample_time_s > 0.0) {
            return Err(format!("sample_time_s: {} must be a positive number of seconds", m.sample_time_s));
        }
        for d in Direction::ALL {
            let Some(x) = m.direction(d) else { continue };
            let name = d.name();
            let finite = [
                ("intercept_a", x.intercept_a),
                ("a_per_speed", x.a_per_speed),
                ("a_per_accel", x.a_per_accel),
                ("a_per_n", x.a_per_n),
                ("breakaway_a", x.breakaway_a),
                ("load_min_n", x.load_min_n),
                ("load_max_n", x.load_max_n),
                ("rms_a", x.rms_a),
                ("r2", x.r2),
            ];
            if let Some((field, v)) = finite.iter().find(|(_, v)| !v.is_finite()) {
                return Err(format!("{name}.{field}: {v} is not a finite number"));
            }
            if x.current_sign != 1.0 && x.current_sign != -1.0 {
                return Err(format!("{name}.current_sign: {} must be 1 or -1", x.current_sign));
            }
            if !(x.spread_a.is_finite() && x.spread_a > 0.0) {
                return Err(format!("{name}.spread_a: {} must be a positive current, A", x.spread_a));
            }
            if !(x.judged_from.is_finite()
                && x.judged_from > 0.0
                && x.speed_max.is_finite()
                && x.speed_max >= x.judged_from)
            {
                return Err(format!(
                    "{name}.judged_from, speed_max: {} and {} must be positive with judged_from <= speed_max",
                    x.judged_from, x.speed_max
                ));
            }
            if x.load_min_n > x.load_max_n {
                return Err(format!(
                    "{name}.load_min_n: {} exceeds load_max_n {}",
                    x.load_min_n, x.load_max_n
                ));
            }
        }
        Ok(m)
    }

    /// The model as TOML, with a header saying what it is.
    pub fn to_toml(&self) -> String {
        let body = toml::to_string(self).expect("a unit model is plain numbers and names");
        format!(
            "# A unit's nominal model, fitted by `ema-twin fit` to its healthy runs (docs/real-data.md).\n\
             # Per direction: current = intercept_a + a_per_speed v + a_per_accel a + a_per_n load\n\
             #   + breakaway_a exp(-t_start / {BREAKAWAY_TAU_S} s), speeds in {}.\n{body}",
            self.speed_from.unit()
        )
    }
}
