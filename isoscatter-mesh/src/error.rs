//! The error type of the mesh crate.

use crate::delaunay::DelaunayError;

/// An error while building the domain cover.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MeshError {
    /// A stencil's tetrahedrization failed.
    #[error("stencil {stencil}: {source}")]
    Delaunay {
        /// The stencil's id.
        stencil: usize,
        /// What went wrong.
        #[source]
        source: DelaunayError,
    },
}
