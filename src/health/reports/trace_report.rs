//! What `analyse` says of one trace, in one shape whatever judged it (the paper actuator's
//! model, a fitted unit model, or neither when the drive gives no torque current): the type
//! `analyse --json` serialises, `analyse` prints and `analyse --batch` tabulates. What the
//! judging model does not give is absent (`None`, null in JSON, an empty cell), never 0.

use crate::health::classify::knn::Prediction;
use crate::health::features::extractor::Identification;
use crate::health::features::identify::NotIdentified;
use crate::health::monitor::report::HealthReport;
use crate::health::traces::analyser::Analysis;
use crate::health::traces::layout::DriveKind;
use crate::health::unit::monitor::{MotionResult, UnitAnalysis};
use serde::Serialize;

/// Which model judged a trace.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Judge {
    /// The paper actuator's nominal model (the built-in parameters or a scenario's).
    Paper,
    /// A unit model fitted to the unit's own healthy runs.
    Unit,
}

/// The k-NN's class at the end of a trace, when the trace ends on a steady plateau.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct KnnReport {
    /// Class and votes.
    #[serde(flatten)]
    pub prediction: Prediction,
    /// Demand speed of the plateau, rpm.
    pub rpm: f64,
    /// Peak Iq over its last second (largest 20 ms mean), A.
    pub peak_iq_a: f64,
    /// Distance to the nearest training point, in training standard deviations.
    pub nearest_std: f64,
    /// The operating point is far from every training point: the class is not to be trusted.
    pub outside_training: bool,
}

/// One trace, judged.
#[derive(Debug, Clone, Serialize)]
pub struct TraceReport {
    /// The trace's file, as given.
    pub trace: String,
    /// Which model judged it.
    pub judged_against: Judge,
    /// The file of that model (a scenario or a unit model); `None` for the built-in one.
    pub nominal: Option<String>,
    /// The kind of current the trace gives.
    pub drive: DriveKind,
    /// Rows read.
    pub rows: u64,
    /// Sample period, s.
    pub sample_time_s: f64,
    /// Time of the last row, s.
    pub end_s: f64,
    /// Why the trace does not match the model, when it does not; then there is no verdict.
    pub mismatch: Option<String>,
    /// The verdict (or why there is none) and what the monitor saw.
    pub health: HealthReport,
    /// Windows the paper model's monitor judged (the residual's fields below are its).
    pub windows_judged: Option<u64>,
    /// Mean residual over the judged windows, A.
    pub residual_mean_a: Option<f64>,
    /// Mean z over them.
    pub residual_mean_z: Option<f64>,
    /// Largest |z| over them.
    pub residual_max_abs_z: Option<f64>,
    /// The k-NN's class, when the trace ends on a steady plateau (the paper model only).
    pub knn: Option<KnnReport>,
    /// Friction and efficiency identified, or why not.
    pub identification: Identification,
    /// Every motion judged (a unit model only).
    pub motions: Option<Vec<MotionResult>>,
}

/// What `analyse` says in place of a verdict when the trace does not match the paper model.
fn no_match(why: &str) -> String {
    format!("trace does not match the nominal model ({why}): fit one with `ema-twin fit`")
}

/// The same, against a fitted unit model: a refit is not the first answer there.
fn no_unit_match(why: &str) -> String {
    format!(
        "trace does not match the unit model ({why}): the unit no longer draws what its healthy runs drew, or it runs in conditions they did not cover"
    )
}

impl TraceReport {
    /// The report of trace `trace` analysed against the paper actuator's model, its parameters
    /// from `nominal` (a scenario's file) or built in.
    pub fn of_paper(trace: String, nominal: Option<String>, a: Analysis) -> Self {
        let mismatch = a.mismatch.as_deref().map(no_match);
        let (health, knn, identification) = match &a.monitored {
            None => (
                HealthReport::mismatch(mismatch.as_deref().unwrap_or_default(), Vec::new()),
                None,
                Identification::absent(NotIdentified::NoTorqueCurrent),
            ),
            Some(m) => {
                let health = match &mismatch {
                    Some(why) => {
                        HealthReport::mismatch(why, m.report.verdicts.clone()).with_monitor(&m.report)
                    }
                    None => HealthReport::of_monitor(&m.report, &m.verdict),
                };
                let l = &m.live;
                let knn = l.prediction.map(|prediction| KnnReport {
                    prediction,
                    rpm: l.rpm,
                    peak_iq_a: l.peak_iq_a,
                    nearest_std: l.nearest_std,
                    outside_training: l.outside_training,
                });
                (health, knn, l.identification)
            }
        };
        Self {
            trace,
            judged_against: Judge::Paper,
            nominal,
            drive: a.drive,
            rows: a.rows,
            sample_time_s: a.sample_time_s,
            end_s: a.end_s,
            mismatch,
            health,
            windows_judged: a.monitored.as_ref().map(|m| m.windows_judged),
            residual_mean_a: a.monitored.as_ref().and_then(|m| m.residual_mean_a),
            residual_mean_z: a.monitored.as_ref().and_then(|m| m.residual_mean_z),
            residual_max_abs_z: a.monitored.as_ref().and_then(|m| m.residual_max_abs_z),
            knn,
            identification,
            motions: None,
        }
    }

    /// The report of trace `trace` analysed against the unit model in file `nominal`.
    pub fn of_unit(trace: String, nominal: String, a: UnitAnalysis) -> Self {
        let mismatch = a.mismatch.as_deref().map(no_unit_match);
        let health = match (&mismatch, &a.verdict) {
            (None, Some(v)) => HealthReport { z: a.z, ..HealthReport::of_verdict(v, a.verdicts) },
            (why, _) => HealthReport {
                z: a.z,
                ..HealthReport::mismatch(why.as_deref().unwrap_or("nothing judged"), a.verdicts)
            },
        };
        let why = match a.drive {
            DriveKind::Current => NotIdentified::NoTorqueCurrent,
            DriveKind::Foc => NotIdentified::UnitModel,
        };
        Self {
            trace,
            judged_against: Judge::Unit,
            nominal: Some(nominal),
            drive: a.drive,
            rows: a.rows,
            sample_time_s: a.sample_time_s,
            end_s: a.end_s,
            mismatch,
            health,
            windows_judged: None,
            residual_mean_a: None,
            residual_mean_z: None,
            residual_max_abs_z: None,
            knn: None,
            identification: Identification::absent(why),
            motions: Some(a.motions),
        }
    }
}
