//! # isoscatter-interp
//!
//! The interpolant of [isoscatter](https://docs.rs/isoscatter) (Co, Hamann, Joy et al. 2005,
//! §5): local Hardy multiquadric RBFs ([`HardyRbf`]) at interpolation nodes placed with the
//! octree as in MPU implicits (Ohtake et al. 2003), blended by a partition of unity into one
//! [`ScalarField`](isoscatter_core::ScalarField), the [`MpuField`]. Nothing downstream depends
//! on the RBFs: [`LocalMethod::ModifiedShepard`] puts local modified Shepard interpolants at the
//! same nodes, behind the same trait.
//!
//! ## Entry points
//! - [`MpuField::build`] (`&ScatteredData`, `&Params`): normalizes the data into the unit cube
//!   (kept as [`MpuField::normalization`]), builds the octree and the field;
//!   [`MpuField::build_with`] takes [`MpuOptions`]; [`MpuField::from_octree`] and
//!   [`MpuField::from_unit_points`] start from unit-cube data (a pipeline reuses its octree).
//! - The field is a `ScalarField` in **unit-cube coordinates**; wrap it in
//!   [`InWorld`](isoscatter_core::InWorld) for the data's coordinates.
//! - [`MpuField::stats`]: node counts, size distribution, radius growths, solve outcomes and
//!   fallbacks, build time split ([`MpuStats`]).
//! - [`HardyRbf::fit`]: one local multiquadric interpolant.
//! - [`Kernel`] ([`MpuOptions::kernel`]): the instructions that evaluate the field, detected
//!   at run time by default; [`Kernel::Portable`] for the same bits on every machine.
//!
//! ## Example
//! ```
//! use isoscatter_core::{analytic::Gyroid, datasets, InWorld, Params, ScalarField, ScatteredData};
//! use isoscatter_interp::MpuField;
//!
//! let gyroid = Gyroid { period: 0.5 };
//! let pts = datasets::clustered_cube(5_000, 3);
//! let vals: Vec<f64> = pts.iter().map(|p| gyroid.value(p)).collect();
//! let data = ScatteredData::new(pts, vals)?;
//! let field = MpuField::build(&data, &Params::default())?;
//! let world = InWorld { field: &field, map: *field.normalization() };
//! // It interpolates the data ...
//! for (p, v) in data.positions().iter().zip(data.values()).take(200) {
//!     assert!((world.value(p) - v).abs() < 1e-6);
//! }
//! // ... and answers anywhere, with its exact gradient.
//! let (v, g) = world.value_and_gradient(&isoscatter_core::Point3::new(0.3, 0.5, 0.7));
//! assert!(v.is_finite() && g.norm().is_finite());
//! let s = field.stats();
//! println!("{} local RBFs, {} to {} points", s.local_count, s.sizes.min, s.sizes.max);
//! # Ok::<(), isoscatter_interp::InterpError>(())
//! ```
//!
//! ## The method
//! - **Nodes** ([`MpuField`]): cells of the octree's lattice, sphere of influence centred at
//!   the cell centre with radius `alpha ×` diagonal (0.75). A cell whose sphere holds more than
//!   `N = max_rbf_points` (100) data points is subdivided (beyond the octree's leaves too: the
//!   cells are the lattice's, the octree answers the sphere queries). A node whose sphere holds
//!   fewer than `min_rbf_points` (15) grows its radius to its 15th nearest data point (the
//!   limit of MPU's stepwise growth); that radius both fits and blends. Each local RBF is
//!   fitted with **all** data points of its closed ball, so the blend interpolates. Filler
//!   points never enter.
//! - **Coverage**: the root cells are the level-0 cells meeting the domain box (by default the
//!   binning grid's box, which reaches one cell beyond the data), and only cells meeting the box
//!   are kept. Every point of the box lies in a leaf cell, strictly inside that cell's sphere,
//!   so the weights sum to a positive number on the whole box (tested on random points, the
//!   corners and every layer-cell centre). Outside the box, `F` is the first-order extension
//!   from the nearest point of the box (continuous, tested).
//! - **Blend**: `w_i = b(3 r / (2 R_i))` with the quadratic B-spline; `F = Σ w_i H_i / Σ w_i`,
//!   exact gradient by the quotient rule; C¹ (tested across sphere boundaries).
//! - **Evaluation** walks a flat depth-first array with skip links, pruning every subtree whose
//!   reach misses `x`: no stack, no allocation, `Sync`. Every data point is stored once (a
//!   table in octree order) and each node's terms as a point index and a coefficient (12 bytes
//!   a term instead of 32 for a copy of the coordinates: a point lies in about nine spheres);
//!   the kernels gather each block's coordinates through the indices, the same values in the
//!   same order as from a copy, so the same bits; square roots and divisions vectorize.
//! - **Local fits**: `H(x) = Σ λ_i sqrt(|x - p_i|² + c²) + a + b·(x - x̄)` by default (the
//!   linear term, [`Polynomial::Linear`], with the side conditions `Σ λ_i = 0`,
//!   `Σ λ_i (p_i - x̄) = 0`: the standard saddle-point system), `c = 4 ×` the node's mean
//!   nearest-neighbour distance.
//! - **Solves**: dense, faer 0.24, checked: residual `max |f - Aλ|` at most
//!   `solve_tolerance` (1e-9) × the node's value spread; otherwise one step of iterative
//!   refinement, then full-pivoting LU, then one retry with Hardy's rule (`c = 0.815 ×` the
//!   mean nearest-neighbour distance, at most a constant term: [`MpuStats::retried`]), then a
//!   local modified Shepard fallback (still interpolating), counted in
//!   [`MpuStats::fallbacks`]; never NaN. The facade's report carries the three counts.
//!
//! ## Choices, from measurements
//! - **Hardy's constant**: `c = 4 ×` the node's mean nearest-neighbour distance with the linear
//!   term is the default because it gave the smallest error between the data points on the
//!   analogs and the analytic fields without degrading Marschner–Lobb near its sampling limit
//!   (5.0 was better on the analogs and worse there; cross-validation per node was no better on
//!   the analogs at 5–10× the fit time, and stays an option). `Params::paper()` keeps the
//!   paper's `Fixed(0.025)`, whose solves failed the check in 36–40 % of the nodes of 345,452
//!   clustered points (the points far denser than `c`).
//! - **Solves**: [`Factorization::NullSpace`] (about a third of the bordered LU's arithmetic,
//!   no allocation) by default; partial-pivoting LU where it does not apply or fails its
//!   check (faster than Bunch–Kaufman `LBLᵀ` with smaller residuals), full-pivoting LU as the
//!   rescue.
//! - **Kernels**: chosen at run time from the CPU ([`Kernel`]): AVX-512 evaluated at about
//!   1.7–2.8× the portable kernel's rate, AVX2+FMA at 1.2–1.9× (2 threads, uniform and
//!   clustered points, random and Morton order).
//!
//! The tables behind these choices, with their dates and conditions (accuracy between the
//! data points, node counts against the paper's Table 1, fit and evaluation times), are in
//! docs/MEASUREMENTS.md in the repository.
//!
//! ## Runtime
//! - Construction: `O(N log N)` for `N` data points (the octree's sort, then a sphere query and
//!   one dense fit of at most `max_rbf_points` points per node: `O(n³)` with `n` bounded).
//! - Evaluation: `O(k)` per point, `k` the terms of the nodes whose spheres hold it (about
//!   nine nodes and 450 terms on uniform data), after a locator descent of `O(depth)`.
#![deny(unsafe_code)]
#![warn(missing_docs)]

mod assembly;
mod blend;
mod block;
mod bspline;
mod check;
mod dense;
mod error;
mod hardy;
mod held;
mod input;
mod kernel;
mod locator;
mod mpu;
mod octree_input;
mod options;
mod placement;
pub mod plane;
mod progress;
mod shepard;
mod solve;
mod space;
mod stats;
mod steps;
mod subset;

pub use check::SANITY_LATTICE;
pub use error::InterpError;
pub use hardy::{HardyOptions, HardyRbf, Polynomial};
pub use kernel::Kernel;
pub use mpu::{FitHere, MpuField};
pub use octree_input::OctreeInput;
pub use options::{LocalMethod, MpuOptions, MAX_LEVEL};
pub use progress::{FitProgress, FitProgressFn};
pub use solve::{Factorization, SolveStatus};
pub use space::FieldSpace;
pub use stats::{MpuMemory, MpuStats, Summary};
pub use subset::Region;

/// The pieces the workspace's other crates build on (the distributed placement of
/// `isoscatter::distributed`).
///
/// **Not a stable API**: it follows the workspace's needs and may change in any release.
#[doc(hidden)]
pub mod internals {
    pub use crate::assembly::PartSkeleton;
    pub use crate::held::{FitScratch, HeldPoints};
    pub use crate::mpu::check_domain;
    pub use crate::steps::{
        whole_placement, NodeSummary, PlacementSteps, StepCell, FIT_RESCUED, FIT_RETRIED,
        FIT_SHEPARD,
    };
}
