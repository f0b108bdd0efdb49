//! [`MeshError2`]: what can go wrong while building the plane's domain cover.

/// An error while building the 2D stencils: [`MeshError`](crate::MeshError) in the plane.
pub type MeshError2 = crate::MeshError<2>;
