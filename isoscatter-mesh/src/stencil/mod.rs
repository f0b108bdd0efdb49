//! The marching stencil: windows of binning cells, regularization with filler points, and the
//! local tetrahedrization of each window.
//!
//! INTERFACE STUB: the signatures below are the contract the contouring crate builds against;
//! the implementation replaces the bodies (and may add items).

use crate::delaunay::Delaunay3;
use crate::error::MeshError;
use isoscatter_core::{Aabb, BinningGrid, Point3, ScalarField};
use std::ops::Range;

/// The windows of cells (stencils) over a binning grid: width `w` at stride `w - 1`, the last
/// window along an axis shifted or truncated so that every 2×2×2 block of cells lies inside
/// at least one window (the cover condition, DESIGN.md).
#[derive(Clone, Debug)]
pub struct StencilPlan {
    _private: (),
}

impl StencilPlan {
    /// The plan for `grid` with windows of `width` cells (paper: 3).
    pub fn new(grid: &BinningGrid, width: usize) -> Self {
        let _ = (grid, width);
        unimplemented!()
    }
    /// Number of stencils.
    pub fn len(&self) -> usize {
        unimplemented!()
    }
    /// Whether there is no stencil.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The cells of stencil `id`, as index ranges per axis.
    pub fn window(&self, id: usize) -> [Range<usize>; 3] {
        let _ = id;
        unimplemented!()
    }
    /// The box stencil `id` owns (unit-cube coordinates): from the centre of its first corner
    /// cell to the centre of its last. These boxes tile the covered box T.
    pub fn owned_box(&self, id: usize) -> Aabb {
        let _ = id;
        unimplemented!()
    }
}

/// Per-thread scratch for building stencils: the Delaunay object and the point buffers.
/// Reused across stencils so that the hot loop allocates nothing after warm-up.
#[derive(Clone, Debug, Default)]
pub struct StencilWorkspace {
    /// The tetrahedrization of the current stencil.
    pub delaunay: Delaunay3,
    /// The current stencil's points (unit-cube coordinates).
    pub points: Vec<Point3>,
    /// Their values.
    pub values: Vec<f64>,
    /// Whether each point is synthetic (a filler or owned-box corner point) rather than data.
    pub synthetic: Vec<bool>,
}

/// One stencil, borrowed from a [`StencilWorkspace`]: valid until the workspace is reused.
#[derive(Clone, Copy, Debug)]
pub struct StencilView<'w> {
    /// The stencil's id (its index in the [`StencilPlan`]).
    pub id: usize,
    /// Its points (data and synthetic), unit-cube coordinates.
    pub points: &'w [Point3],
    /// Their values (data values; interpolant values at synthetic points).
    pub values: &'w [f64],
    /// Whether each point is synthetic.
    pub synthetic: &'w [bool],
    /// The tetrahedra, as indices into `points`, positively oriented.
    pub tets: &'w [[u32; 4]],
    /// The box this stencil owns.
    pub owned: Aabb,
}

/// The marching stencil over a binning grid: produces each stencil's points and local
/// tetrahedrization on demand.
pub struct Stencils<'a, F: ScalarField> {
    _grid: &'a BinningGrid,
    _field: &'a F,
}

impl<'a, F: ScalarField> Stencils<'a, F> {
    /// The stencils of `grid` over the data (`positions` in unit-cube coordinates, indexed as
    /// the grid's cell lists index them; `values` alike), with synthetic points valued by
    /// `field` (unit-cube coordinates), windows of `width` cells.
    ///
    /// # Errors
    /// [`MeshError`] when the input is inconsistent.
    pub fn new(
        grid: &'a BinningGrid,
        positions: &'a [Point3],
        values: &'a [f64],
        field: &'a F,
        width: usize,
    ) -> Result<Self, MeshError> {
        let _ = (positions, values, width);
        let _ = (grid, field);
        unimplemented!()
    }
    /// The plan of windows.
    pub fn plan(&self) -> &StencilPlan {
        unimplemented!()
    }
    /// Builds stencil `id` into `ws` and returns a view of it.
    ///
    /// # Errors
    /// [`MeshError::Delaunay`] if the stencil cannot be tetrahedrized.
    pub fn build<'w>(
        &self,
        id: usize,
        ws: &'w mut StencilWorkspace,
    ) -> Result<StencilView<'w>, MeshError> {
        let _ = (id, ws);
        unimplemented!()
    }
}
