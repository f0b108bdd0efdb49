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
//! - [`extract_into`]: the same streamed into any [`Sink`] (a file writer such as
//!   `io::FileSink` keeps memory bounded), with [`Options`]: progress and cancellation, the
//!   [`Stage`] in progress, the mesh, contour parameters.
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
//! ## Feature flags
//! - `io`: `isoscatter::io`, file I/O — the readers (CSV/TSV, XYZ, PLY, legacy VTK, VTK XML
//!   `.vtp` and `.vtu`, NumPy `.npy`), the streaming PLY and VTP writers and `io::FileSink`,
//!   with atomic writes. Pure Rust.
//! - `mpi`: `isoscatter::distributed`, the driver over MPI (needs an MPI library and
//!   libclang).
//!
//! Neither is on by default: without them the crate does no I/O and needs no system library.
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
#![cfg_attr(docsrs, feature(doc_cfg))]

pub mod budget;
#[cfg(feature = "mpi")]
#[cfg_attr(docsrs, doc(cfg(feature = "mpi")))]
pub mod distributed;
mod error;
#[cfg(feature = "io")]
#[cfg_attr(docsrs, doc(cfg(feature = "io")))]
pub mod io;
mod pipeline;
pub mod plane;
mod report;
mod stage;

pub use error::Error;
pub use pipeline::{extract, extract_into, extract_with_field, Options};
pub use report::{BuildReport, Report, Timings};
pub use stage::Stage;

pub use isoscatter_contour as contour;
pub use isoscatter_core as core;
pub use isoscatter_interp as interp;
pub use isoscatter_mesh as mesh;
pub use nalgebra;

pub use isoscatter_contour::{
    ContourParams, ContourReport, DropCounts, Face, Mesh, Progress, SinkError, SurfaceInfo,
    SurfacePoint,
};

/// # Examples
/// A sink of one's own: count the points and faces of each isovalue as they stream by,
/// keeping nothing else in memory.
/// ```
/// use isoscatter::{core::datasets, Face, Options, Params, Point3, ScatteredData, Sink,
///                  SinkError, SurfaceInfo, SurfacePoint};
///
/// #[derive(Default)]
/// struct Count { points: Vec<usize>, faces: Vec<usize> }
///
/// impl Sink for Count {
///     fn begin(&mut self, info: &SurfaceInfo) -> Result<(), SinkError> {
///         self.points = vec![0; info.isovalues.len()];
///         self.faces = vec![0; info.isovalues.len()];
///         Ok(())
///     }
///     fn points(&mut self, points: &[SurfacePoint]) -> Result<(), SinkError> {
///         points.iter().for_each(|p| self.points[p.iso as usize] += 1);
///         Ok(())
///     }
///     fn faces(&mut self, faces: &[Face]) -> Result<(), SinkError> {
///         faces.iter().for_each(|f| self.faces[f.iso as usize] += 1);
///         Ok(())
///     }
/// }
///
/// let pts = datasets::uniform_cube(2000, 4);
/// let vals = pts.iter().map(|p| (p - Point3::new(0.5, 0.5, 0.5)).norm()).collect();
/// let data = ScatteredData::new(pts, vals)?;
/// let mut count = Count::default();
/// let mut opts = Options::default();
/// opts.mesh = true;
/// isoscatter::extract_into(&data, &[0.2, 0.35], &Params::default(), &mut count, opts)?;
/// assert!(count.points.iter().all(|&n| n > 50));
/// // a closed surface of V vertices has about 2V triangles
/// assert!(count.faces[0] > count.points[0]);
/// # Ok::<(), isoscatter::Error>(())
/// ```
pub use isoscatter_contour::Sink;

/// # Examples
/// The in-memory sink of [`extract`], with the mesh resolved per isovalue.
/// ```
/// use isoscatter::{core::datasets, Options, Params, Point3, ScatteredData, Surface};
/// let pts = datasets::uniform_cube(2000, 6);
/// let vals = pts.iter().map(|p| (p - Point3::new(0.5, 0.5, 0.5)).norm()).collect();
/// let data = ScatteredData::new(pts, vals)?;
/// let mut surface = Surface::new();
/// let mut opts = Options::default();
/// opts.mesh = true;
/// isoscatter::extract_into(&data, &[0.3], &Params::default(), &mut surface, opts)?;
/// let mesh = surface.mesh(0);
/// assert_eq!(mesh.vertices.len(), surface.points_of(0).count());
/// assert!(mesh.faces.iter().flatten().all(|&i| (i as usize) < mesh.vertices.len()));
/// # Ok::<(), isoscatter::Error>(())
/// ```
pub use isoscatter_contour::Surface;
pub use isoscatter_core::{
    Aabb, BinningGrid, BinningRule, DataError, Domain, DuplicatePolicy, HardyConstant, InUnitCube,
    InWorld, Normalization, Octree, Params, Point3, ScalarField, ScatteredData, Vector3,
};
pub use isoscatter_interp::{FitProgress, FitProgressFn, InterpError, MpuField};
pub use isoscatter_mesh::MeshError;

/// The README's Rust examples, compiled as doc tests (with the `io` feature they use).
#[cfg(all(doctest, feature = "io"))]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
