//! # isoscatter-mesh
//!
//! The domain cover of Co, Hamann, Joy et al. (2005, §3–4): an exact-predicate 3D Delaunay
//! tetrahedrization ([`Delaunay3`]), regularization of empty binning cells with filler points,
//! and the marching stencil: 3×3×3 windows of binning cells whose local tetrahedrizations
//! provably cover the data's domain.
//!
//! ## Entry points
//! - [`Stencils::new`]: the marching stencil over a [`BinningGrid`](isoscatter_core::BinningGrid):
//!   the window plan ([`StencilPlan`]), the synthetic point values ([`Regularization`]), and per
//!   stencil its points and tetrahedrization ([`Stencils::build`], [`Stencils::par_map`]). The
//!   cover theorem and the ownership rule are stated on [`Stencils`].
//! - [`Delaunay3`]: the local tetrahedrizations.
//! - In the plane: the same [`Stencils`] with `D = 2` ([`plane::Stencils2`]); what differs
//!   per dimension is the [`Meshing`] trait (the simplex, the local mesher, the lattice
//!   template).
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod delaunay;
mod error;
pub mod plane;
mod stencil;

pub use delaunay::{Delaunay3, DelaunayError, DEFAULT_SPATIAL_SORT_THRESHOLD, MAX_POINTS};
pub use error::MeshError;
pub use stencil::{
    Meshing, Regularization, Simplex, Stencil, StencilPlan, StencilStats, StencilView,
    StencilWorkspace, Stencils, DEFAULT_MAX_POINTS_PER_CELL, DEFAULT_WIDTH, SYNTHETIC,
};

/// What the other isoscatter crates and this crate's tests need and a user should not: the
/// straddle test of a stencil's values, the windows of one axis, the Kuhn split of a lattice,
/// the 2D lattice triangles and the exact predicates.
///
/// **Not a stable API**: it follows the workspace's needs and may change in any release.
#[doc(hidden)]
pub mod internals {
    pub use crate::plane::triangulate::lattice_triangles;
    pub use crate::stencil::{axis_windows, kuhn_lattice_tets, straddles};

    /// The exact geometric predicates of the Delaunay tetrahedrization.
    pub mod predicates {
        pub use crate::delaunay::predicates::*;
    }
}
