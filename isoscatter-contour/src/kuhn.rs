//! [`KuhnStencils`]: a [`StencilSource`] over a regular lattice of points, each cube split
//! into the 6 Kuhn (Freudenthal) tetrahedra around its main diagonal. It needs no Delaunay:
//! for tests, benchmarks, and fields that are given on a grid.
//!
//! The lattice has `cells[a] + 1` points per axis over `bounds`; a stencil is a block of
//! `block³` cubes (fewer at the far ends) and owns its block's box exactly. The Kuhn
//! tetrahedra of neighbouring blocks conform, so the marching-tetrahedra surface is closed.

use crate::source::{LocalMesh, StencilSource};
use isoscatter_core::{Aabb, Point3, ScalarField};
use isoscatter_mesh::MeshError;

/// The Kuhn tetrahedrization of a regular lattice, in blocks (see the module docs).
#[derive(Clone, Debug)]
pub struct KuhnStencils {
    bounds: Aabb,
    cells: [usize; 3],
    block: usize,
    blocks: [usize; 3],
    values: Vec<f64>,
}

/// The scratch of [`KuhnStencils`].
#[derive(Clone, Debug, Default)]
pub struct KuhnWorkspace {
    points: Vec<Point3>,
    values: Vec<f64>,
    tets: Vec<[u32; 4]>,
}

impl KuhnStencils {
    /// The lattice of `cells` cubes per axis over `bounds`, valued by `field`, in blocks of
    /// `block` cubes per axis.
    ///
    /// # Panics
    /// If a count is zero or `bounds` is empty (a test utility, not user input).
    pub fn new<F: ScalarField + ?Sized>(
        field: &F,
        bounds: Aabb,
        cells: [usize; 3],
        block: usize,
    ) -> Self {
        assert!(block > 0 && cells.iter().all(|&c| c > 0));
        assert!((0..3).all(|a| bounds.max[a] > bounds.min[a]));
        let blocks = cells.map(|c| c.div_ceil(block));
        let mut s = Self {
            bounds,
            cells,
            block,
            blocks,
            values: Vec::new(),
        };
        let [nx, ny, nz] = cells.map(|c| c + 1);
        s.values = (0..nx * ny * nz)
            .map(|i| field.value(&s.lattice_point([i % nx, (i / nx) % ny, i / (nx * ny)])))
            .collect();
        s
    }

    fn lattice_point(&self, i: [usize; 3]) -> Point3 {
        let c = |a: usize| {
            let t = i[a] as f64 / self.cells[a] as f64;
            if i[a] == self.cells[a] {
                self.bounds.max[a]
            } else {
                self.bounds.min[a] + t * (self.bounds.max[a] - self.bounds.min[a])
            }
        };
        Point3::new(c(0), c(1), c(2))
    }

    fn block_range(&self, id: usize) -> [std::ops::Range<usize>; 3] {
        let b = [
            id % self.blocks[0],
            (id / self.blocks[0]) % self.blocks[1],
            id / (self.blocks[0] * self.blocks[1]),
        ];
        [0, 1, 2].map(|a| b[a] * self.block..((b[a] + 1) * self.block).min(self.cells[a]))
    }
}

/// The 6 Kuhn tetrahedra of a cube, corners numbered by bits (x = 1, y = 2, z = 4).
const KUHN: [[usize; 4]; 6] = [
    [0, 1, 3, 7],
    [0, 1, 5, 7],
    [0, 2, 3, 7],
    [0, 2, 6, 7],
    [0, 4, 5, 7],
    [0, 4, 6, 7],
];

impl StencilSource for KuhnStencils {
    type Workspace = KuhnWorkspace;

    fn len(&self) -> usize {
        self.blocks.iter().product()
    }

    fn owned_box(&self, id: usize) -> Aabb {
        let r = self.block_range(id);
        Aabb::new(
            self.lattice_point([r[0].start, r[1].start, r[2].start]),
            self.lattice_point([r[0].end, r[1].end, r[2].end]),
        )
    }

    fn neighbour_span(&self) -> usize {
        let [bx, by, _] = self.blocks;
        2 * (bx * by + bx + 1)
    }

    fn workspace(&self) -> KuhnWorkspace {
        KuhnWorkspace::default()
    }

    fn build<'w>(
        &self,
        id: usize,
        ws: &'w mut KuhnWorkspace,
        isovalues: &[f64],
    ) -> Result<Option<LocalMesh<'w>>, MeshError> {
        let r = self.block_range(id);
        let n = [0, 1, 2].map(|a| r[a].len() + 1);
        ws.points.clear();
        ws.values.clear();
        ws.tets.clear();
        let [gx, gy] = [self.cells[0] + 1, self.cells[1] + 1];
        for k in 0..n[2] {
            for j in 0..n[1] {
                for i in 0..n[0] {
                    let g = [r[0].start + i, r[1].start + j, r[2].start + k];
                    ws.points.push(self.lattice_point(g));
                    ws.values.push(self.values[g[0] + gx * (g[1] + gy * g[2])]);
                }
            }
        }
        if !isoscatter_mesh::internals::straddles(&ws.values, isovalues) {
            return Ok(None);
        }
        let local = |i: usize, j: usize, k: usize| (i + n[0] * (j + n[1] * k)) as u32;
        for k in 0..n[2] - 1 {
            for j in 0..n[1] - 1 {
                for i in 0..n[0] - 1 {
                    let corner = |c: usize| local(i + (c & 1), j + ((c >> 1) & 1), k + (c >> 2));
                    for t in KUHN {
                        ws.tets.push(t.map(corner));
                    }
                }
            }
        }
        Ok(Some(LocalMesh {
            id,
            points: &ws.points,
            values: &ws.values,
            synthetic: 0,
            simplices: &ws.tets,
            owned: self.owned_box(id),
        }))
    }
}
