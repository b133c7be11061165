//! The health verdict: the set of Table 3 classes the measured current allows, how confident it
//! is and why, and its fusion with the k-NN's vote.

use crate::health::classify::knn::Prediction;
use crate::health::features::class::HealthClass;
use serde::Serialize;

/// A set of health classes: the verdict when current cannot tell them apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct ClassSet(u8);

impl ClassSet {
    /// No class (nothing judged yet).
    pub const NONE: ClassSet = ClassSet(0);

    /// The set holding `c` alone.
    pub fn of(c: HealthClass) -> Self {
        ClassSet(1 << c.index())
    }
    /// This set with `c` added.
    pub fn with(self, c: HealthClass) -> Self {
        ClassSet(self.0 | 1 << c.index())
    }
    /// Whether `c` is in the set.
    pub fn contains(self, c: HealthClass) -> bool {
        self.0 & (1 << c.index()) != 0
    }
    /// The classes, healthiest first.
    pub fn classes(self) -> impl Iterator<Item = HealthClass> {
        HealthClass::ALL.into_iter().filter(move |&c| self.contains(c))
    }
    /// The one class, when the set holds exactly one.
    pub fn single(self) -> Option<HealthClass> {
        (self.0.count_ones() == 1).then(|| self.classes().next()).flatten()
    }
    /// The worst class in the set.
    pub fn worst(self) -> Option<HealthClass> {
        self.classes().last()
    }
    /// Whether no class is in the set.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }
    /// "H", "H/D", "D/F", ...; "-" when empty: for narrow displays.
    pub fn letters(self) -> String {
        let l: Vec<String> = self.classes().map(|c| c.letter().to_string()).collect();
        if l.is_empty() { "-".to_string() } else { l.join("/") }
    }
    /// "Healthy", "Healthy or Degrading", ...; "-" when empty.
    pub fn label(self) -> String {
        let names: Vec<String> = self.classes().map(|c| c.to_string()).collect();
        if names.is_empty() { "-".to_string() } else { names.join(" or ") }
    }
}

/// Why the verdict is what it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Reason {
    /// Nothing judged yet (standstill, or no full window since the start).
    #[default]
    NoData,
    /// The load is what the nominal model expects, which an angle offset of a few degrees
    /// (Degrading by Table 3) also gives: the paper's finding, said with the verdict.
    Nominal,
    /// The load changed but stays in the healthy band: an angle offset or a small loss, which
    /// current cannot tell from health (the paper's finding).
    SmallChange,
    /// The excess load is proportional to the nominal one: an efficiency loss, or a gust
    /// (Table 10: not separable by current).
    Proportional,
    /// The excess load has a jam's shape.
    Jam,
    /// Seen at one speed only since it appeared: a jam and an efficiency loss look alike there.
    OneSpeed,
    /// Stalled at the current limit.
    Seized,
    /// The breakaway at a start rose beyond the running load: Stribeck friction.
    Breakaway,
    /// The model-based monitor has judged nothing yet; the k-NN alone.
    KnnOnly,
    /// A fitted unit model: the current is within the unit's healthy run-to-run spread.
    UnitNominal,
    /// A fitted unit model: the current is above the unit's healthy model by more than its
    /// spread; how far towards failure a fitted model cannot say.
    UnitExcess,
}

impl Reason {
    /// At most 26 characters, for the dashboard's narrow panel.
    pub fn short(self) -> &'static str {
        match self {
            Reason::NoData => "not judged yet",
            Reason::Nominal => "nominal; angles not seen",
            Reason::SmallChange => "small change (angle?)",
            Reason::Proportional => "load scaled: eff. or gust",
            Reason::Jam => "jam shape identified",
            Reason::OneSpeed => "one speed: jam or eff.?",
            Reason::Seized => "seized at the limit",
            Reason::Breakaway => "breakaway risen (Stribeck)",
            Reason::KnnOnly => "k-NN only",
            Reason::UnitNominal => "as the unit's healthy runs",
            Reason::UnitExcess => "current above unit's model",
        }
    }

    /// A few words for displays.
    pub fn text(self) -> &'static str {
        match self {
            Reason::NoData => "not judged yet",
            Reason::Nominal => {
                "load as the nominal model; a contact-angle offset of a few degrees (Degrading by \
                 Table 3) draws the same current"
            }
            Reason::SmallChange => "small change: angle offset or slight loss, not separable by current",
            Reason::Proportional => "load scaled: efficiency loss or gust, not separable by current",
            Reason::Jam => "friction lifted towards breakaway: jam onset",
            Reason::OneSpeed => "seen at one speed only: jam or efficiency loss, not separable yet",
            Reason::Seized => "stalled at the current limit: screw locked",
            Reason::Breakaway => {
                "breakaway friction at the last start above the first's: Stribeck friction risen"
            }
            Reason::KnnOnly => "k-NN only: the model has not judged yet",
            Reason::UnitNominal => "current within the spread of the unit's own healthy runs",
            Reason::UnitExcess => {
                "current above the unit's healthy model: more friction or load than its healthy runs (a fitted model cannot say how far towards failure)"
            }
        }
    }
}

/// The monitor's health verdict.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Verdict {
    /// The classes current cannot tell apart; one class when it can.
    pub classes: ClassSet,
    /// Confidence in the verdict, 0-1: how far the identified condition lies inside its
    /// class band, blended with the k-NN's vote share when the k-NN has a class.
    pub confidence: f64,
    /// Why.
    pub reason: Reason,
}

/// Table 3's class (or classes, on an edge) of an efficiency, %.
pub fn efficiency_classes(eff_pct: f64) -> ClassSet {
    use HealthClass::*;
    match eff_pct {
        e if e >= 70.0 => ClassSet::of(Healthy),
        // Table 3 leaves 65-70 % to neither class.
        e if e >= 65.0 => ClassSet::of(Healthy).with(Degrading),
        e if e >= 38.0 => ClassSet::of(Degrading),
        // Around the 35 % edge the identification's spread covers both.
        e if e >= 32.0 => ClassSet::of(Degrading).with(Faulty),
        _ => ClassSet::of(Faulty),
    }
}

/// How far `eff_pct` lies inside its Table 3 band, 0-1 (1 at 5 points or more from an edge).
pub fn band_confidence(eff_pct: f64) -> f64 {
    let edges = [32.0, 38.0, 65.0, 70.0];
    let d = edges.iter().map(|e| (eff_pct - e).abs()).fold(f64::INFINITY, f64::min);
    (d / 5.0).clamp(0.0, 1.0)
}

/// The live verdict: the monitor's, with the k-NN's vote share blended into its confidence
/// when the k-NN has a class; the k-NN's class alone (at half its vote share) while the
/// monitor has judged nothing.
pub fn fuse(v: Verdict, knn: Option<Prediction>) -> Verdict {
    let Some(p) = knn else { return v };
    let shares = p.shares();
    let share = shares[p.class.index()];
    if v.classes.is_empty() {
        return Verdict { classes: ClassSet::of(p.class), confidence: 0.5 * share, reason: Reason::KnnOnly };
    }
    let agree: f64 =
        HealthClass::ALL.iter().filter(|c| v.classes.contains(**c)).map(|c| shares[c.index()]).sum();
    Verdict { confidence: 0.5 * (v.confidence + agree), ..v }
}
