//! Benchmark placeholder (filled in by the delaunay work).
fn main() {}
