//! Text renderings shared by `run` and `analyse`: one line for the verdict, one for the
//! identified friction and one for the efficiency, a line a detector; the JSON of the same
//! result types is their serialisation.

use crate::health::features::extractor::Identification;
use crate::health::monitor::detectors::Detector;
use crate::health::monitor::report::{DetectorReport, HealthReport};
use std::collections::BTreeMap;
use std::io::Write;

/// The verdict line of `run` and `analyse`: the verdict, or "none" and the mismatch.
pub(super) fn print_health(
    out: &mut impl Write,
    h: &HealthReport,
    mismatch: Option<&str>,
) -> std::io::Result<()> {
    match (&h.verdict, mismatch) {
        (Some(label), None) => writeln!(
            out,
            "verdict             {label} ({:.0} %): {}",
            100.0 * h.confidence.unwrap_or_default(),
            h.reason_text.as_deref().unwrap_or_default()
        ),
        (_, Some(why)) => writeln!(out, "verdict             none: {why}"),
        (None, None) => writeln!(out, "verdict             none"),
    }
}

/// The identified friction and efficiency, for `run` and `analyse`: a term whose standard
/// error exceeds it is said to be not identified.
pub(super) fn print_identification(out: &mut impl Write, id: &Identification) -> std::io::Result<()> {
    match (id.friction, id.friction_reason) {
        (Some(f), _) => {
            let terms: Vec<String> = f
                .terms()
                .iter()
                .map(|t| {
                    let (x, se, unit, d) = (t.value, t.se, t.unit, t.decimals);
                    if t.identified() {
                        format!("{} {x:.d$} +- {se:.d$} {unit}", t.name)
                    } else {
                        format!("{} not identified (standard error {se:.d$} exceeds {x:.d$} {unit})", t.name)
                    }
                })
                .collect();
            writeln!(out, "friction            {}", terms.join(", "))?
        }
        (None, why) => writeln!(
            out,
            "friction            - ({})",
            why.map_or("not identified".into(), |w| w.to_string())
        )?,
    }
    match (id.efficiency_est_pct, id.efficiency_est_se_pct, id.efficiency_reason) {
        (Some(e), se, _) => writeln!(
            out,
            "efficiency          {e:.1}{} % (implied by the viscous friction: efficiency / load factor)",
            se.map_or(String::new(), |se| format!(" +- {se:.1}"))
        ),
        (None, _, why) => {
            writeln!(
                out,
                "efficiency          - ({})",
                why.map_or("not identified".into(), |w| w.to_string())
            )
        }
    }
}

/// When each detector first rose and how often, for `run` and `analyse`.
pub(super) fn print_detectors(
    out: &mut impl Write,
    detectors: &BTreeMap<&'static str, DetectorReport>,
) -> std::io::Result<()> {
    // In the monitor's order, as the dashboard lists them.
    for d in Detector::ALL {
        let Some(r) = detectors.get(d.name()) else { continue };
        let when = r.first_s.map_or("never".to_string(), |t| format!("first at {t:.3} s, {} times", r.rises));
        writeln!(out, "  detector {:<9}  {when}", d.name())?;
    }
    Ok(())
}
