//! Seeds: the lattice cells where the surface tracking starts, found from each stencil's
//! local tetrahedrization (the paper's marching tetrahedra over the data points).
//!
//! For each isovalue, the marching-tetrahedra triangles of the stencil's tetrahedra that
//! touch its owned box are sampled on a lattice of the tracking's spacing (inside the owned
//! box: the owned boxes tile the domain, so every part of every linear sheet is sampled
//! once), and every sample is projected by Newton's method onto `F = iso`
//! ([`crate::projection`]). The lattice cells of the projected points, and of the samples
//! themselves, are the seeds: from any one of them the tracking follows the whole connected
//! piece of the surface.
//!
//! Each projected sample also checks the surface's thickness at the lattice's resolution
//! and at each refinement of it (two field values per step `h / 2^r`, one step along the
//! normal on each side): where both lie on the same side of the isovalue the surface is
//! thinner than the step ([`ContourReport::thin_samples`]); the driver refines the lattice
//! from these counts ([`ContourParams::max_refinement`]).
//!
//! The linear sheet can miss a piece of `F`'s surface near a tetrahedron it does not cross:
//! where `F` at an edge midpoint or at the centroid lies on the other side of the isovalue
//! than its vertices' linear interpolation says. Such tetrahedra (those whose value range
//! comes within half its width of the isovalue without reaching it) are checked at those 7
//! points, and where `F` disagrees the point's cell, and the cell of the root of `F` between
//! it and the opposite-signed vertex, become seeds too.

use crate::lattice::{self, Lattice};
use crate::marching::{march_tet, McTriangle};
use crate::params::ContourParams;
use crate::projection::project;
use crate::report::ContourReport;
use crate::sampling::{sample_triangle, OwnedBox};
use crate::source::LocalMesh;
use crate::vertex::edge_vertex;
use isoscatter_core::{Aabb, Point3, ScalarField, Vector3};

/// Per-worker scratch of the seeding.
#[derive(Debug, Default)]
pub struct SeedScratch {
    triangles: Vec<McTriangle>,
    near: Vec<u32>,
}

/// Appends the seeds of stencil `view` as `(isovalue index, cell key)` to `seeds`, and counts
/// into `rep`.
#[allow(clippy::too_many_arguments)]
pub fn seed_stencil<F: ScalarField + ?Sized>(
    view: &LocalMesh<'_>,
    field: &F,
    isovalues: &[f64],
    params: &ContourParams,
    covered: &Aabb,
    lattice: &Lattice,
    scratch: &mut SeedScratch,
    seeds: &mut Vec<(u32, u64)>,
    rep: &mut ContourReport,
) {
    let owned = OwnedBox::new(view.owned, covered);
    rep.stencils += 1;
    rep.stencil_points += view.points.len() as u64;
    rep.synthetic_points += view.synthetic as u64;
    rep.max_stencil_points = rep.max_stencil_points.max(view.points.len() as u64);
    rep.tets += view.simplices.len() as u64;
    let ob = &owned.aabb;
    let dom = &lattice.domain;
    rep.thin_samples
        .resize(params.max_refinement as usize + 1, 0);
    scratch.near.clear();
    for (t, tet) in view.simplices.iter().enumerate() {
        let touches = (0..3).all(|a| {
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for &v in tet {
                let x = view.points[v as usize][a];
                lo = lo.min(x);
                hi = hi.max(x);
            }
            hi >= ob.min[a].max(dom.min[a]) && lo <= ob.max[a].min(dom.max[a])
        });
        if touches {
            scratch.near.push(t as u32);
        }
    }
    let h = lattice.max_step();
    // A stencil's seeds stay within its owned box grown by the box's side on every axis (a
    // projection may travel up to `max_travel`): the blocks a stencil seeds are then its
    // neighbours within two windows, which is what a part of the stencils
    // (`StencilSource::neighbour_span`) relies on to see the same seeds as the whole.
    let near = Aabb::new(
        Point3::from([0, 1, 2].map(|a| ob.min[a] - (ob.max[a] - ob.min[a]))),
        Point3::from([0, 1, 2].map(|a| ob.max[a] + (ob.max[a] - ob.min[a]))),
    );
    let push = |ii: usize, p: &Point3, seeds: &mut Vec<(u32, u64)>| {
        if near.contains(p) {
            lattice.cells_at(p, |c| seeds.push((ii as u32, lattice::key(c))));
        }
    };
    for (ii, &iso) in isovalues.iter().enumerate() {
        let tris = &mut scratch.triangles;
        tris.clear();
        for &t in &scratch.near {
            march_tet(
                &view.simplices[t as usize],
                view.points,
                view.values,
                iso,
                tris,
            );
        }
        rep.triangles += tris.len() as u64;
        for tri in tris.iter() {
            sample_triangle(&tri.vertices, h, &owned, |s| {
                rep.samples += 1;
                push(ii, &s.position, seeds);
                match project(field, iso, &s.position, dom, params) {
                    Ok(p) => {
                        rep.newton_iterations += p.iterations as u64;
                        rep.projected_samples += 1;
                        let mut step = h;
                        for t in rep.thin_samples.iter_mut() {
                            *t += thin(field, iso, &p.position, &(p.normal * step)) as u64;
                            step *= 0.5;
                        }
                        push(ii, &p.position, seeds);
                    }
                    Err(r) => rep.dropped.add(r),
                }
            });
        }
        if params.nonlinear_seeds {
            for &t in &scratch.near {
                nonlinear_seeds(
                    &view.simplices[t as usize],
                    view,
                    field,
                    iso,
                    params.tolerance,
                    rep,
                    |p| push(ii, p, seeds),
                );
            }
        }
    }
}

/// Whether the surface at `p` (on `F = iso`) is thinner than `|step|` along `step` (the
/// normal times the lattice step): `F` one step ahead and one step behind lie on the same
/// side of the isovalue.
fn thin<F: ScalarField + ?Sized>(field: &F, iso: f64, p: &Point3, step: &Vector3) -> bool {
    let (a, b) = (field.value(&(p + step)), field.value(&(p - step)));
    a.is_finite() && b.is_finite() && (a >= iso) == (b >= iso)
}

/// The 6 edges of a tetrahedron, as vertex pairs.
const TET_EDGES: [(usize, usize); 6] = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];

/// Seeds where `F` disagrees with the linear interpolation inside tetrahedron `tet`.
fn nonlinear_seeds<F: ScalarField + ?Sized>(
    tet: &[u32; 4],
    view: &LocalMesh<'_>,
    field: &F,
    iso: f64,
    tol: f64,
    rep: &mut ContourReport,
    mut push: impl FnMut(&Point3),
) {
    let p = tet.map(|v| view.points[v as usize]);
    let f = tet.map(|v| view.values[v as usize]);
    let (lo, hi) = f
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    // Tetrahedra the linear sheet crosses are seeded by it (the tracking follows F's surface
    // from there); the others are checked when the isovalue lies within half their value
    // range beyond it, where F can bend across the isovalue between the vertices.
    let w = hi - lo;
    let straddles = lo < iso && iso <= hi;
    if straddles || !(iso >= lo - 0.5 * w && iso <= hi + 0.5 * w) {
        return;
    }
    let mut check = |x: Point3, lin: f64, ends: &[usize]| {
        rep.nonlinear_checks += 1;
        let fx = field.value(&x);
        if (fx >= iso) == (lin >= iso) || !fx.is_finite() {
            return;
        }
        rep.nonlinear_seeds += 1;
        push(&x);
        // The root of F between x and a vertex on the other side of iso from F(x).
        for &e in ends {
            if (f[e] >= iso) != (fx >= iso) {
                let v = edge_vertex(field, iso, &x, fx, &p[e], f[e], tol);
                push(&v.position);
                break;
            }
        }
    };
    for (a, b) in TET_EDGES {
        let x = Point3::from((p[a].coords + p[b].coords) * 0.5);
        check(x, 0.5 * (f[a] + f[b]), &[a, b]);
    }
    let c = Point3::from((p[0].coords + p[1].coords + p[2].coords + p[3].coords) * 0.25);
    check(c, 0.25 * (f[0] + f[1] + f[2] + f[3]), &[0, 1, 2, 3]);
}
