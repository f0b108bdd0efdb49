//! # isoscatter-contour
//!
//! The surface of `F = iso` from a domain cover of local tetrahedrizations (Co, Hamann, Joy
//! et al. 2005, §6, extended), as a welded, watertight triangle mesh whose vertices lie on
//! `F = iso`:
//! - **seeds** (`seeds.rs`): over each stencil's tetrahedrization, marching tetrahedra
//!   give the paper's linear sheets; their samples, projected onto
//!   `F = iso` by Newton's method, mark the cells of one global lattice where the surface
//!   is;
//! - **tracking** (`track.rs`): each stencil's owned box is a block of lattice cells; from the
//!   seeds in its reach, a block follows the surface over the lattice and meshes the cells it
//!   owns by marching tetrahedra over their Kuhn split, each vertex the root of `F`
//!   on its lattice edge;
//! - **the weld** ([`Welder`]): the blocks' meshes joined by lattice edge, in block order, into
//!   one indexed mesh per isovalue, streamed into a [`Sink`].
//!
//! The driver ([`run`]) runs both passes in parallel (rayon); the output does not depend on the
//! number of threads. The crate accepts any [`ScalarField`](isoscatter_core::ScalarField)
//! (unit-cube coordinates, as the stencils): it never depends on a particular interpolant.
//!
//! ## Entry points
//! - [`run`]: the whole surface from any [`StencilSource`] (the mesh crate's `Stencils`, or
//!   [`KuhnStencils`] for a regular lattice).
//! - [`mesh_range`]: a part of the blocks, with the weld left to the caller (a distributed
//!   run).
//! - [`ContourParams::for_cell_size`]: the defaults tied to the binning cell size.
//! - [`check::check_mesh`]: the mesh's invariants (manifold, orientation, Euler
//!   characteristic, area), for tests and users.
//!
//! ## Guarantees
//! - Every emitted point `x` satisfies `|F(x) − iso| <= tolerance · |∇F(x)|`, or is counted
//!   in [`ContourReport::unconverged_vertices`] (only where `∇F` vanishes).
//! - The mesh is closed and oriented (normals toward increasing value): every edge lies in
//!   two triangles, but edges on the domain's faces (counted in
//!   [`ContourReport::boundary_edges`]); its vertices stay on their lattice edges, so it does
//!   not intersect itself; every vertex is emitted once.
//! - The output does not depend on how the lattice is cut into blocks.
//! - A stencil whose values all lie on one side of every isovalue is skipped before its
//!   tetrahedrization.
//! ## Example
//! ```
//! use isoscatter_contour::{run, ContourParams, KuhnStencils, Surface};
//! use isoscatter_core::{analytic::SphereDistance, Aabb, Normalization, Point3};
//!
//! let sphere = SphereDistance { center: Point3::new(0.5, 0.5, 0.5), radius: 0.3 };
//! let cube = Aabb::new(Point3::origin(), Point3::new(1.0, 1.0, 1.0));
//! let stencils = KuhnStencils::new(&sphere, cube, [16; 3], 2);
//! let mut params = ContourParams::for_cell_size(1.0 / 16.0);
//! params.mesh = true;
//! let mut surface = Surface::new();
//! let report = run(&stencils, &sphere, &[0.0], &params, &Normalization::identity(),
//!                  &mut surface, None)?;
//! assert_eq!(report.projected as usize, surface.len());
//! for p in &surface.points {
//!     assert!(((p.position - sphere.center).norm() - 0.3).abs() <= params.tolerance);
//! }
//! // A closed surface of genus 0.
//! let check = isoscatter_contour::check_mesh(&surface.mesh(0), None);
//! assert!(check.is_watertight() && check.boundary_edges == 0);
//! assert_eq!(check.euler, 2);
//! # Ok::<(), isoscatter_contour::ContourError>(())
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod check;
mod driver;
mod error;
mod kuhn;
mod lattice;
mod marching;
mod params;
pub mod plane;
mod projection;
mod report;
mod sampling;
mod seeds;
mod shared;
mod sink;
mod source;
mod track;
mod vertex;
mod weld;

pub use check::{check_mesh, self_intersections, MeshCheck};
pub use driver::{
    finish_report, mesh_range, run, AgreeFn, EmitFn, ExchangeFn, Progress, ProgressFn,
};
pub use error::{ContourError, SinkError};
pub use kuhn::{KuhnStencils, KuhnWorkspace};
pub use params::{default_batch_size, ContourParams};
pub use projection::DropReason;
pub use report::{ContourReport, DropCounts};
pub use sink::{Face, Mesh, Sink, Surface, SurfaceInfo, SurfacePoint};
pub use source::{LocalMesh, StencilSource};
pub use track::{BlockFace, BlockOutput, BlockVertex};
pub use weld::{TooManyVertices, Welder};

/// What the other isoscatter crates need from this one and a user should not: the share of
/// thin blocks that stops the lattice's refinement and the covered box of a stencil source;
/// and the steps of the method whose documentation examples are compiled as doc tests (the
/// global lattice, marching tetrahedra, the samples of a triangle, the projection, the
/// vertex on a lattice edge).
///
/// **Not a stable API**: it follows the workspace's needs and may change in any release.
#[doc(hidden)]
pub mod internals {
    pub use crate::lattice::Lattice;
    pub use crate::marching::march_tet;
    pub use crate::params::THIN_SHARE;
    pub use crate::projection::project;
    pub use crate::sampling::{sample_triangle, OwnedBox};
    pub use crate::source::covered_box;
    pub use crate::vertex::edge_vertex;

    /// The same steps in the plane.
    pub mod plane {
        pub use crate::plane::marching::march_triangle;
        pub use crate::plane::sampling::{sample_segment, OwnedBox2};
        pub use crate::projection::project;
    }
}
