//! What `run` says of a scenario: its summary, the friction identified from what the drive
//! measured, and the health pipeline's verdict; the type `run --json` serialises and `run`
//! prints.

use crate::analysis::summary::Summary;
use crate::health::features::extractor::Identification;
use crate::health::monitor::report::HealthReport;
use serde::Serialize;

/// One scenario run.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    /// The scenario's name.
    pub scenario: String,
    /// Peaks, alarms and the run's extent.
    #[serde(flatten)]
    pub summary: Summary,
    /// Friction and efficiency identified from the whole run, or why not.
    pub identification: Identification,
    /// The verdict at the end and what the monitor saw.
    pub health: HealthReport,
}
