//! [`Triangulator2`]: the local Delaunay triangulation of one stencil, by spade.

use isoscatter_core::plane::Point2;
use spade::{DelaunayTriangulation, Triangulation};

/// A reusable Delaunay triangulator of small point sets on [spade](https://docs.rs/spade)
/// (exact predicates, degenerate-safe): feed it points, take its triangles as index triples
/// into the points given.
///
/// - Points are inserted one by one, in the given order, into a triangulation that keeps its
///   buffers from one call to the next (stencil points come cell by cell, so each walk is
///   short). The same input gives the same triangles.
/// - Triangles are counter-clockwise (positive `orient2d`), the inner faces of spade.
/// - Duplicate positions: the first occurrence is kept, the later ones are triangle-free
///   (counted in [`duplicates`](Self::duplicates)). Collinear input (or fewer than 3 distinct
///   points) gives no triangle and no error.
/// - Coordinates smaller in magnitude than [`spade::MIN_ALLOWED_VALUE`] (about 1.8e-43) are
///   rounded to 0 by [`spade::mitigate_underflow`]; NaN, infinite and huge coordinates are an
///   error naming the point.
///
/// ```
/// use isoscatter_core::plane::Point2;
/// use isoscatter_mesh::plane::Triangulator2;
/// let pts = [Point2::new(0.0, 0.0), Point2::new(1.0, 0.0), Point2::new(1.0, 1.0),
///            Point2::new(0.0, 1.0), Point2::new(1.0, 0.0)]; // a duplicate
/// let mut t = Triangulator2::new();
/// let tris = t.triangulate(&pts).unwrap();
/// assert_eq!(tris.len(), 2);
/// assert!(tris.iter().all(|t| !t.contains(&4)));
/// assert_eq!(t.duplicates(), 1);
/// ```
#[derive(Clone, Debug, Default)]
pub struct Triangulator2 {
    dt: DelaunayTriangulation<spade::Point2<f64>>,
    /// Vertex index in `dt` -> index of the input point.
    map: Vec<u32>,
    triangles: Vec<[u32; 3]>,
    duplicates: usize,
}

impl Triangulator2 {
    /// An empty triangulator.
    pub fn new() -> Self {
        Self::default()
    }

    /// Triangulates `points` and returns the triangles, as indices into `points`.
    ///
    /// # Errors
    /// Spade's [`InsertionError`](spade::InsertionError) with the index of the first point it
    /// refused (NaN, infinite or beyond [`spade::MAX_ALLOWED_VALUE`]).
    pub fn triangulate(
        &mut self,
        points: &[Point2],
    ) -> Result<&[[u32; 3]], (usize, spade::InsertionError)> {
        self.dt.clear();
        self.map.clear();
        self.triangles.clear();
        self.duplicates = 0;
        for (i, p) in points.iter().enumerate() {
            let q = spade::mitigate_underflow(spade::Point2::new(p.x, p.y));
            let h = self.dt.insert(q).map_err(|e| (i, e))?;
            if h.index() == self.map.len() {
                self.map.push(i as u32);
            } else {
                self.duplicates += 1;
            }
        }
        let map = &self.map;
        self.triangles.extend(
            self.dt
                .inner_faces()
                .map(|f| f.vertices().map(|v| map[v.fix().index()])),
        );
        Ok(&self.triangles)
    }

    /// The triangles of the last call.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// How many points of the last call repeated an earlier position (and were left out).
    pub fn duplicates(&self) -> usize {
        self.duplicates
    }

    /// The spade triangulation of the last call (its vertex `k` is the input point
    /// [`input_index`](Self::input_index)`(k)`), for point location or natural-neighbour
    /// interpolation.
    pub fn delaunay(&self) -> &DelaunayTriangulation<spade::Point2<f64>> {
        &self.dt
    }

    /// The input index of spade's vertex `k` of the last call.
    pub fn input_index(&self, k: usize) -> u32 {
        self.map[k]
    }
}

/// The Delaunay triangulation of an `n[0] × n[1]` lattice of points numbered x fastest: two
/// counter-clockwise triangles per unit square, split along the diagonal from its lowest to its
/// highest corner. The 4 corners of a lattice square are cocircular and its circumcircle holds
/// no other lattice point, so this is a Delaunay triangulation (the one used for stencils
/// without data points, which are lattices of filler centres).
///
/// ```
/// let t = isoscatter_mesh::internals::lattice_triangles([3, 2]);
/// assert_eq!(t, vec![[0, 1, 4], [0, 4, 3], [1, 2, 5], [1, 5, 4]]);
/// ```
pub fn lattice_triangles(n: [usize; 2]) -> Vec<[u32; 3]> {
    let id = |i: usize, j: usize| (i + n[0] * j) as u32;
    let mut out = Vec::new();
    for j in 0..n[1].saturating_sub(1) {
        for i in 0..n[0].saturating_sub(1) {
            out.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            out.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    out
}
