//! The error type of the mesh crate.

use crate::delaunay::DelaunayError;

/// An error while building the domain cover, in space or in the plane
/// ([`MeshError2`](crate::plane::MeshError2) is `MeshError<2>`).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MeshError<const D: usize = 3> {
    /// A stencil's tetrahedrization failed (in space).
    #[error("stencil {stencil}: {source}")]
    Delaunay {
        /// The stencil's id.
        stencil: usize,
        /// What went wrong.
        #[source]
        source: DelaunayError,
    },
    /// Spade refused a stencil point (in the plane): a coordinate NaN, infinite or beyond
    /// [`spade::MAX_ALLOWED_VALUE`] (subnormal-small ones are rounded to 0, see
    /// [`Triangulator2`](crate::plane::Triangulator2)).
    #[error("stencil {stencil}: point {point} cannot be triangulated: {source}")]
    Triangulation {
        /// The stencil's id.
        stencil: usize,
        /// The point's index within the stencil.
        point: usize,
        /// What spade said.
        #[source]
        source: spade::InsertionError,
    },
    /// Two inputs that must have one length do not.
    #[error("{what}: expected {expected} entries, got {got}")]
    LengthMismatch {
        /// Which input.
        what: &'static str,
        /// The length it must have.
        expected: usize,
        /// The length it has.
        got: usize,
    },
    /// The binning grid names a data point that `positions` does not hold.
    #[error("the binning grid refers to data point {index}, but only {len} positions were given")]
    PointIndexOutOfRange {
        /// The index the grid holds.
        index: usize,
        /// The number of positions given.
        len: usize,
    },
    /// A stencil width below 2 (a window must hold a 2×2×2 block of cells, in the plane 2×2).
    #[error("stencil width {0}: at least 2 cells are needed")]
    InvalidWidth(usize),
    /// A hand-made window plan is malformed.
    #[error("window plan, axis {axis}: {reason}")]
    InvalidWindows {
        /// The axis (0, 1, 2 for x, y, z).
        axis: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// The field gave a NaN or infinite value at a synthetic point (a filler or an owned-box
    /// corner centre).
    #[error("the field is not finite ({value}) at the centre of cell {cell:?}")]
    NonFiniteFieldValue {
        /// The cell whose centre was evaluated.
        cell: [usize; D],
        /// The value the field gave.
        value: f64,
    },
    /// A stencil id beyond the plan.
    #[error("stencil {id} requested, but the plan has {len}")]
    StencilOutOfRange {
        /// The id asked for.
        id: usize,
        /// The number of stencils.
        len: usize,
    },
}
