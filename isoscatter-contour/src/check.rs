//! Invariant checks of a mesh: edge-manifoldness, orientation, boundary, Euler
//! characteristic, area, and self-intersections (exact predicates). The tests of every crate
//! call them; a user can too, on any [`Mesh`].

use crate::sink::Mesh;
use isoscatter_core::{Aabb, Point3};
use robust::Coord3D;
use std::collections::HashMap;

/// What [`check_mesh`] found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshCheck {
    /// Vertices, edges and faces.
    pub vertices: usize,
    /// Distinct edges.
    pub edges: usize,
    /// Triangles.
    pub faces: usize,
    /// Edges in exactly one triangle.
    pub boundary_edges: usize,
    /// Of those, edges not lying on a face of the given box (holes).
    pub interior_boundary_edges: usize,
    /// Edges in three triangles or more.
    pub non_manifold_edges: usize,
    /// Edges whose two triangles traverse them in the same direction (inconsistent
    /// orientation).
    pub misoriented_edges: usize,
    /// Triangles with a repeated vertex index.
    pub degenerate_faces: usize,
    /// Connected components (through shared edges).
    pub components: usize,
    /// `V − E + F`.
    pub euler: i64,
    /// The total area.
    pub area: f64,
}

impl MeshCheck {
    /// Whether every edge lies in exactly two consistently oriented triangles, except edges
    /// on the box (when one was given): a closed, oriented 2-manifold up to the box.
    pub fn is_watertight(&self) -> bool {
        self.interior_boundary_edges == 0
            && self.non_manifold_edges == 0
            && self.misoriented_edges == 0
            && self.degenerate_faces == 0
    }
}

/// Checks `mesh`; boundary edges with both ends on one face of `boundary` (within `eps`) are
/// the domain's cut, the others are holes.
pub fn check_mesh(mesh: &Mesh, boundary: Option<(&Aabb, f64)>) -> MeshCheck {
    let mut c = MeshCheck {
        vertices: mesh.vertices.len(),
        faces: mesh.faces.len(),
        ..MeshCheck::default()
    };
    // Directed edge uses: (min, max) -> (count, count of min -> max).
    let mut edges: HashMap<(u32, u32), (u32, u32)> = HashMap::new();
    let mut parent: Vec<u32> = (0..mesh.vertices.len() as u32).collect();
    fn find(p: &mut [u32], mut x: u32) -> u32 {
        while p[x as usize] != x {
            p[x as usize] = p[p[x as usize] as usize];
            x = p[x as usize];
        }
        x
    }
    for f in &mesh.faces {
        let [a, b, d] = f.map(|i| i as usize);
        if f[0] == f[1] || f[1] == f[2] || f[0] == f[2] {
            c.degenerate_faces += 1;
        }
        let (pa, pb, pd) = (
            mesh.vertices[a].position,
            mesh.vertices[b].position,
            mesh.vertices[d].position,
        );
        c.area += 0.5 * (pb - pa).cross(&(pd - pa)).norm();
        for k in 0..3 {
            let (u, v) = (f[k], f[(k + 1) % 3]);
            let e = edges.entry((u.min(v), u.max(v))).or_insert((0, 0));
            e.0 += 1;
            e.1 += (u < v) as u32;
            let (ru, rv) = (find(&mut parent, u), find(&mut parent, v));
            parent[ru as usize] = rv;
        }
    }
    c.edges = edges.len();
    let on_box = |p: &Point3, q: &Point3| {
        boundary.is_some_and(|(b, eps)| {
            (0..3).any(|a| {
                ((p[a] - b.min[a]).abs() <= eps && (q[a] - b.min[a]).abs() <= eps)
                    || ((p[a] - b.max[a]).abs() <= eps && (q[a] - b.max[a]).abs() <= eps)
            })
        })
    };
    for (&(u, v), &(n, fwd)) in &edges {
        match n {
            1 => {
                c.boundary_edges += 1;
                let (p, q) = (
                    mesh.vertices[u as usize].position,
                    mesh.vertices[v as usize].position,
                );
                if !on_box(&p, &q) {
                    c.interior_boundary_edges += 1;
                }
            }
            2 => {
                if fwd != 1 {
                    c.misoriented_edges += 1;
                }
            }
            _ => c.non_manifold_edges += 1,
        }
    }
    let mut used = vec![false; mesh.vertices.len()];
    for f in &mesh.faces {
        for &i in f {
            used[i as usize] = true;
        }
    }
    let mut roots = std::collections::HashSet::new();
    for (i, &u) in used.iter().enumerate() {
        if u {
            roots.insert(find(&mut parent, i as u32));
        }
    }
    c.components = roots.len();
    c.euler = c.vertices as i64 - c.edges as i64 + c.faces as i64;
    c
}

fn coord(p: &Point3) -> Coord3D<f64> {
    Coord3D {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}

/// Whether segment `pq` crosses the interior of triangle `abc` (exact; touching and
/// coplanar cases do not count).
fn segment_crosses(p: &Point3, q: &Point3, t: [&Point3; 3]) -> bool {
    let [a, b, c] = t.map(coord);
    let (p, q) = (coord(p), coord(q));
    let sp = robust::orient3d(a, b, c, p);
    let sq = robust::orient3d(a, b, c, q);
    if sp == 0.0 || sq == 0.0 || (sp > 0.0) == (sq > 0.0) {
        return false;
    }
    let s1 = robust::orient3d(p, q, a, b);
    let s2 = robust::orient3d(p, q, b, c);
    let s3 = robust::orient3d(p, q, c, a);
    (s1 > 0.0 && s2 > 0.0 && s3 > 0.0) || (s1 < 0.0 && s2 < 0.0 && s3 < 0.0)
}

/// The pairs of triangles that share no vertex and intersect (an edge of one crosses the
/// other's interior, exactly), found through a uniform grid of cell `cell`.
pub fn self_intersections(mesh: &Mesh, cell: f64) -> usize {
    let key = |p: &Point3| [0, 1, 2].map(|a| (p[a] / cell).floor() as i64);
    let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    let pos = |i: u32| mesh.vertices[i as usize].position;
    for (t, f) in mesh.faces.iter().enumerate() {
        let ks = f.map(|i| key(&pos(i)));
        let lo = [0, 1, 2].map(|a| ks.iter().map(|k| k[a]).min().unwrap_or(0));
        let hi = [0, 1, 2].map(|a| ks.iter().map(|k| k[a]).max().unwrap_or(0));
        for x in lo[0]..=hi[0] {
            for y in lo[1]..=hi[1] {
                for z in lo[2]..=hi[2] {
                    grid.entry([x, y, z]).or_default().push(t as u32);
                }
            }
        }
    }
    let mut hits = std::collections::HashSet::new();
    for list in grid.values() {
        for (i, &s) in list.iter().enumerate() {
            for &t in &list[i + 1..] {
                let (fs, ft) = (mesh.faces[s as usize], mesh.faces[t as usize]);
                if fs.iter().any(|v| ft.contains(v)) {
                    continue;
                }
                let ts = fs.map(pos);
                let tt = ft.map(pos);
                let crosses = (0..3).any(|k| {
                    segment_crosses(&ts[k], &ts[(k + 1) % 3], [&tt[0], &tt[1], &tt[2]])
                        || segment_crosses(&tt[k], &tt[(k + 1) % 3], [&ts[0], &ts[1], &ts[2]])
                });
                if crosses {
                    hits.insert((s.min(t), s.max(t)));
                }
            }
        }
    }
    hits.len()
}
