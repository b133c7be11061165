//! `[[expect]]` entries of a scenario file, in file units, and their translation into
//! [`Expectation`]s (SI).

use super::error::FieldError;
use super::expectation::{Check, Expectation, Quantity, Stat, When};
use super::validate::range;
use crate::health::features::class::HealthClass;
use crate::health::monitor::detectors::Detector;
use crate::model::profile::Windows;
use crate::twin::alarms::AlarmKind;
use serde::Deserialize;

/// One `[[expect]]` table as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ExpectFile {
    #[serde(default)]
    signal: Option<String>,
    #[serde(default)]
    health: Option<OneOrMany>,
    #[serde(default)]
    alarm: Option<String>,
    #[serde(default)]
    verdict: Option<OneOrMany>,
    #[serde(default)]
    detector: Option<String>,
    #[serde(default)]
    at_s: Option<f64>,
    #[serde(default)]
    window_s: Option<WindowFile>,
    #[serde(default)]
    stat: Option<StatName>,
    #[serde(default)]
    min: Option<f64>,
    #[serde(default)]
    max: Option<f64>,
    #[serde(default)]
    value: Option<f64>,
    #[serde(default)]
    tolerance: Option<f64>,
    #[serde(default)]
    tolerance_pct: Option<f64>,
    #[serde(default)]
    raised: Option<bool>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
enum OneOrMany {
    One(String),
    Many(Vec<String>),
}

/// `[from, to]` in seconds, or one of the scenario's named windows.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
enum WindowFile {
    Span([f64; 2]),
    Named(String),
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
enum StatName {
    All,
    Max,
    Min,
    Mean,
}

fn err<T>(field: &str, message: impl Into<String>) -> Result<T, FieldError> {
    Err((field.to_string(), message.into()))
}

fn one_of(names: impl Iterator<Item = &'static str>) -> String {
    names.map(|n| format!("\"{n}\"")).collect::<Vec<_>>().join(", ")
}

/// Names listed when a signal is mistyped.
const LISTED: usize = 8;

/// The [`LISTED`] names of `quantities` closest to the mistyped `name` (edit distance; ties in
/// the table's order), so that the one meant heads the list, and how many there are in all.
fn closest_first(name: &str, quantities: impl Iterator<Item = Quantity>) -> String {
    let mut names: Vec<&'static str> = quantities.map(Quantity::name).collect();
    names.sort_by_key(|n| strsim::levenshtein(name, n));
    let listed = one_of(names.iter().take(LISTED).copied());
    if names.len() > LISTED {
        format!("{listed}, ... ({} signals, listed in docs/checking.md)", names.len())
    } else {
        listed
    }
}

/// The classes named in `field` ("healthy", "degrading", "faulty"; one or a list).
fn classes(field: &str, names: &OneOrMany) -> Result<Vec<HealthClass>, FieldError> {
    let names = match names {
        OneOrMany::One(n) => std::slice::from_ref(n).to_vec(),
        OneOrMany::Many(v) => v.clone(),
    };
    if names.is_empty() {
        return err(field, "empty; one or more of \"healthy\", \"degrading\", \"faulty\"");
    }
    names
        .iter()
        .map(|n| {
            HealthClass::ALL.into_iter().find(|c| format!("{c:?}").to_lowercase() == *n).ok_or_else(|| {
                (
                    field.to_string(),
                    format!("unknown class \"{n}\"; one of \"healthy\", \"degrading\", \"faulty\""),
                )
            })
        })
        .collect()
}

/// Translates entry `e` of a run lasting `duration_s` with feature windows `windows`.
pub(super) fn build(e: &ExpectFile, duration_s: f64, windows: &Windows) -> Result<Expectation, FieldError> {
    let when = match (e.at_s, &e.window_s) {
        (Some(t), None) => {
            range("at_s", t, 0.0, duration_s, "s (within the run)")?;
            When::At(t)
        }
        (None, Some(WindowFile::Span([a, b]))) => {
            range("window_s", *a, 0.0, duration_s, "s (window start, within the run)")?;
            range("window_s", *b, *a, duration_s, "s (window end, after its start, within the run)")?;
            When::Window(*a, *b)
        }
        (None, Some(WindowFile::Named(n))) => {
            let (a, b) = match n.as_str() {
                "start" => windows.start_s,
                "steady" => windows.steady_s,
                "run" => (0.0, duration_s),
                _ => {
                    return err(
                        "window_s",
                        format!(
                            "unknown window \"{n}\"; [from_s, to_s] or one of \"start\", \"steady\", \"run\""
                        ),
                    );
                }
            };
            When::Window(a, b)
        }
        (Some(_), Some(_)) => return err("at_s", "give at_s or window_s, not both"),
        (None, None) => return err("at_s", "missing; give at_s (a time, s) or window_s ([from_s, to_s])"),
    };
    let what = [
        e.signal.is_some(),
        e.health.is_some(),
        e.alarm.is_some(),
        e.verdict.is_some(),
        e.detector.is_some(),
    ];
    if what.iter().filter(|&&b| b).count() != 1 {
        return err("signal", "give exactly one of signal, health, verdict, alarm or detector");
    }
    let unused = |name: &str, present: bool, kind: &str| -> Result<(), FieldError> {
        if present { err(name, format!("not used by a {kind} expectation")) } else { Ok(()) }
    };
    let bounds_given = e.min.is_some() || e.max.is_some() || e.value.is_some();
    let tolerance_given = e.tolerance.is_some() || e.tolerance_pct.is_some();
    let check = if let Some(name) = &e.signal {
        let Some(signal) = Quantity::named(name) else {
            return err(
                "signal",
                format!("unknown signal \"{name}\"; one of {}", closest_first(name, Quantity::all())),
            );
        };
        unused("raised", e.raised.is_some(), "signal")?;
        let stat = match (e.stat, when) {
            (Some(_), When::At(_)) => return err("stat", "only over a window_s"),
            (None, _) | (Some(StatName::All), _) => Stat::All,
            (Some(StatName::Max), _) => Stat::Max,
            (Some(StatName::Min), _) => Stat::Min,
            (Some(StatName::Mean), _) => Stat::Mean,
        };
        let (min, max) = match e.value {
            Some(v) => {
                if e.min.is_some() || e.max.is_some() {
                    return err("value", "give value with a tolerance, or min/max, not both");
                }
                let tol = match (e.tolerance, e.tolerance_pct) {
                    (Some(t), None) => {
                        range("tolerance", t, 0.0, f64::MAX, signal.unit())?;
                        t
                    }
                    (None, Some(p)) => {
                        range("tolerance_pct", p, 0.0, 100.0, "% of value")?;
                        v.abs() * p / 100.0
                    }
                    (Some(_), Some(_)) => {
                        return err("tolerance", "give tolerance or tolerance_pct, not both");
                    }
                    (None, None) => {
                        return err("tolerance", "missing; value needs tolerance or tolerance_pct");
                    }
                };
                (Some(v - tol), Some(v + tol))
            }
            None if tolerance_given => return err("tolerance", "only with value"),
            None if e.min.is_none() && e.max.is_none() => {
                return err("min", "missing; a signal expectation needs min, max, or value with a tolerance");
            }
            None => (e.min, e.max),
        };
        for (field, v) in [("min", min), ("max", max)] {
            if let Some(v) = v {
                range(field, v, -1e12, 1e12, signal.unit())?;
            }
        }
        if let (Some(lo), Some(hi)) = (min, max)
            && lo > hi
        {
            return err("max", format!("{hi} is below min {lo}"));
        }
        Check::Bounds { signal, stat, min: min.map(|v| signal.to_si(v)), max: max.map(|v| signal.to_si(v)) }
    } else {
        let kind = if e.health.is_some() {
            "health"
        } else if e.verdict.is_some() {
            "verdict"
        } else if e.detector.is_some() {
            "detector"
        } else {
            "alarm"
        };
        unused("min", bounds_given, kind)?;
        unused("tolerance", tolerance_given, kind)?;
        unused("stat", e.stat.is_some(), kind)?;
        if let Some(h) = &e.health {
            unused("raised", e.raised.is_some(), kind)?;
            Check::Health { any_of: classes("health", h)? }
        } else if let Some(v) = &e.verdict {
            unused("raised", e.raised.is_some(), kind)?;
            Check::Verdict { within: classes("verdict", v)? }
        } else if let Some(name) = &e.detector {
            let Some(detector) = Detector::from_name(name) else {
                return err(
                    "detector",
                    format!(
                        "unknown detector \"{name}\"; one of {}",
                        one_of(Detector::ALL.into_iter().map(Detector::name))
                    ),
                );
            };
            Check::Detector { detector, raised: e.raised.unwrap_or(true) }
        } else {
            let name = e.alarm.as_deref().unwrap_or_default();
            let Some(kind) = AlarmKind::ALL.into_iter().find(|&k| k.name() == name) else {
                return err(
                    "alarm",
                    format!(
                        "unknown alarm \"{name}\"; one of {}",
                        one_of(AlarmKind::ALL.into_iter().map(AlarmKind::name))
                    ),
                );
            };
            Check::Alarm { kind, raised: e.raised.unwrap_or(true) }
        }
    };
    Ok(Expectation { when, check })
}
