//! Signals that end a long command cleanly: the loop sees a flag and closes its outputs, and the
//! exit status is then 128 + the signal's number, what a shell shows for a process it killed.

use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// The signals a run ends on: interrupt, terminate, hang-up (a closed terminal or SSH session),
/// quit and the two user signals, whose default would kill the process mid-write.
pub const SIGNALS: [i32; 6] = [
    signal_hook::consts::SIGINT,
    signal_hook::consts::SIGTERM,
    signal_hook::consts::SIGHUP,
    signal_hook::consts::SIGQUIT,
    signal_hook::consts::SIGUSR1,
    signal_hook::consts::SIGUSR2,
];

/// The stop flag and the signal that set it.
pub struct Stop {
    flag: Arc<AtomicBool>,
    signal: Arc<AtomicUsize>,
}

impl Stop {
    /// Installs the handlers; call it before opening any output, so that no signal can arrive
    /// unhandled once there is something to clean up.
    pub fn install() -> std::io::Result<Self> {
        let stop = Self { flag: Arc::new(AtomicBool::new(false)), signal: Arc::new(AtomicUsize::new(0)) };
        for sig in SIGNALS {
            signal_hook::flag::register_usize(sig, Arc::clone(&stop.signal), sig as usize)?;
            signal_hook::flag::register(sig, Arc::clone(&stop.flag))?;
        }
        Ok(stop)
    }

    /// The flag the loops poll.
    pub fn flag(&self) -> &AtomicBool {
        &self.flag
    }

    /// Whether a signal has arrived.
    pub fn raised(&self) -> bool {
        self.flag.load(Ordering::Relaxed)
    }

    /// 128 + the number of the signal that arrived (130, SIGINT's, if none is known).
    fn status(&self) -> u8 {
        let sig = self.signal.load(Ordering::Relaxed);
        let sig = if sig == 0 { signal_hook::consts::SIGINT as usize } else { sig };
        (128 + sig).min(255) as u8
    }

    /// The exit status for the signal that arrived: 128 + its number.
    pub fn exit_code(&self) -> ExitCode {
        ExitCode::from(self.status())
    }

    /// For a command that does not poll the flag (dataset, figures, classify, monitor,
    /// reproduce, analyse, bench): a thread that, once a signal arrives, removes the temporary
    /// files of the outputs being written and ends the process with 128 + the signal, within
    /// 20 ms whatever the command is busy with. Outputs already in place stay.
    pub fn watchdog(self) {
        std::thread::spawn(move || {
            while !self.raised() {
                std::thread::sleep(std::time::Duration::from_millis(20));
            }
            // Held until the process is gone, so that no output is renamed into place after.
            let _held = crate::atomic::remove_pending();
            // No flush of stdout: the command may hold its lock.
            std::process::exit(i32::from(self.status()));
        });
    }
}
