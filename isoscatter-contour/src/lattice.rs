//! The global lattice the surface is meshed on: one lattice for the whole run, so that every
//! stencil computes every node, edge and vertex in exactly the same way.
//!
//! # Geometry
//! The lattice spans the *domain* box `D` (by default the data's bounding box) with
//! `n[a] = ceil(extent[a] / h)` cells along axis `a`, of side `step[a] = extent[a] / n[a]
//! <= h`: its outer faces are `D`'s faces exactly. Node `(i, j, k)` sits at
//! `D.min + (i step[0], j step[1], k step[2])`, computed by one formula ([`Lattice::node`]),
//! so its position, hence `F` at it, has the same bits wherever it is needed.
//!
//! # The Kuhn (Freudenthal) split
//! Every cube is split into the 6 tetrahedra of the paths from its corner `000` to its
//! corner `111` along the three axes ([`KUHN_TETS`]). The split is the same in every cube, so
//! neighbouring cubes split their shared face along the same diagonal: the tetrahedra of all
//! cubes form one conforming tetrahedrization of `D`. Its edges run from a node `n` to
//! `n + d` for the 7 directions `d ∈ {0, 1}³ \ {0}` ([`EDGE_DIRS`]).
//!
//! # Keys
//! Node `(i, j, k)` has key `i | j << 20 | k << 40` (so sorting keys orders by `z`, then `y`,
//! then `x`); a cell is keyed by its lowest node; an edge by `node << 3 | direction`.
//! Coordinates are therefore bounded by [`MAX_CELLS_PER_AXIS`].

use isoscatter_core::{Aabb, Point3};

/// The most lattice cells along one axis (keys hold 20 bits per coordinate).
pub const MAX_CELLS_PER_AXIS: usize = (1 << 20) - 2;

/// The 7 edge directions of the Kuhn tetrahedrization, as corner bits (`x = 1, y = 2,
/// z = 4`): an edge runs from node `n` to `n + d`.
#[allow(dead_code)] // named by the docs, used by the tests
pub const EDGE_DIRS: [[u32; 3]; 7] = [
    [1, 0, 0],
    [0, 1, 0],
    [1, 1, 0],
    [0, 0, 1],
    [1, 0, 1],
    [0, 1, 1],
    [1, 1, 1],
];

/// The 6 tetrahedra of a cube, as corner numbers (`x = 1, y = 2, z = 4` bits): the paths
/// `000 → 111` along the axes in every order. All share the main diagonal `0–7`.
pub const KUHN_TETS: [[u8; 4]; 6] = [
    [0, 1, 3, 7],
    [0, 1, 5, 7],
    [0, 2, 3, 7],
    [0, 2, 6, 7],
    [0, 4, 5, 7],
    [0, 4, 6, 7],
];

/// The 6 faces of a cube as their 4 corner numbers, with the neighbour's offset: faces
/// `2a` (low side of axis `a`) and `2a + 1` (high side).
pub const CUBE_FACES: [([u8; 4], [i8; 3]); 6] = [
    ([0, 2, 4, 6], [-1, 0, 0]),
    ([1, 3, 5, 7], [1, 0, 0]),
    ([0, 1, 4, 5], [0, -1, 0]),
    ([2, 3, 6, 7], [0, 1, 0]),
    ([0, 1, 2, 3], [0, 0, -1]),
    ([4, 5, 6, 7], [0, 0, 1]),
];

const BITS: u32 = 20;
const MASK: u64 = (1 << BITS) - 1;

/// The global lattice of one run (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lattice {
    /// The domain box `D`, unit-cube coordinates.
    pub domain: Aabb,
    /// Cells per axis.
    pub cells: [usize; 3],
    /// Cell side per axis (`<= h`).
    pub step: [f64; 3],
}

/// Why a lattice cannot be made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LatticeError {
    /// The spacing is not a positive finite number, or the box is empty or not finite.
    Invalid,
    /// More than [`MAX_CELLS_PER_AXIS`] cells along an axis.
    TooFine {
        /// The axis.
        axis: usize,
        /// The cells it would need.
        cells: f64,
    },
}

impl Lattice {
    /// The lattice of spacing at most `h` over `domain`.
    ///
    /// # Errors
    /// [`LatticeError`] when `h` or `domain` are unusable or the lattice would be too fine.
    ///
    /// # Examples
    /// ```
    /// use isoscatter_contour::internals::Lattice;
    /// use isoscatter_core::{Aabb, Point3};
    /// let l = Lattice::new(Aabb::new(Point3::origin(), Point3::new(1.0, 0.5, 0.25)), 0.1).unwrap();
    /// assert_eq!(l.cells, [10, 5, 3]);
    /// assert_eq!(l.node([10, 5, 3]), Point3::new(1.0, 0.5, 0.25));
    /// ```
    pub fn new(domain: Aabb, h: f64) -> Result<Self, LatticeError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(LatticeError::Invalid);
        }
        let mut cells = [1; 3];
        let mut step = [h; 3];
        for a in 0..3 {
            let e = domain.max[a] - domain.min[a];
            if !(e.is_finite() && e >= 0.0) {
                return Err(LatticeError::Invalid);
            }
            let n = (e / h).ceil().max(1.0);
            if n > MAX_CELLS_PER_AXIS as f64 {
                return Err(LatticeError::TooFine { axis: a, cells: n });
            }
            cells[a] = n as usize;
            step[a] = if e > 0.0 { e / n } else { h };
        }
        Ok(Self {
            domain,
            cells,
            step,
        })
    }

    /// The lattice `r` times refined: `2^r` cells for each of this one's along every axis,
    /// over the same domain. Its node `2^r i` is this one's node `i`, bit for bit (the step
    /// is halved exactly), so every cell of this lattice is a union of refined cells.
    ///
    /// # Errors
    /// [`LatticeError::TooFine`] when an axis would get more than [`MAX_CELLS_PER_AXIS`].
    ///
    /// # Examples
    /// ```
    /// use isoscatter_contour::internals::Lattice;
    /// use isoscatter_core::{Aabb, Point3};
    /// let l = Lattice::new(Aabb::new(Point3::origin(), Point3::new(1.0, 0.5, 0.3)), 0.1).unwrap();
    /// let f = l.refined(2).unwrap();
    /// assert_eq!(f.cells, [40, 20, 12]);
    /// assert_eq!(f.node([4, 8, 12]), l.node([1, 2, 3]));
    /// ```
    pub fn refined(&self, r: u32) -> Result<Self, LatticeError> {
        let k = 1usize << r.min(20);
        let mut cells = self.cells;
        let mut step = self.step;
        for a in 0..3 {
            let n = self.cells[a] * k;
            if n > MAX_CELLS_PER_AXIS {
                return Err(LatticeError::TooFine {
                    axis: a,
                    cells: n as f64,
                });
            }
            cells[a] = n;
            step[a] = self.step[a] / k as f64;
        }
        Ok(Self {
            domain: self.domain,
            cells,
            step,
        })
    }

    /// The position of node `i` (the last node of an axis is `D`'s face exactly).
    #[inline]
    pub fn node(&self, i: [u32; 3]) -> Point3 {
        let c = |a: usize| {
            if i[a] as usize >= self.cells[a] {
                self.domain.max[a]
            } else {
                self.domain.min[a] + i[a] as f64 * self.step[a]
            }
        };
        Point3::new(c(0), c(1), c(2))
    }

    /// The largest cell side.
    pub fn max_step(&self) -> f64 {
        self.step.iter().fold(0.0f64, |m, &s| m.max(s))
    }

    /// The cell holding `p` (clamped into the lattice), or `None` when `p` lies outside `D`.
    pub fn cell_of(&self, p: &Point3) -> Option<[u32; 3]> {
        let mut c = [0u32; 3];
        for a in 0..3 {
            if !(p[a] >= self.domain.min[a] && p[a] <= self.domain.max[a]) {
                return None;
            }
            let t = ((p[a] - self.domain.min[a]) / self.step[a]).floor();
            c[a] = (t.max(0.0) as usize).min(self.cells[a] - 1) as u32;
        }
        Some(c)
    }

    /// Calls `f` with every cell whose closed box holds `p` (one, or up to 8 when `p` lies
    /// exactly on cell faces), nothing when `p` lies outside `D`.
    pub fn cells_at(&self, p: &Point3, mut f: impl FnMut([u32; 3])) {
        let Some(c) = self.cell_of(p) else {
            return;
        };
        let lower = [0, 1, 2].map(|a| c[a] > 0 && self.node_coord(a, c[a] as usize) == p[a]);
        for m in 0..8u8 {
            if (0..3).any(|a| m >> a & 1 == 1 && !lower[a]) {
                continue;
            }
            f([0, 1, 2].map(|a| c[a] - (m >> a & 1) as u32));
        }
    }

    /// The first cell index `i` of axis `a` whose lowest node is at or past `x`
    /// (`cells[a]` when none is).
    pub fn first_at_or_after(&self, a: usize, x: f64) -> u32 {
        let n = self.cells[a];
        let guess = ((x - self.domain.min[a]) / self.step[a]).ceil();
        let mut i = if guess.is_nan() {
            0
        } else {
            guess.clamp(0.0, n as f64) as usize
        };
        // The exact comparison against the node formula decides.
        let at = |i: usize| self.node_coord(a, i);
        while i > 0 && at(i - 1) >= x {
            i -= 1;
        }
        while i < n && at(i) < x {
            i += 1;
        }
        i as u32
    }

    #[inline]
    fn node_coord(&self, a: usize, i: usize) -> f64 {
        if i >= self.cells[a] {
            self.domain.max[a]
        } else {
            self.domain.min[a] + i as f64 * self.step[a]
        }
    }
}

/// The key of node (or cell) `i`.
#[inline]
pub fn key(i: [u32; 3]) -> u64 {
    i[0] as u64 | (i[1] as u64) << BITS | (i[2] as u64) << (2 * BITS)
}

/// The coordinates of key `k`.
#[inline]
pub fn unkey(k: u64) -> [u32; 3] {
    [
        (k & MASK) as u32,
        ((k >> BITS) & MASK) as u32,
        ((k >> (2 * BITS)) & MASK) as u32,
    ]
}

/// The key of the edge from node `n` in direction number `d` (into [`EDGE_DIRS`]).
#[inline]
pub fn edge_key(n: [u32; 3], d: usize) -> u64 {
    key(n) << 3 | d as u64
}

/// The lower node and direction number of edge key `e`.
#[inline]
pub fn unedge(e: u64) -> ([u32; 3], usize) {
    (unkey(e >> 3), (e & 7) as usize)
}

/// Corner `c` (bits `x = 1, y = 2, z = 4`) of cell `cell`.
#[inline]
pub fn corner(cell: [u32; 3], c: u8) -> [u32; 3] {
    [
        cell[0] + (c & 1) as u32,
        cell[1] + ((c >> 1) & 1) as u32,
        cell[2] + ((c >> 2) & 1) as u32,
    ]
}

/// The edge between corners `a` and `b` of `cell` (a Kuhn edge: the bits of the lower
/// corner are a subset of the upper's).
#[inline]
pub fn cell_edge(cell: [u32; 3], a: u8, b: u8) -> u64 {
    let (lo, hi) = if a & b == a { (a, b) } else { (b, a) };
    debug_assert_eq!(lo & hi, lo, "not a Kuhn edge");
    let d = hi ^ lo;
    // Direction number: EDGE_DIRS[k] has bits k + 1.
    edge_key(corner(cell, lo), (d - 1) as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_round_trip_and_sort_by_z_then_y_then_x() {
        let a = [5, 9, 1];
        assert_eq!(unkey(key(a)), a);
        assert!(key([9, 9, 0]) < key([0, 0, 1]));
        assert!(key([9, 0, 1]) < key([0, 1, 1]));
        let e = edge_key(a, 6);
        assert_eq!(unedge(e), (a, 6));
    }

    #[test]
    fn edge_dirs_match_corner_bits() {
        for (k, d) in EDGE_DIRS.iter().enumerate() {
            let bits = d[0] | d[1] << 1 | d[2] << 2;
            assert_eq!(bits as usize, k + 1);
        }
    }

    #[test]
    fn the_kuhn_tets_fill_the_cube_and_every_edge_is_a_kuhn_edge() {
        // Volumes 1/6 each, positive or negative, and the edges ordered by bit inclusion.
        for t in KUHN_TETS {
            let p = t.map(|c| [(c & 1) as f64, ((c >> 1) & 1) as f64, (c >> 2) as f64]);
            let d = |i: usize| [0, 1, 2].map(|a| p[i][a] - p[0][a]);
            let (u, v, w) = (d(1), d(2), d(3));
            let det = u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0])
                + u[2] * (v[0] * w[1] - v[1] * w[0]);
            assert_eq!(det.abs(), 1.0);
            for i in 0..4 {
                for j in i + 1..4 {
                    let (a, b) = (t[i], t[j]);
                    assert!(a & b == a || a & b == b);
                }
            }
        }
    }

    #[test]
    fn nodes_and_cells() {
        let d = Aabb::new(Point3::new(-1.0, 0.0, 0.0), Point3::new(1.0, 0.3, 0.1));
        let l = Lattice::new(d, 0.1).unwrap();
        assert_eq!(l.cells, [20, 3, 1]);
        assert_eq!(l.node([20, 3, 1]), d.max);
        assert_eq!(l.cell_of(&d.max), Some([19, 2, 0]));
        assert_eq!(l.cell_of(&Point3::new(2.0, 0.0, 0.0)), None);
        for x in [-1.0, -0.95, -0.9, 0.0, 0.999, 1.0, 1.5] {
            let i = l.first_at_or_after(0, x);
            let n = i as usize;
            assert!(n == 20 || l.node([i, 0, 0]).x >= x);
            assert!(n == 0 || l.node([i - 1, 0, 0]).x < x);
        }
        assert!(matches!(
            Lattice::new(d, 1e-9),
            Err(LatticeError::TooFine { axis: 0, .. })
        ));
    }
}
