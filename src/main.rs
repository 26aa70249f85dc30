fn main() -> std::process::ExitCode {
    rolltyre::cli::main()
}
