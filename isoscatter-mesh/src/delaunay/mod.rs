//! [`Delaunay3`]: incremental 3D Delaunay tetrahedrization on exact predicates, correct on
//! degenerate input (lattices, cospherical and coplanar points, duplicates).
//!
//! The method and its guarantees are documented on [`Delaunay3`].

mod bigint;
mod build;
mod check;
mod exact;
mod order;
pub mod predicates;

use isoscatter_core::{Degeneracy, Point3};

/// The symbolic vertex at infinity.
pub(crate) const INF: u32 = u32::MAX;
/// Marks a dead tetrahedron (in slot 0 of its vertices).
pub(crate) const DEAD: u32 = u32::MAX - 1;

/// The largest number of input points [`Delaunay3::triangulate`] accepts: `2^26` (the
/// tetrahedron records address `2^30` tetrahedra, about 6.5 per point).
pub const MAX_POINTS: usize = 1 << 26;

/// Sets of at least this many points are inserted in BRIO/Morton order by default (faster than
/// input order above it, slower below: the measurements are in docs/MEASUREMENTS.md).
pub const DEFAULT_SPATIAL_SORT_THRESHOLD: usize = 100;

/// Why a point set could not be tetrahedrized.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DelaunayError {
    /// Fewer than 4 distinct points, or all points collinear or coplanar (an empty input is
    /// reported as [`Degeneracy::Coincident`]).
    #[error("the points do not span 3D: {0}")]
    NotThreeDimensional(Degeneracy),
    /// A coordinate is NaN or infinite.
    #[error("point {index} has a non-finite coordinate")]
    NonFinite {
        /// The point's index in the input.
        index: usize,
    },
    /// More points than [`MAX_POINTS`].
    #[error("{0} points: at most 2^26 are supported")]
    TooManyPoints(usize),
    /// The tetrahedrization needs more than `2^30` tetrahedron records (only for adversarial
    /// input: about 6.5 per point on ordinary data).
    #[error("more than 2^30 tetrahedra")]
    TooManyTetrahedra,
    /// An internal invariant broke (a bug: please report it with the input).
    #[error("internal error: {0}")]
    Internal(&'static str),
}

/// One tetrahedron: vertices and, across the face opposite vertex `i`, the neighbour
/// `n[i] = 4 * tet + slot` (the slot of the neighbour's vertex opposite the shared face).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Tet {
    pub(crate) v: [u32; 4],
    pub(crate) n: [u32; 4],
}

/// A boundary triangle of the cavity: the new tetrahedron's vertices (the cavity tet's with
/// slot `i` replaced by the new point) and the tetrahedron outside.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Boundary {
    pub(crate) v: [u32; 4],
    pub(crate) i: u32,
    pub(crate) out: u32,
}

/// A slot of the edge table that pairs up the faces of new tetrahedra.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Slot {
    pub(crate) key: u64,
    pub(crate) face: u32,
    pub(crate) stamp: u32,
}

/// A reusable 3D Delaunay tetrahedrization. One object per thread: after warm-up,
/// [`triangulate`](Self::triangulate) allocates nothing for point sets no larger than before
/// (scratch space is reserved in proportion to the set size; only adversarial input, with a
/// single insertion's cavity larger than the whole set, could outgrow it).
///
/// # Algorithm
/// Incremental Bowyer–Watson with an *infinite vertex* (no super-tetrahedron, as in CGAL):
/// the convex hull's outside is tiled by *infinite tetrahedra*, one per hull triangle, whose
/// fourth vertex is the symbolic point at infinity. Each insertion of a point `p`
/// 1. **locates** `p` by a remembering stochastic visibility walk from the last created
///    tetrahedron (exact `orient3d` signs; the face order is drawn from a fixed-seed generator,
///    so the walk terminates on any triangulation and the result is deterministic; a linear scan
///    backs it up after a step limit). The walk ends in a finite tetrahedron whose closure holds
///    `p`, or in an infinite one whose hull triangle `p` lies strictly beyond. If `p` equals a
///    vertex of the finite tetrahedron it is an **exact duplicate** and is mapped to that vertex
///    (a point of a closed tetrahedron that is a vertex of the triangulation is one of its four
///    corners);
/// 2. grows the **cavity**, the connected set of tetrahedra in conflict with `p`, by a
///    depth-first search from the located one (per-tet stamps: nothing is cleared between
///    insertions);
/// 3. deletes the cavity (its records go to a free list) and joins `p` to every boundary
///    triangle of it; the new tetrahedra find their neighbours through a small open-addressing
///    table keyed by the edge opposite `p` in each new face.
///
/// Tetrahedra are compact records of four vertex and four neighbour indices (`u32`, the
/// neighbour index also carries the face slot on the other side in its low two bits).
/// Sets of at least [`Delaunay3::spatial_sort_threshold`] points (default
/// [`DEFAULT_SPATIAL_SORT_THRESHOLD`]) are inserted in a biased randomized insertion order
/// (BRIO) with Morton order inside each round; smaller sets in input order. The randomness is a
/// fixed hash of the input index: the same input always gives the same tetrahedra, in the same
/// order.
///
/// # Degeneracy rules, and why they give a valid Delaunay tetrahedrization
/// No symbolic perturbation is used; every sign is exact. `robust`'s floating-point filter
/// (stage A of Shewchuk's predicates) decides almost every call on random data; the undecided
/// ones (many on lattices and voxel centres) go to exact integer arithmetic (384-bit
/// fixed-width when the call's coordinates span at most 62 bits, arbitrary range otherwise),
/// which unlike floating-point expansions cannot underflow. The sign convention and the
/// filter's input range are documented in `delaunay/predicates.rs`.
/// - A finite tetrahedron is in conflict with `p` iff `insphere > 0`: `p` strictly inside its
///   circumsphere. Cospherical is *not* in conflict.
/// - An infinite tetrahedron with hull triangle `f` is in conflict iff `orient3d(f, p) > 0`
///   (`p` strictly beyond `f`), or `orient3d(f, p) = 0` and the finite tetrahedron behind `f`
///   is in conflict. In the plane of `f`, the circumsphere of the tetrahedron behind `f` cuts
///   exactly the circumcircle of `f`, so this is "p inside the open half-space beyond f or inside
///   the open circumdisc of f": the limit of the circumballs of `f` and a point moving to
///   infinity beyond `f`. Call this the generalized circumball of the infinite tetrahedron.
///
/// *Invariant:* the tetrahedrization (finite and infinite) is Delaunay: no vertex lies strictly
/// inside any (generalized) circumball. *Star-shapedness:* let `t` be in the cavity and `t'` its
/// neighbour across a boundary triangle `f` of the cavity (so `t'` is not in conflict). The balls
/// of `t` and `t'` both pass through the circle of `f`; on the side `B` of `f` holding `t'`,
/// the Delaunay invariant (the apex of `t'` is not strictly inside the ball of `t`) nests them:
/// `ball(t) ∩ B ⊆ ball(t') ∩ B`, with equality of the open balls when the apex of `t'` is
/// cospherical. Since `p` is strictly inside `ball(t)` and not strictly inside `ball(t')`, `p`
/// is not strictly on side `B`; if `p` lay in the plane of `f`, it would be in the open
/// circumdisc of `f`, which both balls share, so `t'` would be in conflict. Hence `p` lies
/// *strictly* on the cavity side of every boundary triangle: each new tetrahedron `(f, p)` is
/// positively oriented, never flat, and the new tetrahedra tile the cavity. The same argument
/// with the generalized balls covers hull triangles (this is where the `orient3d = 0` rule is
/// needed: without it a point on the plane of a hull triangle would produce a flat tetrahedron,
/// or a hull that is not convex), and a point on the line of a hull edge is inside the open
/// circumdisc of both hull triangles of that edge, so no infinite tetrahedron of a collinear
/// edge and `p` is ever made. The new tetrahedra are Delaunay by the usual Bowyer–Watson argument
/// (every ball through `p` and a boundary triangle is empty of vertices). The checker
/// [`Delaunay3::sanity_check`] verifies all of it after the fact, with exact predicates.
///
/// # Complexity
/// Expected `O(n log n)` time for points in BRIO order with bounded density (the walk is short
/// and the cavity has a constant expected size), `O(n²)` in the worst case (points on a moment
/// curve). Memory: 36 bytes per tetrahedron record (about 6.5 per point for uniform data), 16
/// per output tetrahedron, and about 50 bytes per point. One object per thread: after warm-up, [`Delaunay3::triangulate`] allocates nothing
/// for point sets no larger than before.
///
/// # Performance
/// Voxel-centre sets (lattices) are slower than random ones: their nearly cospherical
/// `insphere` and nearly coplanar `orient3d` calls take the exact integer paths. The timings
/// (`benches/delaunay.rs`) are in docs/MEASUREMENTS.md.
///
/// # Example
/// ```
/// use isoscatter_core::Point3;
/// use isoscatter_mesh::Delaunay3;
///
/// // The 8 corners of a cube (cospherical) and its centre.
/// let mut pts: Vec<Point3> = (0..8)
///     .map(|i| Point3::new((i & 1) as f64, (i >> 1 & 1) as f64, (i >> 2) as f64))
///     .collect();
/// pts.push(Point3::new(0.5, 0.5, 0.5));
/// pts.push(pts[3]); // an exact duplicate: mapped to point 3
///
/// let mut dt = Delaunay3::new();
/// dt.triangulate(&pts)?;
/// assert_eq!(dt.tets().len(), 12); // two per cube face, each joined to the centre
/// assert!(dt.tets().iter().all(|t| !t.contains(&10)));
/// dt.sanity_check(&pts).unwrap();
/// # Ok::<(), isoscatter_mesh::DelaunayError>(())
/// ```
#[derive(Clone, Debug)]
pub struct Delaunay3 {
    spatial_sort_threshold: usize,
    /// Vertex coordinates, by vertex id (insertion order of the distinct points).
    verts: Vec<[f64; 3]>,
    /// The smallest input index of each vertex.
    vert_input: Vec<u32>,
    /// The vertex of each input point.
    input_vertex: Vec<u32>,
    tets: Vec<Tet>,
    mark: Vec<u32>,
    free: Vec<u32>,
    out: Vec<[u32; 4]>,
    n_input: usize,
    valid: bool,
    /// Every coordinate of the input passes the floating-point filters' range check.
    in_range: bool,
    epoch: u32,
    rng: u32,
    hint: u32,
    order: Vec<u32>,
    keys: Vec<(u64, u32)>,
    stack: Vec<u32>,
    cavity: Vec<u32>,
    boundary: Vec<Boundary>,
    table: Vec<Slot>,
}

impl Default for Delaunay3 {
    fn default() -> Self {
        Self {
            spatial_sort_threshold: DEFAULT_SPATIAL_SORT_THRESHOLD,
            verts: Vec::new(),
            vert_input: Vec::new(),
            input_vertex: Vec::new(),
            tets: Vec::new(),
            mark: Vec::new(),
            free: Vec::new(),
            out: Vec::new(),
            n_input: 0,
            valid: false,
            in_range: false,
            epoch: 2,
            rng: 1,
            hint: 0,
            order: Vec::new(),
            keys: Vec::new(),
            stack: Vec::new(),
            cavity: Vec::new(),
            boundary: Vec::new(),
            table: Vec::new(),
        }
    }
}

impl Delaunay3 {
    /// An empty tetrahedrization.
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets the size from which point sets are inserted in BRIO/Morton order instead of input
    /// order (`usize::MAX`: never; `0`: always).
    pub fn set_spatial_sort_threshold(&mut self, n: usize) {
        self.spatial_sort_threshold = n;
    }

    /// The size from which point sets are inserted in BRIO/Morton order.
    pub fn spatial_sort_threshold(&self) -> usize {
        self.spatial_sort_threshold
    }

    /// Tetrahedrizes `points` (replacing any previous result). Exact duplicates are mapped to
    /// one vertex. The result depends only on the input (order included), never on timing.
    ///
    /// # Errors
    /// [`DelaunayError`] for fewer than 3 dimensions, non-finite input or too many points;
    /// after an error [`tets`](Self::tets) is empty.
    ///
    /// # Performance
    /// Expected `O(n log n)`; no allocation once the object has held a set this large.
    pub fn triangulate(&mut self, points: &[Point3]) -> Result<(), DelaunayError> {
        self.valid = false;
        self.out.clear();
        let r = self.build(points);
        if r.is_err() {
            self.tets.clear();
            self.mark.clear();
            self.out.clear();
        } else {
            self.valid = true;
        }
        r
    }

    /// The finite tetrahedra as indices into the last input slice, each positively oriented:
    /// right-handed, `(b − a) · ((c − a) × (d − a)) > 0`, which is `robust::orient3d(a, b, c, d)
    /// < 0` in robust's convention (see `delaunay/predicates.rs`). An exact duplicate is represented by
    /// its first occurrence in the input.
    pub fn tets(&self) -> &[[u32; 4]] {
        &self.out
    }

    /// The number of distinct points (vertices) of the last successful tetrahedrization.
    pub fn num_vertices(&self) -> usize {
        if self.valid {
            self.verts.len()
        } else {
            0
        }
    }

    /// For each input point of the last call, the input index that represents it in
    /// [`tets`](Self::tets): itself, or the first occurrence of its exact duplicate.
    pub fn representative(&self, index: usize) -> Option<u32> {
        if !self.valid || index >= self.n_input {
            return None;
        }
        Some(self.vert_input[self.input_vertex[index] as usize])
    }

    /// Checks every invariant (orientation, adjacency, hull faces, empty circumspheres with
    /// exact predicates, every distinct input point a vertex, volumes sum to the hull's).
    /// Empty circumspheres are checked against every vertex for small sets (tets × vertices
    /// up to 2·10⁷) and locally (every pair of neighbours, which implies it) always.
    ///
    /// # Errors
    /// A message naming the first broken invariant.
    pub fn sanity_check(&self, points: &[Point3]) -> Result<(), String> {
        check::check(self, points)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use isoscatter_core::datasets::uniform_cube;

    /// The capacities of every buffer: a `Vec` that does not grow did not allocate.
    fn capacities(d: &Delaunay3) -> [usize; 13] {
        [
            d.verts.capacity(),
            d.vert_input.capacity(),
            d.input_vertex.capacity(),
            d.tets.capacity(),
            d.mark.capacity(),
            d.free.capacity(),
            d.out.capacity(),
            d.order.capacity(),
            d.keys.capacity(),
            d.stack.capacity(),
            d.cavity.capacity(),
            d.boundary.capacity(),
            d.table.capacity(),
        ]
    }

    #[test]
    fn no_allocation_after_warm_up() {
        let mut d = Delaunay3::new();
        // Warm up on a larger set (random and lattice-like, BRIO and input order).
        d.triangulate(&uniform_cube(1000, 1)).unwrap();
        let before = capacities(&d);
        for seed in 0..30 {
            let n = 30 + 10 * seed as usize;
            d.triangulate(&uniform_cube(n, seed)).unwrap();
            let voxels: Vec<Point3> = (0..n)
                .map(|i| {
                    let c = |k: usize| (k as f64 + 0.5) * 0.1;
                    Point3::new(c(i % 4), c(i / 4 % 4), c(i / 16))
                })
                .collect();
            d.triangulate(&voxels).unwrap();
        }
        assert_eq!(capacities(&d), before);
    }
}
