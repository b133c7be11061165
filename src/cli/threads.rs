//! How many worker threads a command starts: `--jobs`, or `RAYON_NUM_THREADS`, or one per
//! core, never more than `--jobs` allows.

/// Most worker threads a command starts, as `--jobs` allows.
const MAX_JOBS: usize = 256;

/// `RAYON_NUM_THREADS` sizes the thread pools of `--jobs 0` and of the commands without
/// `--jobs`; a count over [`MAX_JOBS`] (or one rayon would silently ignore) is refused rather
/// than start thousands of threads.
pub(super) fn check_env() -> Result<(), String> {
    let Some(v) = std::env::var_os("RAYON_NUM_THREADS") else { return Ok(()) };
    let text = v.to_string_lossy();
    match text.trim().parse::<usize>() {
        Ok(n) if n <= MAX_JOBS => Ok(()),
        _ => Err(format!(
            "environment variable RAYON_NUM_THREADS = \"{}\": the worker threads must be a whole number from 0 (one per core) to {MAX_JOBS}",
            crate::scenario::error::printable(&text)
        )),
    }
}

/// The worker threads for `--jobs jobs`: `jobs`, or for 0 `RAYON_NUM_THREADS` or one per core,
/// at most [`MAX_JOBS`].
pub(super) fn worker_threads(jobs: usize) -> usize {
    if jobs > 0 {
        return jobs.min(MAX_JOBS);
    }
    let cores = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    let env = std::env::var("RAYON_NUM_THREADS").ok().and_then(|v| v.trim().parse::<usize>().ok());
    env.filter(|&n| n > 0).unwrap_or(cores).min(MAX_JOBS)
}
