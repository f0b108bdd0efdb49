//! The marching stencil (paper §6): stencils built, tetrahedrized, contoured and dropped one
//! after another on each worker, in parallel, with the output in stencil order.
//!
//! # Determinism
//! Stencils are processed in batches of consecutive ids; within a batch the workers take
//! stencils in any order, but each stencil's output is computed by sequential code from its
//! own data only and lands in the slot of its id, and the batch is handed to the sink in id
//! order. The points, their order and their bytes therefore do not depend on the number of
//! threads (nor on the batch size).
//!
//! # Memory
//! A worker holds one stencil's tetrahedrization (in a reused workspace); the driver holds
//! one batch's output. Nothing else grows with the surface unless the sink keeps it.

use crate::error::ContourError;
use crate::marching::{march_tet, McTriangle};
use crate::params::ContourParams;
use crate::projection::project;
use crate::report::ContourReport;
use crate::sampling::{sample_triangle, OwnedBox};
use crate::sink::{Sink, SurfaceInfo, SurfacePoint, Triangle};
use isoscatter_core::{Aabb, Normalization, Point3, ScalarField};
use isoscatter_mesh::stencil::{straddles, StencilWorkspace, Stencils};
use isoscatter_mesh::MeshError;
use rayon::prelude::*;
use std::collections::HashMap;
use std::ops::ControlFlow;
use std::sync::Mutex;
use std::time::Instant;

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
    /// The box this stencil owns (the half-open rule of [`OwnedBox`] applies).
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
    /// A fresh workspace.
    fn workspace(&self) -> Self::Workspace;
    /// Builds stencil `id` in `ws`, or returns `None` when no isosurface of `isovalues` can
    /// cross it: its point values all lie on one side of every isovalue (by the tie rule of
    /// [`crate::marching`]: none `>= iso` or none `< iso`), so that no tetrahedrization is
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

/// How far the run has come, given to the progress callback after each batch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    /// Stencils whose output reached the sink.
    pub stencils_done: usize,
    /// Stencils in all.
    pub stencils_total: usize,
    /// Points emitted so far.
    pub points: u64,
}

/// The progress callback: return [`ControlFlow::Break`] to cancel the run.
pub type ProgressFn<'a> = dyn FnMut(&Progress) -> ControlFlow<()> + 'a;

/// Per-worker scratch of the contouring (reused across stencils).
#[derive(Debug, Default)]
pub struct ContourScratch {
    triangles: Vec<McTriangle>,
    near: Vec<u32>,
    projected: HashMap<(u32, u32), Option<Point3>>,
}

/// The output of one stencil (reused across batches).
#[derive(Debug, Default)]
pub struct StencilOutput {
    /// The points, caller's coordinates.
    pub points: Vec<SurfacePoint>,
    /// The triangles (when asked for).
    pub triangles: Vec<Triangle>,
    /// The counts of this stencil.
    pub report: ContourReport,
    error: Option<MeshError>,
}

impl StencilOutput {
    fn clear(&mut self, n_iso: usize) {
        self.points.clear();
        self.triangles.clear();
        self.report = ContourReport {
            points_per_isovalue: vec![0; n_iso],
            ..ContourReport::default()
        };
        self.error = None;
    }
}

/// Contours one stencil at every isovalue into `out` (appending): marching tetrahedra, lattice
/// samples inside the owned box, Newton projection onto `field = iso` within `covered`, and
/// the map back to the caller's coordinates by `to_world`.
pub fn contour_stencil<F: ScalarField + ?Sized>(
    view: &LocalMesh<'_>,
    field: &F,
    isovalues: &[f64],
    params: &ContourParams,
    covered: &Aabb,
    to_world: &Normalization,
    scratch: &mut ContourScratch,
    out: &mut StencilOutput,
) {
    let owned = OwnedBox::new(view.owned, covered);
    let rep = &mut out.report;
    if rep.points_per_isovalue.len() < isovalues.len() {
        rep.points_per_isovalue.resize(isovalues.len(), 0);
    }
    rep.stencils += 1;
    rep.stencil_points += view.points.len() as u64;
    rep.synthetic_points += view.synthetic as u64;
    rep.max_stencil_points = rep.max_stencil_points.max(view.points.len() as u64);
    rep.tets += view.tets.len() as u64;
    // Only tetrahedra that touch the owned box can hold owned samples (a sample lies on a
    // triangle inside its tetrahedron) or owned triangle centroids.
    let ob = &owned.aabb;
    scratch.near.clear();
    for (t, tet) in view.tets.iter().enumerate() {
        let touches = (0..3).all(|a| {
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for &v in tet {
                let x = view.points[v as usize][a];
                lo = lo.min(x);
                hi = hi.max(x);
            }
            hi >= ob.min[a] && lo <= ob.max[a]
        });
        if touches {
            scratch.near.push(t as u32);
        }
    }
    for (ii, &iso) in isovalues.iter().enumerate() {
        let tris = &mut scratch.triangles;
        tris.clear();
        for &t in &scratch.near {
            march_tet(&view.tets[t as usize], view.points, view.values, iso, tris);
        }
        rep.triangles += tris.len() as u64;
        for tri in tris.iter() {
            sample_triangle(&tri.vertices, params.spacing, &owned, |s| {
                rep.samples += 1;
                match project(field, iso, &s.position, covered, params) {
                    Ok(p) => {
                        rep.projected += 1;
                        rep.newton_iterations += p.iterations as u64;
                        rep.points_per_isovalue[ii] += 1;
                        out.points.push(SurfacePoint {
                            position: to_world.to_world(&p.position),
                            normal: p.normal,
                            radius: to_world.length_to_world(s.radius),
                            iso: ii as u32,
                        });
                    }
                    Err(r) => rep.dropped.add(r),
                }
            });
        }
        if params.triangles {
            let cache = &mut scratch.projected;
            cache.clear();
            for tri in tris.iter() {
                let c = Point3::from(
                    (tri.vertices[0].coords + tri.vertices[1].coords + tri.vertices[2].coords)
                        / 3.0,
                );
                if !owned.contains(&c) {
                    continue;
                }
                let mut v = [Point3::origin(); 3];
                let mut ok = true;
                for k in 0..3 {
                    let q = *cache.entry(tri.edges[k]).or_insert_with(|| {
                        project(field, iso, &tri.vertices[k], covered, params)
                            .ok()
                            .map(|p| p.position)
                    });
                    match q {
                        Some(q) => v[k] = to_world.to_world(&q),
                        None => ok = false,
                    }
                }
                if ok {
                    rep.triangles_emitted += 1;
                    out.triangles.push(Triangle {
                        vertices: v,
                        iso: ii as u32,
                    });
                } else {
                    rep.triangles_dropped += 1;
                }
            }
        }
    }
}

/// Returns a workspace to its pool when a rayon job is done with it.
struct Pooled<'p, W> {
    item: Option<W>,
    pool: &'p Mutex<Vec<W>>,
}

impl<W> Drop for Pooled<'_, W> {
    fn drop(&mut self) {
        if let (Some(w), Ok(mut pool)) = (self.item.take(), self.pool.lock()) {
            pool.push(w);
        }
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

/// Runs the marching stencil over `source`: contours every stencil at every isovalue with
/// `field` (unit-cube coordinates, as the stencils), maps the points to the caller's
/// coordinates by `to_world` and sends them to `sink` in stencil order. `progress` is called
/// after each batch and may cancel.
///
/// # Errors
/// [`ContourError::InvalidParameter`] or [`ContourError::NonFiniteIsovalue`] before any work;
/// [`ContourError::Mesh`] for the first stencil (in id order) that could not be built;
/// [`ContourError::Sink`] when the sink fails; [`ContourError::Cancelled`] when `progress`
/// breaks. The sink's output up to the error is complete stencils only.
pub fn run<S, F, K>(
    source: &S,
    field: &F,
    isovalues: &[f64],
    params: &ContourParams,
    to_world: &Normalization,
    sink: &mut K,
    mut progress: Option<&mut ProgressFn<'_>>,
) -> Result<ContourReport, ContourError>
where
    S: StencilSource + ?Sized,
    F: ScalarField + ?Sized,
    K: Sink + ?Sized,
{
    let start = Instant::now();
    params.validate()?;
    if let Some((index, &value)) = isovalues.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(ContourError::NonFiniteIsovalue { index, value });
    }
    let total = source.len();
    let sink_err = |stencils_done, source| ContourError::Sink {
        stencils_done,
        source,
    };
    sink.begin(&SurfaceInfo {
        isovalues: isovalues.to_vec(),
        stencils: total,
        triangles: params.triangles,
    })
    .map_err(|e| sink_err(0, e))?;
    let mut report = ContourReport {
        points_per_isovalue: vec![0; isovalues.len()],
        ..ContourReport::default()
    };
    let Some(covered) = source.covered_box() else {
        sink.finish().map_err(|e| sink_err(0, e))?;
        report.wall_seconds = start.elapsed().as_secs_f64();
        return Ok(report);
    };
    let pool: Mutex<Vec<(S::Workspace, ContourScratch)>> = Mutex::new(Vec::new());
    let batch = params.batch_size.min(total.max(1));
    let mut outputs: Vec<StencilOutput> = (0..batch).map(|_| StencilOutput::default()).collect();
    let mut done = 0;
    while done < total {
        let n = batch.min(total - done);
        let base = done;
        outputs[..n].par_iter_mut().enumerate().for_each_init(
            || {
                let item = pool
                    .lock()
                    .ok()
                    .and_then(|mut p| p.pop())
                    .unwrap_or_else(|| (source.workspace(), ContourScratch::default()));
                Pooled {
                    item: Some(item),
                    pool: &pool,
                }
            },
            |pooled, (slot, out)| {
                let Some((ws, scratch)) = pooled.item.as_mut() else {
                    return;
                };
                out.clear(isovalues.len());
                let t0 = Instant::now();
                match source.build(base + slot, ws, isovalues) {
                    Ok(None) => {
                        out.report.stencils = 1;
                        out.report.stencils_skipped = 1;
                        out.report.build_seconds = t0.elapsed().as_secs_f64();
                    }
                    Ok(Some(view)) => {
                        let t1 = Instant::now();
                        contour_stencil(
                            &view, field, isovalues, params, &covered, to_world, scratch, out,
                        );
                        out.report.build_seconds = (t1 - t0).as_secs_f64();
                        out.report.contour_seconds = t1.elapsed().as_secs_f64();
                    }
                    Err(e) => out.error = Some(e),
                }
            },
        );
        for (slot, out) in outputs[..n].iter_mut().enumerate() {
            if let Some(e) = out.error.take() {
                return Err(e.into());
            }
            sink.points(&out.points)
                .map_err(|e| sink_err(base + slot, e))?;
            if params.triangles {
                sink.triangles(&out.triangles)
                    .map_err(|e| sink_err(base + slot, e))?;
            }
            report.merge_stencil(&out.report);
        }
        done += n;
        if let Some(cb) = progress.as_deref_mut() {
            let p = Progress {
                stencils_done: done,
                stencils_total: total,
                points: report.projected,
            };
            if cb(&p).is_break() && done < total {
                return Err(ContourError::Cancelled {
                    stencils_done: done,
                    stencils_total: total,
                });
            }
        }
    }
    sink.finish().map_err(|e| sink_err(total, e))?;
    report.wall_seconds = start.elapsed().as_secs_f64();
    Ok(report)
}
