//! [`StencilSource`]: what produces the stencils the contouring marches (the mesh crate's
//! [`Stencils`], or a hand-made source such as [`KuhnStencils`](crate::kuhn::KuhnStencils)),
//! and [`LocalMesh`], one stencil's tetrahedrization as the contouring sees it.

use isoscatter_core::{Aabb, Point3, ScalarField, TrustRegion};
use isoscatter_mesh::internals::straddles;
use isoscatter_mesh::{MeshError, StencilWorkspace, Stencils};

/// One stencil's local tetrahedrization, as the contouring sees it (borrowed from a
/// workspace). The mesh crate's `StencilView` converts into it.
#[derive(Clone, Copy, Debug)]
pub struct LocalMesh<'w> {
    /// The stencil's id.
    pub id: usize,
    /// Its points (data and synthetic), unit-cube coordinates.
    pub points: &'w [Point3],
    /// Their values.
    pub values: &'w [f64],
    /// The tetrahedra, as indices into `points`.
    pub tets: &'w [[u32; 4]],
    /// The box this stencil owns (the half-open rule of [`OwnedBox`](crate::sampling::OwnedBox) applies).
    pub owned: Aabb,
    /// Synthetic points among `points` (fillers and owned-box corners).
    pub synthetic: usize,
}

/// Anything that produces stencils: the mesh crate's [`Stencils`], or a hand-made source such
/// as [`KuhnStencils`](crate::kuhn::KuhnStencils).
pub trait StencilSource: Sync {
    /// The per-worker scratch a stencil is built in.
    type Workspace: Send;
    /// Number of stencils.
    fn len(&self) -> usize;
    /// Whether there is no stencil.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The box stencil `id` owns; the owned boxes tile the covered box.
    fn owned_box(&self, id: usize) -> Aabb;
    /// The covered box T the projection stays in: by default the union of this source's
    /// owned boxes ([`covered_box`]). A source that is a part of a larger one (a range of its
    /// stencils, say) returns the whole one's box, so that its points are those of the whole.
    fn covered_box(&self) -> Option<Aabb> {
        covered_box(self)
    }
    /// A bound on how far apart in id two stencils can be whose owned boxes are at most two
    /// windows apart along every axis (for a plan of `cx × cy × cz` windows numbered `x`
    /// fastest: `2 (cx cy + cx + 1)`). A part of the stencils is meshed from the seeds of the
    /// stencils within this span; by default, all of them.
    fn neighbour_span(&self) -> usize {
        self.len()
    }
    /// Whether `p` (unit-cube coordinates) lies within `k` local data spacings of the data
    /// (the trust region of [`ContourParams::trust`](crate::ContourParams::trust)); by default, everywhere.
    fn trusted(&self, p: &Point3, k: f64) -> bool {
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
    ) -> Result<Option<LocalMesh<'w>>, MeshError>;
}

impl<F: ScalarField> StencilSource for Stencils<'_, F> {
    type Workspace = StencilWorkspace;
    fn len(&self) -> usize {
        self.plan().len()
    }
    fn owned_box(&self, id: usize) -> Aabb {
        self.plan().owned_box(id)
    }
    fn neighbour_span(&self) -> usize {
        let [cx, cy, _] = self.plan().counts();
        2 * (cx * cy + cx + 1)
    }
    fn trusted(&self, p: &Point3, k: f64) -> bool {
        TrustRegion::new(self.grid(), self.positions(), k).contains(p)
    }
    fn workspace(&self) -> StencilWorkspace {
        StencilWorkspace::default()
    }
    fn build<'w>(
        &self,
        id: usize,
        ws: &'w mut StencilWorkspace,
        isovalues: &[f64],
    ) -> Result<Option<LocalMesh<'w>>, MeshError> {
        let v = self.build_if(id, ws, |w| straddles(&w.values, isovalues))?;
        Ok(v.map(|v| LocalMesh {
            id: v.id,
            points: v.points,
            values: v.values,
            tets: v.tets,
            owned: v.owned,
            synthetic: v.synthetic.iter().filter(|&&s| s).count(),
        }))
    }
}

/// The union of the owned boxes of `source`: the covered box T.
pub fn covered_box<S: StencilSource + ?Sized>(source: &S) -> Option<Aabb> {
    let mut b: Option<Aabb> = None;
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
