//! # isoscatter-contour
//!
//! The point-based isosurface of Co, Hamann, Joy et al. (2005, §6): over each stencil's local
//! tetrahedrization, [marching tetrahedra](marching) give an initial triangle approximation of
//! `F = iso`; the triangles are [sampled](sampling) on a global lattice of spacing `h`, only
//! the samples inside the stencil's owned box are kept, and each is
//! [projected](projection) onto the surface of the interpolant by Newton's method. The
//! [driver] marches the stencils in parallel (rayon), streams the points into a [`Sink`] in
//! stencil order (the output does not depend on the number of threads) and counts everything
//! in a [`ContourReport`].
//!
//! The crate accepts any [`ScalarField`](isoscatter_core::ScalarField) (unit-cube
//! coordinates, as the stencils): it never depends on a particular interpolant.
//!
//! ## Entry points
//! - [`run`]: the marching stencil over any [`StencilSource`] (the mesh crate's
//!   `Stencils`, or [`KuhnStencils`] for a regular lattice).
//! - [`contour_stencil`]: one stencil.
//! - [`ContourParams::for_cell_size`]: the defaults tied to the binning cell size.
//!
//! ## Guarantees
//! - Every emitted point `x` satisfies `|F(x) − iso| <= tolerance · |∇F(x)|` with `F` and
//!   `∇F` evaluated at `x`; samples that do not get there are dropped and counted by reason.
//! - The owned boxes tile the covered box with a half-open rule ([`sampling::OwnedBox`]):
//!   no sample is taken twice by overlapping stencils and none is missed between them.
//!
//! - A stencil whose values all lie on one side of every isovalue (none `>= iso` or none
//!   `< iso`) cannot meet the surface and is skipped before its tetrahedrization.
//!
//! ## Measurements (2-core machine, shared and loaded; `examples/table1.rs` of the root package)
//! Points to surface, the whole pipeline, default parameters:
//!
//! | data set | points | l_b | stencils (skipped) | tets | samples | total | peak RSS |
//! |---|---|---|---|---|---|---|---|
//! | buckyball analog | 20,000 | 4 | 729 (457) | 0.20 M | 6,257 | 0.63 s | 18 MB |
//! | silicium analog | 17,532 | 4 | 144 (1) | 0.35 M | 7,527 | 0.58 s | 19 MB |
//! | head analog | 345,452 | 5 | 4,913 (3,730) | 5.1 M | 31,290 | 14.1 s | 257 MB |
//!
//! On analytic fields over Kuhn stencils (tests/analytic.rs): every point within the
//! tolerance of the exact sphere and torus, every true surface point within `2h` of an
//! output point, 0.25 % (sphere) and 0.52 % (torus) of the points with a neighbour closer
//! than `h/10` (where the projection axis changes between neighbouring triangles).
//!
//! ## Example
//! ```
//! use isoscatter_contour::{run, ContourParams, KuhnStencils, Surface};
//! use isoscatter_core::{analytic::SphereDistance, Aabb, Normalization, Point3};
//!
//! let sphere = SphereDistance { center: Point3::new(0.5, 0.5, 0.5), radius: 0.3 };
//! let cube = Aabb::new(Point3::origin(), Point3::new(1.0, 1.0, 1.0));
//! let stencils = KuhnStencils::new(&sphere, cube, [16; 3], 2);
//! let params = ContourParams::for_cell_size(1.0 / 16.0);
//! let mut surface = Surface::new();
//! let report = run(&stencils, &sphere, &[0.0], &params, &Normalization::identity(),
//!                  &mut surface, None)?;
//! assert_eq!(report.projected as usize, surface.len());
//! for p in &surface.points {
//!     assert!(((p.position - sphere.center).norm() - 0.3).abs() <= params.tolerance);
//! }
//! # Ok::<(), isoscatter_contour::ContourError>(())
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod check;
pub mod driver;
pub mod error;
pub mod kuhn;
pub mod lattice;
pub mod marching;
pub mod params;
pub mod plane;
pub mod projection;
pub mod report;
pub mod sampling;
pub mod seeds;
pub mod sink;
pub mod track;
pub mod vertex;
pub mod weld;

pub use driver::{
    covered_box, finish_report, mesh_range, run, run_lattice, EmitFn, LocalMesh, Progress,
    ProgressFn, StencilSource,
};
pub use error::{ContourError, SinkError};
pub use kuhn::KuhnStencils;
pub use params::ContourParams;
pub use projection::DropReason;
pub use report::{ContourReport, DropCounts};
pub use sink::{Face, Mesh, Sink, Surface, SurfaceInfo, SurfacePoint};
pub use weld::Welder;
