//! [`Delaunay3`]: incremental 3D Delaunay tetrahedrization on exact predicates.
//!
//! INTERFACE STUB: the signatures below are the contract the stencil code and the contouring
//! crate build against; the implementation replaces the bodies.

use isoscatter_core::{Degeneracy, Point3};

/// Why a point set could not be tetrahedrized.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DelaunayError {
    /// Fewer than 4 distinct points, or all points collinear or coplanar.
    #[error("the points do not span 3D: {0}")]
    NotThreeDimensional(Degeneracy),
    /// A coordinate is NaN or infinite.
    #[error("point {index} has a non-finite coordinate")]
    NonFinite {
        /// The point's index in the input.
        index: usize,
    },
    /// More points than `u32` indices can address.
    #[error("{0} points: at most 2^32 - 2 are supported")]
    TooManyPoints(usize),
}

/// A reusable 3D Delaunay tetrahedrization. One object per thread: after warm-up,
/// [`triangulate`](Self::triangulate) allocates nothing for point sets no larger than before.
#[derive(Clone, Debug, Default)]
pub struct Delaunay3 {
    _private: (),
}

impl Delaunay3 {
    /// An empty tetrahedrization.
    pub fn new() -> Self {
        Self::default()
    }

    /// Tetrahedrizes `points` (replacing any previous result). Exact duplicates are mapped to
    /// one vertex. The result depends only on the input (order included), never on timing.
    ///
    /// # Errors
    /// [`DelaunayError`] for fewer than 3 dimensions or non-finite input.
    pub fn triangulate(&mut self, points: &[Point3]) -> Result<(), DelaunayError> {
        let _ = points;
        unimplemented!("Delaunay3::triangulate")
    }

    /// The finite tetrahedra as indices into the last input slice, each positively oriented:
    /// `robust::orient3d(a, b, c, d) < 0` (robust's convention: `d` below the plane `a b c`
    /// seen counterclockwise) is documented in the implementation with a test of the sign.
    pub fn tets(&self) -> &[[u32; 4]] {
        unimplemented!("Delaunay3::tets")
    }

    /// Checks every invariant (orientation, adjacency, hull faces, empty circumspheres with
    /// exact predicates, every distinct input point a vertex, volumes sum to the hull's).
    ///
    /// # Errors
    /// A message naming the first broken invariant.
    pub fn sanity_check(&self, points: &[Point3]) -> Result<(), String> {
        let _ = points;
        unimplemented!("Delaunay3::sanity_check")
    }
}
