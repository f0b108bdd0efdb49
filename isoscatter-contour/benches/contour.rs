//! Benchmarks of the contouring stage.
fn main() {}
