//! The dashboard on a real pseudo-terminal, closed under it as a terminal window or an SSH
//! session closes: the process must end promptly and leave its recording complete.
#![cfg(all(feature = "dashboard", feature = "recording"))]

use std::os::fd::{FromRawFd, OwnedFd};
use std::os::unix::process::CommandExt;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A pty pair (master, slave) sized 80x24, or `None` on a machine without pseudo-terminals.
fn openpty() -> Option<(OwnedFd, OwnedFd)> {
    let (mut master, mut slave) = (0, 0);
    let size = libc::winsize { ws_row: 24, ws_col: 80, ws_xpixel: 0, ws_ypixel: 0 };
    // SAFETY: out-pointers to two ints and a valid winsize; no name buffer or termios.
    let rc = unsafe { libc::openpty(&mut master, &mut slave, std::ptr::null_mut(), std::ptr::null(), &size) };
    if rc != 0 {
        // A container without /dev/ptmx cannot host a terminal at all; say so loudly.
        eprintln!("SKIPPED: no pseudo-terminal here: {}", std::io::Error::last_os_error());
        return None;
    }
    // The master must not leak into the child, or closing it here would not hang the pty up.
    // SAFETY: fcntl on the descriptor just opened.
    unsafe { libc::fcntl(master, libc::F_SETFD, libc::FD_CLOEXEC) };
    // SAFETY: both descriptors were just opened and are owned by nobody else.
    Some(unsafe { (OwnedFd::from_raw_fd(master), OwnedFd::from_raw_fd(slave)) })
}

#[test]
fn closing_the_terminal_ends_the_dashboard_and_keeps_the_recording() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("session.rrd");
    let Some((master, slave)) = openpty() else { return };
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_ema-twin"));
    cmd.arg("tui").arg("--record").arg(&rrd);
    cmd.stdin(Stdio::from(slave.try_clone().unwrap()))
        .stdout(Stdio::from(slave.try_clone().unwrap()))
        .stderr(Stdio::from(slave));
    // SAFETY: only async-signal-safe calls between fork and exec: a new session whose
    // controlling terminal is the pty, as a terminal emulator sets up its shell.
    unsafe {
        cmd.pre_exec(|| {
            if libc::setsid() < 0 || libc::ioctl(0, libc::TIOCSCTTY, 0) < 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let mut child = cmd.spawn().unwrap();
    // Let it draw for two seconds, draining what it writes so that it never blocks on the pty
    // (non-blocking reads: a reader thread would hold the master open).
    // SAFETY: fcntl on a descriptor we own.
    unsafe {
        use std::os::fd::AsRawFd;
        let fd = master.as_raw_fd();
        libc::fcntl(fd, libc::F_SETFL, libc::fcntl(fd, libc::F_GETFL) | libc::O_NONBLOCK);
    }
    let mut term = std::fs::File::from(master);
    let mut buf = [0u8; 65536];
    let mut seen = 0usize;
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(2) {
        match std::io::Read::read(&mut term, &mut buf) {
            Ok(n) => seen += n,
            Err(_) => std::thread::sleep(Duration::from_millis(5)),
        }
    }
    assert!(seen > 1000, "the dashboard drew nothing ({seen} bytes)");
    assert!(child.try_wait().unwrap().is_none(), "the dashboard ended by itself");
    // Close the terminal: the only master descriptor goes, the kernel hangs the pty up.
    drop(term);
    let t0 = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if t0.elapsed() > Duration::from_secs(3) {
            let _ = child.kill();
            panic!("the dashboard outlived its terminal by 3 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    assert!(t0.elapsed() < Duration::from_millis(1500), "ended after {:?}", t0.elapsed());
    assert!(!status.success(), "a lost terminal is not a normal end: {status:?}");
    assert!(rrd.exists(), "the recording was not renamed into place");
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(left.len(), 1, "temporary files left: {left:?}");
    assert!(std::fs::metadata(&rrd).unwrap().len() > 1000);
}
