//! Surface tracking on the global lattice: from seed cells, continue along the surface over
//! the cells that `F = iso` crosses, and mesh the cells a block owns by marching tetrahedra
//! over their Kuhn split.
//!
//! # Continuation
//! A cell is *on the surface* when its 8 corner values straddle the isovalue (some `>= iso`,
//! some `< iso`, the tie rule of [`crate::marching`]). The marching-tetrahedra surface of a
//! cell leaves it through a face exactly when that face's 4 corners straddle: the tracking
//! moves to the neighbour across every such face, so it follows each connected piece of the
//! lattice surface from any one of its cells. It runs inside the block's *reach*: its owned
//! cells grown by a margin, so that a piece of surface that enters the owned cells from a
//! neighbour's side is found from seeds on that side.
//!
//! # Why the mesh is watertight
//! The Kuhn split is the same in every cell, so the tetrahedra of all cells form one
//! conforming tetrahedrization of the domain, and marching tetrahedra over it with one tie
//! rule gives a closed surface (boundary only on the domain's faces). Every vertex is keyed
//! by its lattice edge and computed from that edge alone ([`crate::vertex`]), so the cells of
//! different blocks produce the same vertex for a shared edge, and the weld
//! ([`crate::weld`]) joins them by key. A block emits only its owned cells: no cell twice.

use crate::lattice::{self, Lattice, CUBE_FACES, KUHN_TETS};
use crate::shared::OnceMap;
use crate::sink::SurfacePoint;
use crate::vertex::{edge_vertex, EdgeVertex};
use isoscatter_core::{Normalization, Point3, ScalarField};
use rustc_hash::{FxHashMap, FxHashSet};
use std::ops::Range;
use std::sync::OnceLock;

/// A triangle of the marching-tetrahedra table: three edges, each as a pair of cube corners
/// `(inside, outside)`, oriented so that its normal points to increasing value.
type TableTriangle = [(u8, u8); 3];

/// Marching tetrahedra over the Kuhn split, per tetrahedron and inside-mask (bit `i` set when
/// the tetrahedron's vertex `i` is `>= iso`): up to two triangles.
fn table() -> &'static [[Vec<TableTriangle>; 16]; 6] {
    static TABLE: OnceLock<[[Vec<TableTriangle>; 16]; 6]> = OnceLock::new();
    TABLE.get_or_init(|| {
        std::array::from_fn(|t| std::array::from_fn(|mask| tet_case(KUHN_TETS[t], mask as u8)))
    })
}

/// Twice the position of cube corner `c`, in lattice units.
fn corner2(c: u8) -> [i32; 3] {
    [
        2 * (c & 1) as i32,
        2 * ((c >> 1) & 1) as i32,
        2 * ((c >> 2) & 1) as i32,
    ]
}

fn tet_case(tet: [u8; 4], mask: u8) -> Vec<TableTriangle> {
    let inside: Vec<u8> = (0..4)
        .filter(|i| mask >> i & 1 == 1)
        .map(|i| tet[i])
        .collect();
    let outside: Vec<u8> = (0..4)
        .filter(|i| mask >> i & 1 == 0)
        .map(|i| tet[i])
        .collect();
    let tris: Vec<TableTriangle> = match (inside.len(), outside.len()) {
        (1, 3) => vec![[
            (inside[0], outside[0]),
            (inside[0], outside[1]),
            (inside[0], outside[2]),
        ]],
        (3, 1) => vec![[
            (inside[0], outside[0]),
            (inside[1], outside[0]),
            (inside[2], outside[0]),
        ]],
        (2, 2) => {
            let (i0, i1, o0, o1) = (inside[0], inside[1], outside[0], outside[1]);
            // The quadrilateral i0o0 – i0o1 – i1o1 – i1o0, split along i0o0 – i1o1.
            vec![
                [(i0, o0), (i0, o1), (i1, o1)],
                [(i0, o0), (i1, o1), (i1, o0)],
            ]
        }
        _ => Vec::new(),
    };
    // Orient each triangle toward the inside (exact: integer coordinates). The vertices may
    // move along their edges; the orientation of a marching-tetrahedra triangle relative to
    // its tetrahedron never changes (its three points never become collinear).
    let centroid = |s: &[u8]| {
        let mut c = [0i64; 3];
        for &v in s {
            let p = corner2(v);
            for a in 0..3 {
                c[a] += p[a] as i64 * 4 / s.len() as i64;
            }
        }
        c
    };
    let dir = {
        let (ci, co) = (centroid(&inside), centroid(&outside));
        [0, 1, 2].map(|a| ci[a] - co[a])
    };
    tris.into_iter()
        .map(|mut t| {
            let m = t.map(|(a, b)| {
                let (p, q) = (corner2(a), corner2(b));
                [0, 1, 2].map(|k| (p[k] + q[k]) as i64)
            });
            let u = [0, 1, 2].map(|k| m[1][k] - m[0][k]);
            let v = [0, 1, 2].map(|k| m[2][k] - m[0][k]);
            let n = [
                u[1] * v[2] - u[2] * v[1],
                u[2] * v[0] - u[0] * v[2],
                u[0] * v[1] - u[1] * v[0],
            ];
            let dot: i64 = (0..3).map(|k| n[k] * dir[k]).sum();
            debug_assert_ne!(dot, 0);
            if dot < 0 {
                t.swap(1, 2);
            }
            t
        })
        .collect()
}

/// A cell range per axis: `lo..hi` cell indices.
pub type CellRange = [Range<u32>; 3];

/// One vertex of a block's mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlockVertex {
    /// Its lattice edge's key (`lattice::edge_key`).
    pub edge: u64,
    /// The point, its normal and splat radius, caller's coordinates.
    pub point: SurfacePoint,
    /// Whether the edge iteration met the tolerance.
    pub converged: bool,
}

/// One triangle of a block's mesh: indices into [`BlockOutput::vertices`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BlockFace {
    /// Its vertices, counterclockwise seen from the side of increasing value.
    pub vertices: [u32; 3],
    /// Which isovalue.
    pub iso: u32,
    /// How many of its edges lie on the domain's boundary.
    pub boundary_edges: u8,
}

/// What one block contributes: its vertices (in order of first use) and triangles.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BlockOutput {
    /// The block's id.
    pub id: usize,
    /// The vertices its triangles use, each once (per isovalue).
    pub vertices: Vec<BlockVertex>,
    /// Its triangles.
    pub faces: Vec<BlockFace>,
    /// Surface cells visited (in the reach, owned or not).
    pub cells_visited: u64,
    /// Surface cells owned and meshed.
    pub cells_meshed: u64,
    /// Surface cells owned but not meshed: outside the trust region.
    pub cells_cut: u64,
    /// Field values computed at lattice nodes by this block. With values shared between the
    /// blocks (`TrackJob::nodes`) the block that computes a node depends on timing; the
    /// sum over the blocks does not.
    pub node_evaluations: u64,
    /// Field evaluations of the edge iterations (shared as the node values are).
    pub vertex_evaluations: u64,
    /// Time spent on the block (one worker).
    pub seconds: f64,
}

impl BlockOutput {
    /// Empties it for block `id`.
    pub fn clear(&mut self, id: usize) {
        self.id = id;
        self.vertices.clear();
        self.faces.clear();
        self.cells_visited = 0;
        self.cells_meshed = 0;
        self.cells_cut = 0;
        self.node_evaluations = 0;
        self.vertex_evaluations = 0;
        self.seconds = 0.0;
    }
}

/// Per-worker scratch of the tracking (reused across blocks; nothing is allocated once it
/// has grown).
#[derive(Debug, Default)]
pub struct TrackScratch {
    nodes: FxHashMap<u64, f64>,
    visited: FxHashSet<u64>,
    stack: Vec<[u32; 3]>,
    owned: Vec<u64>,
    edges: FxHashMap<u64, u32>,
    trusted: FxHashMap<u64, bool>,
}

/// Everything a block's tracking reads.
#[derive(Clone, Copy)]
pub struct TrackJob<'a, F: ?Sized> {
    /// The field, unit-cube coordinates.
    pub field: &'a F,
    /// The lattice.
    pub lattice: &'a Lattice,
    /// The isovalues.
    pub isovalues: &'a [f64],
    /// Per isovalue, the sorted keys of the seed cells, cells of the lattice `lattice` was
    /// refined from: each stands for its `seed_step³` cells of `lattice`.
    pub seeds: &'a [Vec<u64>],
    /// The refinement factor from the seeds' lattice to `lattice` (1: the same lattice).
    pub seed_step: u32,
    /// The projection tolerance (unit-cube units).
    pub tolerance: f64,
    /// To the caller's coordinates.
    pub to_world: &'a Normalization,
    /// The trust region (unit-cube coordinates), or `None` for all of the lattice: a cell is
    /// meshed only when its centre is trusted.
    pub trusted: Option<&'a (dyn Fn(&Point3) -> bool + Sync)>,
    /// Node values shared with the other blocks of the run, or `None` for none (each block
    /// then computes every node of its reach). No output bit depends on it.
    pub nodes: Option<&'a OnceMap<f64>>,
    /// Per isovalue, the edge vertices shared with the other blocks of the run (empty for
    /// none). No output bit depends on it.
    pub vertices: &'a [OnceMap<EdgeVertex>],
}

impl<F: ?Sized> TrackJob<'_, F> {
    /// Whether cell `c` is meshed (its centre in the trust region), cached in `memo`.
    fn cell_trusted(&self, c: [u32; 3], memo: &mut FxHashMap<u64, bool>) -> bool {
        let Some(t) = self.trusted else {
            return true;
        };
        *memo.entry(lattice::key(c)).or_insert_with(|| {
            let lo = self.lattice.node(c);
            let hi = self.lattice.node(c.map(|x| x + 1));
            t(&Point3::from((lo.coords + hi.coords) / 2.0))
        })
    }
}

/// Tracks and meshes block `id`: `owned` are its cells, `reach` the cells its tracking may
/// visit (`owned` inside it). Appends to `out` (cleared first).
pub fn track_block<F: ScalarField + ?Sized>(
    job: &TrackJob<'_, F>,
    id: usize,
    owned: &CellRange,
    reach: &CellRange,
    scratch: &mut TrackScratch,
    out: &mut BlockOutput,
) {
    out.clear(id);
    scratch.nodes.clear();
    scratch.trusted.clear();
    if owned.iter().any(|r| r.is_empty()) {
        return;
    }
    let radius = job.to_world.length_to_world(job.lattice.max_step());
    for (ii, &iso) in job.isovalues.iter().enumerate() {
        let Some(seeds) = job.seeds.get(ii) else {
            continue;
        };
        scratch.visited.clear();
        scratch.stack.clear();
        scratch.owned.clear();
        seeds_in_reach(seeds, job.seed_step, reach, |c| {
            if scratch.visited.insert(lattice::key(c)) {
                scratch.stack.push(c);
            }
        });
        while let Some(c) = scratch.stack.pop() {
            let v = corner_values(job, c, &mut scratch.nodes, &mut out.node_evaluations);
            let inside = v.map(|x| x >= iso);
            if inside.iter().all(|&b| b) || inside.iter().all(|&b| !b) {
                continue;
            }
            out.cells_visited += 1;
            if (0..3).all(|a| owned[a].contains(&c[a])) {
                scratch.owned.push(lattice::key(c));
            }
            for (face, off) in CUBE_FACES {
                let ins = face.map(|q| inside[q as usize]);
                if ins.iter().all(|&b| b) || ins.iter().all(|&b| !b) {
                    continue;
                }
                let mut n = [0u32; 3];
                let mut ok = true;
                for a in 0..3 {
                    let x = c[a] as i64 + off[a] as i64;
                    ok &= x >= reach[a].start as i64 && x < reach[a].end as i64;
                    n[a] = x.max(0) as u32;
                }
                if ok && scratch.visited.insert(lattice::key(n)) {
                    scratch.stack.push(n);
                }
            }
        }
        // Mesh the owned surface cells in key order (the output depends on no visiting order).
        scratch.owned.sort_unstable();
        scratch.edges.clear();
        for &ck in &scratch.owned {
            let c = lattice::unkey(ck);
            if !job.cell_trusted(c, &mut scratch.trusted) {
                out.cells_cut += 1;
                continue;
            }
            out.cells_meshed += 1;
            let v = corner_values(job, c, &mut scratch.nodes, &mut out.node_evaluations);
            for (t, tet) in KUHN_TETS.iter().enumerate() {
                let mask = (0..4).fold(0u8, |m, i| m | ((v[tet[i] as usize] >= iso) as u8) << i);
                for tri in &table()[t][mask as usize] {
                    let mut ids = [0u32; 3];
                    for (k, &(a, b)) in tri.iter().enumerate() {
                        let e = lattice::cell_edge(c, a, b);
                        ids[k] = match scratch.edges.get(&e) {
                            Some(&i) => i,
                            None => {
                                let i = out.vertices.len() as u32;
                                let (bv, evals) = vertex(job, e, iso, ii, c, (a, b), &v, radius);
                                out.vertices.push(bv);
                                out.vertex_evaluations += evals as u64;
                                scratch.edges.insert(e, i);
                                i
                            }
                        };
                    }
                    let boundary = boundary_edges(job.lattice, c, tri, &mut |n| {
                        !job.cell_trusted(n, &mut scratch.trusted)
                    });
                    out.faces.push(BlockFace {
                        vertices: ids,
                        iso: ii as u32,
                        boundary_edges: boundary,
                    });
                }
            }
        }
    }
}

/// Calls `visit` with each cell of `reach` whose seed cell is in `seeds` (sorted keys of cells
/// of a lattice `k` times coarser on each axis: a seed cell stands for its `k³` cells): one
/// binary search per row of seed cells over the reach.
fn seeds_in_reach(seeds: &[u64], k: u32, reach: &CellRange, mut visit: impl FnMut([u32; 3])) {
    let k = k.max(1);
    let coarse = |r: &std::ops::Range<u32>| r.start / k..r.end.div_ceil(k);
    let (cx, cy, cz) = (coarse(&reach[0]), coarse(&reach[1]), coarse(&reach[2]));
    for z in cz {
        for y in cy.clone() {
            let lo = lattice::key([cx.start, y, z]);
            let hi = lattice::key([cx.end, y, z]);
            let from = seeds.partition_point(|&s| s < lo);
            for &s in seeds[from..].iter().take_while(|&&s| s < hi) {
                let c = lattice::unkey(s);
                let fine =
                    |a: usize| (c[a] * k).max(reach[a].start)..(c[a] * k + k).min(reach[a].end);
                for fz in fine(2) {
                    for fy in fine(1) {
                        for fx in fine(0) {
                            visit([fx, fy, fz]);
                        }
                    }
                }
            }
        }
    }
}

/// The vertex on the edge between corners `a` and `b` of `cell`, and the evaluations spent.
fn vertex<F: ScalarField + ?Sized>(
    job: &TrackJob<'_, F>,
    edge: u64,
    iso: f64,
    ii: usize,
    cell: [u32; 3],
    (a, b): (u8, u8),
    values: &[f64; 8],
    radius: f64,
) -> (BlockVertex, u32) {
    // Always from the edge's lower node, whichever corner is inside.
    let (lo, hi) = if a & b == a { (a, b) } else { (b, a) };
    let (pa, pb) = (
        job.lattice.node(lattice::corner(cell, lo)),
        job.lattice.node(lattice::corner(cell, hi)),
    );
    let compute = || {
        edge_vertex(
            job.field,
            iso,
            &pa,
            values[lo as usize],
            &pb,
            values[hi as usize],
            job.tolerance,
        )
    };
    let (v, computed) = match job.vertices.get(ii) {
        Some(shared) => shared.get_or_compute(edge, compute),
        None => (compute(), true),
    };
    let bv = BlockVertex {
        edge,
        point: SurfacePoint {
            position: job.to_world.to_world(&v.position),
            normal: v.normal,
            radius,
            iso: ii as u32,
        },
        converged: v.converged,
    };
    (bv, if computed { v.evaluations } else { 0 })
}

fn corner_values<F: ScalarField + ?Sized>(
    job: &TrackJob<'_, F>,
    c: [u32; 3],
    nodes: &mut FxHashMap<u64, f64>,
    evaluations: &mut u64,
) -> [f64; 8] {
    std::array::from_fn(|q| {
        let n = lattice::corner(c, q as u8);
        let k = lattice::key(n);
        *nodes.entry(k).or_insert_with(|| {
            let compute = || job.field.value(&job.lattice.node(n));
            let (v, computed) = match job.nodes {
                Some(shared) => shared.get_or_compute(k, compute),
                None => (compute(), true),
            };
            *evaluations += computed as u64;
            v
        })
    })
}

/// How many edges of table triangle `tri` in cell `c` lie on the domain's boundary: an edge
/// joins the crossings of two lattice edges of one tetrahedron face, and lies on the
/// boundary when that face does (all its corners on one face of the cell that is an outer
/// plane of the lattice, or that borders a cell `cut` says is not meshed).
fn boundary_edges(
    l: &Lattice,
    c: [u32; 3],
    tri: &[(u8, u8); 3],
    cut: &mut dyn FnMut([u32; 3]) -> bool,
) -> u8 {
    let mut n = 0;
    for k in 0..3 {
        let (e0, e1) = (tri[k], tri[(k + 1) % 3]);
        let corners = [e0.0, e0.1, e1.0, e1.1];
        let on = (0..3).any(|a| {
            let bit = 1u8 << a;
            let all_lo = corners.iter().all(|q| q & bit == 0);
            let all_hi = corners.iter().all(|q| q & bit != 0);
            let mut across = c;
            if all_lo {
                if c[a] == 0 {
                    return true;
                }
                across[a] -= 1;
            } else if all_hi {
                if c[a] as usize + 1 == l.cells[a] {
                    return true;
                }
                across[a] += 1;
            } else {
                return false;
            }
            cut(across)
        });
        n += on as u8;
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::collections::BTreeSet;

    proptest! {
        /// The cells visited are exactly the reach's cells whose seed cell is a seed, each
        /// once: what the seeds expanded to the refined lattice gave.
        #[test]
        fn seeds_in_reach_are_the_refined_seed_cells_in_the_reach(
            r in 0u32..3,
            cells in proptest::collection::vec((0u32..6, 0u32..6, 0u32..6), 0..40),
            lo in (0u32..20, 0u32..20, 0u32..20),
            len in (0u32..12, 0u32..12, 0u32..12),
        ) {
            let k = 1u32 << r;
            let mut seeds: Vec<u64> = cells.iter().map(|&(x, y, z)| lattice::key([x, y, z])).collect();
            seeds.sort_unstable();
            seeds.dedup();
            let reach: CellRange = [lo.0..lo.0 + len.0, lo.1..lo.1 + len.1, lo.2..lo.2 + len.2];
            let mut got = Vec::new();
            seeds_in_reach(&seeds, k, &reach, |c| got.push(c));
            let mut expected = BTreeSet::new();
            for &s in &seeds {
                let c = lattice::unkey(s);
                for dz in 0..k {
                    for dy in 0..k {
                        for dx in 0..k {
                            let f = [c[0] * k + dx, c[1] * k + dy, c[2] * k + dz];
                            if (0..3).all(|a| reach[a].contains(&f[a])) {
                                expected.insert(f);
                            }
                        }
                    }
                }
            }
            let set: BTreeSet<[u32; 3]> = got.iter().copied().collect();
            prop_assert_eq!(set.len(), got.len());
            prop_assert_eq!(set, expected);
        }
    }
}
