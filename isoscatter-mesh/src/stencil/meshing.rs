//! [`Meshing`]: what the local meshes of a stencil are in each dimension. Everything else of
//! [`Stencils`](super::Stencils) (the plan, the regularization, the gathering of points, the
//! ownership rule, the statistics) is one generic code for the plane and space.

use super::kuhn_lattice_tets;
use crate::delaunay::Delaunay3;
use crate::error::MeshError;
use crate::plane::triangulate::{lattice_triangles, Triangulator2};
use isoscatter_core::{Dim, Point};
use std::fmt::Debug;

/// The per-dimension part of the marching stencil, implemented by [`Dim<3>`] and [`Dim<2>`]:
///
/// | | `Dim<3>` | `Dim<2>` |
/// |---|---|---|
/// | [`Simplex`](Self::Simplex) | tetrahedron `[u32; 4]`, positively oriented | triangle `[u32; 3]`, counter-clockwise |
/// | [`Mesher`](Self::Mesher) | [`Delaunay3`] (ours, exact predicates) | [`Triangulator2`] (spade) |
/// | [`lattice`](Self::lattice) | Kuhn split, 6 per cube ([`kuhn_lattice_tets`]) | diagonal split, 2 per square ([`lattice_triangles`]) |
///
/// Both meshers are Delaunay with exact predicates and keep the first of duplicate points. On
/// flat input (not spanning `D` dimensions) [`Delaunay3`] returns an error (a stencil's
/// [`MeshError::Delaunay`]) and spade no triangle. Both lattice templates are Delaunay
/// triangulations of the lattice, numbered x fastest.
pub trait Meshing<const D: usize> {
    /// A simplex: `D + 1` indices into the stencil's points.
    type Simplex: Copy + Debug + PartialEq + Send + Sync + AsRef<[u32]> + 'static;
    /// The reusable local Delaunay mesher (one per thread, kept in a
    /// [`StencilWorkspace`](super::StencilWorkspace)).
    type Mesher: Clone + Debug + Default + Send;

    /// The Delaunay simplices of `points` (stencil `stencil`'s, for the error), as indices
    /// into `points`, in buffers owned by `mesher`.
    ///
    /// # Errors
    /// [`MeshError::Delaunay`] in space, [`MeshError::Triangulation`] in the plane.
    fn mesh<'m>(
        mesher: &'m mut Self::Mesher,
        stencil: usize,
        points: &[Point<D>],
    ) -> Result<&'m [Self::Simplex], MeshError<D>>;

    /// The Delaunay simplices of an `n[0] × … × n[D-1]` lattice of points numbered x fastest
    /// (the stencils without data points, lattices of filler centres).
    fn lattice(n: [usize; D]) -> Vec<Self::Simplex>;
}

impl Meshing<3> for Dim<3> {
    type Simplex = [u32; 4];
    type Mesher = Delaunay3;

    fn mesh<'m>(
        mesher: &'m mut Delaunay3,
        stencil: usize,
        points: &[Point<3>],
    ) -> Result<&'m [[u32; 4]], MeshError<3>> {
        mesher
            .triangulate(points)
            .map_err(|source| MeshError::Delaunay { stencil, source })?;
        Ok(mesher.tets())
    }

    fn lattice(n: [usize; 3]) -> Vec<[u32; 4]> {
        kuhn_lattice_tets(n)
    }
}

impl Meshing<2> for Dim<2> {
    type Simplex = [u32; 3];
    type Mesher = Triangulator2;

    fn mesh<'m>(
        mesher: &'m mut Triangulator2,
        stencil: usize,
        points: &[Point<2>],
    ) -> Result<&'m [[u32; 3]], MeshError<2>> {
        mesher
            .triangulate(points)
            .map_err(|(point, source)| MeshError::Triangulation {
                stencil,
                point,
                source,
            })
    }

    fn lattice(n: [usize; 2]) -> Vec<[u32; 3]> {
        lattice_triangles(n)
    }
}

/// The simplex of dimension `D`: a tetrahedron `[u32; 4]` in space, a triangle `[u32; 3]` in
/// the plane.
pub type Simplex<const D: usize> = <Dim<D> as Meshing<D>>::Simplex;
