//! Features of one run on the paper's cycle, from what the drive measures and nothing else:
//! measured Iq, measured speed and the speed demand.
//!
//! The paper's feature is the largest Iq of the steady state. Taken sample by sample on a
//! measured current it would pick the largest noise spike, so it is the largest 20 ms mean
//! here (blocks lying wholly inside the window); with ideal sensors the two agree to the
//! steady-state ripple. The start-up peak is the largest 1 ms mean of the start-up window, and
//! the friction is identified ([`crate::health::features::identify`]) from every sample of the run.

use crate::analysis::peak::{BlockPeak, START_BLOCK_S, STEADY_BLOCK_S};
use crate::health::features::identify::{FrictionEstimate, FrictionIdentifier, NotIdentified};
use crate::model::profile::Windows;
use crate::twin::Sample;
use crate::twin::alarms::AlarmFlags;
use crate::twin::run::Observer;
use crate::units::fraction_to_pct;
use serde::Serialize;

/// What a run's measurements give.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Features {
    /// Largest 20 ms mean of Iq in the steady window (the paper's feature), A; `None` if the
    /// window holds no whole block.
    pub peak_iq_steady_a: Option<f64>,
    /// Largest 1 ms mean of Iq in the start-up window, A.
    pub peak_iq_start_a: Option<f64>,
    /// Friction identified from the whole run.
    pub friction: Result<FrictionEstimate, NotIdentified>,
}

/// What the identification gives, each value valid or `None` with its reason beside: the
/// form `run`, `analyse` and the dataset report it in.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Identification {
    /// The identified friction law, when the data determine it.
    pub friction: Option<FrictionEstimate>,
    /// Why not, when they do not.
    pub friction_reason: Option<NotIdentified>,
    /// Share of the Coulomb level in the friction at the fastest speed, 0-1.
    pub coulomb_fraction: Option<f64>,
    /// Efficiency implied by the viscous coefficient (eta / load factor), %, when in 0-100 %.
    pub efficiency_est_pct: Option<f64>,
    /// Its standard error, %.
    pub efficiency_est_se_pct: Option<f64>,
    /// Why the efficiency is not given, when it is not.
    pub efficiency_reason: Option<NotIdentified>,
}

impl Identification {
    /// The report of an identifier's `friction` estimate, the efficiency taken against the
    /// nominal screw's viscous coefficient `reference_viscous` (N m s/rad at 100 %).
    pub fn of(friction: Result<FrictionEstimate, NotIdentified>, reference_viscous: f64) -> Self {
        let efficiency = friction.and_then(|f| f.efficiency(reference_viscous));
        Self {
            friction: friction.ok(),
            friction_reason: friction.err(),
            coulomb_fraction: friction.ok().map(|f| f.coulomb_fraction()),
            efficiency_est_pct: efficiency.ok().map(|e| fraction_to_pct(e.efficiency)),
            efficiency_est_se_pct: efficiency.ok().map(|e| fraction_to_pct(e.se)),
            efficiency_reason: efficiency.err(),
        }
    }

    /// Nothing identified, for `why`.
    pub fn absent(why: NotIdentified) -> Self {
        Self { friction_reason: Some(why), efficiency_reason: Some(why), ..Self::default() }
    }
}

impl Features {
    /// The identification in report form (see [`Identification::of`]).
    pub fn identification(&self, reference_viscous: f64) -> Identification {
        Identification::of(self.friction, reference_viscous)
    }
}

/// Builds [`Features`] sample by sample, allocation-free.
#[derive(Debug, Clone)]
pub struct FeatureExtractor {
    steady: BlockPeak,
    start: BlockPeak,
    ident: FrictionIdentifier,
}

impl FeatureExtractor {
    /// An extractor for a run with feature windows `windows`, samples `ts` (s) apart, on a
    /// drive with torque constant `kt` (N m/A) and inertia `inertia` (kg m^2).
    pub fn new(windows: Windows, ts: f64, kt: f64, inertia: f64) -> Self {
        let (a, b) = windows.steady_s;
        let (c, d) = windows.start_s;
        Self {
            steady: BlockPeak::new(a, b, STEADY_BLOCK_S, ts),
            start: BlockPeak::new(c, d, START_BLOCK_S, ts),
            ident: FrictionIdentifier::new(kt, inertia, ts),
        }
    }

    /// Takes one sample: time (s), speed demand (rad/s), measured speed (rad/s), measured Iq (A).
    #[inline(always)]
    pub fn push(&mut self, t_s: f64, speed_ref: f64, speed: f64, iq: f64) {
        // Retracting, the drive pushes the other way: the feature is the current against motion.
        let against = if speed_ref < 0.0 { -iq } else { iq };
        self.steady.push(t_s, against);
        self.start.push(t_s, against);
        self.ident.push(speed, iq);
    }

    /// The features of everything pushed.
    pub fn finish(&self) -> Features {
        Features {
            peak_iq_steady_a: self.steady.peak(),
            peak_iq_start_a: self.start.peak(),
            friction: self.ident.estimate(),
        }
    }
}

impl<C: ?Sized> Observer<C> for FeatureExtractor {
    #[inline(always)]
    fn observe(&mut self, s: &Sample, _: &AlarmFlags, _: &C) {
        self.push(s.t_s, s.speed_ref_rad_s, s.speed_meas_rad_s, s.i_dq_meas.y);
    }
}
