//! `isoscatter`: the facade crate (work in progress).
pub use isoscatter_core as core;
pub use nalgebra;
