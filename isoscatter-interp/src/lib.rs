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
//! **Between the data points** (example `measure between`): `|F - f|` at 50,000 random points
//! within 1 % of the domain's side of the true isosurface (by `|f - iso| / |∇f|`), RMS / 99th
//! percentile, and the largest interpolation error at the data points. Data: the buckyball
//! (20,000 uniform points), silicium (17,532, clustered at the atoms) and head (345,452,
//! clustered at the edges) analogs at isovalue 0.5, and the sphere and torus distance fields
//! (`[-1, 1]³`, isovalue 0) on 20,000 uniform or `clustered_cube` points; value ranges 1.05,
//! 0.99, 0.99, 1.6, 1.3; Marschner–Lobb on 60,000 uniform points of `[-1, 1]³`, isovalue 0.5,
//! range 1.0.
//!
//! | data | `NearestNeighbour(3.0)`, no polynomial (before) | **`NearestNeighbour(4.0)` + linear** (default) | at the data points, before → after |
//! |---|---|---|---|
//! | buckyball | 4.84e-3 / 1.63e-2 | **3.82e-3 / 1.35e-2** | 2.4e-14 → 1.5e-13 |
//! | silicium | 2.55e-2 / 1.28e-1 | **2.34e-2 / 1.14e-1** | 1.0e-13 → 1.2e-12 |
//! | head | 1.27e-2 / 4.32e-2 | **1.18e-2 / 4.04e-2** | 6.0e-12 → 4.6e-11 |
//! | sphere, uniform | 2.33e-4 / 7.48e-4 | **8.77e-5 / 3.11e-4** | 2.5e-15 → 5.2e-15 |
//! | sphere, clustered | 3.72e-3 / 1.71e-2 | **1.05e-3 / 3.59e-3** | 6.3e-12 → 6.4e-11 |
//! | torus, uniform | 4.02e-4 / 1.40e-3 | **3.51e-4 / 1.25e-3** | 1.4e-14 → 1.0e-13 |
//! | torus, clustered | 4.47e-3 / 1.61e-2 | **3.99e-3 / 1.38e-2** | 6.3e-12 → 2.9e-11 |
//! | Marschner–Lobb, 60,000 | 3.14e-2 / 1.03e-1 | **3.11e-2 / 1.04e-1** | 6.3e-13 → 3.9e-12 |
//!
//! The largest error near the silicium surface rose from 0.38 to 0.47 (one spot; the 99th
//! percentile fell). Points where `F - iso` and `f - iso` differ in sign: buckyball 1.64 % →
//! 1.27 %, silicium 3.1 % → 2.75 %, head 1.09 % → 1.00 %. Rules tried on the same sets (RMS;
//! in order buckyball, silicium, sphere u/c, torus u/c):
//! - 5.0 with the linear term: 3.28e-3, 2.22e-2, 6.1e-5, 9.3e-4, 3.53e-4, 4.26e-3, head
//!   1.14e-2 — 4–14 % better than 4.0 on the analogs, but on Marschner–Lobb at 60,000 points
//!   (three samples per ripple) the extracted surface inside the data box lies 3 % farther
//!   from the truth than with 3.0, and the extrapolated layer outside it doubles the
//!   pipeline test's RMS (6.1e-2 against 3.1e-2; 4.0: 2.7e-2), so 4.0 is the default;
//! - the factor alone, no polynomial: 5.0 gives 3.29e-3, 2.22e-2, 9.2e-5, 2.68e-3, 3.53e-4,
//!   4.53e-3 (the linear term matters on clustered data, where nodes extrapolate);
//! - a constant term at 3.0: within 1–3 % of none;
//! - larger factors with the linear term: 8.0 gives 3.10e-3, 2.25e-2, 2.5e-5, 7.3e-4,
//!   4.8e-4, 4.9e-3 (better on the smooth sphere, worse on the torus and silicium's maximum
//!   0.78); 12.0 fails about 20 % of the buckyball's and silicium's solves (retried);
//! - leave-one-out cross-validation per node ([`HardyConstant::CrossValidated`](isoscatter_core::HardyConstant::CrossValidated), Rippa's
//!   rule, factors 1, 2, 4, 8, with the linear term): 3.40e-3, 2.22e-2, 2.5e-5, 7.4e-4,
//!   2.8e-4, 3.6e-3, and 1.19e-2 on the head — better on the analytic fields, no better on
//!   the analogs (worse on the head and the buckyball), at 5–10× the fit time (a
//!   factorization and an inverse per candidate; head 40.6 s against 6.7 s). Kept as an
//!   option, not the default (factors 2, 4.9, 12: similar, with more retries).
//!
//! Construction time (example `measure buildtime`, the two rules built alternately five times
//! in one run, medians): 1.05× (buckyball), 1.15× (silicium), 1.02× (head) of the
//! previous default (a system of `n + 4` instead of `n`; the head's nodes hold 21 points at
//! the median).
//!
//! On uniform test points of `[-1, 1]³` (the table below, which measured the rules before
//! the linear term), the default gives RMS / max 1.68e-4 / 2.5e-2 (sphere), 6.27e-4 / 2.5e-2
//! (torus), 4.01e-3 / 9.8e-2 (gyroid), 8.04e-2 / 0.75 (Marschner–Lobb, under-resolved at
//! 20,000 points, where larger c overshoots: 7 % worse than before) at 20,000 points and
//! 2.00e-5 / 2.2e-3, 1.35e-4 / 9.0e-3, 6.46e-4 / 1.5e-2, 5.16e-3 / 0.12 at 200,000 (tests
//! assert 1.5× these).
//!
//! Accuracy at 100,000 uniform test points in `[-1, 1]³`, data uniform in `[-1, 1]³` (example
//! `measure`, rows "20k / 200k points", RMS error; value ranges: sphere 1.6, torus 1.3,
//! gyroid 3.0, Marschner–Lobb 1.0), without a polynomial term:
//!
//! | c rule | sphere | torus | gyroid | Marschner–Lobb |
//! |---|---|---|---|---|
//! | Fixed(0.025) (paper)       | 1.06e-3 / 1.80e-4 | 1.22e-3 / 2.21e-4 | 1.39e-2 / 1.59e-3 | 6.54e-2 / 7.27e-3 |
//! | NearestNeighbour(0.815) (Hardy) | 1.24e-3 / 4.23e-4 | 1.40e-3 / 4.44e-4 | 1.64e-2 / 3.46e-3 | 6.45e-2 / 1.34e-2 |
//! | NearestNeighbour(3.0) (the previous default) | 4.01e-4 / 1.29e-4 | 7.05e-4 / 1.83e-4 | 5.71e-3 / 1.19e-3 | 7.52e-2 / 6.24e-3 |
//! | modified Shepard           | 1.43e-2 / 5.36e-3 | 1.43e-2 / 5.38e-3 | 1.26e-1 / 4.29e-2 | 6.35e-2 / 3.92e-2 |
//!
//! On 345,452 **clustered** points (`datasets::clustered_cube`, test points from the same
//! distribution), gyroid of period 0.25 / Marschner–Lobb: Fixed(0.025) fails the solve check
//! in 43,031 / 47,079 of 118,869 nodes (36–40 % Shepard fallbacks, before the Hardy retry
//! existed in 3D; the points are far denser than c); RMS 1.94e-2 / 3.67e-2.
//! NearestNeighbour(0.815): no failure, RMS 2.85e-2 / 4.07e-2. NearestNeighbour(3.0): no
//! failure (one refined solve), RMS 1.09e-2 / 3.27e-2. Larger factors failed solves on
//! clustered data before the retry (4.5: 2 fallbacks; 6.0: 17); with it, they are rescued.
//! `Params::paper()` keeps `Fixed(0.025)`; the previous default is
//! `HardyConstant::NearestNeighbour(3.0)` with [`Polynomial::None`].
//!
//! The factorization (benchmark group `factorization`: a whole `HardyRbf::fit` of 30, 60 and
//! 100 points in a ball, medians; loaded machine, so compare ratios): faer 0.24's
//! Bunch–Kaufman `LBLᵀ` 62.8 / 223 / 530 µs, partial-pivoting LU 50.7 / 186 / 424 µs,
//! full-pivoting LU 85.2 / 251 / 737 µs. Over the 118,869 nodes of the clustered set
//! (Hardy's c rule), the relative residuals are median 2.1e-14 / max 1.8e-12 with `LBLᵀ` and
//! median 4.0e-16 / max 1.7e-13 with partial-pivoting LU. Hence partial-pivoting LU over
//! `LBLᵀ` (about 20 % faster, 10–50× smaller residuals); full-pivoting LU is the rescue of a
//! failed check.
//!
//! The default is now [`Factorization::NullSpace`] (issue 16): with the polynomial term the
//! system is solved on the null space of the side conditions (Householder QR of the
//! polynomial block, then Cholesky of the projected multiquadric matrix, which is negative
//! definite there), about a third of the bordered LU's arithmetic, without allocation, the
//! squared distances computed once for both Hardy's `c` and the matrix. A system it does not
//! apply to, or whose residual fails the check, goes to partial-pivoting LU as before.
//! Example `build_scale fit` (CPU µs a fit of a ball of `n` uniform points, 2026-12-18, shared
//! machine at load 5–7, two runs each): `n` = 15: 4.1 against 4.9–5.3; 44: 16.5–17.6 against
//! 23.1; 56: 23.8 against 36.4–37.8; 100 (before the last tuning): 82.5–87.5 against 110. The
//! residuals stay far inside the tolerance 1e-9 (1 M uniform points of Marschner–Lobb: median
//! 5.1e-13 / max 4.4e-11, against 1.7e-13 / 1.4e-11 with partial-pivoting LU; every node
//! solved directly).
//!
//! ## Node counts against the paper (Table 1)
//! - 20,000 uniform points (the paper's buckyball: 4,096 local RBFs): **4,096** nodes inside
//!   the unit cube (16³ cells of level 4, tested), plus 486 covering the binning grid's layer;
//!   sizes 15–98 points, median 42, mean 43.
//! - 345,452 clustered points (the paper's HighResHead, different data, 92,022 local RBFs):
//!   118,869 nodes (117,349 inside the unit cube), levels down to 12, 32,863 grown to 15
//!   points; sizes 15–100, median 21, mean 29.6, p90 61.
//!
//! ## Performance
//! Benchmark `interp` (criterion, medians) and example `measure`, on the shared 2-core machine
//! while it ran other builds (load average 12–16): wall times are several times what an idle
//! machine gives, so CPU time is quoted too.
//! - Construction (placement, fits, layout; octree included): 20,000 uniform points 0.84 s wall
//!   (0.15 s CPU); 345,452 clustered points 11.9 s wall, **3.4 s CPU over both threads**
//!   (placement ≈ 45 %, fits ≈ 55 %). The paper: 3.1 s and 48.8 s.
//! - Evaluation, value and gradient, random points of the binning-grid box: a point lies in
//!   9.2 (uniform) / 9.9 (clustered) spheres, 454 / 586 multiquadric terms. The nodes are
//!   found through a locator (per placement cell, the nodes whose sphere meets it: one
//!   descent and a short list). The terms are summed by a [`Kernel`] chosen at run time from
//!   the CPU: the portable one (SSE2 on x86-64, a square root and a division per term, which
//!   the divider bounds), or AVX2+FMA / AVX-512 ones that take `1/sqrt` from the hardware
//!   estimate and Newton steps (no square root, no division). Criterion (`interp` bench,
//!   `evaluation` group, 200,000 points, 2 threads, medians; the machine is shared, so
//!   ratios within one run):
//!
//!   | 2 threads, M/s            | portable  | AVX2      | AVX-512   |
//!   |---------------------------|-----------|-----------|-----------|
//!   | uniform, random order     | 0.85–1.01 | 1.02–1.38 | **1.57–1.99** |
//!   | uniform, Morton order     | 1.27–1.40 | 1.55–2.02 | **2.38–2.50** |
//!   | clustered, random order   | 0.56–0.78 | 0.66–0.91 | **0.95–1.36** |
//!   | clustered, Morton order   | 0.78–0.81 | 1.50–1.51 | **2.17–2.21** |
//!
//!   (Two full runs; the clustered random case in three more runs of its own: portable 0.66 /
//!   0.78 / 0.70, AVX-512 1.07 / 1.12 / 0.95. One full run met a neighbour loading memory and
//!   gave 0.56 M/s for it, confidence interval 0.53–0.88: not in the table.) The Morton order
//!   is the contouring's (stencil by stencil). The clustered set in random order is bound by
//!   memory (3.5 M stored terms, 112 MB, 18.7 kB per evaluation, in the copied layout these
//!   numbers were measured with; now 12 bytes a term and the point table): the kernel matters
//!   less there than anywhere else. The development machine is an AMD EPYC (Zen 4), where `Auto`
//!   picks AVX-512. Tried and dropped: prefetching the nodes' points before summing them (no
//!   gain measurable through the noise), f32 point offsets (20 instead of 32 bytes per term, but
//!   the interpolation error at the data points rose from 1e-13 to about 1e-7 with the fits
//!   on the exact positions).
#![deny(unsafe_code)]
#![warn(missing_docs)]

mod block;
mod bspline;
mod check;
mod dense;
pub mod error;
pub mod hardy;
mod input;
mod kernel;
mod locator;
pub mod mpu;
pub mod options;
mod placement;
pub mod plane;
mod progress;
mod shepard;
pub mod solve;
pub mod stats;
pub mod subset;

pub use bspline::bspline;
pub use check::SANITY_LATTICE;
pub use error::InterpError;
pub use hardy::{HardyOptions, HardyRbf, Polynomial};
pub use kernel::Kernel;
pub use mpu::MpuField;
pub use options::{LocalMethod, MpuOptions, MAX_LEVEL};
pub use progress::{FitProgress, FitProgressFn};
pub use solve::{Factorization, SolveStatus};
pub use stats::{MpuMemory, MpuStats, Summary};
pub use subset::Region;
