//! # isoscatter-core
//!
//! The foundation of [isoscatter](https://docs.rs/isoscatter): scattered data, its
//! normalization into the unit cube, the adaptive [`Octree`] and the [`BinningGrid`] of
//! Co, Hamann, Joy et al. (2005, §3), the [`ScalarField`] trait every interpolant implements,
//! analytic test fields, and the [`Params`] of the method.
//!
//! ## Entry points
//! - [`ScatteredData::new`]: validate points and values (typed [`DataError`]s, duplicate
//!   merging by [`DuplicatePolicy`]).
//! - [`Normalization::fit`]: the uniform scale and shift into the unit cube; the paper's
//!   constants are in unit-cube units.
//! - [`Octree::new`]: refined until each leaf holds at most one point; sphere and leaf queries.
//! - [`BinningGrid::new`]: the level `l_b` by the median rule (with a guard against its
//!   collapse on hollow or flat data), one layer of cells around the data, points per cell.
//! - [`ScalarField`]: value and gradient; [`analytic`] has sphere, torus, gyroid and
//!   Marschner–Lobb fields.
//!
//! ## Example
//! ```
//! use isoscatter_core::{datasets, BinningGrid, Normalization, Octree, Params, ScatteredData};
//!
//! let pts = datasets::uniform_cube(20_000, 1);
//! let vals = pts.iter().map(|p| p.coords.norm()).collect();
//! let data = ScatteredData::new(pts, vals)?;
//! let norm = Normalization::fit(&data.bounds());
//! let unit: Vec<_> = data.positions().iter().map(|p| norm.to_unit(p)).collect();
//! let tree = Octree::new(&unit);
//! let grid = BinningGrid::new(&tree, &Params::default().binning)?;
//! assert_eq!(grid.level(), 4); // as the paper's buckyball: 16³ cells of ~5 points
//! assert!(grid.interior_empty_count() < 100);
//! # Ok::<(), isoscatter_core::DataError>(())
//! ```
//!
//! ## Guarantees
//! - Every point lies in exactly one octree leaf; a leaf holds at most one point unless it
//!   sits at the depth cap [`MAX_DEPTH`] (points closer than `2^-21` unit-cube units).
//! - Every data point lies in its binning-grid cell; the cells of index 0 and `dims - 1` on
//!   each axis (the layer) are empty and surround the data's bounding box.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod analytic;
mod binning;
mod data;
pub mod datasets;
mod error;
mod field;
mod geometry;
mod morton;
mod normalize;
mod params;
pub mod plane;
mod tree;
mod trust;

pub use binning::{BinningGrid, BinningRule};
pub use data::{DuplicatePolicy, DuplicateReport, ScatteredData};
pub use error::{DataError, Degeneracy};
pub use field::{FnField, InUnitCube, InWorld, ScalarField};
pub use geometry::{Aabb, Dim, Point, Point3, Vector, Vector3};
pub use nalgebra;
pub use normalize::Normalization;
pub use params::{Domain, HardyConstant, Params};
pub use tree::{DepthFirst, Node, NodeId, Octree, Tree, MAX_DEPTH, QUERY_LEAF_SIZE};
pub use trust::TrustRegion;

/// What the other isoscatter crates need from this one and a user should not: Morton codes,
/// the median rule alone, the octree's cell sides, the trust region's cap.
///
/// **Not a stable API**: it follows the workspace's needs and may change in any release.
#[doc(hidden)]
pub mod internals {
    pub use crate::binning::{
        cells_at, crowded_points, grid_coords, guard_level, linear_index, listed_counts_in_cell,
        listed_levels, median_level, MAX_LEVELS,
    };
    pub use crate::data::{
        affine_span, degeneracy_at, key as coordinate_key, max_abs, merge_duplicates, Merged,
    };
    pub use crate::plane::internals::*;
    pub use crate::tree::cell_side;
    pub use crate::trust::MAX_TRUST_FACTOR;

    /// Morton codes of the octree (21 bits an axis).
    pub mod morton {
        pub use crate::morton::*;
    }
}
