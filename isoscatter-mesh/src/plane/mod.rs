//! The plane: 2D stencils over the binning grid of a quadtree, their Delaunay triangulations
//! (spade), and the 2D domain cover (the paper's Figure 3).
//!
//! The method of [`Stencils`](crate::Stencils) with squares for cubes:
//!
//! # The cover theorem in 2D
//! In binning-grid cell units (cell `k` is `[k, k + 1)` per axis, cells `0` and `N − 1` the
//! surrounding layer, each layer cell holding exactly its centre point), after regularization
//! every cell holds at least one point. Let `T` be the rectangle spanned by the layer's centre
//! points ([`BinningGrid2::covered_box`]). **If every 2×2 block of cells lies inside at least
//! one stencil, the union of the stencils' convex hulls covers `T`**: pick one point per cell,
//! map the lattice of cell indices onto them piecewise linearly over the two triangles of each
//! unit square; each image triangle lies in one 2×2 block, hence in one stencil's hull; on
//! `∂T` the map is the identity, so by Brouwer's no-retraction theorem its image is all of `T`.
//! A Delaunay triangulation covers exactly the hull of its points. The condition is also
//! necessary for box-shaped stencils (cluster a block's 4 points at their shared vertex and no
//! hull reaches it; the negative control of `tests/plane_cover.rs`). The windows of
//! [`StencilPlan2`] (width `w` at stride `w − 1`, the last one truncated, `axis_windows`,
//! shared with 3D) meet it; [`StencilPlan2::uncovered_block`] checks it.
//!
//! # Ownership
//! Each stencil owns the rectangle between the centres of its window's corner cells
//! ([`StencilPlan2::owned_box`]); they tile `T`, half-open per axis except on the far side of
//! `T`, so every point of `T` has exactly one owner. Each stencil also holds the 4 centres of
//! its corner cells (an empty corner cell's filler already is that centre; a data point sitting
//! exactly on it is not doubled), so its own triangulation contains its owned rectangle.
//!
//! # Degenerate input
//! The local triangulations are spade's ([`Triangulator2`]): exact predicates, duplicates kept
//! once (the first), collinear sets without triangles and without error, lattices (cocircular
//! everywhere) triangulated consistently. A stencil without data points is a lattice of filler
//! centres and takes the precomputed [`lattice_triangles`]. Crowded cells are thinned as in 3D
//! ([`Stencils2::with_max_points_per_cell`]).
//!
//! # Runtime
//! [`Stencils2::new`]: O(cells); a stencil's triangulation: expected O(m log m) for its m
//! points (spade). On a million uniform points all stencils take about as long as one
//! global triangulation (the dated measurements: docs/MEASUREMENTS.md in the repository).
//!
//! # Example
//! ```
//! use isoscatter_core::plane::{analytic::Franke, datasets, BinningGrid2, Quadtree};
//! use isoscatter_core::ScalarField;
//! use isoscatter_core::BinningRule;
//! use isoscatter_mesh::plane::{StencilWorkspace2, Stencils2};
//!
//! let pts = datasets::uniform_square(5_000, 7);
//! let vals: Vec<f64> = pts.iter().map(|p| Franke.value(p)).collect();
//! let grid = BinningGrid2::new(&Quadtree::new(&pts), &BinningRule::default())?;
//! let stencils = Stencils2::new(&grid, &pts, &vals, &Franke, 3)?;
//! assert!(stencils.plan().uncovered_block().is_none());
//!
//! let q = grid.covered_box().center();
//! let id = stencils.plan().owner_of(&q).unwrap();
//! let mut ws = StencilWorkspace2::new();
//! let view = stencils.build(id, &mut ws)?;
//! assert!(view.owns(&q) && !view.triangles.is_empty());
//!
//! let triangles: Vec<usize> = stencils.par_map(|v| v.triangles.len())?;
//! assert_eq!(triangles.len(), stencils.len());
//! println!("{}", stencils.stats());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod error;
pub(crate) mod triangulate;

use crate::stencil::SYNTHETIC;
pub use error::MeshError2;
use isoscatter_core::ScalarField;
/// The plane's window plan: [`StencilPlan`](crate::StencilPlan) in two dimensions.
pub type StencilPlan2 = crate::StencilPlan<2>;
/// The plane's synthetic point values: [`Regularization`](crate::Regularization) in two
/// dimensions.
pub type Regularization2 = crate::Regularization<2>;
/// The sizes of the plane's stencils: [`StencilStats`](crate::StencilStats) in two dimensions.
pub type StencilStats2 = crate::StencilStats<2>;
use triangulate::lattice_triangles;
pub use triangulate::Triangulator2;

use isoscatter_core::plane::{Aabb2, BinningGrid2, Point2};
use rayon::prelude::*;

/// The default cap on data points per cell in a 2D stencil (see
/// [`Stencils2::with_max_points_per_cell`]): as in 3D, 4 × the 64 points per typical cell of
/// the collapse guard, so a 3×3 stencil holds at most 9 × 256 + 4 = 2,308 points.
pub const DEFAULT_MAX_POINTS_PER_CELL_2D: usize = 256;

/// Per-thread scratch for building 2D stencils: the triangulator and the point buffers, reused
/// across stencils.
#[derive(Clone, Debug, Default)]
pub struct StencilWorkspace2 {
    /// The triangulation of the current stencil.
    pub triangulator: Triangulator2,
    /// The current stencil's points (unit-square coordinates).
    pub points: Vec<Point2>,
    /// Their values.
    pub values: Vec<f64>,
    /// Whether each point is synthetic (a filler or owned-box corner point) rather than data.
    pub synthetic: Vec<bool>,
    /// The caller's index of each data point ([`SYNTHETIC`] for a synthetic point).
    pub indices: Vec<u32>,
    /// The triangles of the current stencil when it holds no data point (a lattice of filler
    /// centres, triangulated by [`lattice_triangles`]).
    pub lattice: Vec<[u32; 3]>,
}

impl StencilWorkspace2 {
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
    fn push(&mut self, p: Point2, v: f64, index: u32) {
        self.points.push(p);
        self.values.push(v);
        self.synthetic.push(index == SYNTHETIC);
        self.indices.push(index);
    }
}

/// One 2D stencil, borrowed from a [`StencilWorkspace2`]: valid until the workspace is reused.
#[derive(Clone, Copy, Debug)]
pub struct StencilView2<'w> {
    /// The stencil's id (its index in the [`StencilPlan2`]).
    pub id: usize,
    /// Its points (data and synthetic), unit-square coordinates.
    pub points: &'w [Point2],
    /// Their values (data values; field values at synthetic points).
    pub values: &'w [f64],
    /// Whether each point is synthetic.
    pub synthetic: &'w [bool],
    /// The caller's index of each data point ([`SYNTHETIC`] for synthetic points).
    pub indices: &'w [u32],
    /// The Delaunay triangles, as indices into `points`, counter-clockwise.
    pub triangles: &'w [[u32; 3]],
    /// The rectangle this stencil owns.
    pub owned: Aabb2,
    /// Per axis, whether `owned` is closed at its upper side (the far side of `T`).
    pub owned_closed_max: [bool; 2],
}

impl StencilView2<'_> {
    /// Whether this stencil owns `p` by the half-open rule: `lo <= x < hi` per axis, `x == hi`
    /// included only on the far side of `T`. Every point of `T` has exactly one owner.
    #[inline]
    pub fn owns(&self, p: &Point2) -> bool {
        (0..2).all(|a| {
            self.owned.min[a] <= p[a]
                && (p[a] < self.owned.max[a]
                    || (self.owned_closed_max[a] && p[a] == self.owned.max[a]))
        })
    }
}

/// The marching stencil over a [`BinningGrid2`]: each stencil's points and local Delaunay
/// triangulation, on demand.
///
/// # Performance
/// [`new`](Self::new) evaluates the field once per empty cell and per non-empty corner cell
/// (in parallel); [`build`](Self::build) costs one spade triangulation of the stencil's points
/// (9 cells for the paper's width 3) in buffers kept by the workspace.
pub struct Stencils2<'a, F: ScalarField<2>> {
    grid: &'a BinningGrid2,
    positions: &'a [Point2],
    values: &'a [f64],
    plan: StencilPlan2,
    reg: Regularization2,
    field: &'a F,
    corner_points: bool,
    max_points_per_cell: Option<usize>,
    templates: Vec<([usize; 2], Vec<[u32; 3]>)>,
}

impl<'a, F: ScalarField<2>> Stencils2<'a, F> {
    /// The stencils of `grid` over the data (`positions` in unit-square coordinates, indexed
    /// as the grid's cell lists index them; `values` alike), synthetic points valued by `field`
    /// (unit-square coordinates), windows of `width` cells (paper: 3).
    ///
    /// # Errors
    /// [`MeshError2`] for `values` and `positions` of different lengths, a grid naming a point
    /// beyond `positions`, a width below 2, or a field not finite at a synthetic point.
    pub fn new(
        grid: &'a BinningGrid2,
        positions: &'a [Point2],
        values: &'a [f64],
        field: &'a F,
        width: usize,
    ) -> Result<Self, MeshError2> {
        if width < 2 {
            return Err(MeshError2::InvalidWidth(width));
        }
        Self::with_plan(
            grid,
            positions,
            values,
            field,
            StencilPlan2::new(grid, width),
        )
    }

    /// As [`new`](Self::new) with a given plan (for example one of
    /// [`StencilPlan2::from_windows`]).
    ///
    /// # Errors
    /// As [`new`](Self::new), and [`MeshError2::InvalidWindows`] for a plan of another grid.
    pub fn with_plan(
        grid: &'a BinningGrid2,
        positions: &'a [Point2],
        values: &'a [f64],
        field: &'a F,
        plan: StencilPlan2,
    ) -> Result<Self, MeshError2> {
        if values.len() != positions.len() {
            return Err(MeshError2::LengthMismatch {
                what: "values (one per position)",
                expected: positions.len(),
                got: values.len(),
            });
        }
        if plan.dims() != grid.dims() {
            return Err(MeshError2::InvalidWindows {
                axis: (plan.dims()[0] == grid.dims()[0]) as usize,
                reason: "the plan was made for another grid",
            });
        }
        for i in 0..grid.cell_count() {
            if let Some(&bad) = grid
                .cell_points(grid.coords(i))
                .iter()
                .find(|&&p| p as usize >= positions.len())
            {
                return Err(MeshError2::PointIndexOutOfRange {
                    index: bad as usize,
                    len: positions.len(),
                });
            }
        }
        let reg = Regularization2::new(grid, &plan, field)?;
        let mut shapes: Vec<[usize; 2]> = (0..plan.len())
            .map(|id| plan.window(id).map(|r| r.len()))
            .collect();
        shapes.sort_unstable();
        shapes.dedup();
        let templates = shapes
            .into_iter()
            .map(|n| (n, lattice_triangles(n)))
            .collect();
        Ok(Self {
            grid,
            positions,
            values,
            plan,
            reg,
            field,
            corner_points: true,
            max_points_per_cell: Some(DEFAULT_MAX_POINTS_PER_CELL_2D),
            templates,
        })
    }

    /// Thins crowded cells: a cell with more than `k >= 1` data points contributes only `k`
    /// of them, those at positions `⌊i n / k⌋` of its list (Morton order: a spatially stratified
    /// subset), as in 3D ([`Stencils::with_max_points_per_cell`](crate::Stencils::with_max_points_per_cell)).
    /// The cover theorem needs one point per cell, so it is unaffected. On by default with
    /// [`DEFAULT_MAX_POINTS_PER_CELL_2D`].
    pub fn with_max_points_per_cell(mut self, k: usize) -> Self {
        self.max_points_per_cell = Some(k.max(1));
        self
    }

    /// Uses every data point of every cell, as the paper does.
    pub fn without_thinning(mut self) -> Self {
        self.max_points_per_cell = None;
        self
    }

    /// The same stencils without the owned-box corner points (only data and filler points, as
    /// in the paper): the cover theorem holds for them alone, but the owned rectangles are then
    /// not guaranteed to lie inside their own stencil's triangulation.
    pub fn without_corner_points(mut self) -> Self {
        self.corner_points = false;
        self
    }

    /// The cap on points per cell, if any.
    pub fn max_points_per_cell(&self) -> Option<usize> {
        self.max_points_per_cell
    }

    #[inline]
    fn kept(&self, n: usize) -> usize {
        self.max_points_per_cell.map_or(n, |k| n.min(k))
    }

    /// The plan of windows.
    pub fn plan(&self) -> &StencilPlan2 {
        &self.plan
    }
    /// The binning grid.
    pub fn grid(&self) -> &'a BinningGrid2 {
        self.grid
    }
    /// The field that values the synthetic points.
    pub fn field(&self) -> &'a F {
        self.field
    }
    /// The synthetic values (the regularization stage).
    pub fn regularization(&self) -> &Regularization2 {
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
    /// The rectangle stencil `id` owns (see [`StencilPlan2::owned_box`]).
    ///
    /// # Panics
    /// If `id >= self.len()`.
    pub fn owned_box(&self, id: usize) -> Aabb2 {
        self.plan.owned_box(id)
    }

    /// The value to add at the centre of non-empty corner cell `c`, or `None` when the cell is
    /// empty (its filler is the centre) or a kept data point sits on the centre exactly.
    fn corner_needed(&self, c: [usize; 2]) -> Option<f64> {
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

    /// Collects stencil `id`'s points into `ws` without triangulating them: the data points of
    /// its cells (row by row, x fastest, each cell's points in the grid's order), a filler at
    /// the centre of each empty cell, then the centres of its non-empty corner cells.
    ///
    /// # Errors
    /// [`MeshError2::StencilOutOfRange`] for an id beyond the plan.
    pub fn gather(&self, id: usize, ws: &mut StencilWorkspace2) -> Result<(), MeshError2> {
        self.gather_points(id, ws).map(|_| ())
    }

    fn gather_points(&self, id: usize, ws: &mut StencilWorkspace2) -> Result<bool, MeshError2> {
        if id >= self.plan.len() {
            return Err(MeshError2::StencilOutOfRange {
                id,
                len: self.plan.len(),
            });
        }
        ws.clear();
        let [rx, ry] = self.plan.window(id);
        let empty = self.grid.empty_cells();
        let filler = self.reg.filler_values();
        let mut has_data = false;
        for j in ry {
            let row = self.grid.index([rx.start, j]);
            let mut e = empty.partition_point(|&c| (c as usize) < row);
            for i in rx.clone() {
                let c = [i, j];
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
        }
        if self.corner_points {
            for c in self.plan.corner_cells(id) {
                if let Some(v) = self.corner_needed(c) {
                    ws.push(self.grid.cell_center(c), v, SYNTHETIC);
                }
            }
        }
        Ok(has_data)
    }

    /// (points, data points) of stencil `id`, from the cell counts alone.
    fn sizes(&self, id: usize) -> (usize, usize) {
        let [rx, ry] = self.plan.window(id);
        let (mut n, mut data) = (0, 0);
        for j in ry {
            let row = self.grid.index([rx.start, j]);
            for i in row..row + rx.len() {
                let kept = self.kept(self.grid.count(i));
                n += kept.max(1);
                data += kept;
            }
        }
        if self.corner_points {
            n += self
                .plan
                .corner_cells(id)
                .into_iter()
                .filter(|&c| self.corner_needed(c).is_some())
                .count();
        }
        (n, data)
    }

    /// The number of points stencil `id` holds (what [`gather`](Self::gather) collects).
    ///
    /// # Panics
    /// If `id >= self.len()`.
    pub fn point_count(&self, id: usize) -> usize {
        self.sizes(id).0
    }

    /// Builds stencil `id` into `ws`: the points of [`gather`](Self::gather) and their Delaunay
    /// triangulation by spade. A stencil without data points (a lattice of filler centres) gets
    /// the precomputed [`lattice_triangles`] instead (Delaunay as well).
    ///
    /// # Errors
    /// [`MeshError2::Triangulation`] if spade refuses a point (a NaN, infinite or huge
    /// coordinate), [`MeshError2::StencilOutOfRange`] for an id beyond the plan.
    pub fn build<'w>(
        &self,
        id: usize,
        ws: &'w mut StencilWorkspace2,
    ) -> Result<StencilView2<'w>, MeshError2> {
        let has_data = self.gather_points(id, ws)?;
        self.triangulate(id, has_data, ws)
    }

    /// Gathers stencil `id` and triangulates it only if `keep` accepts its points (for example
    /// `straddles` on its values: a stencil whose values all lie on one side of every
    /// isovalue holds no isoline).
    ///
    /// # Errors
    /// As [`build`](Self::build).
    pub fn build_if<'w>(
        &self,
        id: usize,
        ws: &'w mut StencilWorkspace2,
        keep: impl FnOnce(&StencilWorkspace2) -> bool,
    ) -> Result<Option<StencilView2<'w>>, MeshError2> {
        let has_data = self.gather_points(id, ws)?;
        if !keep(ws) {
            return Ok(None);
        }
        self.triangulate(id, has_data, ws).map(Some)
    }

    fn triangulate<'w>(
        &self,
        id: usize,
        has_data: bool,
        ws: &'w mut StencilWorkspace2,
    ) -> Result<StencilView2<'w>, MeshError2> {
        let triangles: &[[u32; 3]] = if has_data {
            ws.triangulator
                .triangulate(&ws.points)
                .map_err(|(point, source)| MeshError2::Triangulation {
                    stencil: id,
                    point,
                    source,
                })?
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
        Ok(StencilView2 {
            id,
            points: &ws.points,
            values: &ws.values,
            synthetic: &ws.synthetic,
            indices: &ws.indices,
            triangles,
            owned: self.plan.owned_box(id),
            owned_closed_max: self.plan.owned_closed_max(id),
        })
    }

    /// Runs `f` on every stencil in id order, in one workspace.
    ///
    /// # Errors
    /// The first stencil that fails to build; `f` has then seen every stencil before it.
    pub fn for_each(&self, mut f: impl FnMut(StencilView2<'_>)) -> Result<(), MeshError2> {
        let mut ws = StencilWorkspace2::new();
        for id in 0..self.len() {
            f(self.build(id, &mut ws)?);
        }
        Ok(())
    }

    /// Runs `f` on every stencil in parallel (rayon, one workspace per job split) and returns
    /// the results in stencil order: deterministic whatever the thread count.
    ///
    /// # Errors
    /// The failure of the lowest-numbered stencil that fails to build.
    pub fn par_map<R, G>(&self, f: G) -> Result<Vec<R>, MeshError2>
    where
        R: Send,
        G: Fn(StencilView2<'_>) -> R + Sync + Send,
    {
        let out: Vec<Result<R, MeshError2>> = (0..self.len())
            .into_par_iter()
            .map_init(StencilWorkspace2::new, |ws, id| self.build(id, ws).map(&f))
            .collect();
        out.into_iter().collect()
    }

    /// Sizes of the stencils and of the grid (from the cell counts, no triangulation).
    pub fn stats(&self) -> StencilStats2 {
        let sizes: Vec<(usize, usize)> = (0..self.len())
            .into_par_iter()
            .map(|id| self.sizes(id))
            .collect();
        let counts: Vec<usize> = sizes.iter().map(|s| s.0).collect();
        let lattice = sizes.iter().filter(|s| s.1 == 0).count();
        let thinned = if self.max_points_per_cell.is_some() {
            (0..self.grid.cell_count())
                .map(|i| self.grid.count(i) - self.kept(self.grid.count(i)))
                .sum()
        } else {
            0
        };
        StencilStats2::new(self.grid, &self.plan, &self.reg, &counts, lattice, thinned)
    }
}
