//! Recording runs and dashboard sessions as Rerun traces: a `.rrd` file, a live viewer, or both.
//!
//! The options and errors are `options.rs`; the recorder is Rerun's ([`layout`] says what a file
//! holds, docs/recording.md how it is written) when the `recording` feature is on, and a
//! recorder that refuses to start, saying how to get one, when it is off.

#[cfg(feature = "recording")]
mod buffer;
#[cfg(not(feature = "recording"))]
mod disabled;
#[cfg(feature = "recording")]
pub mod layout;
mod options;
#[cfg(feature = "recording")]
mod part;
#[cfg(feature = "recording")]
mod recorder;
#[cfg(feature = "recording")]
mod viewer;

#[cfg(not(feature = "recording"))]
pub use disabled::{Closed, Recorder};
#[cfg(feature = "recording")]
pub use recorder::{Closed, MAX_ROWS, Recorder, recording_name};

pub use options::{DEFAULT_EVERY, DEFAULT_VIEWER, RecordError, RecordOptions, TIMELINE};
