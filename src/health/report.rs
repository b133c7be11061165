//! A run seen through the monitor: when each detector first rose, the verdict's changes over
//! time and the last state, as `run`, `analyse` and their JSON report them.

use super::monitor::{DETECTORS, Detector, MonitorState};
use super::verdict::{ClassSet, Verdict};
use serde::Serialize;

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

    /// The report as JSON: verdict, confidence, reason, detectors and the identified values.
    pub fn to_json(&self, v: &Verdict) -> serde_json::Value {
        let mut detectors = serde_json::Map::new();
        for (k, d) in Detector::ALL.iter().enumerate() {
            detectors.insert(
                d.name().to_string(),
                serde_json::json!({ "up": self.last.detectors[k], "first_s": self.first_s[k], "rises": self.rises[k] }),
            );
        }
        let classes: Vec<String> = v.classes.classes().map(|c| c.to_string().to_lowercase()).collect();
        serde_json::json!({
            "verdict": v.classes.label(),
            "classes": classes,
            "confidence": v.confidence,
            "reason": v.reason,
            "reason_text": v.reason.text(),
            "residual_a": self.last.residual_a,
            "z": self.last.z,
            "efficiency_eq_pct": self.last.efficiency_eq_pct,
            "jam_severity": self.last.jam_severity,
            "separable": self.last.separable,
            "breakaway_ratio": self.last.breakaway_ratio,
            "detectors": detectors,
            "verdicts": self.verdicts,
        })
    }
}
