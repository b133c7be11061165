//! The dashboard on a real pseudo-terminal, closed under it as a terminal window or an SSH
//! session closes: the process must end promptly and leave its recording complete.
#![cfg(all(feature = "dashboard", feature = "recording"))]

use std::os::fd::{FromRawFd, OwnedFd};
use std::os::unix::process::CommandExt;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod common;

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

/// `ema-twin tui ARGS` with the pty's slave as its standard streams.
fn dashboard_on(slave: OwnedFd, args: &[&std::ffi::OsStr]) -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_ema-twin"));
    cmd.arg("tui").args(args);
    cmd.stdin(Stdio::from(slave.try_clone().unwrap()))
        .stdout(Stdio::from(slave.try_clone().unwrap()))
        .stderr(Stdio::from(slave));
    cmd
}

/// Starts `cmd` in a session of its own whose controlling terminal is the pty on its standard
/// input, as a terminal emulator starts its shell.
fn in_own_session(cmd: &mut Command) {
    // SAFETY: only async-signal-safe calls between fork and exec.
    unsafe {
        cmd.pre_exec(|| {
            if libc::setsid() < 0 || libc::ioctl(0, libc::TIOCSCTTY, 0) < 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
}

#[test]
fn closing_the_terminal_ends_the_dashboard_and_keeps_the_recording() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("session.rrd");
    let Some((master, slave)) = openpty() else { return };
    let mut cmd = dashboard_on(slave, &["--record".as_ref(), rrd.as_os_str()]);
    in_own_session(&mut cmd);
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

/// The scheduler's state letter of process `pid` (`T` when stopped), from /proc.
fn proc_state(pid: i32) -> Option<char> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    stat.rsplit_once(") ")?.1.chars().next()
}

/// Whether the terminal of `fd` is in canonical mode with echo: as a shell leaves it.
fn cooked(fd: i32) -> bool {
    // SAFETY: a zeroed termios is a valid out-parameter for tcgetattr.
    let mut t: libc::termios = unsafe { std::mem::zeroed() };
    // SAFETY: `fd` is an open terminal descriptor owned by the caller.
    assert_eq!(unsafe { libc::tcgetattr(fd, &mut t) }, 0);
    t.c_lflag & libc::ICANON != 0 && t.c_lflag & libc::ECHO != 0
}

#[test]
fn ctrl_z_and_sigtstp_suspend_with_the_terminal_restored_and_fg_brings_the_dashboard_back() {
    use std::os::fd::AsRawFd;
    if proc_state(std::process::id() as i32).is_none() {
        eprintln!("SKIPPED: no /proc to see a process stop");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let Some((master, slave)) = openpty() else { return };
    let probe = slave.try_clone().unwrap();
    let mut cmd = dashboard_on(slave, &[]);
    cmd.current_dir(dir.path());
    // A stop only stops a process whose group has a parent in its session (the kernel discards
    // SIGTSTP in an orphaned group), so this sets up what a shell does: a session leader that
    // holds the terminal and waits, and the dashboard in a foreground group of its own.
    // SAFETY: only async-signal-safe calls between fork and exec (setsid, ioctl, pipe, fork,
    // setpgid, tcsetpgrp, read, write, close, waitpid, _exit).
    unsafe {
        cmd.pre_exec(|| {
            if libc::setsid() < 0 || libc::ioctl(0, libc::TIOCSCTTY, 0) < 0 {
                return Err(std::io::Error::last_os_error());
            }
            let mut go = [0; 2];
            if libc::pipe(go.as_mut_ptr()) < 0 {
                return Err(std::io::Error::last_os_error());
            }
            let pid = libc::fork();
            if pid < 0 {
                return Err(std::io::Error::last_os_error());
            }
            if pid == 0 {
                // The dashboard: in its own group, once that group holds the terminal.
                libc::setpgid(0, 0);
                libc::close(go[1]);
                let mut b = 0u8;
                libc::read(go[0], (&raw mut b).cast(), 1);
                libc::close(go[0]);
                return Ok(());
            }
            // The shell: every descriptor but the terminal closed (the pty master and the
            // spawn's status pipe among them), then it waits without seeing stops.
            libc::setpgid(pid, pid);
            libc::tcsetpgrp(0, pid);
            libc::write(go[1], b"g".as_ptr().cast(), 1);
            for fd in 1..1024 {
                libc::close(fd);
            }
            loop {
                let mut st = 0;
                let r = libc::waitpid(pid, &mut st, 0);
                if r == pid && libc::WIFEXITED(st) {
                    libc::_exit(libc::WEXITSTATUS(st));
                }
                if r == pid && libc::WIFSIGNALED(st) {
                    libc::_exit(128 + libc::WTERMSIG(st));
                }
                if r < 0 && *libc::__errno_location() != libc::EINTR {
                    libc::_exit(127);
                }
            }
        });
    }
    let mut shell = cmd.spawn().unwrap();
    let fd = master.as_raw_fd();
    // SAFETY: fcntl and tcgetpgrp on the master we own; the foreground group of a pty is read
    // on its master.
    let pid = unsafe {
        libc::fcntl(fd, libc::F_SETFL, libc::fcntl(fd, libc::F_GETFL) | libc::O_NONBLOCK);
        libc::tcgetpgrp(fd)
    };
    assert!(pid > 0 && pid != shell.id() as i32, "the dashboard's group holds the terminal");
    let term = std::fs::File::from(master);
    let mut seen: Vec<u8> = Vec::new();
    // Drains the terminal for up to `limit`, until `done` holds.
    let pump = |seen: &mut Vec<u8>, limit: Duration, done: &dyn Fn(&[u8]) -> bool| {
        let start = Instant::now();
        let mut buf = [0u8; 65536];
        while start.elapsed() < limit && !done(seen) {
            match std::io::Read::read(&mut &term, &mut buf) {
                Ok(n) => seen.extend_from_slice(&buf[..n]),
                Err(_) => std::thread::sleep(Duration::from_millis(5)),
            }
        }
        done(seen)
    };
    let never = |_: &[u8]| false;
    pump(&mut seen, Duration::from_millis(1500), &never);
    assert!(seen.len() > 1000, "the dashboard drew nothing ({} bytes)", seen.len());
    assert!(!cooked(probe.as_raw_fd()), "the dashboard runs in raw mode");
    let contains = |hay: &[u8], needle: &[u8]| hay.windows(needle.len()).any(|w| w == needle);
    const LEAVE_ALT: &[u8] = b"\x1b[?1049l";
    const ENTER_ALT: &[u8] = b"\x1b[?1049h";
    for (how, stop) in [("Ctrl-Z", true), ("kill -TSTP", false)] {
        seen.clear();
        if stop {
            std::io::Write::write_all(&mut &term, b"\x1a").unwrap();
        } else {
            // SAFETY: a signal to the child we spawned.
            unsafe { libc::kill(pid, libc::SIGTSTP) };
        }
        let stopped = pump(&mut seen, Duration::from_secs(5), &|_| proc_state(pid) == Some('T'));
        assert!(stopped, "{how}: the dashboard did not stop ({:?})", proc_state(pid));
        // What it wrote before it stopped may still wait in the pty.
        pump(&mut seen, Duration::from_secs(1), &|s| contains(s, LEAVE_ALT));
        assert!(contains(&seen, LEAVE_ALT), "{how}: the screen was not given back");
        assert!(cooked(probe.as_raw_fd()), "{how}: stopped with the terminal still raw");
        // What `fg` does once the group has the terminal: continue it.
        seen.clear();
        // SAFETY: a signal to the child we spawned.
        unsafe { libc::kill(pid, libc::SIGCONT) };
        let back = pump(&mut seen, Duration::from_secs(5), &|s| contains(s, ENTER_ALT) && s.len() > 1000);
        assert!(back, "{how}: no redraw after fg ({} bytes)", seen.len());
        assert!(proc_state(pid) != Some('T') && !cooked(probe.as_raw_fd()), "{how}: raw mode not back");
    }
    std::io::Write::write_all(&mut &term, b"q").unwrap();
    let t0 = Instant::now();
    let status = loop {
        pump(&mut seen, Duration::from_millis(20), &never);
        if let Some(s) = shell.try_wait().unwrap() {
            break s;
        }
        if t0.elapsed() > Duration::from_secs(5) {
            // SAFETY: signals to the children we spawned.
            unsafe { libc::kill(pid, libc::SIGKILL) };
            let _ = shell.kill();
            panic!("q did not end the dashboard after a suspend");
        }
    };
    assert!(status.success(), "{status:?}");
    assert!(cooked(probe.as_raw_fd()), "the terminal was left raw");
}

#[test]
fn q_ends_a_dashboard_streaming_to_a_viewer_that_stopped_reading() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("live.rrd");
    let Some((master, slave)) = openpty() else { return };
    let url = common::silent_viewer(true);
    let mut cmd =
        dashboard_on(slave, &["--record".as_ref(), rrd.as_os_str(), "--connect".as_ref(), url.as_ref()]);
    in_own_session(&mut cmd);
    let mut child = cmd.spawn().unwrap();
    let term = std::fs::File::from(master);
    // SAFETY: fcntl on a descriptor we own.
    unsafe {
        use std::os::fd::AsRawFd;
        let fd = term.as_raw_fd();
        libc::fcntl(fd, libc::F_SETFL, libc::fcntl(fd, libc::F_GETFL) | libc::O_NONBLOCK);
    }
    let drain = |limit: Duration| {
        let (start, mut buf) = (Instant::now(), [0u8; 4096]);
        while start.elapsed() < limit {
            if std::io::Read::read(&mut &term, &mut buf).is_err() {
                std::thread::sleep(Duration::from_millis(5));
            }
        }
    };
    drain(Duration::from_secs(2));
    assert!(child.try_wait().unwrap().is_none(), "the dashboard ended by itself");
    std::io::Write::write_all(&mut &term, b"q").unwrap();
    let t0 = Instant::now();
    let status = loop {
        drain(Duration::from_millis(20));
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if t0.elapsed() > Duration::from_secs(10) {
            let _ = child.kill();
            panic!("q did not end a dashboard whose viewer stopped reading");
        }
    };
    assert!(t0.elapsed() < Duration::from_secs(7), "ended {:?} after q", t0.elapsed());
    assert!(!status.success(), "the viewer's failure is reported: {status:?}");
    assert!(std::fs::metadata(&rrd).unwrap().len() > 1000, "the recording was not committed");
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(left.len(), 1, "temporary files left: {left:?}");
}
