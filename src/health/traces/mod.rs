//! Recorded or measured traces: the columns a stand or drive logs and their checks, the
//! samples they give with the speeds derived from positions, the reader, the motions of a
//! trace, and a trace analysed against the paper actuator's model.

pub mod analyser;
pub mod derive;
pub mod layout;
pub mod motion;
pub mod stand;
