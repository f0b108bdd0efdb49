//! [`InterpError`]: what can go wrong when building an interpolant, and where.

use isoscatter_core::DataError;

/// An error building an interpolant. Evaluation never fails: a built field answers everywhere.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum InterpError {
    /// The data or the parameters were refused by `isoscatter-core`'s validation.
    #[error("invalid input: {0}")]
    Data(#[from] DataError),
    /// Points and values have different lengths.
    #[error("{points} points but {values} values")]
    LengthMismatch {
        /// Number of points given.
        points: usize,
        /// Number of values given.
        values: usize,
    },
    /// No points at all.
    #[error("no data points: an interpolant needs at least one")]
    Empty,
    /// A point coordinate or a value is NaN or infinite.
    #[error("point {index}: {what} is not finite")]
    NonFinite {
        /// The point's index (the caller's order).
        index: usize,
        /// `"coordinate"` or `"value"`.
        what: &'static str,
    },
    /// A Hardy constant `c` that is not a positive finite number (or could not be derived
    /// from the point spacing, e.g. for a single point under the nearest-neighbour rule).
    #[error("Hardy constant c = {0} is not a positive finite number")]
    BadHardyConstant(f64),
    /// The evaluation domain box has no volume or is not finite.
    #[error("the evaluation domain box is empty or not finite")]
    BadDomain,
    /// The fit progress callback returned `ControlFlow::Break` (see
    /// [`MpuField::from_octree_with_progress`](crate::MpuField::from_octree_with_progress)).
    #[error("cancelled after {done} of {total} local fits")]
    Cancelled {
        /// Local fits done when the run stopped.
        done: usize,
        /// Local fits in all.
        total: usize,
    },
    /// A box of a part's region misses the domain box on an axis (see
    /// [`Region::reach`](crate::Region::reach)): the part would not evaluate there as the
    /// whole field does.
    #[error("a box of the region's reach misses the evaluation domain box on an axis")]
    BadRegion,
    /// The nodes, rows or fits given to assemble a part of a field do not make one (see
    /// [`MpuField::from_placed_fits`](crate::MpuField::from_placed_fits)).
    #[error("the placed nodes and fits do not make a field: {0}")]
    Assembly(&'static str),
}
