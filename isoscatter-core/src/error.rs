//! The error type of the core crate: what is wrong with the user's data, and where.

/// Why a set of points does not span a 3D domain.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Degeneracy {
    /// Every point has the same coordinates.
    Coincident,
    /// All points lie on one line.
    Collinear,
    /// All points lie in one plane.
    Coplanar,
}

impl std::fmt::Display for Degeneracy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Degeneracy::Coincident => "all points coincide",
            Degeneracy::Collinear => "all points are collinear",
            Degeneracy::Coplanar => "all points are coplanar",
        })
    }
}

/// An error in the input data or parameters. Indices name the point as the caller gave it
/// (0-based, before duplicates are merged).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DataError {
    /// A coordinate is NaN or infinite.
    #[error("point {index}: coordinate {axis} is not finite ({value})")]
    NonFiniteCoordinate {
        /// The point's index.
        index: usize,
        /// The axis (`'x'`, `'y'` or `'z'`).
        axis: char,
        /// The offending value.
        value: f64,
    },
    /// A value is NaN or infinite.
    #[error("point {index}: value is not finite ({value})")]
    NonFiniteValue {
        /// The point's index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// Positions and values have different lengths.
    #[error("{positions} positions but {values} values")]
    LengthMismatch {
        /// Number of positions given.
        positions: usize,
        /// Number of values given.
        values: usize,
    },
    /// Fewer than 4 distinct points: no 3D domain.
    #[error("{distinct} distinct points ({given} given): at least 4 are needed for a 3D domain")]
    TooFewPoints {
        /// Points given.
        given: usize,
        /// Distinct points after merging duplicates.
        distinct: usize,
    },
    /// The points do not span 3D.
    #[error("the data has no 3D extent: {0}")]
    Degenerate(Degeneracy),
    /// Fewer than 3 distinct points: no 2D domain (the plane's
    /// [`ScatteredData2`](crate::plane::ScatteredData2)).
    #[error("{distinct} distinct points ({given} given): at least 3 are needed for a 2D domain")]
    TooFewPoints2 {
        /// Points given.
        given: usize,
        /// Distinct points after merging duplicates.
        distinct: usize,
    },
    /// The points do not span the plane (all coincident or collinear; the plane's
    /// [`ScatteredData2`](crate::plane::ScatteredData2)).
    #[error("the data has no 2D extent: {0}")]
    Degenerate2(Degeneracy),
    /// The data's extent (the longest side of the bounding box) cannot be normalized to the
    /// unit cube in floating point: below `1/f64::MAX` (about 5.6e-309, subnormal
    /// coordinates) its reciprocal overflows, and it overflows itself when the coordinates span
    /// more than `f64::MAX`.
    #[error(
        "the data's extent ({extent:e}) is out of the range that can be normalized (about \
         5.6e-309 to 1.8e308): rescale the coordinates"
    )]
    ExtentOutOfRange {
        /// The longest side of the bounding box (`inf` when it overflows).
        extent: f64,
    },
    /// Two points share their coordinates but not their values, under
    /// [`DuplicatePolicy::Error`](crate::DuplicatePolicy::Error).
    #[error("points {first} and {second} share coordinates but have values {first_value} and {second_value}")]
    ConflictingDuplicates {
        /// The first point's index.
        first: usize,
        /// The second point's index.
        second: usize,
        /// The first point's value.
        first_value: f64,
        /// The second point's value.
        second_value: f64,
    },
    /// A parameter is out of its range.
    #[error("parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// The parameter's name (as in [`Params`](crate::Params)).
        name: &'static str,
        /// Its value.
        value: f64,
        /// What is expected.
        reason: &'static str,
    },
}
