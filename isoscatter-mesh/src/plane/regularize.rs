//! [`Regularization2`]: the values of the plane's synthetic points, filler and owned-box corner
//! centres (the paper's "Regularization" stage).

use super::error::MeshError2;
use super::plan::StencilPlan2;
use isoscatter_core::plane::{BinningGrid2, ScalarField2};
use rayon::prelude::*;

const NONE: u32 = u32::MAX;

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
    corner_slot: [Vec<u32>; 2],
    corner_dims: [usize; 2],
    corner: Vec<f64>,
    evaluations: usize,
}

impl Regularization2 {
    /// Evaluates `field` (unit-square coordinates) at every filler and corner centre of `plan`
    /// over `grid`.
    ///
    /// # Errors
    /// [`MeshError2::NonFiniteFieldValue`] naming the first cell (fillers in ascending cell
    /// order, then corners) where the field is NaN or infinite.
    pub fn new<F: ScalarField2>(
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
        let dims = grid.dims();
        let mut corner_slot = [0, 1].map(|a| vec![NONE; dims[a]]);
        let mut corner_cells: [Vec<usize>; 2] = Default::default();
        for a in 0..2 {
            let ks = plan.axis_plan(a).corner_cells();
            for (slot, &k) in ks.iter().enumerate() {
                corner_slot[a][k] = slot as u32;
            }
            corner_cells[a] = ks;
        }
        let corner_dims = [0, 1].map(|a| corner_cells[a].len());
        let cell_of = |s: usize| {
            [
                corner_cells[0][s % corner_dims[0]],
                corner_cells[1][s / corner_dims[0]],
            ]
        };
        let corner: Vec<(f64, bool)> = (0..corner_dims[0] * corner_dims[1])
            .into_par_iter()
            .map(|s| {
                let c = cell_of(s);
                let lin = grid.index(c);
                if grid.count(lin) == 0 {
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
            return Err(MeshError2::NonFiniteFieldValue {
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

    /// The filler values, aligned with [`BinningGrid2::empty_cells`].
    pub fn filler_values(&self) -> &[f64] {
        &self.filler
    }

    /// The value at the centre of `cell` if it is a corner cell of some window.
    pub fn corner_value(&self, cell: [usize; 2]) -> Option<f64> {
        let mut s = [0usize; 2];
        for a in 0..2 {
            let v = *self.corner_slot[a].get(cell[a])?;
            if v == NONE {
                return None;
            }
            s[a] = v as usize;
        }
        Some(self.corner[s[0] + self.corner_dims[0] * s[1]])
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
