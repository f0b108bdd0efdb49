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
//!   cover theorem and the ownership rule are stated in [`stencil`].
//! - [`Delaunay3`]: the local tetrahedrizations.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod delaunay;
pub mod error;
pub mod plane;
pub mod stencil;

pub use delaunay::{Delaunay3, DelaunayError};
pub use error::MeshError;
pub use stencil::{
    axis_windows, kuhn_lattice_tets, straddles, Regularization, Stencil, StencilPlan, StencilStats,
    StencilView, StencilWorkspace, Stencils,
};
