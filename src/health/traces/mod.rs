//! Recorded or measured traces: the columns a stand or drive logs and their checks, the
//! motions of a trace, and a trace analysed against the paper actuator's model.

pub mod analyser;
pub mod motion;
pub mod stand;
