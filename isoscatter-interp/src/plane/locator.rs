//! [`Locator`]: for every leaf cell of the quadtree placement, the interpolation nodes whose
//! disc of influence meets the cell, so that an evaluation finds its nodes by one descent of
//! the placement tree (one comparison per axis and level) and a short list, instead of a
//! pruned walk over the whole node hierarchy (which visits ~14 nodes per level, scattered in
//! memory: the bottleneck of evaluation on large fields).
//!
//! The leaf cells partition the root cells that meet the domain box, so every point of the
//! box lies in some leaf cell, and a node whose disc holds the point meets that cell: the
//! cell's list is a superset of the nodes the blend needs. Lists hold node indices in
//! increasing order (the evaluation order of the hierarchy), so the blend sums the same terms
//! in the same order as the walk, bit for bit.

use super::placement::Tree;
use isoscatter_core::plane::Aabb2;
use rayon::prelude::*;

const NONE: u32 = u32::MAX;

/// One placement cell: an internal cell's children by quadrant (bit 0: upper half in x, bit
/// 1: upper half in y), or a leaf cell's list `lists[start..end]`.
#[derive(Clone, Copy, Debug)]
enum LCell {
    Internal { center: [f64; 2], child: [u32; 4] },
    Leaf { start: u32, end: u32 },
}

/// The cell-to-nodes index of an [`MpuField2`](super::MpuField2).
#[derive(Clone, Debug, Default)]
pub struct Locator {
    /// Integer coordinates of the first root cell (level 0, side 1).
    lo: [i64; 2],
    dims: [usize; 2],
    /// Dense array of root cells, [`NONE`] where no root cell exists.
    roots: Vec<u32>,
    cells: Vec<LCell>,
    lists: Vec<u32>,
}

impl Locator {
    /// Builds the index over the placement trees `roots` (level-0 cells) of the domain box;
    /// `meets(lo, hi, out)` appends to `out`, in increasing order, the evaluation indices of
    /// the nodes whose disc meets the closed box `[lo, hi]` (a superset is fine).
    pub(crate) fn build(
        roots: &[Tree],
        domain: &Aabb2,
        meets: impl Fn(&[f64; 2], &[f64; 2], &mut Vec<u32>) + Sync,
    ) -> Self {
        let lo = [0, 1].map(|a| domain.min[a].floor() as i64);
        let hi = [0, 1].map(|a| (domain.max[a].ceil() as i64).max(lo[a] + 1));
        let dims = [0, 1].map(|a| (hi[a] - lo[a]) as usize);
        let mut loc = Self {
            lo,
            dims,
            roots: vec![NONE; dims[0] * dims[1]],
            cells: Vec::new(),
            lists: Vec::new(),
        };
        // Leaf cells' boxes, in the order of their `LCell`s.
        let mut boxes: Vec<(u32, [f64; 2], [f64; 2])> = Vec::new();
        for t in roots {
            let c = t.center();
            let ij = [0, 1].map(|a| (c[a].floor() as i64 - lo[a]) as usize);
            let id = loc.flatten(t, 0.5, &mut boxes);
            loc.roots[ij[0] + dims[0] * ij[1]] = id;
        }
        let lists: Vec<Vec<u32>> = boxes
            .par_iter()
            .map(|(_, bl, bh)| {
                let mut out = Vec::new();
                meets(bl, bh, &mut out);
                out
            })
            .collect();
        loc.lists
            .reserve_exact(lists.iter().map(Vec::len).sum::<usize>());
        for ((id, _, _), list) in boxes.iter().zip(lists) {
            let start = loc.lists.len() as u32;
            loc.lists.extend(list);
            loc.cells[*id as usize] = LCell::Leaf {
                start,
                end: loc.lists.len() as u32,
            };
        }
        loc
    }

    /// Appends `t` (a cell of half side `half`) and its subtree; returns its index.
    fn flatten(&mut self, t: &Tree, half: f64, boxes: &mut Vec<(u32, [f64; 2], [f64; 2])>) -> u32 {
        let id = self.cells.len() as u32;
        let c = t.center();
        match t {
            Tree::Leaf(_) => {
                self.cells.push(LCell::Leaf { start: 0, end: 0 });
                boxes.push((id, c.map(|v| v - half), c.map(|v| v + half)));
            }
            Tree::Internal { children, .. } => {
                self.cells.push(LCell::Internal {
                    center: c,
                    child: [NONE; 4],
                });
                let mut child = [NONE; 4];
                for ch in children {
                    let cc = ch.center();
                    let q = (cc[0] > c[0]) as usize | ((cc[1] > c[1]) as usize) << 1;
                    child[q] = self.flatten(ch, 0.5 * half, boxes);
                }
                self.cells[id as usize] = LCell::Internal { center: c, child };
            }
        }
        id
    }

    /// The candidate nodes of `x` (a point of the domain box): a superset, in increasing
    /// order, of the nodes whose disc holds `x`; empty where no cell holds `x`.
    #[inline]
    pub(crate) fn candidates(&self, x: &[f64; 2]) -> &[u32] {
        let ij = [0, 1].map(|a| {
            let k = x[a].floor() as i64 - self.lo[a];
            k.clamp(0, self.dims[a] as i64 - 1) as usize
        });
        let mut id = self.roots[ij[0] + self.dims[0] * ij[1]];
        while id != NONE {
            match self.cells[id as usize] {
                LCell::Leaf { start, end } => return &self.lists[start as usize..end as usize],
                LCell::Internal { center, child } => {
                    let q = (x[0] >= center[0]) as usize | ((x[1] >= center[1]) as usize) << 1;
                    id = child[q];
                    // On a cell edge the neighbour across it holds `x` too (a child that
                    // meets the domain only along that edge is not stored).
                    if id == NONE && x[0] == center[0] {
                        id = child[q ^ 1];
                    }
                    if id == NONE && x[1] == center[1] {
                        id = child[q ^ 2];
                    }
                    if id == NONE && x[0] == center[0] && x[1] == center[1] {
                        id = child[q ^ 3];
                    }
                }
            }
        }
        &[]
    }
}
