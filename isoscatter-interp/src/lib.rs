//! # isoscatter-interp
//!
//! The interpolant of [isoscatter](https://docs.rs/isoscatter) (Co, Hamann, Joy et al. 2005,
//! §5): local Hardy multiquadric RBFs ([`HardyRbf`]) at interpolation nodes placed with the
//! octree as in MPU implicits (Ohtake et al. 2003), blended by a partition of unity into one
//! [`ScalarField`](isoscatter_core::ScalarField), the [`MpuField`].
//!
//! TODO: measurements.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod block;
mod bspline;
pub mod error;
pub mod hardy;
pub mod mpu;
pub mod options;
mod placement;
mod shepard;
pub mod solve;
pub mod stats;

pub use bspline::bspline;
pub use error::InterpError;
pub use hardy::{HardyOptions, HardyRbf};
pub use mpu::MpuField;
pub use options::{LocalMethod, MpuOptions};
pub use solve::{Factorization, SolveStatus};
pub use stats::{MpuStats, Summary};
