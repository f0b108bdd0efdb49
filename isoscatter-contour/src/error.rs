//! The error type of the contouring stage.

use isoscatter_mesh::MeshError;

/// The error a [`Sink`](crate::Sink) returns (an I/O error of a file writer, for instance).
pub type SinkError = Box<dyn std::error::Error + Send + Sync + 'static>;

/// An error while contouring.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ContourError {
    /// A stencil could not be built or tetrahedrized.
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// The sink refused the output.
    #[error("the sink failed after {stencils_done} stencils")]
    Sink {
        /// Stencils whose output had been written before the failure.
        stencils_done: usize,
        /// What the sink reported.
        #[source]
        source: SinkError,
    },
    /// The progress callback asked to stop.
    #[error("cancelled after {stencils_done} of {stencils_total} stencils")]
    Cancelled {
        /// Stencils whose output reached the sink.
        stencils_done: usize,
        /// Stencils in all.
        stencils_total: usize,
    },
    /// A parameter is out of its range.
    #[error("contour parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// The parameter's name (as in [`ContourParams`](crate::ContourParams)).
        name: &'static str,
        /// Its value.
        value: f64,
        /// What is expected.
        reason: &'static str,
    },
    /// Another part of a distributed run failed before the meshing pass (this part stopped
    /// there; the other part's error says why).
    #[error("another part of the run failed")]
    OtherPart,
    /// An isovalue is NaN or infinite.
    #[error("isovalue {index} is not finite ({value})")]
    NonFiniteIsovalue {
        /// Its index in the list of isovalues.
        index: usize,
        /// The value.
        value: f64,
    },
}
