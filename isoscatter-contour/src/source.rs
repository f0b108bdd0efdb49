//! [`StencilSource`]: what produces the stencils the contouring marches (the mesh crate's
//! [`Stencils`], or a hand-made source such as [`KuhnStencils`](crate::kuhn::KuhnStencils)),
//! and [`LocalMesh`], one stencil's local mesh as the contouring sees it; in space and in the
//! plane (`D = 2`, the plane's driver).

use isoscatter_core::{Aabb, Dim, Point, ScalarField, TrustRegion};
use isoscatter_mesh::internals::straddles;
use isoscatter_mesh::{MeshError, Meshing, Simplex, StencilWorkspace, Stencils};

/// One stencil's local mesh, as the contouring sees it (borrowed from a workspace): its
/// tetrahedra in space, its triangles in the plane. The mesh crate's `StencilView` converts
/// into it.
#[derive(Clone, Copy, Debug)]
pub struct LocalMesh<'w, const D: usize = 3>
where
    Dim<D>: Meshing<D>,
{
    /// The stencil's id.
    pub id: usize,
    /// Its points (data and synthetic), unit-cube coordinates.
    pub points: &'w [Point<D>],
    /// Their values.
    pub values: &'w [f64],
    /// The simplices (tetrahedra, or triangles in the plane), as indices into `points`.
    pub simplices: &'w [Simplex<D>],
    /// The box this stencil owns (the half-open rule of [`OwnedBox`](crate::sampling::OwnedBox) applies).
    pub owned: Aabb<D>,
    /// Synthetic points among `points` (fillers and owned-box corners).
    pub synthetic: usize,
}

/// Anything that produces stencils: the mesh crate's [`Stencils`], or a hand-made source such
/// as [`KuhnStencils`](crate::kuhn::KuhnStencils); `StencilSource<2>` in the plane.
pub trait StencilSource<const D: usize = 3>: Sync
where
    Dim<D>: Meshing<D>,
{
    /// The per-worker scratch a stencil is built in.
    type Workspace: Send;
    /// Number of stencils.
    fn len(&self) -> usize;
    /// Whether there is no stencil.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The box stencil `id` owns; the owned boxes tile the covered box.
    fn owned_box(&self, id: usize) -> Aabb<D>;
    /// The covered box T the projection stays in: by default the union of this source's
    /// owned boxes ([`covered_box`]). A source that is a part of a larger one (a range of its
    /// stencils, say) returns the whole one's box, so that its points are those of the whole.
    fn covered_box(&self) -> Option<Aabb<D>> {
        covered_box(self)
    }
    /// A bound on how far apart in id two stencils can be whose owned boxes are at most two
    /// windows apart along every axis (for a plan of `cx × cy × cz` windows numbered `x`
    /// fastest: `2 (cx cy + cx + 1)`; in the plane `2 (cx + 1)`). A part of the stencils is meshed from the seeds of the
    /// stencils within this span; by default, all of them.
    fn neighbour_span(&self) -> usize {
        self.len()
    }
    /// Whether `p` (unit-cube coordinates) lies within `k` local data spacings of the data
    /// (the trust region of [`ContourParams::trust`](crate::ContourParams::trust)); by default, everywhere.
    fn trusted(&self, p: &Point<D>, k: f64) -> bool {
        let _ = (p, k);
        true
    }
    /// A fresh workspace.
    fn workspace(&self) -> Self::Workspace;
    /// Builds stencil `id` in `ws`, or returns `None` when no isosurface of `isovalues` can
    /// cross it: its point values all lie on one side of every isovalue (by the tie rule of
    /// marching tetrahedra: none `>= iso` or none `< iso`), so that no tetrahedrization is
    /// needed.
    ///
    /// # Errors
    /// [`MeshError`] when the stencil cannot be built.
    fn build<'w>(
        &self,
        id: usize,
        ws: &'w mut Self::Workspace,
        isovalues: &[f64],
    ) -> Result<Option<LocalMesh<'w, D>>, MeshError<D>>;
}

impl<F: ScalarField<D>, const D: usize> StencilSource<D> for Stencils<'_, F, D>
where
    Dim<D>: Meshing<D>,
{
    type Workspace = StencilWorkspace<D>;
    fn len(&self) -> usize {
        self.plan().len()
    }
    fn owned_box(&self, id: usize) -> Aabb<D> {
        self.plan().owned_box(id)
    }
    fn neighbour_span(&self) -> usize {
        // Two windows along every axis: twice the sum of the axes' id strides.
        let counts = self.plan().counts();
        let mut stride = 1;
        2 * (0..D)
            .map(|a| {
                let s = stride;
                stride *= counts[a];
                s
            })
            .sum::<usize>()
    }
    fn trusted(&self, p: &Point<D>, k: f64) -> bool {
        TrustRegion::new(self.grid(), self.positions(), k).contains(p)
    }
    fn workspace(&self) -> StencilWorkspace<D> {
        StencilWorkspace::default()
    }
    fn build<'w>(
        &self,
        id: usize,
        ws: &'w mut StencilWorkspace<D>,
        isovalues: &[f64],
    ) -> Result<Option<LocalMesh<'w, D>>, MeshError<D>> {
        let v = self.build_if(id, ws, |w| straddles(&w.values, isovalues))?;
        Ok(v.map(|v| LocalMesh {
            id: v.id,
            points: v.points,
            values: v.values,
            simplices: v.simplices,
            owned: v.owned,
            synthetic: v.synthetic.iter().filter(|&&s| s).count(),
        }))
    }
}

/// The union of the owned boxes of `source`: the covered box T.
pub fn covered_box<S: StencilSource<D> + ?Sized, const D: usize>(source: &S) -> Option<Aabb<D>>
where
    Dim<D>: Meshing<D>,
{
    let mut b: Option<Aabb<D>> = None;
    for id in 0..source.len() {
        let o = source.owned_box(id);
        match &mut b {
            None => b = Some(o),
            Some(b) => {
                b.grow(&o.min);
                b.grow(&o.max);
            }
        }
    }
    b
}
