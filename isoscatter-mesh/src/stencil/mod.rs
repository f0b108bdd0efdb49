//! The marching stencil (Co, Hamann, Joy et al. 2005, §3–4): windows of binning cells,
//! regularization with filler points, and the local tetrahedrization of each window.
//!
//! The method and its guarantees are documented on [`Stencils`].

mod axis;
mod corner;
mod meshing;
mod plan;
mod regularize;
mod stats;

pub use meshing::{Meshing, Simplex};
pub use plan::{axis_windows, StencilPlan, DEFAULT_WIDTH};
pub use regularize::Regularization;
pub use stats::StencilStats;

use crate::error::MeshError;
use isoscatter_core::{Aabb, BinningGrid, Dim, Point, ScalarField};
use rayon::prelude::*;
use std::ops::Range;

/// The default cap on data points per cell in a stencil (see
/// [`Stencils::with_max_points_per_cell`]): 4 × the 64 points per typical cell that
/// [`BinningRule`](isoscatter_core::BinningRule)'s collapse guard aims for, so a 3×3×3 stencil
/// holds at most 27 × 256 + 8 = 6,920 points. It shortens the tetrahedrization of the largest
/// stencils of clustered data (docs/MEASUREMENTS.md); data with fewer points per cell is
/// unaffected.
pub const DEFAULT_MAX_POINTS_PER_CELL: usize = 256;

/// The index in [`StencilWorkspace::indices`] of a synthetic point.
pub const SYNTHETIC: u32 = u32::MAX;

/// Per-thread scratch for building stencils: the local mesher and the point buffers.
/// Reused across stencils so that the hot loop allocates nothing after warm-up.
#[derive(Clone, Debug, Default)]
pub struct StencilWorkspace<const D: usize = 3>
where
    Dim<D>: Meshing<D>,
{
    /// The local Delaunay mesher of the current stencil ([`Delaunay3`](crate::Delaunay3)(crate::Delaunay3) in
    /// space, [`Triangulator2`](crate::plane::Triangulator2) in the plane).
    pub mesher: <Dim<D> as Meshing<D>>::Mesher,
    /// The current stencil's points (unit-cube coordinates).
    pub points: Vec<Point<D>>,
    /// Their values.
    pub values: Vec<f64>,
    /// Whether each point is synthetic (a filler or owned-box corner point) rather than data.
    pub synthetic: Vec<bool>,
    /// The caller's index of each data point ([`SYNTHETIC`] for a synthetic point).
    pub indices: Vec<u32>,
    /// The simplices of the current stencil when it holds no data point: its points are then
    /// a lattice of filler centres, split by the lattice template (see [`Stencils::build`])
    /// instead of by the [`mesher`](Self::mesher).
    pub lattice: Vec<Simplex<D>>,
}

impl<const D: usize> StencilWorkspace<D>
where
    Dim<D>: Meshing<D>,
{
    /// An empty workspace.
    pub fn new() -> Self {
        Self::default()
    }

    fn clear(&mut self) {
        self.points.clear();
        self.values.clear();
        self.synthetic.clear();
        self.indices.clear();
    }

    #[inline]
    fn push(&mut self, p: Point<D>, v: f64, index: u32) {
        self.points.push(p);
        self.values.push(v);
        self.synthetic.push(index == SYNTHETIC);
        self.indices.push(index);
    }
}

/// One stencil, borrowed from a [`StencilWorkspace`]: valid until the workspace is reused.
#[derive(Clone, Copy, Debug)]
pub struct StencilView<'w, const D: usize = 3>
where
    Dim<D>: Meshing<D>,
{
    /// The stencil's id (its index in the [`StencilPlan`]).
    pub id: usize,
    /// Its points (data and synthetic), unit-cube coordinates.
    pub points: &'w [Point<D>],
    /// Their values (data values; interpolant values at synthetic points).
    pub values: &'w [f64],
    /// Whether each point is synthetic.
    pub synthetic: &'w [bool],
    /// The caller's index of each data point ([`SYNTHETIC`] for synthetic points).
    pub indices: &'w [u32],
    /// The simplices, as indices into `points`: tetrahedra positively oriented in space,
    /// triangles counter-clockwise in the plane.
    pub simplices: &'w [Simplex<D>],
    /// The box this stencil owns.
    pub owned: Aabb<D>,
    /// Per axis, whether `owned` is closed at its upper face (the far face of `T`) rather than
    /// half-open; see [`owns`](Self::owns).
    pub owned_closed_max: [bool; D],
}

impl<const D: usize> StencilView<'_, D>
where
    Dim<D>: Meshing<D>,
{
    /// Whether this stencil owns `p` by the half-open rule: `lo <= x < hi` per axis, `x == hi`
    /// included only on the far face of `T`. Every point of `T` is owned by exactly one stencil.
    #[inline]
    pub fn owns(&self, p: &Point<D>) -> bool {
        owns(&self.owned, self.owned_closed_max, p)
    }

    /// A copy that owns its buffers.
    pub fn to_owned(&self) -> Stencil<D> {
        Stencil {
            id: self.id,
            points: self.points.to_vec(),
            values: self.values.to_vec(),
            synthetic: self.synthetic.to_vec(),
            indices: self.indices.to_vec(),
            simplices: self.simplices.to_vec(),
            owned: self.owned,
            owned_closed_max: self.owned_closed_max,
        }
    }
}

#[inline]
fn owns<const D: usize>(b: &Aabb<D>, closed: [bool; D], p: &Point<D>) -> bool {
    (0..D).all(|a| b.min[a] <= p[a] && (p[a] < b.max[a] || (closed[a] && p[a] == b.max[a])))
}

/// One stencil with its own buffers (what [`Stencils::iter`] yields): the fields of a
/// [`StencilView`].
#[derive(Clone, Debug, PartialEq)]
pub struct Stencil<const D: usize = 3>
where
    Dim<D>: Meshing<D>,
{
    /// The stencil's id.
    pub id: usize,
    /// Its points, unit-cube coordinates.
    pub points: Vec<Point<D>>,
    /// Their values.
    pub values: Vec<f64>,
    /// Whether each point is synthetic.
    pub synthetic: Vec<bool>,
    /// The caller's index of each data point ([`SYNTHETIC`] for synthetic points).
    pub indices: Vec<u32>,
    /// The simplices, oriented as [`StencilView::simplices`].
    pub simplices: Vec<Simplex<D>>,
    /// The box this stencil owns.
    pub owned: Aabb<D>,
    /// Per axis, whether `owned` is closed at its upper face.
    pub owned_closed_max: [bool; D],
}

impl<const D: usize> Stencil<D>
where
    Dim<D>: Meshing<D>,
{
    /// Whether this stencil owns `p`, as [`StencilView::owns`].
    pub fn owns(&self, p: &Point<D>) -> bool {
        owns(&self.owned, self.owned_closed_max, p)
    }
}

/// The marching stencil over a binning grid: produces each stencil's points and local
/// tetrahedrization on demand.
///
/// # Performance
/// [`new`](Self::new) evaluates the field once per empty cell and per non-empty corner cell
/// (in parallel); [`build`](Self::build) costs one Delaunay tetrahedrization of the stencil's
/// points (27 cells of at most [`BinningRule::max_points_per_cell`] points each under the
/// default rule) and allocates nothing once the workspace has grown.
///
/// [`BinningRule::max_points_per_cell`]: isoscatter_core::BinningRule
///
/// # The cover theorem
/// Work in binning-grid cell units: cell `k` is `[k, k + 1)` on each axis, cells `0` and
/// `N − 1` form the surrounding layer, each layer cell holding exactly its centre point. After
/// regularization (a filler point at the centre of every empty cell, see [`Regularization`])
/// every cell holds at least one point. Let `T` be the box spanned by the layer's centre points
/// ([`BinningGrid::covered_box`]); it contains the data's bounding box.
///
/// **If every 2×2×2 block of cells lies inside at least one stencil, the union of the
/// stencils' convex hulls covers `T`.** Proof: pick one point per cell and map the lattice of
/// cell indices onto them, piecewise linearly over the Kuhn triangulation of each unit cube of
/// the lattice of cell centres. Each image tetrahedron has its vertices in one 2×2×2 block,
/// hence lies in the hull of a stencil holding that block. On the boundary of the lattice box
/// the chosen points are the layer's centres, so the map is the identity onto `∂T` (the layer
/// cells' points lie on `∂T`, and the map is affine on each boundary face); by Brouwer's
/// no-retraction theorem its image is all of `T`. A Delaunay tetrahedrization covers exactly the
/// hull of its points, so the stencils' local meshes cover `T`.
///
/// The condition is also necessary for box-shaped stencils: cluster one block's 8 points
/// next to their shared vertex and no stencil's hull reaches it (the negative control of the
/// tests). Windows of `w` cells at stride `w − 1` ([`axis_windows`]) meet it, the last window
/// along each axis truncated at the grid's last cell; `w = 3` is the paper's 3×3×3 stencil at
/// alternate cells. [`StencilPlan::uncovered_block`] checks it.
///
/// # Ownership
/// Each stencil owns the box from the centre of its window's first corner cell to the centre of
/// its last ([`StencilPlan::owned_box`]); along each axis consecutive windows share one cell, so
/// these boxes tile `T`. A point on a shared face belongs to the upper box: per axis the box is
/// half-open `[lo, hi)`, closed only on the far face of `T` ([`StencilPlan::owns`],
/// [`StencilView::owns`]), so every point of `T` has exactly one owner. Each stencil also gets
/// the 8 centres of its corner cells as synthetic points (an empty corner cell's filler already
/// is that centre and is not added twice; neither is a centre that a data point sits on
/// exactly), so its own tetrahedrization contains the box it owns: a stencil that emits only
/// the samples in its owned box leaves no holes and no duplicates.
///
/// # Lattice stencils and crowded cells
/// A stencil with no data point is a cubic lattice of filler centres: the slowest input for
/// exact predicates (everything cospherical), and most stencils of strongly clustered data
/// (65 % of them on the head analog at width 3, docs/MEASUREMENTS.md). [`Stencils::build`] gives it the
/// precomputed Kuhn tetrahedrization ([`kuhn_lattice_tets`], Delaunay as well) instead of
/// running [`Delaunay3`](crate::Delaunay3). [`Stencils::build_if`] with [`straddles`] skips the tetrahedrization
/// of stencils that no isosurface crosses. Tight clusters that the binning level cannot
/// resolve (the grid is bounded by `BinningRule::max_cells`) give stencils of thousands of
/// points (15,542 on the head analog); by default a stencil takes at most
/// [`DEFAULT_MAX_POINTS_PER_CELL`] points of a cell, a stratified subset
/// ([`Stencils::with_max_points_per_cell`]; the cover theorem needs only one point per cell).
/// [`Stencils::stats`] reports the sizes and the points left out.
///
/// # Choosing the width
/// Width 4 is faster on uniform data and slower on large clustered data than the paper's 3,
/// so the default stays [`DEFAULT_WIDTH`] = 3 (the dated measurements: docs/MEASUREMENTS.md
/// in the repository).
///
/// # Runtime
/// [`Stencils::new`]: O(cells) (the plan and the filler values, one field evaluation per
/// empty or corner cell). [`Stencils::build`]: the points of the stencil's cells, then an
/// expected O(m log m) Delaunay tetrahedrization of its m points (none for a lattice
/// stencil).
///
/// # Memory and parallelism
/// The synthetic values are evaluated once each, in parallel and deterministically, when
/// [`Stencils::new`] runs (one `f64` per empty cell and per corner-lattice cell, see
/// [`Regularization`]: 19 MB for the 2.15 M empty cells of the head analog, bounded
/// through `BinningRule::max_cells` like the grid itself). A stencil's points and tetrahedra live in a per-thread
/// [`StencilWorkspace`], reused from one stencil to the next; nothing of a stencil outlives its
/// processing. [`Stencils::par_map`] runs a closure on every stencil with rayon and returns the
/// results in stencil order, whatever the thread count.
///
/// # Example
/// ```
/// use isoscatter_core::{analytic::SphereDistance, datasets, BinningGrid, Octree, Params, Point3};
/// use isoscatter_mesh::{StencilWorkspace, Stencils};
///
/// let pts = datasets::uniform_cube(2_000, 7);
/// let field = SphereDistance { center: Point3::new(0.5, 0.5, 0.5), radius: 0.3 };
/// let vals: Vec<f64> = pts.iter().map(|p| (p - field.center).norm() - field.radius).collect();
/// let tree = Octree::new(&pts);
/// let grid = BinningGrid::new(&tree, &Params::default().binning)?;
/// let stencils = Stencils::new(&grid, &pts, &vals, &field, 3)?;
/// assert!(stencils.plan().uncovered_block().is_none()); // the cover condition holds
///
/// // Every point of T has exactly one owner, and its stencil holds the 8 corners of that box.
/// let t = grid.covered_box();
/// let q = t.center();
/// let id = stencils.plan().owner_of(&q).expect("q lies in T");
/// let mut ws = StencilWorkspace::new();
/// stencils.gather(id, &mut ws)?;
/// let owned = stencils.plan().owned_box(id);
/// assert!(owned.contains(&q));
/// assert!(ws.points.iter().any(|p| *p == owned.min) && ws.points.iter().any(|p| *p == owned.max));
///
/// // Its local tetrahedrization (right-handed tetrahedra indexing `points`).
/// let view = stencils.build(id, &mut ws)?;
/// assert!(view.owns(&q) && !view.simplices.is_empty());
///
/// // All stencils in parallel, results in stencil order whatever the thread count.
/// let tets: Vec<usize> = stencils.par_map(|v| v.simplices.len())?;
/// assert_eq!(tets.len(), stencils.len());
/// let stats = stencils.stats();
/// assert!(stats.max_points < 27 * 64 + 8);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct Stencils<'a, F: ScalarField<D>, const D: usize = 3>
where
    Dim<D>: Meshing<D>,
{
    grid: &'a BinningGrid<D>,
    positions: &'a [Point<D>],
    values: &'a [f64],
    field: &'a F,
    plan: StencilPlan<D>,
    reg: Regularization<D>,
    corner_points: bool,
    max_points_per_cell: Option<usize>,
    /// The lattice templates of the window shapes of the plan (cells per axis).
    templates: Vec<([usize; D], Vec<Simplex<D>>)>,
}

/// Calls `f` with the first cell of each row (the cells along x) of `window`, rows in x-fastest
/// order of their other coordinates.
#[inline]
fn for_each_row<const D: usize>(window: &[Range<usize>; D], mut f: impl FnMut([usize; D])) {
    if window.iter().any(|r| r.is_empty()) {
        return;
    }
    let mut c: [usize; D] = std::array::from_fn(|a| window[a].start);
    loop {
        f(c);
        let mut a = 1;
        loop {
            if a >= D {
                return;
            }
            c[a] += 1;
            if c[a] < window[a].end {
                break;
            }
            c[a] = window[a].start;
            a += 1;
        }
    }
}

/// Whether marching tetrahedra can find any isosurface among points with these `values`: for
/// some isovalue, some value is `>= iso` and some `< iso` (the contouring's tie rule: a vertex
/// is inside when its value is `>= iso`). When it is false, no tetrahedron over these points
/// meets any of the isosurfaces.
pub fn straddles(values: &[f64], isovalues: &[f64]) -> bool {
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    isovalues.iter().any(|&iso| lo < iso && hi >= iso)
}

/// The Kuhn (Freudenthal) tetrahedrization of an `n[0] × n[1] × n[2]` lattice of points
/// numbered x fastest: 6 tetrahedra per unit cube around its main diagonal, consistent across
/// cubes, each right-handed (positively oriented in the convention of [`Delaunay3`](crate::Delaunay3)). The 8
/// corners of a lattice cube are cospherical and its circumsphere holds no other lattice
/// point, so this is a Delaunay tetrahedrization of the lattice.
pub fn kuhn_lattice_tets(n: [usize; 3]) -> Vec<[u32; 4]> {
    let id = |c: [usize; 3]| (c[0] + n[0] * (c[1] + n[1] * c[2])) as u32;
    let perms = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];
    let mut out = Vec::new();
    for k in 0..n[2].saturating_sub(1) {
        for j in 0..n[1].saturating_sub(1) {
            for i in 0..n[0].saturating_sub(1) {
                for p in perms {
                    let mut c = [i, j, k];
                    let mut t = [id(c); 4];
                    for (s, &a) in p.iter().enumerate() {
                        c[a] += 1;
                        t[s + 1] = id(c);
                    }
                    // det[e_p0; e_p1; e_p2] is the permutation's sign.
                    let odd = (p[0] > p[1]) as u32 + (p[0] > p[2]) as u32 + (p[1] > p[2]) as u32;
                    if odd % 2 == 1 {
                        t.swap(2, 3);
                    }
                    out.push(t);
                }
            }
        }
    }
    out
}

impl<'a, F: ScalarField<D>, const D: usize> Stencils<'a, F, D>
where
    Dim<D>: Meshing<D>,
{
    /// The stencils of `grid` over the data (`positions` in unit-cube coordinates, indexed as
    /// the grid's cell lists index them; `values` alike), with synthetic points valued by
    /// `field` (unit-cube coordinates), windows of `width` cells.
    ///
    /// # Errors
    /// [`MeshError`] when the input is inconsistent: `values` and `positions` of different
    /// lengths, a grid that names a point beyond `positions`, a width below 2, or a field that
    /// is not finite at some synthetic point.
    pub fn new(
        grid: &'a BinningGrid<D>,
        positions: &'a [Point<D>],
        values: &'a [f64],
        field: &'a F,
        width: usize,
    ) -> Result<Self, MeshError<D>> {
        if width < 2 {
            return Err(MeshError::InvalidWidth(width));
        }
        Self::with_plan(
            grid,
            positions,
            values,
            field,
            StencilPlan::new(grid, width),
        )
    }

    /// As [`new`](Self::new) with a given plan (for example one of
    /// [`StencilPlan::from_windows`]).
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn with_plan(
        grid: &'a BinningGrid<D>,
        positions: &'a [Point<D>],
        values: &'a [f64],
        field: &'a F,
        plan: StencilPlan<D>,
    ) -> Result<Self, MeshError<D>> {
        if values.len() != positions.len() {
            return Err(MeshError::LengthMismatch {
                what: "values (one per position)",
                expected: positions.len(),
                got: values.len(),
            });
        }
        if plan.dims() != grid.dims() {
            return Err(MeshError::InvalidWindows {
                axis: (0..D)
                    .find(|&a| plan.dims()[a] != grid.dims()[a])
                    .unwrap_or(0),
                reason: "the plan was made for another grid",
            });
        }
        for i in 0..grid.cell_count() {
            if let Some(&bad) = grid
                .cell_points(grid.coords(i))
                .iter()
                .find(|&&p| p as usize >= positions.len())
            {
                return Err(MeshError::PointIndexOutOfRange {
                    index: bad as usize,
                    len: positions.len(),
                });
            }
        }
        let reg = Regularization::new(grid, &plan, field)?;
        let mut shapes: Vec<[usize; D]> = (0..plan.len())
            .map(|id| plan.window(id).map(|r| r.len()))
            .collect();
        shapes.sort_unstable();
        shapes.dedup();
        let templates = shapes
            .into_iter()
            .map(|n| (n, <Dim<D> as Meshing<D>>::lattice(n)))
            .collect();
        Ok(Self {
            grid,
            positions,
            values,
            field,
            plan,
            reg,
            corner_points: true,
            max_points_per_cell: Some(DEFAULT_MAX_POINTS_PER_CELL),
            templates,
        })
    }

    /// Thins crowded cells: a cell with more than `k` data points (`k >= 1`) contributes only
    /// `k` of them to each stencil, the points at positions `⌊i n / k⌋`, `i < k`, of its list
    /// (the grid lists a cell's points in Morton order, so this is a spatially stratified
    /// subset). Every cell still holds at least one point, so the cover theorem is unaffected;
    /// the tetrahedrization of a tight cluster gets coarser, which only changes the starting
    /// triangles of the contouring (the surface is the interpolant's, evaluated from all data;
    /// a thinned cell still holds `k` points, finer than the sampling). This is the guard for
    /// clusters the binning level cannot resolve (the grid is bounded by
    /// [`BinningRule::max_cells`](isoscatter_core::BinningRule)): a stencil of `c` cells then
    /// holds at most `c k + 8` points. On by default with [`DEFAULT_MAX_POINTS_PER_CELL`];
    /// [`without_thinning`](Self::without_thinning) uses every data point, as the paper does.
    pub fn with_max_points_per_cell(mut self, k: usize) -> Self {
        self.max_points_per_cell = Some(k.max(1));
        self
    }

    /// Uses every data point of every cell (no cap on points per cell; see
    /// [`with_max_points_per_cell`](Self::with_max_points_per_cell)).
    pub fn without_thinning(mut self) -> Self {
        self.max_points_per_cell = None;
        self
    }

    /// The cap of [`with_max_points_per_cell`](Self::with_max_points_per_cell), if any.
    pub fn max_points_per_cell(&self) -> Option<usize> {
        self.max_points_per_cell
    }

    #[inline]
    fn kept(&self, n: usize) -> usize {
        self.max_points_per_cell.map_or(n, |k| n.min(k))
    }

    /// The same stencils without the owned-box corner points: only data and filler points,
    /// as in the paper. The cover theorem holds for them alone; the owned boxes are then not
    /// guaranteed to lie inside their own stencil's tetrahedrization (the tests use this to
    /// test the theorem itself).
    pub fn without_corner_points(mut self) -> Self {
        self.corner_points = false;
        self
    }

    /// The plan of windows.
    pub fn plan(&self) -> &StencilPlan<D> {
        &self.plan
    }
    /// The binning grid.
    pub fn grid(&self) -> &'a BinningGrid<D> {
        self.grid
    }
    /// The data points the grid bins (unit-cube coordinates).
    pub fn positions(&self) -> &'a [Point<D>] {
        self.positions
    }
    /// The field that values the synthetic points.
    pub fn field(&self) -> &'a F {
        self.field
    }
    /// The synthetic values (the regularization stage).
    pub fn regularization(&self) -> &Regularization<D> {
        &self.reg
    }
    /// Number of stencils.
    pub fn len(&self) -> usize {
        self.plan.len()
    }
    /// Whether there is no stencil.
    pub fn is_empty(&self) -> bool {
        self.plan.is_empty()
    }
    /// The box stencil `id` owns (see [`StencilPlan::owned_box`]).
    ///
    /// # Panics
    /// If `id >= self.len()`.
    pub fn owned_box(&self, id: usize) -> Aabb<D> {
        self.plan.owned_box(id)
    }

    /// Whether corner cell `c` (non-empty) needs its centre added: not when a data point sits
    /// on it exactly.
    fn corner_needed(&self, c: [usize; D]) -> Option<f64> {
        let pts = self.grid.cell_points(c);
        if pts.is_empty() {
            return None;
        }
        let centre = self.grid.cell_center(c);
        let (n, kept) = (pts.len(), self.kept(pts.len()));
        if (0..kept).any(|t| self.positions[pts[t * n / kept] as usize] == centre) {
            return None;
        }
        self.reg.corner_value(c)
    }

    /// Collects stencil `id`'s points into `ws` without tetrahedrizing them: the data points
    /// of its cells (cell by cell, x fastest, each cell's points in the grid's order), a filler
    /// at the centre of each empty cell, then the centres of its non-empty corner cells.
    ///
    /// # Errors
    /// [`MeshError::StencilOutOfRange`] for an id beyond the plan.
    pub fn gather(&self, id: usize, ws: &mut StencilWorkspace<D>) -> Result<(), MeshError<D>> {
        self.gather_points(id, ws).map(|_| ())
    }

    /// [`gather`](Self::gather), returning whether the stencil holds a data point.
    fn gather_points(&self, id: usize, ws: &mut StencilWorkspace<D>) -> Result<bool, MeshError<D>> {
        if id >= self.plan.len() {
            return Err(MeshError::StencilOutOfRange {
                id,
                len: self.plan.len(),
            });
        }
        ws.clear();
        let window = self.plan.window(id);
        let empty = self.grid.empty_cells();
        let filler = self.reg.filler_values();
        let mut has_data = false;
        for_each_row(&window, |first| {
            let row = self.grid.index(first);
            let mut e = empty.partition_point(|&c| (c as usize) < row);
            for i in window[0].clone() {
                let mut c = first;
                c[0] = i;
                let pts = self.grid.cell_points(c);
                if pts.is_empty() {
                    debug_assert_eq!(empty[e] as usize, self.grid.index(c));
                    ws.push(self.grid.cell_center(c), filler[e], SYNTHETIC);
                    e += 1;
                } else {
                    has_data = true;
                    let n = pts.len();
                    let kept = self.kept(n);
                    for t in 0..kept {
                        let p = pts[if kept == n { t } else { t * n / kept }] as usize;
                        ws.push(self.positions[p], self.values[p], p as u32);
                    }
                }
            }
        });
        if self.corner_points {
            for c in self.plan.corner_iter(id) {
                if let Some(v) = self.corner_needed(c) {
                    ws.push(self.grid.cell_center(c), v, SYNTHETIC);
                }
            }
        }
        Ok(has_data)
    }

    /// The number of points stencil `id` holds (what [`gather`](Self::gather) collects),
    /// from the cell counts alone.
    ///
    /// # Panics
    /// If `id >= self.len()`.
    pub fn point_count(&self, id: usize) -> usize {
        self.sizes(id).0
    }

    /// (points, data points) of stencil `id`.
    fn sizes(&self, id: usize) -> (usize, usize) {
        let window = self.plan.window(id);
        let (mut n, mut data) = (0, 0);
        for_each_row(&window, |first| {
            let row = self.grid.index(first);
            for i in row..row + window[0].len() {
                let kept = self.kept(self.grid.count(i));
                n += kept.max(1);
                data += kept;
            }
        });
        if self.corner_points {
            n += self
                .plan
                .corner_iter(id)
                .filter(|&c| self.corner_needed(c).is_some())
                .count();
        }
        (n, data)
    }

    /// Builds stencil `id` into `ws` and returns a view of it: the points of
    /// [`gather`](Self::gather) and their Delaunay tetrahedrization. A stencil without data
    /// points (all its cells empty: a cubic lattice of filler centres, most stencils of
    /// strongly clustered data) is tetrahedrized by the precomputed Kuhn template
    /// ([`kuhn_lattice_tets`], also Delaunay) instead: lattices are the slowest input for exact
    /// predicates.
    ///
    /// # Errors
    /// [`MeshError::Delaunay`] if the stencil cannot be tetrahedrized,
    /// [`MeshError::StencilOutOfRange`] for an id beyond the plan.
    pub fn build<'w>(
        &self,
        id: usize,
        ws: &'w mut StencilWorkspace<D>,
    ) -> Result<StencilView<'w, D>, MeshError<D>> {
        let has_data = self.gather_points(id, ws)?;
        self.mesh(id, has_data, ws)
    }

    /// Gathers stencil `id` and tetrahedrizes it only if `keep` accepts its points: the
    /// tetrahedrization is most of a stencil's cost, and a caller often knows from the values
    /// alone that it needs none (see [`straddles`]: no tetrahedron of a stencil whose values
    /// all lie on one side of every isovalue meets the isosurface).
    ///
    /// # Errors
    /// As [`build`](Self::build).
    ///
    /// # Examples
    /// ```
    /// # use isoscatter_core::{analytic::SphereDistance, datasets, BinningGrid, Octree, Params, Point3};
    /// # use isoscatter_mesh::internals::straddles;
    /// # use isoscatter_mesh::{StencilWorkspace, Stencils};
    /// # let pts = datasets::uniform_cube(2_000, 7);
    /// # let field = SphereDistance { center: Point3::new(0.5, 0.5, 0.5), radius: 0.3 };
    /// # let vals: Vec<f64> = pts.iter().map(|p| (p - field.center).norm() - field.radius).collect();
    /// # let grid = BinningGrid::new(&Octree::new(&pts), &Params::default().binning)?;
    /// let stencils = Stencils::new(&grid, &pts, &vals, &field, 3)?;
    /// let mut ws = StencilWorkspace::new();
    /// let mut built = 0;
    /// for id in 0..stencils.len() {
    ///     if let Some(view) = stencils.build_if(id, &mut ws, |w| straddles(&w.values, &[0.0]))? {
    ///         built += 1;
    ///         assert!(!view.simplices.is_empty());
    ///     }
    /// }
    /// assert!(0 < built && built < stencils.len());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn build_if<'w>(
        &self,
        id: usize,
        ws: &'w mut StencilWorkspace<D>,
        keep: impl FnOnce(&StencilWorkspace<D>) -> bool,
    ) -> Result<Option<StencilView<'w, D>>, MeshError<D>> {
        let has_data = self.gather_points(id, ws)?;
        if !keep(ws) {
            return Ok(None);
        }
        self.mesh(id, has_data, ws).map(Some)
    }

    fn mesh<'w>(
        &self,
        id: usize,
        has_data: bool,
        ws: &'w mut StencilWorkspace<D>,
    ) -> Result<StencilView<'w, D>, MeshError<D>> {
        let simplices: &[Simplex<D>] = if has_data {
            <Dim<D> as Meshing<D>>::mesh(&mut ws.mesher, id, &ws.points)?
        } else {
            let shape = self.plan.window(id).map(|r| r.len());
            let t = &self
                .templates
                .iter()
                .find(|(n, _)| *n == shape)
                .expect("a template per window shape")
                .1;
            ws.lattice.clear();
            ws.lattice.extend_from_slice(t);
            &ws.lattice
        };
        Ok(StencilView {
            id,
            points: &ws.points,
            values: &ws.values,
            synthetic: &ws.synthetic,
            indices: &ws.indices,
            simplices,
            owned: self.plan.owned_box(id),
            owned_closed_max: self.plan.owned_closed_max(id),
        })
    }

    /// Every stencil in id order, each built in one workspace kept by the iterator and copied
    /// out (one allocation per stencil; use [`for_each`](Self::for_each) or
    /// [`par_map`](Self::par_map) to avoid it).
    pub fn iter(&self) -> impl Iterator<Item = Result<Stencil<D>, MeshError<D>>> + '_ {
        let mut ws = StencilWorkspace::new();
        (0..self.len()).map(move |id| self.build(id, &mut ws).map(|v| v.to_owned()))
    }

    /// Every stencil as a rayon parallel iterator (one workspace per rayon job split), each
    /// copied out; indexed, so `collect` keeps stencil order.
    pub fn par_iter(
        &self,
    ) -> impl IndexedParallelIterator<Item = Result<Stencil<D>, MeshError<D>>> + '_ {
        (0..self.len())
            .into_par_iter()
            .map_init(StencilWorkspace::new, move |ws, id| {
                self.build(id, ws).map(|v| v.to_owned())
            })
    }

    /// Runs `f` on every stencil in id order, in one workspace.
    ///
    /// # Errors
    /// The first stencil that fails to build; `f` has then seen every stencil before it.
    pub fn for_each(&self, mut f: impl FnMut(StencilView<'_, D>)) -> Result<(), MeshError<D>> {
        let mut ws = StencilWorkspace::new();
        for id in 0..self.len() {
            f(self.build(id, &mut ws)?);
        }
        Ok(())
    }

    /// Runs `f` on every stencil in parallel (rayon, one workspace per job split) and returns
    /// the results in stencil order: deterministic whatever the thread count.
    ///
    /// # Errors
    /// The failure of the lowest-numbered stencil that fails to build (also deterministic).
    pub fn par_map<R, G>(&self, f: G) -> Result<Vec<R>, MeshError<D>>
    where
        R: Send,
        G: Fn(StencilView<'_, D>) -> R + Sync + Send,
    {
        let out: Vec<Result<R, MeshError<D>>> = (0..self.len())
            .into_par_iter()
            .map_init(StencilWorkspace::new, |ws, id| self.build(id, ws).map(&f))
            .collect();
        out.into_iter().collect()
    }

    /// Sizes of the stencils (points per stencil, from the cell counts, no tetrahedrization)
    /// and of the grid: what to check against the `l_b` collapse.
    pub fn stats(&self) -> StencilStats<D> {
        let sizes: Vec<(usize, usize)> = (0..self.len())
            .into_par_iter()
            .map(|id| self.sizes(id))
            .collect();
        let counts: Vec<usize> = sizes.iter().map(|s| s.0).collect();
        let lattice = sizes.iter().filter(|s| s.1 == 0).count();
        let dropped = if self.max_points_per_cell.is_some() {
            (0..self.grid.cell_count())
                .map(|i| self.grid.count(i) - self.kept(self.grid.count(i)))
                .sum()
        } else {
            0
        };
        StencilStats::new(self.grid, &self.plan, &self.reg, &counts, lattice, dropped)
    }
}
