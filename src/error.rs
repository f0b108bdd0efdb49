//! The top-level error: every stage's error, chained.

/// An error of the pipeline, from any stage; [`std::error::Error::source`] gives the stage's
/// own error with the place where it broke.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The data or the parameters (validation, normalization, octree, binning grid).
    #[error("data: {0}")]
    Data(#[from] isoscatter_core::DataError),
    /// Building the interpolant.
    #[error("interpolant: {0}")]
    Interp(#[from] isoscatter_interp::InterpError),
    /// Building the stencils (regularization, tetrahedrization).
    #[error("domain cover: {0}")]
    Mesh(#[from] isoscatter_mesh::MeshError),
    /// Contouring (parameters, the sink, cancellation).
    #[error("contouring: {0}")]
    Contour(#[from] isoscatter_contour::ContourError),
}
