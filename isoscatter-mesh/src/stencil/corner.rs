//! [`CornerLattice`]: the field's values at the centres of the windows' corner cells, in any
//! dimension (shared by the 3D [`Regularization`](super::Regularization) and the plane's
//! [`Regularization2`](crate::plane::Regularization2)).

use rayon::prelude::*;

const NONE: u32 = u32::MAX;

/// Values on the lattice of corner cells: the cells that are a window's first or last cell on
/// every axis, numbered x fastest.
#[derive(Clone, Debug)]
pub(crate) struct CornerLattice<const D: usize> {
    /// Per axis and grid cell: its slot among the axis's corner cells, or `NONE`.
    slot: [Vec<u32>; D],
    /// Corner cells per axis.
    dims: [usize; D],
    values: Vec<f64>,
    evaluations: usize,
}

impl<const D: usize> CornerLattice<D> {
    /// The lattice of `axes[a]` (the corner cells along axis `a`, ascending, of `cells[a]`
    /// grid cells), each value `value(cell)` = (the value, whether it cost a field
    /// evaluation), computed in parallel and deterministically.
    ///
    /// # Errors
    /// The first corner cell (x fastest) whose value is not finite, with that value.
    pub(crate) fn new(
        axes: [Vec<usize>; D],
        cells: [usize; D],
        value: impl Fn([usize; D]) -> (f64, bool) + Sync,
    ) -> Result<Self, ([usize; D], f64)> {
        let mut slot: [Vec<u32>; D] = std::array::from_fn(|a| vec![NONE; cells[a]]);
        for a in 0..D {
            for (s, &k) in axes[a].iter().enumerate() {
                slot[a][k] = s as u32;
            }
        }
        let dims: [usize; D] = std::array::from_fn(|a| axes[a].len());
        let cell_of = |mut s: usize| {
            std::array::from_fn(|a| {
                let k = axes[a][s % dims[a]];
                s /= dims[a];
                k
            })
        };
        let vals: Vec<(f64, bool)> = (0..dims.iter().product::<usize>())
            .into_par_iter()
            .map(|s| value(cell_of(s)))
            .collect();
        if let Some(s) = vals.iter().position(|v| !v.0.is_finite()) {
            return Err((cell_of(s), vals[s].0));
        }
        Ok(Self {
            slot,
            dims,
            evaluations: vals.iter().filter(|v| v.1).count(),
            values: vals.into_iter().map(|v| v.0).collect(),
        })
    }

    /// The value at the centre of `cell` if it is a corner cell.
    pub(crate) fn get(&self, cell: [usize; D]) -> Option<f64> {
        let (mut s, mut stride) = (0usize, 1usize);
        for a in 0..D {
            let v = *self.slot[a].get(cell[a])?;
            if v == NONE {
                return None;
            }
            s += v as usize * stride;
            stride *= self.dims[a];
        }
        Some(self.values[s])
    }

    /// How many values cost a field evaluation.
    pub(crate) fn evaluations(&self) -> usize {
        self.evaluations
    }

    /// Bytes held.
    pub(crate) fn memory_bytes(&self) -> usize {
        self.values.len() * std::mem::size_of::<f64>()
            + self.slot.iter().map(|v| v.len() * 4).sum::<usize>()
    }
}
