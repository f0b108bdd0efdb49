//! The plane: the types of the 2D pipeline (isolines of scattered `(x, y, value)` data).
//!
//! The method is the same as in 3D with squares for cubes (the paper's Figure 3 explains the
//! domain cover in 2D): a quadtree and a binning grid, 3×3 stencils, local Delaunay
//! triangulations, marching triangles and Newton projection onto the isoline of a
//! [`ScalarField<2>`](crate::ScalarField). This module holds the geometry ([`Point2`], [`Aabb2`]), the map into the
//! unit square ([`Normalization2`]), the field trait and analytic 2D fields
//! ([`analytic`]: circle and Franke's function), and the data structures of §3 in the plane:
//! [`ScatteredData2`] (validated data), [`Quadtree`] (≤ 1 point per leaf, Morton order),
//! [`BinningGrid2`] (the median rule and its guards, shared with 3D through
//! [`BinningRule`](crate::BinningRule), one layer of empty cells), and seeded [`datasets`].
//!
//! ```
//! use isoscatter_core::plane::{datasets, BinningGrid2, Quadtree};
//! use isoscatter_core::BinningRule;
//! let pts = datasets::uniform_square(10_000, 1);
//! let tree = Quadtree::new(&pts);
//! let grid = BinningGrid2::new(&tree, &BinningRule::default())?;
//! assert!(pts.iter().all(|p| !grid.is_layer(grid.cell_of(p).unwrap())));
//! # Ok::<(), isoscatter_core::DataError>(())
//! ```
//!
//! ```
//! use isoscatter_core::plane::{analytic::CircleDistance, Point2};
//! use isoscatter_core::ScalarField;
//! let c = CircleDistance { center: Point2::new(0.5, 0.5), radius: 0.25 };
//! assert!((c.value(&Point2::new(1.0, 0.5)) - 0.25).abs() < 1e-15);
//! ```

pub mod analytic;
mod data;
pub mod datasets;
mod field;

pub use crate::geometry::{Aabb2, Point2, Vector2};
pub use crate::normalize::Normalization2;
/// The plane's binning grid: [`BinningGrid`](crate::BinningGrid) in two dimensions.
pub type BinningGrid2 = crate::BinningGrid<2>;
pub use data::ScatteredData2;
pub use field::{InUnitSquare, InWorld2};

/// The plane's adaptive tree: [`Tree`](crate::Tree) in two dimensions (the paper's octree,
/// §3, with squares).
pub type Quadtree = crate::Tree<2>;
/// A quadtree node.
pub type QuadNode = crate::Node<2>;
/// Index of a node in [`Quadtree::nodes`](crate::Tree::nodes).
pub type QuadId = crate::NodeId;
/// The deepest level a quadtree may reach: cells of `2^-31` ≈ 4.7e-10 unit-square units.
pub const QUADTREE_MAX_DEPTH: u8 = Quadtree::MAX_DEPTH;

/// The 2D half of the crate's [`internals`](crate::internals) (not a stable API).
pub(crate) mod internals {
    pub use crate::morton::{child_slot2, code_of, encode2, MORTON_BITS_2D};
}
