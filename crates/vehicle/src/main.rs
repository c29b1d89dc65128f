//! The `vehsim` command-line tool; see `vehsim --help`.

fn main() -> std::process::ExitCode {
    vehsim::cli::main()
}
