//! # The plane: isolines of 2D scattered data
//!
//! The 2D twin of the crate's point-based isosurface: over each stencil's local Delaunay
//! triangulation, marching triangles give an initial segment approximation of
//! `F = iso`; the segments are sampled where they cross a global lattice of lines
//! of spacing `h`, only the samples in the stencil's owned box are kept (the half-open rule
//! of 3D), and each is projected onto the isoline of any
//! [`ScalarField<2>`](isoscatter_core::ScalarField) by Newton's method (the 3D stop
//! rule). The segments are oriented (higher values on the left) and chained within each
//! stencil; the chains are cut at the owned box into pieces, and the pieces of
//! neighbouring stencils are joined into [polylines](Polyline), open or closed.
//!
//! ## Entry points
//! - [`run`]: the marching stencil over any [`StencilSource<2>`](crate::StencilSource) (the mesh crate's
//!   [`Stencils2`](isoscatter_mesh::plane::Stencils2), or a hand-made source), into
//!   [`Isolines`] and an [`IsolineReport`].
//! - [`IsolineParams::for_cell_size`]: the defaults tied to the binning cell size.
//!
//! ## Guarantees
//! - Every emitted point `x` satisfies `|F(x) − iso| <= tolerance · |∇F(x)|` (unit-square
//!   units); samples that do not get there are dropped and counted by reason.
//! - The owned boxes tile the covered box with the half-open rule: no sample is taken twice
//!   by overlapping stencils, none is missed between them.
//! - Every point is in exactly one polyline; polylines run with the higher values on their
//!   left; the output does not depend on the number of threads.

mod driver;
mod error;
mod join;
pub(crate) mod marching;
mod output;
mod params;
mod pieces;

mod report;
pub(crate) mod sampling;

pub use driver::{run, LocalMesh2};
pub use error::IsolineError;
pub use output::{IsoPoint, Isolines, Polyline};
pub use params::IsolineParams;
pub use report::IsolineReport;
