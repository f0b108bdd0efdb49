//! [`Regularization`]: the values of the synthetic points, filler and owned-box corner centres
//! (the paper's §3 "Regularization" stage, timed on its own in the paper's Table 1), in space
//! or in the plane ([`Regularization2`](crate::plane::Regularization2) is `Regularization<2>`).

use super::corner::CornerLattice;
use crate::error::MeshError;
use crate::stencil::plan::StencilPlan;
use isoscatter_core::{BinningGrid, ScalarField};
use rayon::prelude::*;

/// The field's values at every synthetic point the stencils use, each evaluated exactly once.
///
/// - **Filler points**: one at the centre of every empty binning cell (the surrounding layer
///   included: its cells are all empty and hold exactly their centre point).
/// - **Corner points**: the centres of the corner cells of the stencils' windows (the corners
///   of the owned boxes). A corner cell that is empty already holds its centre as a filler, so
///   only non-empty corner cells cost an evaluation.
///
/// The values are computed up front, in parallel (rayon) and deterministically (each value is
/// the field at one point, written to its own slot, whatever the thread count), and shared by
/// every stencil that needs them.
///
/// # Memory
/// One `f64` per empty cell (aligned with [`BinningGrid::empty_cells`]) plus one per cell of
/// the corner lattice (the cells whose index is a window's first or last cell on every axis:
/// about `cells / (w − 1)³`, an eighth of the grid for the paper's `w = 3`). The grid itself
/// already spends 4 bytes per cell, so this at most triples its footprint; the guard of
/// [`BinningRule::max_cells`](isoscatter_core::BinningRule) bounds both. (In the plane the
/// corner lattice is about a quarter of the grid for `w = 3`.)
#[derive(Clone, Debug)]
pub struct Regularization<const D: usize = 3> {
    filler: Vec<f64>,
    corner: CornerLattice<D>,
    evaluations: usize,
}

impl<const D: usize> Regularization<D> {
    /// Evaluates `field` (unit-cube coordinates) at every filler and corner centre of `plan`
    /// over `grid`.
    ///
    /// # Errors
    /// [`MeshError::NonFiniteFieldValue`] naming the first cell (fillers in ascending cell
    /// order, then corners) where the field is NaN or infinite.
    pub fn new<F: ScalarField<D>>(
        grid: &BinningGrid<D>,
        plan: &StencilPlan<D>,
        field: &F,
    ) -> Result<Self, MeshError<D>> {
        let empty = grid.empty_cells();
        let filler: Vec<f64> = empty
            .par_iter()
            .map(|&i| field.value(&grid.cell_center(grid.coords(i as usize))))
            .collect();
        if let Some(k) = filler.iter().position(|v| !v.is_finite()) {
            return Err(MeshError::NonFiniteFieldValue {
                cell: grid.coords(empty[k] as usize),
                value: filler[k],
            });
        }

        let axes: [Vec<usize>; D] = std::array::from_fn(|a| plan.axis_plan(a).corner_cells());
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
        .map_err(|(cell, value)| MeshError::NonFiniteFieldValue { cell, value })?;
        let evaluations = filler.len() + corner.evaluations();
        Ok(Self {
            filler,
            corner,
            evaluations,
        })
    }

    /// The filler values, aligned with [`BinningGrid::empty_cells`].
    pub fn filler_values(&self) -> &[f64] {
        &self.filler
    }

    /// The value at the centre of `cell` if it is a corner cell of some window.
    pub fn corner_value(&self, cell: [usize; D]) -> Option<f64> {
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
