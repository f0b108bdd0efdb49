//! The `isoscatter` binary.
fn main() {
    eprintln!("isoscatter: the command line is not built yet");
    std::process::exit(1);
}
