//! [`Locator`]: for every leaf cell of the node placement, the interpolation nodes whose
//! sphere of influence meets the cell, so that an evaluation finds its nodes by one descent of
//! the placement tree (a few comparisons per level) and a short list, instead of a pruned walk
//! over the whole node hierarchy.
//!
//! The leaf cells of the placement partition the root cells that meet the domain box, so
//! every point of the box lies in some leaf cell, and a node whose sphere holds the point
//! meets that cell: the cell's list is a superset of the nodes the blend needs. Lists hold
//! node indices in increasing order (the evaluation order of the hierarchy), so the blend sums
//! the same terms in the same order as the walk, bit for bit.

use crate::placement::{CellKind, Placement};
use rayon::prelude::*;

const NONE: u32 = u32::MAX;

/// One placement cell: an internal cell's entry in `inner`, or a leaf cell's list (12 bytes:
/// most cells are leaves).
#[derive(Clone, Copy, Debug)]
enum LCell {
    /// `inner[i]`.
    Internal(u32),
    /// `lists[start..end]`.
    Leaf { start: u32, end: u32 },
}

/// The lists of a chunk of groups, flat, and per leaf cell (id, length), in id order.
type ChunkLists = (Vec<u32>, Vec<(u32, u32)>);

/// An internal cell: its centre and its children by octant (bit `a` set: upper half on axis
/// `a`); [`NONE`] where the child does not meet the domain box.
#[derive(Clone, Copy, Debug)]
struct Inner {
    center: [f64; 3],
    child: [u32; 8],
}

/// The cell-to-nodes index of an [`MpuField`](crate::MpuField).
#[derive(Clone, Debug, Default)]
pub struct Locator {
    /// Integer coordinates of the first root cell (level 0, side 1).
    lo: [i64; 3],
    dims: [usize; 3],
    /// Dense array of root cells, [`NONE`] where no root cell exists.
    roots: Vec<u32>,
    cells: Vec<LCell>,
    inner: Vec<Inner>,
    lists: Vec<u32>,
}

impl Locator {
    /// Builds the index over the cells of `pl`; `meets(lo, hi, out)` appends to `out`, in
    /// increasing order, the evaluation indices of the nodes whose sphere meets the closed box
    /// `[lo, hi]` (a superset is fine: the evaluation tests each candidate), and
    /// `keep(node, lo, hi)` says whether `meets` would list `node` for that box.
    ///
    /// The leaf children of one internal cell share one query over the parent's box (which
    /// holds theirs, so its list holds each child's), filtered by `keep` per child: the same
    /// lists as one query per leaf cell, for about an eighth of the hierarchy walks.
    pub(crate) fn build(
        pl: &Placement,
        meets: impl Fn(&[f64; 3], &[f64; 3], &mut Vec<u32>) + Sync,
        keep: impl Fn(u32, &[f64; 3], &[f64; 3]) -> bool + Sync,
    ) -> Self {
        // Sides of the cells (roots have side 1; children half their parent's).
        let mut side = vec![0.0f64; pl.cells.len()];
        for s in side.iter_mut().take(pl.root_count) {
            *s = 1.0;
        }
        // Children always come after their parent in the arena.
        for id in 0..pl.cells.len() {
            if let CellKind::Internal { first, count } = pl.cells[id].kind {
                for ch in first..first + count {
                    side[ch as usize] = side[id] * 0.5;
                }
            }
        }
        let is_leaf = |id: usize| matches!(pl.cells[id].kind, CellKind::Leaf(_));
        let cell_box = |id: usize| {
            let c = pl.cells[id].center;
            let h = side[id] * 0.5;
            (c.map(|v| v - h), c.map(|v| v + h))
        };
        // Groups: (the cell whose box is queried, its leaf cells), in increasing id order of
        // the leaves within each group.
        let mut groups: Vec<(usize, Vec<usize>)> = (0..pl.root_count)
            .filter(|&id| is_leaf(id))
            .map(|id| (id, vec![id]))
            .collect();
        for (id, cell) in pl.cells.iter().enumerate() {
            if let CellKind::Internal { first, count } = cell.kind {
                let leaves: Vec<usize> = (first as usize..(first + count) as usize)
                    .filter(|&ch| is_leaf(ch))
                    .collect();
                if !leaves.is_empty() {
                    groups.push((id, leaves));
                }
            }
        }
        // The lists, flat per chunk of groups (no Vec per leaf: the build's peak memory is
        // here). The groups' leaves come in increasing id order (roots first, then the
        // children of each internal cell, allotted in the order of their parents), the order
        // of the lists.
        let per_chunk: Vec<ChunkLists> = groups
            .par_chunks(256)
            .map(|gs| {
                let mut flat = Vec::new();
                let mut spans = Vec::new();
                let mut all = Vec::new();
                for (query, leaves) in gs {
                    let (lo, hi) = cell_box(*query);
                    all.clear();
                    meets(&lo, &hi, &mut all);
                    for &id in leaves {
                        let start = flat.len();
                        if id == *query {
                            flat.extend_from_slice(&all);
                        } else {
                            let (lo, hi) = cell_box(id);
                            flat.extend(all.iter().copied().filter(|&n| keep(n, &lo, &hi)));
                        }
                        spans.push((id as u32, (flat.len() - start) as u32));
                    }
                }
                flat.shrink_to_fit();
                (flat, spans)
            })
            .collect();
        drop(groups);

        let mut cells = vec![LCell::Leaf { start: 0, end: 0 }; pl.cells.len()];
        let mut lists = Vec::with_capacity(per_chunk.iter().map(|(f, _)| f.len()).sum());
        let mut last = None;
        for (flat, spans) in per_chunk {
            let mut at = lists.len() as u32;
            lists.extend_from_slice(&flat);
            drop(flat);
            for (id, len) in spans {
                debug_assert!(last < Some(id), "leaf lists out of order");
                last = Some(id);
                cells[id as usize] = LCell::Leaf {
                    start: at,
                    end: at + len,
                };
                at += len;
            }
        }
        let mut inner = Vec::with_capacity(
            pl.cells.len()
                - pl.cells
                    .iter()
                    .filter(|c| matches!(c.kind, CellKind::Leaf(_)))
                    .count(),
        );
        for (id, cell) in pl.cells.iter().enumerate() {
            if let CellKind::Internal { first, count } = cell.kind {
                let mut child = [NONE; 8];
                for ch in first..first + count {
                    let cc = pl.cells[ch as usize].center;
                    let oct = (0..3).fold(0usize, |o, a| {
                        o | (usize::from(cc[a] > cell.center[a]) << a)
                    });
                    child[oct] = ch;
                }
                cells[id] = LCell::Internal(inner.len() as u32);
                inner.push(Inner {
                    center: cell.center,
                    child,
                });
            }
        }

        let root_ijk: Vec<[i64; 3]> = pl.cells[..pl.root_count]
            .iter()
            .map(|c| c.center.map(|v| v.floor() as i64))
            .collect();
        let lo = [0, 1, 2].map(|a| root_ijk.iter().map(|r| r[a]).min().unwrap_or(0));
        let hi = [0, 1, 2].map(|a| root_ijk.iter().map(|r| r[a]).max().unwrap_or(-1));
        let dims = [0, 1, 2].map(|a| (hi[a] - lo[a] + 1).max(0) as usize);
        let mut roots = vec![NONE; dims.iter().product()];
        for (id, r) in root_ijk.iter().enumerate() {
            let [i, j, k] = [0, 1, 2].map(|a| (r[a] - lo[a]) as usize);
            roots[i + dims[0] * (j + dims[1] * k)] = id as u32;
        }
        Self {
            lo,
            dims,
            roots,
            cells,
            inner,
            lists,
        }
    }

    /// The bytes this index holds on the heap, by capacity.
    pub(crate) fn heap_bytes(&self) -> usize {
        self.roots.capacity() * 4
            + self.cells.capacity() * std::mem::size_of::<LCell>()
            + self.inner.capacity() * std::mem::size_of::<Inner>()
            + self.lists.capacity() * 4
    }

    /// The nodes whose sphere may hold `x` (a superset, in increasing order), or `None` when
    /// `x` lies in no leaf cell (outside the cells that meet the domain box).
    #[inline]
    pub(crate) fn candidates(&self, x: &[f64; 3]) -> Option<&[u32]> {
        let mut idx = 0usize;
        let mut stride = 1usize;
        for a in 0..3 {
            let k = x[a].floor();
            if !k.is_finite() {
                return None;
            }
            let k = k as i64 - self.lo[a];
            if k < 0 || k as usize >= self.dims[a] {
                return None;
            }
            idx += k as usize * stride;
            stride *= self.dims[a];
        }
        let mut id = self.roots[idx];
        loop {
            if id == NONE {
                return None;
            }
            match self.cells[id as usize] {
                LCell::Internal(i) => {
                    let Inner { center, child } = &self.inner[i as usize];
                    let oct = usize::from(x[0] >= center[0])
                        | usize::from(x[1] >= center[1]) << 1
                        | usize::from(x[2] >= center[2]) << 2;
                    id = child[oct];
                }
                LCell::Leaf { start, end } => {
                    return Some(&self.lists[start as usize..end as usize]);
                }
            }
        }
    }
}
