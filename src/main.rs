fn main() -> std::process::ExitCode {
    // Recording happens only when asked for (--record, --connect), so Rerun's RERUN=off switch
    // must not silently disable it; the SDK's blueprint builder reads the variable on its own
    // and panics when it finds it off, so it is removed before anything reads it.
    // SAFETY: the first statement of `main`, before any thread exists to read the environment.
    unsafe { std::env::remove_var("RERUN") };
    ema_twin::cli::main()
}
