//! The plane: the MPU blend of local 2D Hardy multiquadrics, a `ScalarField2`.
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
//! - The field is a [`ScalarField2`](isoscatter_core::plane::ScalarField2) in unit-square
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
//! ## Hardy's constant, measured
//! RMS error at 100,000 test points from the data's distribution (example `plane_measure`),
//! data `uniform_square` / `clustered_square` of 2,000 / 20,000 points; circle: distance to
//! the circle of radius 0.3 around (0.5, 0.5); Franke: Franke's function (range 0–1.22):
//!
//! | c rule | circle, uniform | Franke, uniform | circle, clustered | Franke, clustered |
//! |---|---|---|---|---|
//! | Fixed(0.025) (paper) | 4.8e-4 / 1.3e-5 | 2.9e-4 / 7.7e-6 | 2.0e-3 / 1.3e-4 (26 / 976) | 2.1e-3 / 1.7e-4 (28 / 990) |
//! | NearestNeighbour(0.815) | 8.0e-4 / 1.0e-4 | 6.2e-4 / 1.1e-4 | 2.2e-3 / 2.9e-4 | 2.7e-3 / 4.5e-4 |
//! | NearestNeighbour(3.0) (the previous default) | 3.6e-4 / 3.7e-5 | 2.2e-4 / 4.0e-5 | 1.4e-3 / 1.6e-4 (1 / 0) | 1.8e-3 / 2.3e-4 (3 / 0) |
//! | NearestNeighbour(4.5) | 2.3e-4 / 1.9e-5 | 1.4e-4 / 2.0e-5 | 1.2e-3 / 1.1e-4 (3 / 1) | 1.4e-3 / 1.6e-4 (3 / 0) |
//! | NearestNeighbour(6.0) | 1.9e-4 / 1.3e-5 | 9.1e-5 / 1.0e-5 | 1.1e-3 / 8.2e-5 (8 / 3) | 1.2e-3 / 1.1e-4 (7 / 2) |
//! | **NearestNeighbour(4.0) + linear term** (default) | 1.5e-4 / 4.7e-6 | 2.9e-4 / 9.3e-6 | 8.7e-4 / 3.8e-5 | 8.6e-4 / 7.0e-5 |
//!
//! In parentheses: nodes refined or rescued (most of them refitted with Hardy's 0.815 after
//! the chosen c failed every check; without that retry they fall back to Shepard and the
//! clustered errors of the fixed c are 2–4× larger). No node falls back to Shepard in this
//! table. As in 3D, larger factors are more accurate and need more rescues; the paper's
//! fixed c fails 5 % of the clustered nodes (the points are far denser than c). The rows
//! above have no polynomial term. The 3D default (`NearestNeighbour(4.0)` with the
//! linear term, [`Polynomial::Linear`](crate::Polynomial::Linear), chosen on 3D data) serves
//! the plane too, since `Params::default()` and `MpuOptions` serve both: its row is the
//! accuracy test's output (`tests/plane_mpu.rs`, the same sets and test points), 1.6–8×
//! better than the previous default except on Franke's function at 2,000 uniform points,
//! where it is 1.3× worse (2.9e-4 against 2.2e-4).
//!
//! ## Performance
//! Benchmark `plane` (criterion medians, shared 2-core machine under a load of 3–10 from
//! other builds, so the two-thread numbers mostly show whether the second core was free);
//! Franke's function sampled at `uniform_square` / `clustered_square` points:
//!
//! | points | construction | nodes (levels) | value + gradient, 1 thread / 2 threads |
//! |---|---|---|---|
//! | 100,000 uniform | 0.66 s | 4,927 (to 7) | 777 k/s / 1.02 M/s |
//! | 1,000,000 uniform | 4.95 s | 66,052 (to 8) | 428 k/s / 418 k/s |
//! | 100,000 clustered | 0.41 s | 8,472 (to 12) | 879 k/s / 542 k/s |
//! | 1,000,000 clustered | 3.79 s | 75,076 (to 13) | 263 k/s / 288 k/s |
//!
//! Construction is 75–80 % dense solves (placement 10 %, layout and locator 5 %). Test points
//! are random over the data, so the 10⁶-point fields are bound by memory (84 MB of terms);
//! a point lies in 3.5–3.7 discs (190–290 terms). Node sizes: uniform 10⁶ points 23–90
//! (median 54), clustered 15–100 (median 42, 294 grown).
//!
mod block;
mod field;
mod locator;
mod placement;

pub use field::MpuField2;
