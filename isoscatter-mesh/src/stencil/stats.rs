//! [`StencilStats`]: the sizes of the stencils, to watch for the `l_b` collapse (in space or
//! in the plane: [`StencilStats2`](crate::plane::StencilStats2) is `StencilStats<2>`).

use crate::stencil::{Regularization, StencilPlan};
use isoscatter_core::BinningGrid;

/// Sizes of a marching stencil: the grid, the synthetic points, and points per stencil.
///
/// A hollow or flat data set collapses the paper's median rule to a coarse grid, and the
/// stencils stop being local (tens of thousands of points each). The core's
/// [`BinningRule`](isoscatter_core::BinningRule) guard raises `l_b` while a cell holds more
/// than 64 points; these numbers are where to see that it worked.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct StencilStats<const D: usize = 3> {
    /// The binning level `l_b` in use.
    pub level: u8,
    /// The level the median rule gave, before the floor and the guard.
    pub median_level: u8,
    /// Cells per axis, the layer included.
    pub dims: [usize; D],
    /// The window width (`None` for a hand-made plan).
    pub width: Option<usize>,
    /// Number of stencils.
    pub stencils: usize,
    /// Empty cells, the layer included (one filler point each).
    pub filler_points: usize,
    /// Empty cells inside the layer (the paper's Table 1 "number of empty cells").
    pub interior_empty_cells: usize,
    /// Field evaluations made by the regularization (fillers plus non-empty corner cells).
    pub evaluations: usize,
    /// Fewest points in a stencil.
    pub min_points: usize,
    /// Mean points per stencil.
    pub mean_points: f64,
    /// Most points in a stencil.
    pub max_points: usize,
    /// Points summed over all stencils (each point counted once per stencil holding it).
    pub total_points: usize,
    /// Stencils without data points (lattices of fillers, tetrahedrized by the Kuhn template).
    pub lattice_stencils: usize,
    /// Data points left out of the tetrahedrizations by
    /// [`Stencils::with_max_points_per_cell`](crate::stencil::Stencils::with_max_points_per_cell)
    /// (each counted once, however many stencils hold its cell).
    pub thinned_points: usize,
}

impl<const D: usize> StencilStats<D> {
    pub(crate) fn new(
        grid: &BinningGrid<D>,
        plan: &StencilPlan<D>,
        reg: &Regularization<D>,
        counts: &[usize],
        lattice_stencils: usize,
        thinned_points: usize,
    ) -> Self {
        let total: usize = counts.iter().sum();
        Self {
            level: grid.level(),
            median_level: grid.median_level(),
            dims: grid.dims(),
            width: plan.width(),
            stencils: counts.len(),
            filler_points: grid.empty_cells().len(),
            interior_empty_cells: grid.interior_empty_count(),
            evaluations: reg.evaluations(),
            min_points: counts.iter().copied().min().unwrap_or(0),
            mean_points: total as f64 / counts.len().max(1) as f64,
            max_points: counts.iter().copied().max().unwrap_or(0),
            total_points: total,
            lattice_stencils,
            thinned_points,
        }
    }
}

impl<const D: usize> std::fmt::Display for StencilStats<D> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let dims: Vec<String> = self.dims.iter().map(|d| d.to_string()).collect();
        write!(
            f,
            "l_b {} (median rule {}), {} cells, {} stencils of width {}, points per stencil min {} mean {:.1} max {}, {} lattice stencils, {} fillers ({} interior), {} field evaluations, {} points thinned",
            self.level,
            self.median_level,
            dims.join("×"),
            self.stencils,
            self.width.map_or("custom".to_string(), |w| w.to_string()),
            self.min_points,
            self.mean_points,
            self.max_points,
            self.lattice_stencils,
            self.filler_points,
            self.interior_empty_cells,
            self.evaluations,
            self.thinned_points
        )
    }
}
