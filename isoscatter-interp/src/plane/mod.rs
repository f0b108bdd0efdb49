//! The plane: the MPU blend of local 2D Hardy multiquadrics, a `ScalarField<2>`.
//!
//! [`MpuField2`] is the 2D twin of [`MpuField`](crate::MpuField) for scattered `(x, y, value)`
//! data: interpolation nodes at the cells of a quadtree over the unit square, each with a
//! disc of influence of radius `alpha ×` the cell diagonal (0.75) holding at most
//! `N = max_rbf_points` (100) data points (cells with more are subdivided) and at least
//! `min_rbf_points` (15) (discs with fewer grow to their 15th nearest point); a local Hardy
//! multiquadric per node, fitted with the same dense checked solve and the same per-node
//! Hardy constant as in 3D ([`HardyOptions`](crate::HardyOptions), `Params::hardy_c`); the
//! quadratic B-spline partition of unity `b(3 r / (2 R))`, exact gradient by the quotient
//! rule; the same [`MpuOptions`](crate::MpuOptions) and [`MpuStats`](crate::MpuStats).
//!
//! ## Entry points
//! - [`MpuField2::build`] (`&ScatteredData2`, `&Params`): normalizes the data into the unit
//!   square ([`MpuField2::normalization`]), builds the quadtree and the field;
//!   [`MpuField2::build_with`] takes [`MpuOptions`](crate::MpuOptions).
//! - [`MpuField2::from_quadtree`] (a pipeline reuses its quadtree; covers the binning grid's
//!   box), [`MpuField2::from_quadtree_covering`] (any box), [`MpuField2::from_unit_points`].
//! - The field is a [`ScalarField<2>`](isoscatter_core::ScalarField) in unit-square
//!   coordinates; wrap it in [`InWorld2`](isoscatter_core::plane::InWorld2) for the data's.
//!
//! ## How it differs from the volume
//! - **Disc queries** need no spatial index: the cells are refined depth first, each
//!   filtering its parent's point list (a child's disc lies in its parent's for
//!   `alpha >= 1/2`); a grown disc walks up the chain of ancestors' lists to the first one
//!   whose disc contains it, so its 15 nearest points are exact. (The core `Quadtree` orders
//!   the points in Morton order for locality.)
//! - **Evaluation** descends the placement tree to the leaf cell holding `x` and tests that
//!   cell's list of the nodes whose disc meets it (a locator, built once), instead of the
//!   pruned walk over the node hierarchy: the same nodes in the same order, bit for bit
//!   (tested), 2.5–3.5× faster on 10⁵–10⁶ points.
//!
//! ## Hardy's constant
//! The default `NearestNeighbour(4.0)` with a linear term is the 3D default, and measures
//! 1.6–8× more accurate than the previous `NearestNeighbour(3.0)` on the plane's test sets
//! except Franke's function at 2,000 uniform points (1.3× worse); the table, with the
//! construction and evaluation rates, is in docs/MEASUREMENTS.md in the repository.
//!
//! ## Runtime
//! Construction: O(n log n) (the quadtree, the placement's disc queries, a fit of O(m³) per
//! node of m points). Evaluation: one descent of the placement tree and the terms of the
//! nodes whose disc holds the point.
pub(crate) mod block;
mod field;
pub(crate) mod locator;
mod placement;

pub use field::MpuField2;
