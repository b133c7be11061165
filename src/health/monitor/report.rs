//! A run seen through the monitor: when each detector first rose, the verdict's changes over
//! time and the last state, as `run`, `analyse` and their JSON report them.

use crate::health::monitor::detectors::{DETECTORS, Detector, MonitorState};
use crate::health::monitor::verdict::{ClassSet, Reason, Verdict};
use serde::Serialize;
use std::collections::BTreeMap;

/// Most verdict changes a [`MonitorReport`] keeps (a flickering trace cannot grow it without
/// bound).
pub const MAX_CHANGES: usize = 1000;

/// A run seen through the monitor: when each detector first rose and how often, the verdict
/// over time (its changes) and the last state.
#[derive(Debug, Clone, Default, Serialize)]
pub struct MonitorReport {
    /// Per detector, in [`Detector::ALL`] order: time of the first rise, s.
    pub first_s: [Option<f64>; DETECTORS],
    /// Per detector: how many times it rose.
    pub rises: [u32; DETECTORS],
    /// (time s, verdict) at every change of the verdict's classes, up to [`MAX_CHANGES`].
    pub verdicts: Vec<(f64, String)>,
    /// The state at the end.
    pub last: MonitorState,
    #[serde(skip)]
    was: [bool; DETECTORS],
    #[serde(skip)]
    classes: Option<ClassSet>,
}

impl MonitorReport {
    /// Takes the monitor's state at time `t_s` (s) with the fused verdict `v`.
    #[inline]
    pub fn push(&mut self, t_s: f64, st: &MonitorState, v: &Verdict) {
        for (k, &up) in st.detectors.iter().enumerate() {
            if up && !self.was[k] {
                self.rises[k] += 1;
                self.first_s[k].get_or_insert(t_s);
            }
            self.was[k] = up;
        }
        if self.classes != Some(v.classes) && self.verdicts.len() < MAX_CHANGES {
            self.classes = Some(v.classes);
            self.verdicts.push((t_s, v.classes.label()));
        }
        self.last = *st;
    }
}

/// A detector as reported: up at the end, when it first rose (s) and how often.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DetectorReport {
    /// Up at the end.
    pub up: bool,
    /// Time of its first rise, s.
    pub first_s: Option<f64>,
    /// How many times it rose.
    pub rises: u32,
}

/// Why there is a verdict, or that there is none because the model does not fit the trace.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Why {
    /// The verdict's reason.
    Verdict(Reason),
    /// No verdict: the trace does not match the model (the report's `mismatch` says how).
    Mismatch(NoVerdict),
}

/// The one reason for no verdict.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum NoVerdict {
    /// The trace does not match the model.
    Mismatch,
}

/// The `health` part of `run --json` and `analyse --json`: the verdict, or that there is none
/// and why, and what the model-based monitor saw. What the judging model does not give (the
/// detectors, against a fitted unit model) is absent, never 0.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HealthReport {
    /// The verdict's label ("Degrading or Faulty"); `None` when there is no verdict.
    pub verdict: Option<String>,
    /// Its classes, lower case; empty when there is no verdict.
    pub classes: Vec<String>,
    /// Its confidence, 0-1.
    pub confidence: Option<f64>,
    /// Why, as a name.
    pub reason: Option<Why>,
    /// Why, in words.
    pub reason_text: Option<String>,
    /// Excess current over the nominal model in the last judged window, A.
    pub residual_a: Option<f64>,
    /// The residual in healthy spreads: the last window's against the paper model, the latest
    /// out-and-back's against a unit model.
    pub z: Option<f64>,
    /// Efficiency that would explain the excess as a loss, %.
    pub efficiency_eq_pct: Option<f64>,
    /// Identified jam severity, 0-1.
    pub jam_severity: Option<f64>,
    /// Whether the speeds seen since the last change separate a jam from an efficiency loss.
    pub separable: Option<bool>,
    /// The last start's breakaway over the first start's.
    pub breakaway_ratio: Option<f64>,
    /// Each detector by name.
    pub detectors: Option<BTreeMap<&'static str, DetectorReport>>,
    /// (time s, verdict) at every change of the verdict's classes.
    pub verdicts: Vec<(f64, String)>,
}

impl HealthReport {
    /// The verdict `v` alone, with its history `verdicts`; the monitor's fields absent.
    pub fn of_verdict(v: &Verdict, verdicts: Vec<(f64, String)>) -> Self {
        Self {
            verdict: Some(v.classes.label()),
            classes: v.classes.classes().map(|c| c.to_string().to_lowercase()).collect(),
            confidence: Some(v.confidence),
            reason: Some(Why::Verdict(v.reason)),
            reason_text: Some(v.reason.text().to_string()),
            residual_a: None,
            z: None,
            efficiency_eq_pct: None,
            jam_severity: None,
            separable: None,
            breakaway_ratio: None,
            detectors: None,
            verdicts,
        }
    }

    /// No verdict, since the trace does not match the model, `why` in words.
    pub fn mismatch(why: &str, verdicts: Vec<(f64, String)>) -> Self {
        Self {
            verdict: None,
            classes: Vec::new(),
            confidence: None,
            reason: Some(Why::Mismatch(NoVerdict::Mismatch)),
            reason_text: Some(why.to_string()),
            ..Self::of_verdict(&Verdict::default(), verdicts)
        }
    }

    /// The monitor's report `r` with the fused verdict `v`.
    pub fn of_monitor(r: &MonitorReport, v: &Verdict) -> Self {
        Self::of_verdict(v, r.verdicts.clone()).with_monitor(r)
    }

    /// The monitor's last state and detectors of `r` beside what is here.
    pub fn with_monitor(self, r: &MonitorReport) -> Self {
        let detectors = Detector::ALL
            .iter()
            .enumerate()
            .map(|(k, d)| {
                (
                    d.name(),
                    DetectorReport { up: r.last.detectors[k], first_s: r.first_s[k], rises: r.rises[k] },
                )
            })
            .collect();
        Self {
            residual_a: r.last.residual_a,
            z: r.last.z,
            efficiency_eq_pct: r.last.efficiency_eq_pct,
            jam_severity: r.last.jam_severity,
            separable: Some(r.last.separable),
            breakaway_ratio: r.last.breakaway_ratio,
            detectors: Some(detectors),
            ..self
        }
    }
}
