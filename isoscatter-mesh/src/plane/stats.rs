//! [`StencilStats2`]: the sizes of the 2D stencils, to watch for the `l_b` collapse.

/// Sizes of the plane's marching stencil: the grid, the synthetic points, points per stencil
/// (the 2D twin of [`StencilStats`](crate::StencilStats)).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct StencilStats2 {
    /// The binning level `l_b` in use.
    pub level: u8,
    /// The level the median rule gave, before the floor and the guards.
    pub median_level: u8,
    /// Cells per axis, the layer included.
    pub dims: [usize; 2],
    /// The window width (`None` for a hand-made plan).
    pub width: Option<usize>,
    /// Number of stencils.
    pub stencils: usize,
    /// Empty cells, the layer included (one filler point each).
    pub filler_points: usize,
    /// Empty cells inside the layer.
    pub interior_empty_cells: usize,
    /// Field evaluations made by the regularization (fillers plus non-empty corner cells).
    pub evaluations: usize,
    /// Fewest points in a stencil.
    pub min_points: usize,
    /// Mean points per stencil.
    pub mean_points: f64,
    /// Most points in a stencil.
    pub max_points: usize,
    /// Points summed over all stencils (each counted once per stencil holding it).
    pub total_points: usize,
    /// Stencils without data points (lattices of fillers, triangulated by the lattice template).
    pub lattice_stencils: usize,
    /// Data points left out of the triangulations by thinning (each counted once).
    pub thinned_points: usize,
}

impl std::fmt::Display for StencilStats2 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "l_b {} (median rule {}), {}×{} cells, {} stencils of width {}, points per stencil min {} mean {:.1} max {}, {} lattice stencils, {} fillers ({} interior), {} field evaluations, {} points thinned",
            self.level,
            self.median_level,
            self.dims[0],
            self.dims[1],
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
