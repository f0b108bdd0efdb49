//! The plane: 2D stencils over the binning grid of a quadtree, their Delaunay triangulations
//! (spade), and the 2D domain cover (the paper's Figure 3).
//!
//! The method of [`Stencils`](crate::Stencils) with squares for cubes:
//!
//! # The cover theorem in 2D
//! In binning-grid cell units (cell `k` is `[k, k + 1)` per axis, cells `0` and `N − 1` the
//! surrounding layer, each layer cell holding exactly its centre point), after regularization
//! every cell holds at least one point. Let `T` be the rectangle spanned by the layer's centre
//! points ([`BinningGrid2::covered_box`](isoscatter_core::plane::BinningGrid2::covered_box)). **If every 2×2 block of cells lies inside at least
//! one stencil, the union of the stencils' convex hulls covers `T`**: pick one point per cell,
//! map the lattice of cell indices onto them piecewise linearly over the two triangles of each
//! unit square; each image triangle lies in one 2×2 block, hence in one stencil's hull; on
//! `∂T` the map is the identity, so by Brouwer's no-retraction theorem its image is all of `T`.
//! A Delaunay triangulation covers exactly the hull of its points. The condition is also
//! necessary for box-shaped stencils (cluster a block's 4 points at their shared vertex and no
//! hull reaches it; the negative control of `tests/plane_cover.rs`). The windows of
//! [`StencilPlan2`] (width `w` at stride `w − 1`, the last one truncated, `axis_windows`,
//! shared with 3D) meet it; [`StencilPlan2::uncovered_block`] checks it.
//!
//! # Ownership
//! Each stencil owns the rectangle between the centres of its window's corner cells
//! ([`StencilPlan2::owned_box`]); they tile `T`, half-open per axis except on the far side of
//! `T`, so every point of `T` has exactly one owner. Each stencil also holds the 4 centres of
//! its corner cells (an empty corner cell's filler already is that centre; a data point sitting
//! exactly on it is not doubled), so its own triangulation contains its owned rectangle.
//!
//! # Degenerate input
//! The local triangulations are spade's ([`Triangulator2`]): exact predicates, duplicates kept
//! once (the first), collinear sets without triangles and without error, lattices (cocircular
//! everywhere) triangulated consistently. A stencil without data points is a lattice of filler
//! centres and takes the precomputed [`lattice_triangles`](crate::internals::lattice_triangles). Crowded cells are thinned as in 3D
//! ([`Stencils2::with_max_points_per_cell`]).
//!
//! # Runtime
//! [`Stencils2::new`]: O(cells); a stencil's triangulation: expected O(m log m) for its m
//! points (spade). On a million uniform points all stencils take about as long as one
//! global triangulation (the dated measurements: docs/MEASUREMENTS.md in the repository).
//!
//! # Example
//! ```
//! use isoscatter_core::plane::{analytic::Franke, datasets, BinningGrid2, Quadtree};
//! use isoscatter_core::ScalarField;
//! use isoscatter_core::BinningRule;
//! use isoscatter_mesh::plane::{StencilWorkspace2, Stencils2};
//!
//! let pts = datasets::uniform_square(5_000, 7);
//! let vals: Vec<f64> = pts.iter().map(|p| Franke.value(p)).collect();
//! let grid = BinningGrid2::new(&Quadtree::new(&pts), &BinningRule::default())?;
//! let stencils = Stencils2::new(&grid, &pts, &vals, &Franke, 3)?;
//! assert!(stencils.plan().uncovered_block().is_none());
//!
//! let q = grid.covered_box().center();
//! let id = stencils.plan().owner_of(&q).unwrap();
//! let mut ws = StencilWorkspace2::new();
//! let view = stencils.build(id, &mut ws)?;
//! assert!(view.owns(&q) && !view.simplices.is_empty());
//!
//! let triangles: Vec<usize> = stencils.par_map(|v| v.simplices.len())?;
//! assert_eq!(triangles.len(), stencils.len());
//! println!("{}", stencils.stats());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod error;
pub(crate) mod triangulate;

pub use error::MeshError2;
/// The plane's window plan: [`StencilPlan`](crate::StencilPlan) in two dimensions.
pub type StencilPlan2 = crate::StencilPlan<2>;
/// The plane's synthetic point values: [`Regularization`](crate::Regularization) in two
/// dimensions.
pub type Regularization2 = crate::Regularization<2>;
/// The sizes of the plane's stencils: [`StencilStats`](crate::StencilStats) in two dimensions.
pub type StencilStats2 = crate::StencilStats<2>;
pub use triangulate::Triangulator2;

/// The default cap on data points per cell in a 2D stencil (see
/// [`Stencils::with_max_points_per_cell`](crate::Stencils::with_max_points_per_cell)): the
/// same as in space, 4 × the 64 points per typical cell of the collapse guard, so a 3×3
/// stencil holds at most 9 × 256 + 4 = 2,308 points.
pub const DEFAULT_MAX_POINTS_PER_CELL_2D: usize = crate::DEFAULT_MAX_POINTS_PER_CELL;

/// Per-thread scratch for building 2D stencils: [`StencilWorkspace`](crate::StencilWorkspace)
/// in two dimensions (spade's triangulator and the point buffers).
pub type StencilWorkspace2 = crate::StencilWorkspace<2>;

/// One 2D stencil, borrowed from a [`StencilWorkspace2`]: [`StencilView`](crate::StencilView)
/// in two dimensions (its `simplices` are counter-clockwise triangles).
pub type StencilView2<'w> = crate::StencilView<'w, 2>;

/// The marching stencil over a [`BinningGrid2`](isoscatter_core::plane::BinningGrid2):
/// [`Stencils`](crate::Stencils) in two dimensions, each stencil's points and local Delaunay
/// triangulation (spade) on demand.
pub type Stencils2<'a, F> = crate::Stencils<'a, F, 2>;
