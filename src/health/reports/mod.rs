//! The results of `run` and `analyse`, as types: the command line prints them and `--json`
//! serialises them.

pub mod run_report;
pub mod trace_report;
