//! # isoscatter
//!
//! Isosurfaces extracted directly from large 3D scattered data — points `(x, y, z)` with one
//! scalar value each, no mesh, no grid — by the method of Co, Hamann, Joy et al. (2005):
//! local Delaunay tetrahedrizations of 3×3×3 stencils of binning cells that provably cover
//! the domain, an interpolant of blended local Hardy multiquadrics (MPU), and a point-based
//! isosurface: marching-tetrahedra triangles, sampled and projected by Newton's method onto
//! the interpolant's own surface `F = iso`.
//!
//! ## Entry points
//! - [`extract`]: data in, [`Surface`] (points with normals and splat radii) and [`Report`]
//!   out.
//! - [`extract_into`]: the same streamed into any [`Sink`] (a file writer keeps memory
//!   bounded), with [`Options`]: progress and cancellation, triangles, contour parameters.
//! - [`extract_with_field`]: your own [`ScalarField`] (in your coordinates) instead of the
//!   paper's interpolant.
//!
//! The stages are the crates [`core`] (data, octree, binning grid, parameters),
//! [`interp`] (the interpolant), [`mesh`] (the domain cover) and [`contour`] (the point-based
//! surface), re-exported here.
//!
//! ## Example
//! ```
//! use isoscatter::{core::datasets, Params, Point3, ScatteredData};
//!
//! // 5000 random points in the unit cube, valued by the distance to the centre.
//! let c = Point3::new(0.5, 0.5, 0.5);
//! let pts = datasets::uniform_cube(5000, 7);
//! let vals: Vec<f64> = pts.iter().map(|p| (p - c).norm()).collect();
//! let data = ScatteredData::new(pts, vals)?;
//!
//! let (surface, report) = isoscatter::extract(&data, &[0.3], &Params::default())?;
//! // The sphere of radius 0.3, as points on the interpolant's isosurface.
//! let rms = (surface.points.iter().map(|p| ((p.position - c).norm() - 0.3).powi(2)).sum::<f64>()
//!     / surface.len() as f64).sqrt();
//! assert!(rms < 0.01, "{rms}");
//! assert_eq!(report.contour.projected as usize, surface.len());
//! # Ok::<(), isoscatter::Error>(())
//! ```
//!
//! ## Guarantees
//! - Every emitted point `x` satisfies `|F(x) − iso| <= newton_tol · |∇F(x)|` (unit-cube
//!   units) for the interpolant `F`; samples that cannot be projected are dropped and counted
//!   by reason in [`Report::contour`].
//! - The output (order and bytes) does not depend on the number of threads.
//! - Lengths in [`Params`] are unit-cube units (the data's longest side is 1); the surface is
//!   in the caller's coordinates.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

#[cfg(feature = "mpi")]
pub mod distributed;
mod error;
mod pipeline;
pub mod plane;
mod report;

pub use error::Error;
pub use pipeline::{extract, extract_into, extract_with_field, Options};
pub use report::{BuildReport, Report, Timings};

pub use isoscatter_contour as contour;
pub use isoscatter_core as core;
pub use isoscatter_interp as interp;
pub use isoscatter_mesh as mesh;
pub use nalgebra;

pub use isoscatter_contour::{
    ContourParams, ContourReport, DropCounts, Face, Mesh, Progress, Sink, SinkError, Surface,
    SurfaceInfo, SurfacePoint,
};
pub use isoscatter_core::{
    Aabb, BinningGrid, BinningRule, DataError, Domain, DuplicatePolicy, HardyConstant, InUnitCube,
    InWorld, Normalization, Octree, Params, Point3, ScalarField, ScatteredData, Vector3,
};
pub use isoscatter_interp::{InterpError, MpuField};
pub use isoscatter_mesh::MeshError;
