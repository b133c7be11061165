//! How a command ends: its result, the exit status an error or a closed pipe gives, and the
//! watchdog that ends the commands which do not poll for signals.

use super::stop::Stop;
use std::io::Write;
use std::process::ExitCode;

/// What a command returns: its exit status, or the error that ended it.
pub type CmdResult = Result<ExitCode, Box<dyn std::error::Error>>;

/// Runs a command that does not poll for signals under a watchdog, installed before it opens
/// any output: a signal removes its temporary files and ends it (docs/robustness.md).
pub fn watched(command: impl FnOnce() -> CmdResult) -> CmdResult {
    Stop::install()?.watchdog();
    command()
}

/// The exit status of a command's `result`: its own, 141 for a reader that closed the pipe, 2
/// for an error (printed on stderr).
pub fn status(result: CmdResult) -> ExitCode {
    match result {
        Ok(code) => code,
        // A reader that closed the pipe early (`| head`) wanted no more: end quietly, with the
        // status a process killed by SIGPIPE would have.
        Err(e)
            if e.downcast_ref::<std::io::Error>()
                .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe) =>
        {
            ExitCode::from(128 + 13)
        }
        Err(e) => {
            // Not eprintln: with the terminal gone, a failed print must not become a panic.
            let _ = writeln!(std::io::stderr(), "error: {e}");
            ExitCode::from(2)
        }
    }
}
