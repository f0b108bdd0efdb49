//! [`Regularization`]: the values of the synthetic points, filler and owned-box corner centres
//! (the paper's §3 "Regularization" stage, timed on its own in the paper's Table 1).

use crate::error::MeshError;
use crate::stencil::plan::StencilPlan;
use isoscatter_core::{BinningGrid, ScalarField};
use rayon::prelude::*;

const NONE: u32 = u32::MAX;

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
/// [`BinningRule::max_cells`](isoscatter_core::BinningRule) bounds both.
#[derive(Clone, Debug)]
pub struct Regularization {
    filler: Vec<f64>,
    corner_slot: [Vec<u32>; 3],
    corner_dims: [usize; 3],
    corner: Vec<f64>,
    evaluations: usize,
}

impl Regularization {
    /// Evaluates `field` (unit-cube coordinates) at every filler and corner centre of `plan`
    /// over `grid`.
    ///
    /// # Errors
    /// [`MeshError::NonFiniteFieldValue`] naming the first cell (fillers in ascending cell
    /// order, then corners) where the field is NaN or infinite.
    pub fn new<F: ScalarField>(
        grid: &BinningGrid,
        plan: &StencilPlan,
        field: &F,
    ) -> Result<Self, MeshError> {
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

        let dims = grid.dims();
        let mut corner_slot = [0, 1, 2].map(|a| vec![NONE; dims[a]]);
        let mut corner_cells: [Vec<usize>; 3] = Default::default();
        for a in 0..3 {
            let ks = plan.axis_plan(a).corner_cells();
            for (slot, &k) in ks.iter().enumerate() {
                corner_slot[a][k] = slot as u32;
            }
            corner_cells[a] = ks;
        }
        let corner_dims = [0, 1, 2].map(|a| corner_cells[a].len());
        let n = corner_dims.iter().product::<usize>();
        let cell_of = |s: usize| {
            let (i, j, k) = (
                s % corner_dims[0],
                (s / corner_dims[0]) % corner_dims[1],
                s / (corner_dims[0] * corner_dims[1]),
            );
            [corner_cells[0][i], corner_cells[1][j], corner_cells[2][k]]
        };
        let corner: Vec<(f64, bool)> = (0..n)
            .into_par_iter()
            .map(|s| {
                let c = cell_of(s);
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
            .collect();
        if let Some(s) = corner.iter().position(|v| !v.0.is_finite()) {
            return Err(MeshError::NonFiniteFieldValue {
                cell: cell_of(s),
                value: corner[s].0,
            });
        }
        let evaluations = filler.len() + corner.iter().filter(|v| v.1).count();
        Ok(Self {
            filler,
            corner_slot,
            corner_dims,
            corner: corner.into_iter().map(|v| v.0).collect(),
            evaluations,
        })
    }

    /// The filler values, aligned with [`BinningGrid::empty_cells`].
    pub fn filler_values(&self) -> &[f64] {
        &self.filler
    }

    /// The value at the centre of `cell` if it is a corner cell of some window.
    pub fn corner_value(&self, cell: [usize; 3]) -> Option<f64> {
        let mut s = [0usize; 3];
        for a in 0..3 {
            let v = *self.corner_slot[a].get(cell[a])?;
            if v == NONE {
                return None;
            }
            s[a] = v as usize;
        }
        let [nx, ny, _] = self.corner_dims;
        Some(self.corner[s[0] + nx * (s[1] + ny * s[2])])
    }

    /// How many times the field was evaluated: every empty cell once, plus every non-empty
    /// corner cell once.
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }

    /// Bytes held by the cached values.
    pub fn memory_bytes(&self) -> usize {
        (self.filler.len() + self.corner.len()) * std::mem::size_of::<f64>()
            + self.corner_slot.iter().map(|v| v.len() * 4).sum::<usize>()
    }
}
