//! [`Regularization2`]: the values of the plane's synthetic points, filler and owned-box corner
//! centres (the paper's "Regularization" stage).

use super::error::MeshError2;
use super::plan::StencilPlan2;
use crate::stencil::CornerLattice;
use isoscatter_core::plane::BinningGrid2;
use isoscatter_core::ScalarField;
use rayon::prelude::*;

/// The field's values at every synthetic point of the 2D stencils, each evaluated exactly once
/// (in parallel, deterministically: one value per slot whatever the thread count).
///
/// - **Filler points**: one at the centre of every empty cell (the layer included: its cells
///   are all empty and hold exactly their centre point).
/// - **Corner points**: the centres of the corner cells of the windows (the corners of the
///   owned boxes). An empty corner cell already holds its centre as a filler, so only non-empty
///   corner cells cost an evaluation.
///
/// # Memory
/// One `f64` per empty cell (aligned with [`BinningGrid2::empty_cells`]) plus one per cell of
/// the corner lattice (about a quarter of the grid for `w = 3`).
#[derive(Clone, Debug)]
pub struct Regularization2 {
    filler: Vec<f64>,
    corner: CornerLattice<2>,
    evaluations: usize,
}

impl Regularization2 {
    /// Evaluates `field` (unit-square coordinates) at every filler and corner centre of `plan`
    /// over `grid`.
    ///
    /// # Errors
    /// [`MeshError2::NonFiniteFieldValue`] naming the first cell (fillers in ascending cell
    /// order, then corners) where the field is NaN or infinite.
    pub fn new<F: ScalarField<2>>(
        grid: &BinningGrid2,
        plan: &StencilPlan2,
        field: &F,
    ) -> Result<Self, MeshError2> {
        let empty = grid.empty_cells();
        let filler: Vec<f64> = empty
            .par_iter()
            .map(|&i| field.value(&grid.cell_center(grid.coords(i as usize))))
            .collect();
        if let Some(k) = filler.iter().position(|v| !v.is_finite()) {
            return Err(MeshError2::NonFiniteFieldValue {
                cell: grid.coords(empty[k] as usize),
                value: filler[k],
            });
        }
        let axes = [0, 1].map(|a| plan.axis_plan(a).corner_cells());
        let corner = CornerLattice::new(axes, grid.dims(), |c| {
            let lin = grid.index(c);
            if grid.count(lin) == 0 {
                // An empty corner cell: its filler is this very centre.
                let k = empty
                    .binary_search(&(lin as u32))
                    .expect("an empty cell is in the grid's empty list");
                (filler[k], false)
            } else {
                (field.value(&grid.cell_center(c)), true)
            }
        })
        .map_err(|(cell, value)| MeshError2::NonFiniteFieldValue { cell, value })?;
        let evaluations = filler.len() + corner.evaluations();
        Ok(Self {
            filler,
            corner,
            evaluations,
        })
    }

    /// The filler values, aligned with [`BinningGrid2::empty_cells`].
    pub fn filler_values(&self) -> &[f64] {
        &self.filler
    }

    /// The value at the centre of `cell` if it is a corner cell of some window.
    pub fn corner_value(&self, cell: [usize; 2]) -> Option<f64> {
        self.corner.get(cell)
    }

    /// How many times the field was evaluated: every empty cell once, plus every non-empty
    /// corner cell once.
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }

    /// Bytes held by the cached values.
    pub fn memory_bytes(&self) -> usize {
        self.filler.len() * std::mem::size_of::<f64>() + self.corner.memory_bytes()
    }
}
