fn main() -> std::process::ExitCode {
    signmotion::cli::main()
}
