//! The plane: the types of the 2D pipeline (isolines of scattered `(x, y, value)` data).
//!
//! The method is the same as in 3D with squares for cubes (the paper's Figure 3 explains the
//! domain cover in 2D): a quadtree and a binning grid, 3×3 stencils, local Delaunay
//! triangulations, marching triangles and Newton projection onto the isoline of a
//! [`ScalarField2`]. This module holds the geometry ([`Point2`], [`Aabb2`]), the map into the
//! unit square ([`Normalization2`]), the field trait and analytic 2D fields
//! ([`analytic`]: circle and Franke's function).
//!
//! ```
//! use isoscatter_core::plane::{analytic::CircleDistance, Point2, ScalarField2};
//! let c = CircleDistance { center: Point2::new(0.5, 0.5), radius: 0.25 };
//! assert!((c.value(&Point2::new(1.0, 0.5)) - 0.25).abs() < 1e-15);
//! ```

pub mod analytic;
pub mod field;
pub mod geometry;
pub mod normalize;

pub use field::{InUnitSquare, InWorld2, ScalarField2};
pub use geometry::{Aabb2, Point2, Vector2};
pub use normalize::Normalization2;
