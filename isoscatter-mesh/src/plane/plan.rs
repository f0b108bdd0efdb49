//! [`StencilPlan2`]: which cells each 2D stencil holds and which rectangle it owns.

use super::error::MeshError2;
use crate::stencil::{axis_windows, AxisPlan};
use isoscatter_core::plane::{Aabb2, BinningGrid2, Point2};
use std::ops::Range;

/// The windows of cells (stencils) over a [`BinningGrid2`]: width `w` at stride `w - 1` per
/// axis ([`axis_windows`], the same rule as in 3D: `w = 3` is the paper's 3×3 stencil at
/// alternate cells, the last window along an axis truncated so that every 2×2 block of cells
/// lies inside at least one window).
///
/// Stencils are the products of one window per axis, numbered x fastest: stencil
/// `ix + nx iy` for window indices `(ix, iy)` ([`counts`](Self::counts) gives `(nx, ny)`).
/// The per-axis bookkeeping (owned intervals, the half-open rule, owner lookup, the cover
/// condition) is the 3D plan's own code, shared.
///
/// # Ownership
/// Stencil `id` owns the rectangle from the centre of its window's first corner cell to the
/// centre of its last ([`owned_box`](Self::owned_box)); these rectangles tile the covered box
/// `T` = [`BinningGrid2::covered_box`]. Per axis an owned interval is half-open `[lo, hi)`,
/// closed only where `hi` is the far side of `T` ([`owns`](Self::owns),
/// [`owner_of`](Self::owner_of)), so every point of `T` has exactly one owner.
#[derive(Clone, Debug)]
pub struct StencilPlan2 {
    width: Option<usize>,
    dims: [usize; 2],
    axes: [AxisPlan; 2],
}

impl StencilPlan2 {
    /// The plan for `grid` with windows of `width` cells (paper: 3). A width below 2 is taken
    /// as 2 ([`Stencils2::new`](super::Stencils2::new) rejects it instead).
    pub fn new(grid: &BinningGrid2, width: usize) -> Self {
        let dims = grid.dims();
        let windows = [0, 1].map(|a| axis_windows(dims[a], width));
        Self::assemble(grid, Some(width.max(2)), windows)
    }

    /// A plan of hand-made windows, per axis a list of cell ranges sorted by their start. For
    /// experiments and negative controls: it need not meet the cover condition
    /// ([`uncovered_block`](Self::uncovered_block) says), nor need its owned boxes tile `T`.
    ///
    /// # Errors
    /// [`MeshError2::InvalidWindows`] for an axis without windows, a window narrower than 2
    /// cells or reaching past the grid, or starts that do not increase.
    pub fn from_windows(
        grid: &BinningGrid2,
        windows: [Vec<Range<usize>>; 2],
    ) -> Result<Self, MeshError2> {
        for (a, w) in windows.iter().enumerate() {
            AxisPlan::check(w, grid.dims()[a])
                .map_err(|reason| MeshError2::InvalidWindows { axis: a, reason })?;
        }
        Ok(Self::assemble(grid, None, windows))
    }

    fn assemble(
        grid: &BinningGrid2,
        width: Option<usize>,
        windows: [Vec<Range<usize>>; 2],
    ) -> Self {
        let t_max = grid.covered_box().max;
        let [wx, wy] = windows;
        let axes = [
            AxisPlan::new(wx, |k| grid.cell_center([k, 0]).x, t_max.x),
            AxisPlan::new(wy, |k| grid.cell_center([0, k]).y, t_max.y),
        ];
        Self {
            width,
            dims: grid.dims(),
            axes,
        }
    }

    /// The per-axis plans (for the regularization's corner lattice).
    pub(crate) fn axis_plan(&self, a: usize) -> &AxisPlan {
        &self.axes[a]
    }
    /// The window width, or `None` for a plan of hand-made windows.
    pub fn width(&self) -> Option<usize> {
        self.width
    }
    /// The grid's number of cells per axis.
    pub fn dims(&self) -> [usize; 2] {
        self.dims
    }
    /// Number of windows per axis.
    pub fn counts(&self) -> [usize; 2] {
        [0, 1].map(|a| self.axes[a].len())
    }
    /// Number of stencils.
    pub fn len(&self) -> usize {
        self.axes[0].len() * self.axes[1].len()
    }
    /// Whether there is no stencil.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The windows along `axis` (0 or 1).
    pub fn axis(&self, axis: usize) -> &[Range<usize>] {
        &self.axes[axis].windows
    }
    /// The window indices `(ix, iy)` of stencil `id`.
    #[inline]
    pub fn coords(&self, id: usize) -> [usize; 2] {
        let nx = self.axes[0].len();
        [id % nx, id / nx]
    }
    /// The id of the stencil with window indices `w`.
    #[inline]
    pub fn id_of(&self, w: [usize; 2]) -> usize {
        w[0] + self.axes[0].len() * w[1]
    }
    /// The cells of stencil `id`, as index ranges per axis.
    ///
    /// # Panics
    /// If `id >= self.len()`.
    pub fn window(&self, id: usize) -> [Range<usize>; 2] {
        let w = self.coords(id);
        [0, 1].map(|a| self.axes[a].windows[w[a]].clone())
    }
    /// The 4 corner cells of stencil `id`'s window (corner `b` takes the last cell along axis
    /// `a` when bit `a` of `b` is set). Their centres are the corners of the owned box.
    pub fn corner_cells(&self, id: usize) -> [[usize; 2]; 4] {
        let w = self.window(id);
        std::array::from_fn(|b| {
            [0, 1].map(|a| {
                if b >> a & 1 == 0 {
                    w[a].start
                } else {
                    w[a].end - 1
                }
            })
        })
    }
    /// The rectangle stencil `id` owns (unit-square coordinates): from the centre of its first
    /// corner cell to the centre of its last.
    pub fn owned_box(&self, id: usize) -> Aabb2 {
        let w = self.coords(id);
        let (x, y) = (self.axes[0].owned(w[0]), self.axes[1].owned(w[1]));
        Aabb2::new(Point2::new(x.0, y.0), Point2::new(x.1, y.1))
    }
    /// Per axis, whether stencil `id`'s owned box is closed at its upper side (it lies on the
    /// far side of `T`) rather than half-open.
    pub fn owned_closed_max(&self, id: usize) -> [bool; 2] {
        let w = self.coords(id);
        [0, 1].map(|a| self.axes[a].closed_max(w[a]))
    }
    /// Whether stencil `id` owns `p` (unit-square coordinates), by the half-open rule.
    pub fn owns(&self, id: usize, p: &Point2) -> bool {
        let w = self.coords(id);
        (0..2).all(|a| self.axes[a].owns(w[a], p[a]))
    }
    /// The stencil that owns `p`, or `None` outside `T` (or in a gap of a hand-made plan).
    /// O(log of the windows per axis).
    pub fn owner_of(&self, p: &Point2) -> Option<usize> {
        Some(self.id_of([self.axes[0].owner(p.x)?, self.axes[1].owner(p.y)?]))
    }
    /// The ids of every stencil whose window holds `cell`, ascending, into `out` (cleared
    /// first).
    pub fn stencils_containing(&self, cell: [usize; 2], out: &mut Vec<usize>) {
        out.clear();
        let hits = [0, 1].map(|a| self.axes[a].candidates(cell[a], self.width.is_some()));
        for iy in hits[1].clone() {
            for ix in hits[0].clone() {
                if (0..2).all(|a| self.axes[a].windows[[ix, iy][a]].contains(&cell[a])) {
                    out.push(self.id_of([ix, iy]));
                }
            }
        }
    }
    /// The cover condition: `None` when every 2×2 block of cells lies inside at least one
    /// window, otherwise the lowest cell of a block that lies in none (a block is inside a
    /// stencil iff each of its two pairs of neighbouring cells is inside the window on its
    /// axis).
    pub fn uncovered_block(&self) -> Option<[usize; 2]> {
        (0..2).find_map(|a| {
            self.axes[a].uncovered_pair(self.dims[a]).map(|k| {
                let mut b = [0usize; 2];
                b[a] = k;
                b
            })
        })
    }
}
