//! The 2D marching stencil: stencils built, triangulated, contoured and dropped one after
//! another on each worker, in parallel, with the output in stencil order; then the pieces are
//! joined into polylines.
//!
//! # Determinism
//! As in 3D ([`crate::driver`]): stencils in batches of consecutive ids, each stencil's output
//! computed by sequential code from its own data into the slot of its id, the batch appended
//! in id order; the join runs sequentially over the pieces in that order. The points, the
//! polylines and their bytes do not depend on the number of threads nor on the batch size.
//!
//! # Memory
//! A worker holds one stencil's triangulation (in a reused workspace). Isolines are curves:
//! the output is kept in memory ([`Isolines`]), since the polylines are joined across
//! stencils at the end.

use super::error::IsolineError;
use super::join::{join, PlacedPiece};
use super::output::{IsoPoint, Isolines};
use super::params::IsolineParams;
use super::pieces::{Piece, PieceContext, PieceScratch};
use super::report::IsolineReport;
use super::sampling::OwnedBox2;
use crate::driver::{Progress, ProgressFn};
use crate::error::ContourError;
use crate::source::{covered_box, StencilSource};
use isoscatter_core::plane::Normalization2;
use isoscatter_core::ScalarField;
use isoscatter_mesh::plane::MeshError2;
use rayon::prelude::*;
use std::ops::ControlFlow;
use std::sync::Mutex;
use std::time::Instant;

/// One stencil's local triangulation, as the 2D contouring sees it:
/// [`LocalMesh`](crate::LocalMesh) in the plane (its `simplices` are triangles, either
/// orientation).
pub type LocalMesh2<'w> = crate::LocalMesh<'w, 2>;

#[derive(Debug, Default)]
struct StencilOutput2 {
    points: Vec<IsoPoint>,
    pieces: Vec<Piece>,
    report: IsolineReport,
    error: Option<MeshError2>,
}

impl StencilOutput2 {
    fn clear(&mut self, n_iso: usize) {
        self.points.clear();
        self.pieces.clear();
        self.report = IsolineReport {
            points_per_isovalue: vec![0; n_iso],
            ..IsolineReport::default()
        };
        self.error = None;
    }
}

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

/// Runs the 2D marching stencil over `source`: contours every stencil at every isovalue with
/// `field` (unit-square coordinates, as the stencils), maps the points to the caller's
/// coordinates by `to_world`, and joins the pieces into polylines. `progress` is called after
/// each batch and may cancel.
///
/// # Errors
/// [`ContourError::InvalidParameter`] or [`ContourError::NonFiniteIsovalue`] (as
/// [`IsolineError::Contour`]) before any work; [`IsolineError::Mesh`] for the first stencil
/// (in id order) that could not be built; [`ContourError::Cancelled`] when `progress` breaks.
///
/// # Examples
/// See `tests/plane_contour.rs`; the facade's `isoscatter::plane::extract_isolines` runs it
/// on the mesh crate's stencils.
pub fn run<S, F>(
    source: &S,
    field: &F,
    isovalues: &[f64],
    params: &IsolineParams,
    to_world: &Normalization2,
    mut progress: Option<&mut ProgressFn<'_>>,
) -> Result<(Isolines, IsolineReport), IsolineError>
where
    S: StencilSource<2> + ?Sized,
    F: ScalarField<2> + ?Sized,
{
    let start = Instant::now();
    params.validate()?;
    if let Some((index, &value)) = isovalues.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(ContourError::NonFiniteIsovalue { index, value }.into());
    }
    let cp = &params.contour;
    let total = source.len();
    let mut lines = Isolines {
        isovalues: isovalues.to_vec(),
        ..Isolines::default()
    };
    let mut report = IsolineReport {
        points_per_isovalue: vec![0; isovalues.len()],
        ..IsolineReport::default()
    };
    let Some(covered) = covered_box(source) else {
        report.wall_seconds = start.elapsed().as_secs_f64();
        return Ok((lines, report));
    };
    let pool: Mutex<Vec<(S::Workspace, PieceScratch)>> = Mutex::new(Vec::new());
    let batch = cp.batch_size.min(total.max(1));
    let mut outputs: Vec<StencilOutput2> = (0..batch).map(|_| StencilOutput2::default()).collect();
    let mut placed: Vec<PlacedPiece> = Vec::new();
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
                    .unwrap_or_else(|| (source.workspace(), PieceScratch::default()));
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
                        let rep = &mut out.report;
                        rep.stencils = 1;
                        rep.stencil_points = view.points.len() as u64;
                        rep.synthetic_points = view.synthetic as u64;
                        rep.max_stencil_points = view.points.len() as u64;
                        rep.triangles = view.simplices.len() as u64;
                        let ctx = PieceContext {
                            points: view.points,
                            values: view.values,
                            triangles: view.simplices,
                            owned: OwnedBox2::new(view.owned, &covered),
                            covered,
                            field,
                            params: cp,
                            to_world,
                        };
                        ctx.build(isovalues, scratch, &mut out.points, &mut out.pieces, rep);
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
            let offset = lines.points.len() as u32;
            lines.points.extend_from_slice(&out.points);
            placed.extend(out.pieces.iter().map(|p| PlacedPiece {
                piece: Piece {
                    start: p.start + offset,
                    ..*p
                },
                stencil: (base + slot) as u32,
            }));
            report.merge_stencil(&out.report);
        }
        done += n;
        if let Some(cb) = progress.as_deref_mut() {
            let p = Progress {
                stencils_done: done,
                stencils_total: total,
                points: report.projected,
            };
            if cb(&p) == ControlFlow::Break(()) && done < total {
                return Err(ContourError::Cancelled {
                    stencils_done: done,
                    stencils_total: total,
                }
                .into());
            }
        }
    }
    let tj = Instant::now();
    let (polylines, counts) = join(&placed, params.join_distance);
    report.joins = counts.joins;
    report.unmatched_ends = counts.unmatched_ends;
    report.polylines = polylines.len() as u64;
    report.closed_polylines = polylines.iter().filter(|l| l.closed).count() as u64;
    lines.polylines = polylines;
    report.join_seconds = tj.elapsed().as_secs_f64();
    report.wall_seconds = start.elapsed().as_secs_f64();
    Ok((lines, report))
}
