//! [`StencilRange`]: a contiguous range of a [`StencilSource`]'s stencils, itself a source.

use isoscatter_contour::driver::{LocalMesh, StencilSource};
use isoscatter_core::Aabb;
use isoscatter_mesh::MeshError;
use std::ops::Range;

/// The stencils `range` of `inner`, renumbered from 0, with the covered box of the whole of
/// `inner`: the driver then projects every sample exactly as a run over all of `inner` does,
/// so the points of stencil `range.start + i` are, bit for bit, those of stencil `i` here.
#[derive(Debug)]
pub struct StencilRange<'s, S: StencilSource + ?Sized> {
    inner: &'s S,
    range: Range<usize>,
    covered: Option<Aabb>,
}

impl<'s, S: StencilSource + ?Sized> StencilRange<'s, S> {
    /// The stencils `range` of `inner` (clamped to its length).
    ///
    /// # Performance
    /// Computes the covered box of `inner` once: O(`inner.len()`).
    pub fn new(inner: &'s S, range: Range<usize>) -> Self {
        let end = range.end.min(inner.len());
        let start = range.start.min(end);
        Self {
            inner,
            range: start..end,
            covered: inner.covered_box(),
        }
    }

    /// The range of `inner`'s ids this source runs.
    pub fn range(&self) -> Range<usize> {
        self.range.clone()
    }
}

impl<S: StencilSource + ?Sized> StencilSource for StencilRange<'_, S> {
    type Workspace = S::Workspace;
    fn len(&self) -> usize {
        self.range.len()
    }
    fn owned_box(&self, id: usize) -> Aabb {
        self.inner.owned_box(self.range.start + id)
    }
    fn covered_box(&self) -> Option<Aabb> {
        self.covered
    }
    fn workspace(&self) -> S::Workspace {
        self.inner.workspace()
    }
    fn build<'w>(
        &self,
        id: usize,
        ws: &'w mut S::Workspace,
        isovalues: &[f64],
    ) -> Result<Option<LocalMesh<'w>>, MeshError> {
        self.inner.build(self.range.start + id, ws, isovalues)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::distributed::partition::even_ranges;
    use isoscatter_contour::{run, ContourParams, Surface};
    use isoscatter_core::analytic::SphereDistance;
    use isoscatter_core::{datasets, Aabb, BinningGrid, Normalization, Octree, Params, Point3};
    use isoscatter_mesh::stencil::Stencils;

    fn bits(s: &Surface) -> Vec<u64> {
        s.points
            .iter()
            .flat_map(|p| {
                [
                    p.position.x,
                    p.position.y,
                    p.position.z,
                    p.normal.x,
                    p.normal.y,
                    p.normal.z,
                    p.radius,
                ]
                .map(f64::to_bits)
                .into_iter()
                .chain([p.iso as u64])
            })
            .collect()
    }

    /// The ranges of a partition, run one after another, give the whole run's points bit
    /// for bit, with the whole's covered box (a part's own box is smaller, and the covered
    /// box bounds the projection).
    #[test]
    fn ranges_concatenate_to_the_whole_run() {
        let field = SphereDistance {
            center: Point3::new(0.5, 0.5, 0.5),
            radius: 0.3,
        };
        let pts = datasets::uniform_cube(4000, 5);
        let vals: Vec<f64> = pts
            .iter()
            .map(|p| isoscatter_core::ScalarField::value(&field, p))
            .collect();
        let grid = BinningGrid::new(&Octree::new(&pts), &Params::default().binning).unwrap();
        let stencils = Stencils::new(&grid, &pts, &vals, &field, 3).unwrap();
        let cp = ContourParams::for_cell_size(grid.cell_size());
        let norm = Normalization::fit(&Aabb::new(Point3::origin(), Point3::new(1.0, 1.0, 1.0)));
        let iso = [0.0, 0.1];
        let mut whole = Surface::new();
        run(&stencils, &field, &iso, &cp, &norm, &mut whole, None).unwrap();
        assert!(whole.len() > 500);
        for parts in [1, 2, 3, 7] {
            let mut joined = Surface::new();
            let mut reports = 0;
            for r in even_ranges(stencils.len(), parts) {
                let part = StencilRange::new(&stencils, r.clone());
                assert_eq!(part.range(), r);
                let mut s = Surface::new();
                let rep = run(&part, &field, &iso, &cp, &norm, &mut s, None).unwrap();
                reports += rep.stencils;
                joined.points.extend_from_slice(&s.points);
            }
            assert_eq!(reports as usize, stencils.len());
            assert_eq!(bits(&joined), bits(&whole), "{parts} parts");
        }
        // the whole's box is what makes it exact: a part's own box is smaller
        let r = 0..stencils.len() / 3;
        let part = StencilRange::new(&stencils, r.clone());
        let own = (r.start..r.end).fold(None::<Aabb>, |b, id| {
            let o = stencils.plan().owned_box(id);
            Some(match b {
                None => o,
                Some(mut b) => {
                    b.grow(&o.min);
                    b.grow(&o.max);
                    b
                }
            })
        });
        assert_ne!(part.covered_box(), own);
        assert_eq!(part.covered_box(), stencils.covered_box());
    }
}
