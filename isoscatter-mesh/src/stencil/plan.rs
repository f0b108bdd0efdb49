//! [`StencilPlan`]: which cells each stencil holds and which box it owns.

use super::axis::AxisPlan;
use crate::error::MeshError;
use isoscatter_core::{Aabb, BinningGrid, Point3};
use std::ops::Range;

/// The default stencil width in cells: the paper's 3×3×3 stencils (see [`Stencils`](crate::Stencils)
/// for the benchmark that chose it).
pub const DEFAULT_WIDTH: usize = 3;

/// The windows along one axis of `cells` cells: width `width` (at least 2) at stride
/// `width - 1`, starting at cell 0; the last window is truncated at the last cell.
///
/// Consecutive windows share exactly one cell, so every pair of neighbouring cells
/// `(k, k + 1)` lies in exactly one window: along each axis this is the 2×2×2 condition of
/// the module docs. The last window starts at `⌊(cells − 2)/(w − 1)⌋ (w − 1)` and holds at
/// least 2 cells; dropping it instead (as a plain "centred at odd cells" loop does on an even
/// side) would leave the last pair of cells in no window.
///
/// # Examples
/// ```
/// use isoscatter_mesh::internals::axis_windows;
/// assert_eq!(axis_windows(5, 3), vec![0..3, 2..5]); // odd side: the paper's rule exactly
/// assert_eq!(axis_windows(6, 3), vec![0..3, 2..5, 4..6]); // even side: last one truncated
/// assert_eq!(axis_windows(8, 4), vec![0..4, 3..7, 6..8]);
/// ```
pub fn axis_windows(cells: usize, width: usize) -> Vec<Range<usize>> {
    let w = width.max(2);
    if cells < 2 {
        return Vec::new(); // no pair of cells to cover (a binning grid has at least 3)
    }
    let s = w - 1;
    (0..=(cells - 2) / s)
        .map(|t| t * s..(t * s + w).min(cells))
        .collect()
}

/// The windows of cells (stencils) over a binning grid: width `w` at stride `w - 1`, the last
/// window along an axis truncated so that every 2×2×2 block of cells lies inside at least one
/// window (the cover condition, docs/METHOD.md §3; see [`axis_windows`]).
///
/// Stencils are the products of one window per axis, numbered with x fastest: stencil
/// `ix + nx (iy + ny iz)` for window indices `(ix, iy, iz)` and counts `(nx, ny, nz)`
/// ([`counts`](Self::counts)).
///
/// # Ownership
/// Stencil `id` owns the box from the centre of its window's first corner cell to the centre
/// of its last ([`owned_box`](Self::owned_box)); with the windows of [`new`](Self::new) these
/// boxes tile the covered box `T` = [`BinningGrid::covered_box`]. A point on a face shared by
/// two boxes belongs to the upper one: per axis a box is half-open `[lo, hi)`, closed `[lo, hi]`
/// only where `hi` is the far face of `T` ([`owns`](Self::owns), [`owner_of`](Self::owner_of)).
/// So every point of `T` has exactly one owner.
#[derive(Clone, Debug)]
pub struct StencilPlan {
    width: Option<usize>,
    dims: [usize; 3],
    /// Per axis: the windows and their owned intervals, unit-cube coordinates.
    axes: [AxisPlan; 3],
}

impl StencilPlan {
    /// The plan for `grid` with windows of `width` cells (paper: 3). A width below 2 is
    /// taken as 2 ([`Stencils::new`](crate::stencil::Stencils::new) rejects it instead).
    pub fn new(grid: &BinningGrid, width: usize) -> Self {
        let dims = grid.dims();
        let windows = [0, 1, 2].map(|a| axis_windows(dims[a], width));
        Self::assemble(grid, Some(width.max(2)), windows)
    }

    /// A plan of hand-made windows, per axis a list of cell ranges sorted by their start
    /// (stencils are again their products). For experiments and for negative controls: such a
    /// plan need not meet the cover condition ([`uncovered_block`](Self::uncovered_block)
    /// says), nor need its owned boxes tile `T`.
    ///
    /// # Errors
    /// [`MeshError::InvalidWindows`] for an axis without windows, a window narrower than 2
    /// cells or reaching past the grid, or starts that do not increase.
    pub fn from_windows(
        grid: &BinningGrid,
        windows: [Vec<Range<usize>>; 3],
    ) -> Result<Self, MeshError> {
        let dims = grid.dims();
        for a in 0..3 {
            AxisPlan::check(&windows[a], dims[a])
                .map_err(|reason| MeshError::InvalidWindows { axis: a, reason })?;
        }
        Ok(Self::assemble(grid, None, windows))
    }

    fn assemble(grid: &BinningGrid, width: Option<usize>, windows: [Vec<Range<usize>>; 3]) -> Self {
        let centre = |a: usize, k: usize| {
            let mut c = [0usize; 3];
            c[a] = k;
            grid.cell_center(c)[a]
        };
        let t_max = grid.covered_box().max;
        let [wx, wy, wz] = windows;
        let axis = |a: usize, w| AxisPlan::new(w, |k| centre(a, k), t_max[a]);
        let axes = [axis(0, wx), axis(1, wy), axis(2, wz)];
        Self {
            width,
            dims: grid.dims(),
            axes,
        }
    }

    /// The window width, or `None` for a plan of hand-made windows.
    pub fn width(&self) -> Option<usize> {
        self.width
    }
    /// The grid's number of cells per axis.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }
    /// Number of windows per axis.
    pub fn counts(&self) -> [usize; 3] {
        [0, 1, 2].map(|a| self.axes[a].len())
    }
    /// Number of stencils.
    pub fn len(&self) -> usize {
        self.counts().iter().product()
    }
    /// Whether there is no stencil.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The windows along `axis` (0, 1, 2).
    pub fn axis(&self, axis: usize) -> &[Range<usize>] {
        &self.axes[axis].windows
    }
    /// The window indices `(ix, iy, iz)` of stencil `id`.
    #[inline]
    pub fn coords(&self, id: usize) -> [usize; 3] {
        let [nx, ny, _] = self.counts();
        [id % nx, (id / nx) % ny, id / (nx * ny)]
    }
    /// The id of the stencil with window indices `w`.
    #[inline]
    pub fn id_of(&self, w: [usize; 3]) -> usize {
        let [nx, ny, _] = self.counts();
        w[0] + nx * (w[1] + ny * w[2])
    }
    /// The cells of stencil `id`, as index ranges per axis.
    ///
    /// # Panics
    /// If `id >= self.len()`.
    pub fn window(&self, id: usize) -> [Range<usize>; 3] {
        let w = self.coords(id);
        [0, 1, 2].map(|a| self.axes[a].windows[w[a]].clone())
    }
    /// The 8 corner cells of stencil `id`'s window (x fastest: corner `b` takes the last cell
    /// along axis `a` when bit `a` of `b` is set). Their centres are the corners of the owned
    /// box.
    pub fn corner_cells(&self, id: usize) -> [[usize; 3]; 8] {
        let w = self.window(id);
        std::array::from_fn(|b| {
            [0, 1, 2].map(|a| {
                if b >> a & 1 == 0 {
                    w[a].start
                } else {
                    w[a].end - 1
                }
            })
        })
    }
    /// The box stencil `id` owns (unit-cube coordinates): from the centre of its first corner
    /// cell to the centre of its last. These boxes tile the covered box T.
    pub fn owned_box(&self, id: usize) -> Aabb {
        let w = self.coords(id);
        let iv = [0, 1, 2].map(|a| self.axes[a].owned(w[a]));
        Aabb::new(Point3::from(iv.map(|i| i.0)), Point3::from(iv.map(|i| i.1)))
    }
    /// Per axis, whether stencil `id`'s owned box is closed at its upper face (it lies on the
    /// far face of `T`) rather than half-open.
    pub fn owned_closed_max(&self, id: usize) -> [bool; 3] {
        let w = self.coords(id);
        [0, 1, 2].map(|a| self.axes[a].closed_max(w[a]))
    }
    /// Whether stencil `id` owns `p` (unit-cube coordinates), by the half-open rule of the
    /// type docs.
    pub fn owns(&self, id: usize, p: &Point3) -> bool {
        let w = self.coords(id);
        (0..3).all(|a| self.axes[a].owns(w[a], p[a]))
    }
    /// The stencil that owns `p` (unit-cube coordinates), or `None` outside `T` (or in a gap
    /// of a hand-made plan). O(log of the windows per axis).
    pub fn owner_of(&self, p: &Point3) -> Option<usize> {
        let mut w = [0usize; 3];
        for a in 0..3 {
            w[a] = self.axes[a].owner(p[a])?;
        }
        Some(self.id_of(w))
    }
    /// The windows of axis `a` with their owned intervals (shared with the plane's plan).
    pub(crate) fn axis_plan(&self, a: usize) -> &AxisPlan {
        &self.axes[a]
    }
    /// The ids of every stencil whose window holds `cell`, ascending, into `out` (cleared
    /// first).
    pub fn stencils_containing(&self, cell: [usize; 3], out: &mut Vec<usize>) {
        out.clear();
        // Windows of `new` have increasing ends too; hand-made ones need not.
        let hits = [0, 1, 2].map(|a| self.axes[a].candidates(cell[a], self.width.is_some()));
        for iz in hits[2].clone() {
            for iy in hits[1].clone() {
                for ix in hits[0].clone() {
                    if (0..3).all(|a| self.axes[a].windows[[ix, iy, iz][a]].contains(&cell[a])) {
                        out.push(self.id_of([ix, iy, iz]));
                    }
                }
            }
        }
    }
    /// Checks the plan's invariants, for tests and fuzzing: per axis, windows of at least 2
    /// cells inside the grid with increasing starts, every pair of neighbouring cells inside
    /// one of them (so every 2×2×2 block lies in a stencil: the cover condition,
    /// [`uncovered_block`](Self::uncovered_block)), and owned intervals that tile the axis of
    /// `T` with the half-open rule (so the owned boxes tile `T`: every point of `T` has exactly
    /// one owner).
    ///
    /// # Errors
    /// The axis and the first broken invariant, in words.
    ///
    /// # Runtime
    /// O(windows × cells) per axis.
    pub fn sanity_check(&self) -> Result<(), String> {
        for a in 0..3 {
            self.axes[a]
                .sanity_check(self.dims[a])
                .map_err(|e| format!("axis {a}: {e}"))?;
        }
        Ok(())
    }
    /// The cover condition: `None` when every 2×2×2 block of cells lies inside at least one
    /// window, otherwise the lowest cell of a block that lies in none. Since stencils are
    /// products of per-axis windows, a block is inside a stencil iff each of its three pairs
    /// of neighbouring cells is inside that stencil's window on its axis.
    pub fn uncovered_block(&self) -> Option<[usize; 3]> {
        for a in 0..3 {
            if let Some(k) = self.axes[a].uncovered_pair(self.dims[a]) {
                let mut b = [0usize; 3];
                b[a] = k;
                return Some(b);
            }
        }
        None
    }
}
