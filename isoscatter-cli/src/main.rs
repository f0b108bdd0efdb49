//! The `isoscatter` binary: see the `isoscatter_cli` library for the commands.
fn main() {
    // SIGINT and SIGTERM remove the temporary files of unfinished outputs (exit 130 and 143)
    if let Err(e) = isoscatter::io::install_signal_cleanup() {
        eprintln!("isoscatter: warning: no cleanup on signals: {e}");
    }
    std::process::exit(isoscatter_cli::run(std::env::args_os()));
}
