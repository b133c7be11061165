//! Hostile outputs, closed streams, oversized inputs and odd files: each gets a clear
//! refusal and a non-zero exit, never a panic, a hang or a clobbered file.

use std::path::Path;
use std::process::{Command, Output, Stdio};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ema-twin"))
}

const SCENARIO: &str = "[profile]\nkind = \"trapezoid\"\nspeed_rpm = 500\nstart_s = 0.2\ndecel_start_s = 1.5\nduration_s = 2.0\n\n\
    [[expect]]\nsignal = \"speed_rpm\"\nat_s = 1.9\nvalue = 0\ntolerance = 600\n";

fn run(args: &[&std::ffi::OsStr], dir: &Path) -> Output {
    bin().args(args).current_dir(dir).stdout(Stdio::piped()).stderr(Stdio::piped()).output().unwrap()
}

fn refused(out: &Output, says: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains(says), "expected {says:?} in: {err}");
}

#[test]
fn outputs_never_clobber_inputs_links_devices_or_each_other() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("s.toml"), SCENARIO).unwrap();
    let os = std::ffi::OsStr::new;
    refused(&run(&[os("run"), os("s.toml"), os("--csv"), os("s.toml")], d), "is the input s.toml");
    refused(&run(&[os("run"), os("s.toml"), os("--record"), os("./s.toml")], d), "is the input");
    refused(&run(&[os("check"), os("s.toml"), os("--junit"), os("s.toml")], d), "is the input");
    refused(
        &run(&[os("run"), os("s.toml"), os("--csv"), os("o"), os("--record"), os("o")], d),
        "name the same file",
    );
    std::os::unix::fs::symlink("s.toml", d.join("link.csv")).unwrap();
    refused(&run(&[os("run"), os("s.toml"), os("--csv"), os("link.csv")], d), "a symbolic link");
    refused(&run(&[os("run"), os("s.toml"), os("--csv"), os("/dev/null")], d), "a device, FIFO or socket");
    std::fs::create_dir(d.join("folder")).unwrap();
    refused(&run(&[os("run"), os("s.toml"), os("--record"), os("folder")], d), "a folder");
    // Nothing was touched: the scenario, the link and the folder are as they were.
    assert_eq!(std::fs::read_to_string(d.join("s.toml")).unwrap(), SCENARIO);
    assert!(std::fs::symlink_metadata(d.join("link.csv")).unwrap().file_type().is_symlink());
    let mut names: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["folder", "link.csv", "s.toml"]);
    // A regular target is replaced and keeps its permissions.
    use std::os::unix::fs::PermissionsExt;
    std::fs::write(d.join("o.csv"), "old").unwrap();
    std::fs::set_permissions(d.join("o.csv"), std::fs::Permissions::from_mode(0o600)).unwrap();
    let out = run(&[os("run"), os("s.toml"), os("--csv"), os("o.csv")], d);
    assert!(out.status.success(), "{out:?}");
    let m = std::fs::metadata(d.join("o.csv")).unwrap();
    assert_eq!(m.permissions().mode() & 0o777, 0o600);
    assert!(m.len() > 1000);
}

#[test]
fn a_full_or_closed_stdout_is_an_error_or_a_quiet_end_never_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
    let out = bin()
        .args(["dataset", "--runs", "12", "--out", "d.csv"])
        .current_dir(d)
        .stdout(full)
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    assert!(String::from_utf8_lossy(&out.stderr).contains("No space left"), "{out:?}");
    // A reader that leaves early: the pipe's read end is closed before the output comes.
    let mut child = bin()
        .args(["classify", "--data", concat!(env!("CARGO_MANIFEST_DIR"), "/assets/dataset.csv")])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(141), "ends as SIGPIPE would: {out:?}");
    assert!(out.stderr.is_empty(), "quietly: {}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn oversized_and_unending_inputs_are_refused_by_their_limit() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let os = std::ffi::OsStr::new;
    refused(&run(&[os("run"), os("/dev/zero")], d), "not a regular file");
    // A valid 12-point cycle of 0.11 s repeated 100 000 times: 1.1 million points in 3 hours.
    let pts: Vec<String> = (0..12)
        .map(|k| format!("[{:.2}, {}.0]", 0.01 * f64::from(k), if k % 11 == 0 { 0 } else { 10 }))
        .collect();
    std::fs::write(
        d.join("rep.toml"),
        format!("[profile]\nkind = \"points\"\npoints = [{}]\nrepeat = 100000\n", pts.join(", ")),
    )
    .unwrap();
    refused(&run(&[os("run"), os("rep.toml")], d), "profile points in all");
    // 17 MiB of comment.
    let big = format!("# {}\n{SCENARIO}", "x".repeat(17 << 20));
    std::fs::write(d.join("big.toml"), big).unwrap();
    refused(&run(&[os("run"), os("big.toml")], d), "larger than a scenario file may be");
    let out = run(&[os("check"), os("--jobs"), os("100000"), os("rep.toml")], d);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not in 0..=256"), "{out:?}");
}

#[test]
fn check_skips_fifos_and_linked_folders_instead_of_hanging_or_looping() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("lib")).unwrap();
    std::fs::write(d.join("lib/s.toml"), SCENARIO).unwrap();
    std::os::unix::fs::symlink("..", d.join("lib/up")).unwrap();
    std::os::unix::fs::symlink(".", d.join("lib/self")).unwrap();
    let fifo = d.join("lib/pipe.toml");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let out = run(&[std::ffi::OsStr::new("check"), std::ffi::OsStr::new("lib")], d);
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{stdout}{stderr}");
    assert!(stdout.contains("1 scenarios run"), "the one file, once: {stdout}");
    assert!(stderr.contains("pipe.toml: not a regular file"), "{stderr}");
    assert!(stderr.contains("self: a symbolic link"), "{stderr}");
}

#[test]
fn classify_refuses_a_non_finite_feature_with_its_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let shipped =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/dataset.csv")).unwrap();
    let header: Vec<&str> = shipped.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "peak_iq_steady_a").unwrap();
    for bad in ["inf", "-inf", "NaN"] {
        let mut lines: Vec<String> = shipped.lines().map(str::to_string).collect();
        let mut cells: Vec<String> = lines[7].split(',').map(str::to_string).collect();
        cells[col] = bad.to_string();
        lines[7] = cells.join(",");
        std::fs::write(d.join("bad.csv"), lines.join("\n") + "\n").unwrap();
        let out = bin()
            .args(["classify", "--data", "bad.csv", "--plots", "plots"])
            .current_dir(d)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .output()
            .unwrap();
        refused(&out, &format!("line 8, column peak_iq_steady_a: {bad} is not a finite number"));
        assert!(!d.join("plots").exists(), "no plots from refused data");
    }
}

#[test]
fn scenario_mistakes_get_exact_printable_messages() {
    use ema_twin::scenario::Scenario;
    let msg = |src: &str| Scenario::parse(src, Path::new("m.toml")).unwrap_err().to_string();
    let base = "[profile]\nkind = \"trapezoid\"\nspeed_rpm = 100\n";
    // A value the fault kind does not take.
    let e = msg(&format!(
        "{base}[[faults]]\nkind = \"efficiency_drop\"\ndrop_pct = 5\ncontact = \"nut\"\nat_s = 2\n"
    ));
    assert_eq!(
        e,
        "m.toml:7: field `faults[0].contact`: does not apply to kind = \"efficiency_drop\" (it takes drop_pct)"
    );
    let e = msg(&format!("{base}[[faults]]\nkind = \"seizure\"\nseverity = 1\nat_s = 2\n"));
    assert!(e.contains("does not apply to kind = \"seizure\" (it takes no value)"), "{e}");
    // Duplicate keys are named.
    assert_eq!(
        msg(&format!("{base}speed_rpm = 200\n")),
        "m.toml:4: duplicate key `speed_rpm`: each key once per table"
    );
    // No Rust type names.
    let e = msg(&format!("[params.drive]\nsample_rate_hz = \"fast\"\n{base}"));
    assert!(e.ends_with("invalid type: string \"fast\", expected a number"), "{e}");
    // A type error inside [profile] names its field and line.
    assert_eq!(
        msg("[profile]\nkind = \"trapezoid\"\nspeed_rpm = \"fast\"\n"),
        "m.toml:3: field `profile.speed_rpm`: invalid type: string \"fast\", expected a number"
    );
    let e = msg("name = \"x\"\n\n[profile]\nkind = \"points\"\npoints = [[0, 0], [1, \"a\"]]\n");
    assert!(e.starts_with("m.toml:5: field `profile.points"), "{e}");
    // So does one in a fault, an expectation or a plain table, and at the top level.
    let t = "[profile]\nkind = \"trapezoid\"\nspeed_rpm = 100\n";
    assert_eq!(
        msg(&format!(
            "{t}[[faults]]\nkind = \"jam\"\nseverity = 1\nat_s = 1\n[[faults]]\nkind = \"coulomb\"\nfactor = \"x\"\n"
        )),
        "m.toml:10: field `faults[1].factor`: invalid type: string \"x\", expected a number"
    );
    assert_eq!(
        msg(&format!("{t}[[faults]]\nkind = \"jam\"\nseverity = 1\n")),
        "m.toml:4: field `faults[0]`: missing field `at_s`"
    );
    assert_eq!(
        msg(&format!("{t}[[expect]]\nsignal = \"iq_a\"\nmax = true\n")),
        "m.toml:6: field `expect[0].max`: invalid type: boolean `true`, expected a number"
    );
    assert_eq!(
        msg(&format!("seed = -1\n{t}")),
        "m.toml:1: field `seed`: invalid value: integer `-1`, expected a whole number"
    );
    assert_eq!(
        msg(&format!("{t}[sensors]\nmodel = 3\n")),
        "m.toml:5: field `sensors.model`: invalid type: integer `3`, expected a string"
    );
    let e = msg(
        "[profile]\nkind = \"position_sine\"\noffset_mm = 100\namplitude_mm = 10\nfrequency_hz = 1\ncycles = 2\nstroke = 3\n",
    );
    assert_eq!(
        e,
        "m.toml:7: field `profile.stroke`: unknown field `stroke`, expected one of `offset_mm`, `amplitude_mm`, `frequency_hz`, `cycles`, `start_s`, `hold_s`, `bandwidth_rad_s`, `max_speed_rpm`, `max_accel_rpm_per_s`"
    );
    // Control characters from the file are escaped, never sent to the terminal.
    let e = msg("[profile]\nkind = \"trapezoid\"\nspeed_rpm = 100\nstart_s = \"\\u001b[31m\\u0007\"\n");
    assert!(!e.chars().any(char::is_control) && e.contains("\\u{1b}[31m\\u{7}"), "{e:?}");
    // A 5000-character value is cut in the middle, keeping what was expected.
    let e = msg(&format!("[profile]\nkind = \"t{}\"\nspeed_rpm = 100\n", "x".repeat(5000)));
    assert!(
        e.len() < 420 && e.contains("characters left out") && e.contains("expected one of `trapezoid`"),
        "{e}"
    );
    // A run far beyond hours of wall time needs to be asked for.
    let day = "[params.drive]\nsample_rate_hz = 1000000\nsubsteps = 100\n[profile]\nkind = \"trapezoid\"\nspeed_rpm = 100\nduration_s = 86400\n";
    assert!(msg(day).contains("8.64e12 integration steps"), "{}", msg(day));
    assert!(Scenario::parse(&format!("{day}[output]\nlong_run = true\n"), Path::new("m.toml")).is_ok());
}

#[cfg(feature = "recording")]
#[test]
fn an_explicit_recording_survives_rerun_off_and_names_its_time_in_short_form() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // 0.6144 s: a duration whose f64 sum prints with 16 digits unless shortened.
    std::fs::write(
        d.join("s.toml"),
        SCENARIO
            .replace("decel_start_s = 1.5\nduration_s = 2.0", "decel_start_s = 0.5\nduration_s = 0.6144")
            .replace("at_s = 1.9", "at_s = 0.6"),
    )
    .unwrap();
    let out = bin()
        .args(["run", "s.toml", "--record", "r.rrd"])
        .env("RERUN", "off")
        .current_dir(d)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("recorded 0.614 s to r.rrd"), "{err}");
    assert!(std::fs::metadata(d.join("r.rrd")).unwrap().len() > 1000);
}

#[test]
fn a_malformed_source_date_epoch_is_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("s.toml"), SCENARIO).unwrap();
    for bad in ["yesterday", "-5", "1e9"] {
        let out = bin()
            .args(["run", "s.toml", "--record", "r.rrd", "--csv", "c.csv"])
            .env("SOURCE_DATE_EPOCH", bad)
            .current_dir(d)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .output()
            .unwrap();
        refused(&out, &format!("SOURCE_DATE_EPOCH = \"{bad}\" is not whole seconds"));
        let names: Vec<_> = std::fs::read_dir(d).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names.len(), 1, "{names:?}");
    }
}

/// The pids the next processes are likely to get, from the kernel's last one (Linux).
#[cfg(feature = "recording")]
fn next_pids(n: u32) -> Option<std::ops::Range<u32>> {
    let last: u32 = std::fs::read_to_string("/proc/sys/kernel/ns_last_pid").ok()?.trim().parse().ok()?;
    Some(last + 1..last + 1 + n)
}

#[cfg(feature = "recording")]
#[test]
fn a_recording_never_writes_through_a_planted_link_or_file() {
    use std::os::unix::fs::PermissionsExt;
    let Some(pids) = next_pids(400) else {
        eprintln!("SKIPPED: no /proc/sys/kernel/ns_last_pid to guess the next pids");
        return;
    };
    for plant_links in [true, false] {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        std::fs::write(d.join("s.toml"), SCENARIO).unwrap();
        std::fs::write(d.join("victim"), "not a recording").unwrap();
        // What a pid-named temporary file (`.NAME.part-PID`) would have opened: a link to a file
        // of someone else's, or a read-only file, at each of the next pids' names.
        let planted: Vec<_> = pids.clone().map(|pid| d.join(format!(".t.rrd.part-{pid}"))).collect();
        for p in &planted {
            if plant_links {
                std::os::unix::fs::symlink(d.join("victim"), p).unwrap();
            } else {
                std::fs::write(p, "planted").unwrap();
                std::fs::set_permissions(p, std::fs::Permissions::from_mode(0o444)).unwrap();
            }
        }
        let os = std::ffi::OsStr::new;
        let out = run(&[os("run"), os("s.toml"), os("--record"), os("t.rrd")], d);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        assert_eq!(std::fs::read_to_string(d.join("victim")).unwrap(), "not a recording");
        for p in &planted {
            let m = std::fs::symlink_metadata(p).unwrap();
            assert_eq!(m.file_type().is_symlink(), plant_links, "{} replaced", p.display());
            if !plant_links {
                assert_eq!(std::fs::read_to_string(p).unwrap(), "planted", "{} written", p.display());
            }
        }
        let rrd = std::fs::symlink_metadata(d.join("t.rrd")).unwrap();
        assert!(rrd.is_file() && rrd.len() > 1000, "{rrd:?}");
        assert_eq!(rrd.permissions().mode() & 0o777, 0o644);
        let entries = std::fs::read_dir(d).unwrap().count();
        assert_eq!(entries, planted.len() + 3, "a temporary file or folder was left");
    }
}

/// Runs `ema-twin ARGS` in `dir` with its files limited to `limit` bytes (RLIMIT_FSIZE, with
/// SIGXFSZ ignored so that a write past it fails as on a full disk instead of killing).
#[cfg(feature = "recording")]
fn run_with_file_limit(args: &[&str], dir: &Path, limit: u64) -> Output {
    use std::os::unix::process::CommandExt;
    let mut cmd = bin();
    cmd.args(args).current_dir(dir);
    // SAFETY: setrlimit and signal are async-signal-safe.
    unsafe {
        cmd.pre_exec(move || {
            let lim = libc::rlimit { rlim_cur: limit, rlim_max: limit };
            libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
            if libc::setrlimit(libc::RLIMIT_FSIZE, &lim) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    cmd.stdout(Stdio::piped()).stderr(Stdio::piped()).output().unwrap()
}

#[cfg(feature = "recording")]
#[test]
fn a_recording_that_cannot_be_written_says_why_and_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper_3000rpm.toml");
    let scenario = scenario.to_str().unwrap();
    // The 20 s cycle's file is about 1.4 MB: a 200 kB limit stops the writer mid-run.
    let out = run_with_file_limit(&["run", scenario, "--record", "t.rrd"], d, 200_000);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("t.rrd") && err.contains("File too large"), "the cause is named: {err}");
    assert_eq!(std::fs::read_dir(d).unwrap().count(), 0, "something was left");

    // A real full disk, where this machine lets the test mount one (root, or it says so).
    let mnt = d.join("small");
    std::fs::create_dir(&mnt).unwrap();
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=512k", "tmpfs"])
        .arg(&mnt)
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        eprintln!("SKIPPED the full-disk half: cannot mount a small tmpfs here (needs root)");
        return;
    }
    struct Unmount<'a>(&'a Path);
    impl Drop for Unmount<'_> {
        fn drop(&mut self) {
            let _ = Command::new("umount").arg(self.0).status();
        }
    }
    let _unmount = Unmount(&mnt);
    let target = mnt.join("t.rrd");
    let os = std::ffi::OsStr::new;
    // Filling during the run, then full from the start.
    for prefill in [false, true] {
        if prefill {
            let mut f = std::fs::File::create(mnt.join("filler")).unwrap();
            while std::io::Write::write_all(&mut f, &[0u8; 4096]).is_ok() {}
        }
        let out = run(&[os("run"), os(scenario), os("--record"), target.as_os_str()], d);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "prefill {prefill}: {err}");
        assert!(err.contains("is full"), "prefill {prefill}: the full disk is named: {err}");
        let left: Vec<_> = std::fs::read_dir(&mnt).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(left.len(), usize::from(prefill), "prefill {prefill}: left {left:?}");
    }
}

/// The highest resident size of process `pid` so far, kB.
#[cfg(feature = "recording")]
fn peak_rss_kb(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

#[cfg(feature = "recording")]
#[test]
fn a_recording_whose_writer_lags_holds_a_bounded_backlog() {
    use std::os::unix::process::CommandExt;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // 60 s at the full 10 kHz with noisy sensors: 600 000 rows, about 80 MB to compress.
    let scenario = "[profile]\nkind = \"trapezoid\"\nspeed_rpm = 1500\nstart_s = 1\ndecel_start_s = 59\n\
        duration_s = 60\n\n[sensors]\nmodel = \"realistic\"\n";
    std::fs::write(d.join("s.toml"), scenario).unwrap();
    let mut cmd = bin();
    cmd.args(["run", "s.toml", "--record", "t.rrd", "--record-every", "1"]).current_dir(d);
    cmd.stdout(Stdio::null()).stderr(Stdio::piped());
    // One core for the twin and the SDK's writer, and the writer (reniced below) gets a sliver
    // of it: a writer far slower than the twin, as a slow disk makes it, on any machine.
    // SAFETY: sched_setaffinity is async-signal-safe.
    unsafe {
        cmd.pre_exec(|| {
            let mut set: libc::cpu_set_t = std::mem::zeroed();
            libc::CPU_SET(0, &mut set);
            if libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let mut child = cmd.spawn().unwrap();
    let pid = child.id();
    let started = std::time::Instant::now();
    let mut reniced = false;
    let mut peak = 0;
    while child.try_wait().unwrap().is_none() {
        if !reniced && let Ok(tasks) = std::fs::read_dir(format!("/proc/{pid}/task")) {
            for t in tasks.flatten() {
                let comm = std::fs::read_to_string(t.path().join("comm")).unwrap_or_default();
                if comm.trim() == "file_writer"
                    && let Ok(tid) = t.file_name().to_string_lossy().parse::<libc::id_t>()
                {
                    // SAFETY: a plain system call on a thread of our child.
                    reniced = unsafe { libc::setpriority(libc::PRIO_PROCESS, tid, 19) } == 0;
                }
            }
        }
        peak = peak.max(peak_rss_kb(pid).unwrap_or(0));
        assert!(started.elapsed().as_secs() < 300, "the run did not end");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(reniced, "the SDK's writer thread was not found by its name");
    assert!(d.join("t.rrd").metadata().unwrap().len() > 40_000_000);
    // The twin alone peaks near 20 MB; an unbounded queue holds most of the 80 MB.
    assert!(peak < 50_000, "peak resident size {peak} kB");
}

#[test]
fn a_full_stderr_never_panics_a_command_or_changes_its_status() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("s.toml"), SCENARIO).unwrap();
    std::fs::write(
        d.join("long.toml"),
        "[profile]\nkind = \"trapezoid\"\nspeed_rpm = 500\nduration_s = 3600\n",
    )
    .unwrap();
    let full = || Stdio::from(std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap());
    let status = |args: &[&str]| {
        let out = bin().args(args).current_dir(d).stdout(Stdio::null()).stderr(full()).output().unwrap();
        out.status.code()
    };
    // Its notes, progress and errors all go to stderr; none of them may turn into a panic (101).
    #[cfg(feature = "recording")]
    {
        assert_eq!(status(&["run", "s.toml", "--record", "t.rrd"]), Some(0));
        assert!(d.join("t.rrd").is_file());
    }
    assert_eq!(status(&["monitor", "--runs", "9"]), Some(0));
    assert_eq!(status(&["run", "missing.toml"]), Some(2));
    // Interrupted: the note that it was is lost, the status is still 128 + SIGTERM.
    let mut child =
        bin().args(["run", "long.toml"]).current_dir(d).stdout(Stdio::null()).stderr(full()).spawn().unwrap();
    std::thread::sleep(std::time::Duration::from_millis(500));
    // SAFETY: a signal to the child we spawned.
    unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
    assert_eq!(child.wait().unwrap().code(), Some(143));
}

#[test]
fn a_thread_count_from_the_environment_is_bounded_like_jobs() {
    let dir = tempfile::tempdir().unwrap();
    for bad in ["5000", "-1", "many", "1e3"] {
        let out = bin()
            .args(["dataset", "--runs", "3", "--out", "d.csv"])
            .env("RAYON_NUM_THREADS", bad)
            .current_dir(dir.path())
            .output()
            .unwrap();
        refused(
            &out,
            &format!("RAYON_NUM_THREADS = \"{bad}\": the worker threads must be a whole number from 0"),
        );
        assert!(!dir.path().join("d.csv").exists());
    }
    let out = bin()
        .args(["dataset", "--runs", "3", "--out", "d.csv"])
        .env("RAYON_NUM_THREADS", "2")
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn traces_datasets_and_stdout_failures_say_what_is_wrong_and_where() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let os = std::ffi::OsStr::new;
    let cases = [
        (
            "semi.csv",
            "time_s;iq_a;speed_rpm\n0;0;0\n",
            "the header \"time_s;iq_a;speed_rpm\" is separated by ';'",
        ),
        (
            "tabs.csv",
            "time_s\tiq_a\tspeed_rpm\n0\t0\t0\n",
            "is separated by tabs; traces are comma-separated",
        ),
        ("note.csv", "# rig 3\ntime_s,iq_a,speed_rpm\n0,0,0\n", "the first line, \"# rig 3\", is a comment"),
        ("other.csv", "foo,bar\n1,2\n", "missing column time_s (the header has foo, bar)"),
    ];
    for (file, text, says) in cases {
        std::fs::write(d.join(file), text).unwrap();
        refused(&run(&[os("analyse"), os(file)], d), &format!("{file}: missing column time_s"));
        refused(&run(&[os("analyse"), os(file)], d), says);
    }
    let header = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/dataset.csv")).unwrap();
    std::fs::write(d.join("empty.csv"), format!("{}\n", header.lines().next().unwrap())).unwrap();
    refused(&run(&[os("classify"), os("--data"), os("empty.csv")], d), "empty.csv: the dataset has no rows");
    let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
    let out = bin().arg("reproduce").current_dir(d).stdout(full).stderr(Stdio::piped()).output().unwrap();
    refused(&out, "cannot write to standard output: No space left on device");
}

#[test]
fn ambiguous_columns_flags_and_absurd_features_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let os = std::ffi::OsStr::new;
    let cases = [
        (
            "twice.csv",
            "time_s,iq_a,speed_rpm,iq_a\n0,0,0,1\n0.001,0,0,1\n",
            "column iq_a appears 2 times (columns 2, 4)",
        ),
        (
            "times.csv",
            "time_s,iq_a,time_s,speed_rpm\n0,0,0,0\n",
            "column time_s appears 2 times (columns 1, 3)",
        ),
        (
            "half.csv",
            "time_s,iq_a,speed_rpm,current_limited\n0,0,0,0\n0.001,0,0,0.5\n",
            "line 3: field current_limited: 0.5 is neither 0 nor 1",
        ),
        (
            "angles.csv",
            "time_s,ia_a,ib_a,theta_e_rad,theta_e_deg,speed_rpm\n0,0,0,0,0,0\n",
            "both theta_e_rad and theta_e_deg",
        ),
    ];
    for (file, text, says) in cases {
        std::fs::write(d.join(file), text).unwrap();
        refused(&run(&[os("analyse"), os(file)], d), says);
    }
    let data = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/dataset.csv")).unwrap();
    let mut lines: Vec<String> = data.lines().take(30).map(str::to_string).collect();
    let col = lines[0].split(',').position(|c| c == "peak_iq_steady_a").unwrap();
    let mut cells: Vec<String> = lines[5].split(',').map(str::to_string).collect();
    cells[col] = "-1e308".to_string();
    lines[5] = cells.join(",");
    std::fs::write(d.join("huge.csv"), lines.join("\n") + "\n").unwrap();
    refused(
        &run(&[os("classify"), os("--data"), os("huge.csv")], d),
        "huge.csv: line 6, column peak_iq_steady_a: -1e308 is beyond +-1e9",
    );
}

#[test]
fn inputs_without_line_breaks_devices_and_fifos_are_refused_before_they_fill_memory() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let os = std::ffi::OsStr::new;
    // 3 MB of NUL bytes: one "line" that a CSV reader would hold whole.
    std::fs::write(d.join("nul.csv"), vec![0u8; 3 << 20]).unwrap();
    std::fs::write(d.join("long.csv"), format!("time_s,iq_a,speed_rpm\n{}\n", "1".repeat(3 << 20))).unwrap();
    refused(
        &run(&[os("analyse"), os("nul.csv")], d),
        "nul.csv: cannot read the header: line 1 is longer than 1 MiB",
    );
    refused(&run(&[os("analyse"), os("long.csv")], d), "line 2 is longer than 1 MiB");
    refused(&run(&[os("classify"), os("--data"), os("nul.csv")], d), "nul.csv: line 1 is longer than 1 MiB");
    refused(&run(&[os("classify"), os("--data"), os("/dev/zero")], d), "/dev/zero: not a regular file");
    assert!(Command::new("mkfifo").arg(d.join("fifo")).status().unwrap().success());
    // Without a writer, opening the FIFO would block for ever: it is refused before that.
    refused(&run(&[os("classify"), os("--data"), os("fifo")], d), "fifo: not a regular file");
}
