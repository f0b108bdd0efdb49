//! [`StencilPlan`]: which cells each stencil holds and which box it owns, in space or in the
//! plane ([`StencilPlan2`](crate::plane::StencilPlan2) is `StencilPlan<2>`).

use super::axis::AxisPlan;
use crate::error::MeshError;
use isoscatter_core::internals::{grid_coords, linear_index};
use isoscatter_core::{Aabb, BinningGrid, Point};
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
///
/// In the plane (`D = 2`) the same holds with rectangles: 2×2 blocks, windows per axis x and y.
#[derive(Clone, Debug)]
pub struct StencilPlan<const D: usize = 3> {
    width: Option<usize>,
    dims: [usize; D],
    /// Per axis: the windows and their owned intervals, unit-cube coordinates.
    axes: [AxisPlan; D],
}

impl<const D: usize> StencilPlan<D> {
    /// The plan for `grid` with windows of `width` cells (paper: 3). A width below 2 is
    /// taken as 2 ([`Stencils::new`](crate::stencil::Stencils::new) rejects it instead).
    pub fn new(grid: &BinningGrid<D>, width: usize) -> Self {
        let dims = grid.dims();
        let windows = dims.map(|d| axis_windows(d, width));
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
        grid: &BinningGrid<D>,
        windows: [Vec<Range<usize>>; D],
    ) -> Result<Self, MeshError<D>> {
        let dims = grid.dims();
        for a in 0..D {
            AxisPlan::check(&windows[a], dims[a])
                .map_err(|reason| MeshError::InvalidWindows { axis: a, reason })?;
        }
        Ok(Self::assemble(grid, None, windows))
    }

    fn assemble(
        grid: &BinningGrid<D>,
        width: Option<usize>,
        windows: [Vec<Range<usize>>; D],
    ) -> Self {
        let centre = |a: usize, k: usize| {
            let mut c = [0usize; D];
            c[a] = k;
            grid.cell_center(c)[a]
        };
        let t_max = grid.covered_box().max;
        let mut windows = windows.into_iter().enumerate();
        let axes = std::array::from_fn(|_| {
            let (a, w) = windows.next().expect("one window list per axis");
            AxisPlan::new(w, |k| centre(a, k), t_max[a])
        });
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
    pub fn dims(&self) -> [usize; D] {
        self.dims
    }
    /// Number of windows per axis.
    pub fn counts(&self) -> [usize; D] {
        std::array::from_fn(|a| self.axes[a].len())
    }
    /// Number of stencils.
    pub fn len(&self) -> usize {
        self.counts().iter().product()
    }
    /// Whether there is no stencil.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The windows along `axis` (0, 1, 2; in the plane 0, 1).
    pub fn axis(&self, axis: usize) -> &[Range<usize>] {
        &self.axes[axis].windows
    }
    /// The corner cells along `axis`, ascending: the cells that are a window's first or
    /// last. The corner lattice, whose non-empty cells the regularization evaluates
    /// ([`Regularization::evaluations`](crate::Regularization::evaluations)), is their product
    /// over the axes.
    pub fn corner_cells_along(&self, axis: usize) -> Vec<usize> {
        self.axes[axis].corner_cells()
    }
    /// The window indices `(ix, iy, iz)` of stencil `id`.
    #[inline]
    pub fn coords(&self, id: usize) -> [usize; D] {
        grid_coords(&self.counts(), id)
    }
    /// The id of the stencil with window indices `w`.
    #[inline]
    pub fn id_of(&self, w: [usize; D]) -> usize {
        linear_index(&self.counts(), w)
    }
    /// The cells of stencil `id`, as index ranges per axis.
    ///
    /// # Panics
    /// If `id >= self.len()`.
    pub fn window(&self, id: usize) -> [Range<usize>; D] {
        let w = self.coords(id);
        std::array::from_fn(|a| self.axes[a].windows[w[a]].clone())
    }
    /// The `N = 2^D` corner cells of stencil `id`'s window (x fastest: corner `b` takes the
    /// last cell along axis `a` when bit `a` of `b` is set); `corner_cells` of each dimension.
    fn corners<const N: usize>(&self, id: usize) -> [[usize; D]; N] {
        debug_assert_eq!(N, 1 << D);
        let w = self.window(id);
        std::array::from_fn(|b| {
            std::array::from_fn(|a| {
                if b >> a & 1 == 0 {
                    w[a].start
                } else {
                    w[a].end - 1
                }
            })
        })
    }
    /// The `2^D` corner cells of stencil `id`'s window, in the order of `corner_cells`.
    pub(crate) fn corner_iter(&self, id: usize) -> impl Iterator<Item = [usize; D]> {
        let w = self.window(id);
        (0..1usize << D).map(move |b| {
            std::array::from_fn(|a| {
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
    pub fn owned_box(&self, id: usize) -> Aabb<D> {
        let w = self.coords(id);
        let iv: [(f64, f64); D] = std::array::from_fn(|a| self.axes[a].owned(w[a]));
        Aabb::new(Point::from(iv.map(|i| i.0)), Point::from(iv.map(|i| i.1)))
    }
    /// Per axis, whether stencil `id`'s owned box is closed at its upper face (it lies on the
    /// far face of `T`) rather than half-open.
    pub fn owned_closed_max(&self, id: usize) -> [bool; D] {
        let w = self.coords(id);
        std::array::from_fn(|a| self.axes[a].closed_max(w[a]))
    }
    /// Whether stencil `id` owns `p` (unit-cube coordinates), by the half-open rule of the
    /// type docs.
    pub fn owns(&self, id: usize, p: &Point<D>) -> bool {
        let w = self.coords(id);
        (0..D).all(|a| self.axes[a].owns(w[a], p[a]))
    }
    /// The stencil that owns `p` (unit-cube coordinates), or `None` outside `T` (or in a gap
    /// of a hand-made plan). O(log of the windows per axis).
    pub fn owner_of(&self, p: &Point<D>) -> Option<usize> {
        let mut w = [0usize; D];
        for a in 0..D {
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
    pub fn stencils_containing(&self, cell: [usize; D], out: &mut Vec<usize>) {
        out.clear();
        // Windows of `new` have increasing ends too; hand-made ones need not.
        let hits: [Range<usize>; D] =
            std::array::from_fn(|a| self.axes[a].candidates(cell[a], self.width.is_some()));
        if hits.iter().any(|h| h.is_empty()) {
            return;
        }
        // Every combination of candidate windows, x fastest (ascending ids).
        let mut w: [usize; D] = std::array::from_fn(|a| hits[a].start);
        loop {
            if (0..D).all(|a| self.axes[a].windows[w[a]].contains(&cell[a])) {
                out.push(self.id_of(w));
            }
            let mut a = 0;
            loop {
                w[a] += 1;
                if w[a] < hits[a].end {
                    break;
                }
                w[a] = hits[a].start;
                a += 1;
                if a == D {
                    return;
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
        for a in 0..D {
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
    pub fn uncovered_block(&self) -> Option<[usize; D]> {
        for a in 0..D {
            if let Some(k) = self.axes[a].uncovered_pair(self.dims[a]) {
                let mut b = [0usize; D];
                b[a] = k;
                return Some(b);
            }
        }
        None
    }
}

impl StencilPlan<3> {
    /// The 8 corner cells of stencil `id`'s window (x fastest: corner `b` takes the last cell
    /// along axis `a` when bit `a` of `b` is set). Their centres are the corners of the owned
    /// box.
    pub fn corner_cells(&self, id: usize) -> [[usize; 3]; 8] {
        self.corners(id)
    }
}

impl StencilPlan<2> {
    /// The 4 corner cells of stencil `id`'s window (corner `b` takes the last cell along axis
    /// `a` when bit `a` of `b` is set). Their centres are the corners of the owned rectangle.
    pub fn corner_cells(&self, id: usize) -> [[usize; 2]; 4] {
        self.corners(id)
    }
}
