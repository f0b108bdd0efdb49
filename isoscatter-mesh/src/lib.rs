//! # isoscatter-mesh
//!
//! The domain cover of Co, Hamann, Joy et al. (2005, §3–4): an exact-predicate 3D Delaunay
//! tetrahedrization ([`Delaunay3`]), regularization of empty binning cells with filler points,
//! and the marching stencil: 3×3×3 windows of binning cells whose local tetrahedrizations
//! provably cover the data's domain.
//!
//! (Work in progress: see the workspace README for the status.)
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod delaunay;
pub mod error;
pub mod stencil;

pub use delaunay::{Delaunay3, DelaunayError};
pub use error::MeshError;
