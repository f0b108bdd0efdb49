//! [`IsolineError`]: the errors of the 2D contouring.

use crate::error::ContourError;
use isoscatter_mesh::plane::MeshError2;

/// An error while contouring in the plane.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IsolineError {
    /// A stencil could not be built or triangulated.
    #[error(transparent)]
    Mesh(#[from] MeshError2),
    /// A parameter out of range, a non-finite isovalue, or a cancellation (the variants of
    /// the 3D stage, shared).
    #[error(transparent)]
    Contour(#[from] ContourError),
}
