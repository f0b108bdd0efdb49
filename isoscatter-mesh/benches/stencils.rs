//! Benchmark placeholder (filled in by the stencils work).
fn main() {}
