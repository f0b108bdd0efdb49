//! A hand-made 2D stencil source for the tests: overlapping, non-conforming spade
//! triangulations of scattered points, owned boxes tiling the unit square.

use isoscatter_contour::plane::LocalMesh2;
use isoscatter_contour::StencilSource;
use isoscatter_core::plane::{Aabb2, Point2};
use isoscatter_core::ScalarField;
use isoscatter_mesh::plane::MeshError2;
use spade::{DelaunayTriangulation, HasPosition, Triangulation};

struct V {
    p: spade::Point2<f64>,
    i: u32,
}

impl HasPosition for V {
    type Scalar = f64;
    fn position(&self) -> spade::Point2<f64> {
        self.p
    }
}

/// Scattered points valued by a field; `blocks × blocks` owned boxes over [0, 1]²; each
/// stencil holds the points within `margin` of its box plus the box's 4 corners (valued by
/// the field), triangulated on its own (so neighbours overlap and do not conform).
pub struct SpadeStencils<'f, F> {
    pub points: Vec<Point2>,
    pub values: Vec<f64>,
    pub blocks: usize,
    pub margin: f64,
    pub field: &'f F,
}

#[derive(Default)]
pub struct Ws {
    points: Vec<Point2>,
    values: Vec<f64>,
    tris: Vec<[u32; 3]>,
}

/// `n` points in [0, 1]², uniform, from a small LCG (seeded).
pub fn scattered(n: usize, seed: u64) -> Vec<Point2> {
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut next = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n).map(|_| Point2::new(next(), next())).collect()
}

impl<'f, F: ScalarField<2>> SpadeStencils<'f, F> {
    pub fn new(points: Vec<Point2>, field: &'f F, blocks: usize) -> Self {
        let values = points.iter().map(|p| field.value(p)).collect();
        Self {
            points,
            values,
            blocks,
            margin: 0.5 / blocks as f64,
            field,
        }
    }
}

impl<F: ScalarField<2>> StencilSource<2> for SpadeStencils<'_, F> {
    type Workspace = Ws;
    fn len(&self) -> usize {
        self.blocks * self.blocks
    }
    fn owned_box(&self, id: usize) -> Aabb2 {
        let b = self.blocks as f64;
        let (i, j) = ((id % self.blocks) as f64, (id / self.blocks) as f64);
        let c = |k: f64| if k == b { 1.0 } else { k / b };
        Aabb2::new(Point2::new(c(i), c(j)), Point2::new(c(i + 1.0), c(j + 1.0)))
    }
    fn workspace(&self) -> Ws {
        Ws::default()
    }
    fn build<'w>(
        &self,
        id: usize,
        ws: &'w mut Ws,
        isovalues: &[f64],
    ) -> Result<Option<LocalMesh2<'w>>, MeshError2> {
        let o = self.owned_box(id);
        ws.points.clear();
        ws.values.clear();
        ws.tris.clear();
        for c in [
            o.min,
            Point2::new(o.max.x, o.min.y),
            o.max,
            Point2::new(o.min.x, o.max.y),
        ] {
            ws.points.push(c);
            ws.values.push(self.field.value(&c));
        }
        let m = self.margin;
        for (p, v) in self.points.iter().zip(&self.values) {
            if p.x >= o.min.x - m && p.x <= o.max.x + m && p.y >= o.min.y - m && p.y <= o.max.y + m
            {
                ws.points.push(*p);
                ws.values.push(*v);
            }
        }
        if !isoscatter_mesh::internals::straddles(&ws.values, isovalues) {
            return Ok(None);
        }
        let verts: Vec<V> = ws
            .points
            .iter()
            .enumerate()
            .map(|(i, p)| V {
                p: spade::Point2::new(p.x, p.y),
                i: i as u32,
            })
            .collect();
        let dt = DelaunayTriangulation::<V>::bulk_load(verts).expect("finite points");
        for f in dt.inner_faces() {
            let v = f.vertices();
            ws.tris.push([v[0].data().i, v[1].data().i, v[2].data().i]);
        }
        Ok(Some(LocalMesh2 {
            id,
            points: &ws.points,
            values: &ws.values,
            simplices: &ws.tris,
            owned: o,
            synthetic: 4,
        }))
    }
}
