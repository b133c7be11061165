//! The health-state dataset of the paper's Table 3: many simulated actuators in known states on
//! the paper's cycle, one row of conditions and measured features per run.
//!
//! Composition (docs/dataset.md): a balanced design of cells (class x demand speed x load)
//! dealt to the runs in a seeded random order, so that a run's index says nothing about its
//! class. Within a cell the conditions are drawn from Table 3's ranges by a ChaCha8 stream of
//! the run's own (seed, stream = run index), together with the unit's own friction
//! coefficients (each within +-[`Design::unit_spread`] of nominal, [`UNIT_SPREAD`] by default)
//! and its sensor-noise seed; any row can be regenerated alone and the dataset does not depend
//! on the number of threads.
//!
//! The design and the draws are in `design.rs`, the rows and their CSV in `rows.rs`, the runs
//! in `run.rs`, a dataset split over machines in `shard.rs`, Parquet in `columnar.rs`.

#[cfg(feature = "parquet")]
mod columnar;
mod design;
mod rows;
mod run;
mod shard;

#[cfg(feature = "parquet")]
pub use columnar::{Metadata, read_parquet, write_batch, write_parquet};
pub use design::{
    DEFAULT_RUNS, DEFAULT_SEED, Design, ENVELOPE_RPM, JAM_SEVERITY, JamSite, MAX_UNIT_SPREAD, Measurement,
    PAPER_SPEEDS_RPM, RunCondition, Speeds, Subtype, UNIT_SPREAD, UnitFriction, condition, conditions,
};
pub use rows::{
    DEFAULT_DATASET_CSV, ENVELOPE_DATASET_CSV, ENVELOPE_RUNS, Row, default_dataset, envelope_dataset,
    read_csv, write_csv,
};
pub use run::{generate, generate_runs, setup, simulate};
pub use shard::{
    DesignRecord, MANIFEST_FORMAT, MANIFEST_VERSION, Manifest, Shard, build_name, coverage, sha256_hex,
};
