//! The `rolltyre` binary: the command line ([`rolltyre::cli`]) over the library's pipeline
//! (scenario ► modal_base ► rotation ► frequency ► contact ► output).

fn main() -> std::process::ExitCode {
    rolltyre::cli::main()
}
