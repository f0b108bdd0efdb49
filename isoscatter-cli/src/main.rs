//! The `isoscatter` binary: see the `isoscatter_cli` library for the commands.
fn main() {
    std::process::exit(isoscatter_cli::run(std::env::args_os()));
}
