//! The `jounce` binary: a thin shell around `jounce_cli::run`.

fn main() {
    std::process::exit(jounce_cli::run(std::env::args_os()));
}
