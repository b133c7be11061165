fn main() -> std::process::ExitCode {
    ema_twin::cli::main()
}
