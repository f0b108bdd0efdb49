//! The marching stencil (paper §6) and the surface on one global lattice, in two passes.
//!
//! 1. **Seeds** ([`crate::seeds`]): stencils are built, tetrahedrized, marched and dropped one
//!    after another on each worker, in parallel; each gives the lattice cells where its
//!    linear sheets, projected onto `F = iso`, meet the surface.
//! 2. **Mesh** ([`crate::track`], [`crate::weld`]): each stencil's owned box is a *block* of
//!    lattice cells. From the seeds in its reach, a block follows the surface over the
//!    lattice and meshes the surface cells it owns; the blocks' meshes are welded by lattice
//!    edge, in block order, into one indexed mesh per isovalue, streamed to the [`Sink`].
//!
//! # Determinism
//! Both passes run in batches of consecutive ids; within a batch the workers take ids in any
//! order, but each id's output is computed by sequential code from its own data only, lands
//! in the slot of its id, and is merged (seeds: sorted; meshes: welded) in id order. The
//! points, faces, their order and their bytes therefore do not depend on the number of
//! threads (nor on the batch size).
//!
//! # Memory
//! A worker holds one stencil's tetrahedrization or one block's node values (in reused
//! workspaces); the driver holds one batch's output, the seed cells (8 bytes each, about
//! two per cell of the seeding lattice the surface crosses: cells of the lattice before
//! its refinement, which the blocks expand inside their reaches), the node values and
//! vertices the blocks share
//! ([`crate::shared`], about one layer of blocks' reaches) and the weld's index of one layer
//! of blocks.
//! The surface itself is not held unless the sink keeps it.

use crate::error::{ContourError, SinkError};
use crate::lattice::Lattice;
use crate::params::{ContourParams, THIN_SHARE};
use crate::report::ContourReport;
use crate::sampling::OwnedBox;
use crate::seeds::{seed_stencil, SeedScratch};
use crate::shared::OnceMap;
use crate::sink::{Sink, SurfaceInfo};
use crate::source::StencilSource;
use crate::track::{track_block, BlockOutput, CellRange, TrackJob, TrackScratch};
use crate::vertex::EdgeVertex;
use crate::weld::Welder;
use isoscatter_core::{Aabb, Normalization, Point3, ScalarField};
use isoscatter_mesh::MeshError;
use rayon::prelude::*;
use std::ops::{ControlFlow, Range};
use std::sync::Mutex;
use std::time::Instant;

/// How far the run has come, given to the progress callback after each batch. Both passes
/// count: the seeding's stencils, then the meshing's blocks (one per stencil), so that
/// `stencils_total` is twice the number of stencils.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    /// Stencils (first pass) plus blocks (second pass) done.
    pub stencils_done: usize,
    /// Twice the stencils.
    pub stencils_total: usize,
    /// Points emitted so far.
    pub points: u64,
}

/// The progress callback: return [`ControlFlow::Break`] to cancel the run.
pub type ProgressFn<'a> = dyn FnMut(&Progress) -> ControlFlow<()> + 'a;

/// Returns a workspace to its pool when a rayon job is done with it.
struct Pooled<'p, W> {
    item: Option<W>,
    pool: &'p Mutex<Vec<W>>,
}

impl<'p, W> Pooled<'p, W> {
    fn take(pool: &'p Mutex<Vec<W>>, make: impl FnOnce() -> W) -> Self {
        let item = pool
            .lock()
            .ok()
            .and_then(|mut p| p.pop())
            .unwrap_or_else(make);
        Self {
            item: Some(item),
            pool,
        }
    }
}

impl<W> Drop for Pooled<'_, W> {
    fn drop(&mut self) {
        if let (Some(w), Ok(mut pool)) = (self.item.take(), self.pool.lock()) {
            pool.push(w);
        }
    }
}

/// The lattice of a run: `params.spacing` over `params.domain` (or the covered box),
/// clipped to the covered box (where the stencils and the field live).
///
/// # Errors
/// [`ContourError::InvalidParameter`] when the lattice cannot be made.
pub fn run_lattice(params: &ContourParams, covered: &Aabb) -> Result<Lattice, ContourError> {
    let d = params.domain.unwrap_or(*covered);
    let min = Point3::from([0, 1, 2].map(|a| d.min[a].max(covered.min[a])));
    let max = Point3::from([0, 1, 2].map(|a| d.max[a].min(covered.max[a]).max(min[a])));
    Lattice::new(Aabb::new(min, max), params.spacing).map_err(|e| ContourError::InvalidParameter {
        name: "spacing",
        value: params.spacing,
        reason: match e {
            crate::lattice::LatticeError::Invalid => "a positive number over a finite domain",
            crate::lattice::LatticeError::TooFine { .. } => {
                "at most 1,048,574 lattice cells along each axis of the domain"
            }
        },
    })
}

/// The cells block `id` owns and the cells its tracking may reach.
fn block_cells(owned: &OwnedBox, lattice: &Lattice, reach: f64) -> (CellRange, CellRange) {
    let b = &owned.aabb;
    let o: CellRange = [0, 1, 2].map(|a| {
        let lo = lattice.first_at_or_after(a, b.min[a]);
        let hi = if owned.closed_max[a] {
            lattice.cells[a] as u32
        } else {
            lattice.first_at_or_after(a, b.max[a])
        };
        lo..hi.max(lo)
    });
    let r: CellRange = [0, 1, 2].map(|a| {
        let m = (reach * (b.max[a] - b.min[a]) / lattice.step[a])
            .ceil()
            .max(1.0);
        let m = m.min(lattice.cells[a] as f64) as u32;
        o[a].start.saturating_sub(m)..(o[a].end + m).min(lattice.cells[a] as u32)
    });
    (o, r)
}

/// Runs the marching stencil over `source` and meshes `field = iso` on the global lattice
/// for every isovalue: see the module docs. The points (the mesh's vertices, in the caller's
/// coordinates by `to_world`) and, when `params.mesh`, the faces go to `sink` in block order.
/// `progress` is called after each batch and may cancel.
///
/// # Errors
/// [`ContourError::InvalidParameter`] or [`ContourError::NonFiniteIsovalue`] before any work;
/// [`ContourError::Mesh`] for the first stencil (in id order) that could not be built;
/// [`ContourError::Sink`] when the sink fails; [`ContourError::Cancelled`] when `progress`
/// breaks. The sink's output up to the error is complete blocks only.
///
/// # Runtime
/// `O(S + C · E)` for `S` stencils (each gathered, and meshed only where its values straddle
/// an isovalue), `C` lattice cells tracked along the surface (about its area over the
/// spacing squared, per isovalue) and `E` the cost of a field evaluation; memory one batch of
/// blocks and the weld's index, not the surface.
pub fn run<S, F, K>(
    source: &S,
    field: &F,
    isovalues: &[f64],
    params: &ContourParams,
    to_world: &Normalization,
    sink: &mut K,
    progress: Option<&mut ProgressFn<'_>>,
) -> Result<ContourReport, ContourError>
where
    S: StencilSource + ?Sized,
    F: ScalarField + ?Sized,
    K: Sink + ?Sized,
{
    let start = Instant::now();
    params.validate()?;
    check_isovalues(isovalues)?;
    let total = source.len();
    sink.begin(&SurfaceInfo {
        isovalues: isovalues.to_vec(),
        stencils: total,
        mesh: params.mesh,
    })
    .map_err(|e| sink_err(0, e))?;
    let mut welder = Welder::new(isovalues.len(), params.mesh);
    let mut report = mesh_range(
        source,
        0..total,
        field,
        isovalues,
        params,
        to_world,
        &mut |out: &BlockOutput, forget: Option<u32>| {
            if let Some(z0) = forget {
                welder.forget_below(z0);
            }
            welder.push(out, sink)
        },
        progress,
        None,
        None,
    )?;
    sink.finish().map_err(|e| sink_err(total, e))?;
    finish_report(&mut report, &welder);
    report.wall_seconds = start.elapsed().as_secs_f64();
    Ok(report)
}

/// Adds the weld's counts to `report`.
pub fn finish_report(report: &mut ContourReport, welder: &Welder) {
    report.points_per_isovalue = welder.counts().iter().map(|&c| c as u64).collect();
    report.projected = report.points_per_isovalue.iter().sum();
    report.unconverged_vertices = welder.unconverged;
    report.boundary_edges = welder.boundary_edges;
    report.peak_weld_vertices = welder.peak_held as u64;
}

fn check_isovalues(isovalues: &[f64]) -> Result<(), ContourError> {
    if let Some((index, &value)) = isovalues.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(ContourError::NonFiniteIsovalue { index, value });
    }
    Ok(())
}

fn sink_err(stencils_done: usize, source: SinkError) -> ContourError {
    ContourError::Sink {
        stencils_done,
        source,
    }
}

/// The emit callback of [`mesh_range`]: a block's output, in block order, and the cell layer
/// below which no later block can use a vertex (when the blocks come in layer order).
pub type EmitFn<'a> = dyn FnMut(&BlockOutput, Option<u32>) -> Result<(), SinkError> + 'a;

/// How the parts of a distributed run agree between [`mesh_range`]'s two passes: every part
/// calls it once, with its counts (summed over all parts in place: the refinement is decided
/// from the whole run's) and whether its seeding failed; it returns whether any part failed.
/// Without it a part decides from its own counts, which for the whole range are the run's.
pub type AgreeFn<'a> = dyn FnMut(&mut [u64], bool) -> bool + 'a;

/// How the parts of a distributed run share their seeds between [`mesh_range`]'s
/// two passes: every part calls it once with the seeds of its own stencils (isovalue index,
/// key of the unrefined lattice cell) and gets, in the same vector, the whole run's (in any
/// order: the driver sorts and deduplicates them).
pub type ExchangeFn<'a> = dyn FnMut(&mut Vec<(u32, u64)>) + 'a;

/// The two passes for the blocks `blocks` of `source` (a part of its stencils, or all): the
/// seeds, then the lattice's refinement ([`ContourParams::max_refinement`], agreed by
/// `agree` in a distributed run), then the blocks' meshes, handed to `emit` in block order.
/// Returns the counts (without the weld's: see [`finish_report`]). A distributed run calls
/// it per rank, and welds on one rank.
///
/// Without `exchange` the first pass seeds the stencils within
/// [`StencilSource::neighbour_span`] of the range (the seeds its blocks' tracking may
/// reach). With it, the first pass seeds only the range's own stencils and `exchange`
/// gives it the other parts' seeds: with every part's, the whole run's seeds, those a
/// one-process run tracks from, and the field is evaluated only in the range's own
/// stencils and the cells their tracking reaches. The report's `seeds` counts the seeds
/// tracked from.
///
/// # Errors
/// As [`run`] (the sink's errors are `emit`'s); [`ContourError::OtherPart`] when `agree`
/// says another part failed.
///
/// # Runtime
/// As [`run`], for the blocks of the range and the stencils within `neighbour_span` of it.
#[allow(clippy::too_many_arguments)]
pub fn mesh_range<S, F>(
    source: &S,
    blocks: Range<usize>,
    field: &F,
    isovalues: &[f64],
    params: &ContourParams,
    to_world: &Normalization,
    emit: &mut EmitFn<'_>,
    mut progress: Option<&mut ProgressFn<'_>>,
    agree: Option<&mut AgreeFn<'_>>,
    exchange: Option<&mut ExchangeFn<'_>>,
) -> Result<ContourReport, ContourError>
where
    S: StencilSource + ?Sized,
    F: ScalarField + ?Sized,
{
    params.validate()?;
    check_isovalues(isovalues)?;
    let total = source.len();
    let mut report = ContourReport {
        points_per_isovalue: vec![0; isovalues.len()],
        ..ContourReport::default()
    };
    let Some(covered) = source.covered_box() else {
        return Ok(report);
    };
    let lattice = run_lattice(params, &covered)?;
    let blocks = blocks.start.min(total)..blocks.end.min(total);
    let span = if exchange.is_some() {
        0
    } else {
        source.neighbour_span()
    };
    let stencils = blocks.start.saturating_sub(span)..(blocks.end + span).min(total);
    let n_done = 2 * blocks.len();
    let batch = params.batch_size.max(1);

    // Pass 1: seeds.
    let t_seed = Instant::now();
    report.thin_samples = vec![0; params.max_refinement as usize + 1];
    let mut seeds: Vec<(u32, u64)> = Vec::new();
    let seeded = (|| -> Result<(), ContourError> {
        let pool: Mutex<Vec<(S::Workspace, SeedScratch)>> = Mutex::new(Vec::new());
        let mut seed_out: Vec<SeedOutput> = (0..batch.min(stencils.len().max(1)))
            .map(|_| SeedOutput::default())
            .collect();
        let mut at = stencils.start;
        while at < stencils.end {
            let n = batch.min(stencils.end - at);
            let base = at;
            seed_out[..n].par_iter_mut().enumerate().for_each_init(
                || Pooled::take(&pool, || (source.workspace(), SeedScratch::default())),
                |pooled, (slot, out)| {
                    let Some((ws, scratch)) = pooled.item.as_mut() else {
                        return;
                    };
                    out.clear(isovalues.len());
                    let id = base + slot;
                    let t0 = Instant::now();
                    match source.build(id, ws, isovalues) {
                        Ok(None) => {
                            out.report.stencils = 1;
                            out.report.stencils_skipped = 1;
                            out.report.build_seconds = t0.elapsed().as_secs_f64();
                        }
                        Ok(Some(view)) => {
                            let t1 = Instant::now();
                            seed_stencil(
                                &view,
                                field,
                                isovalues,
                                params,
                                &covered,
                                &lattice,
                                scratch,
                                &mut out.seeds,
                                &mut out.report,
                            );
                            out.report.build_seconds = (t1 - t0).as_secs_f64();
                            out.report.contour_seconds = t1.elapsed().as_secs_f64();
                        }
                        Err(e) => out.error = Some(e),
                    }
                },
            );
            for (slot, out) in seed_out[..n].iter_mut().enumerate() {
                if let Some(e) = out.error.take() {
                    return Err(e.into());
                }
                let id = base + slot;
                // Only the range's own stencils count (a neighbour's are another part's).
                if blocks.contains(&id) {
                    report.merge_stencil(&out.report);
                }
                seeds.extend_from_slice(&out.seeds);
            }
            at += n;
            let done = (at - stencils.start) * blocks.len() / stencils.len().max(1);
            tick(&mut progress, done, n_done, 0)?;
        }
        Ok(())
    })();

    // The refinement, from the whole run's thin samples.
    let mut counts = report.thin_samples.clone();
    counts.push(report.projected_samples);
    if let Some(agree) = agree {
        let other_failed = agree(&mut counts, seeded.is_err());
        seeded?;
        if other_failed {
            return Err(ContourError::OtherPart);
        }
    } else {
        seeded?;
    }
    if let Some(exchange) = exchange {
        exchange(&mut seeds);
    }
    let projected = counts.pop().unwrap_or(0);
    let r = (0..counts.len())
        .find(|&r| counts[r] as f64 <= THIN_SHARE * projected as f64)
        .unwrap_or(counts.len().saturating_sub(1)) as u32;
    let lattice = if r > 0 {
        lattice
            .refined(r)
            .map_err(|_| ContourError::InvalidParameter {
                name: "max_refinement",
                value: r as f64,
                reason: "a refined lattice of at most 1,048,574 cells along each axis",
            })?
    } else {
        lattice
    };
    report.refinement = r;
    report.lattice_cells = lattice.cells;
    report.lattice_step = lattice.max_step();
    // The seed cells stay cells of the seeding lattice: each stands for its `k³` refined
    // cells, which the blocks expand inside their reaches (held expanded, they were 64 times
    // as many keys at `r = 2`: 67 MB for 1 M uniform points).
    let mut per_iso: Vec<Vec<u64>> = vec![Vec::new(); isovalues.len()];
    let k = 1u32 << r;
    for (ii, c) in seeds.drain(..) {
        per_iso[ii as usize].push(c);
    }
    drop(seeds);
    for s in &mut per_iso {
        s.par_sort_unstable();
        s.dedup();
        s.shrink_to_fit();
        report.seeds += s.len() as u64 * u64::from(k).pow(3);
    }
    report.seed_seconds = t_seed.elapsed().as_secs_f64();

    // Pass 2: blocks.
    let t_mesh = Instant::now();
    let trust = params.trust.map(|k| move |p: &Point3| source.trusted(p, k));
    let mut done = n_done / 2;
    let layout: Vec<(CellRange, CellRange)> = blocks
        .clone()
        .map(|id| {
            block_cells(
                &OwnedBox::new(source.owned_box(id), &covered),
                &lattice,
                params.reach,
            )
        })
        .collect();
    let layered = layout
        .windows(2)
        .all(|w| w[0].0[2].start <= w[1].0[2].start);
    // The node values and vertices shared between the blocks, and, from each block on, the
    // lowest cell layer any block from there on reaches (nodes) or owns (vertices): below
    // them, nothing can be needed again.
    let mut shared_nodes = OnceMap::<f64>::nodes();
    let mut shared_vertices: Vec<OnceMap<EdgeVertex>> =
        isovalues.iter().map(|_| OnceMap::edges()).collect();
    let mut lowest: Vec<(u32, u32)> = vec![(u32::MAX, u32::MAX); layout.len() + 1];
    for i in (0..layout.len()).rev() {
        let (o, r) = &layout[i];
        lowest[i] = (
            lowest[i + 1].0.min(r[2].start),
            lowest[i + 1].1.min(o[2].start),
        );
    }
    let tpool: Mutex<Vec<TrackScratch>> = Mutex::new(Vec::new());
    let mut outs: Vec<BlockOutput> = (0..batch.min(blocks.len().max(1)))
        .map(|_| BlockOutput::default())
        .collect();
    let mut points = 0u64;
    let mut at = blocks.start;
    while at < blocks.end {
        let n = batch.min(blocks.end - at);
        let base = at;
        if layered {
            let (nodes_z, edges_z) = lowest[at - blocks.start];
            shared_nodes.forget_below(nodes_z);
            for m in &mut shared_vertices {
                m.forget_below(edges_z);
            }
        }
        let job = TrackJob {
            field,
            lattice: &lattice,
            isovalues,
            seeds: &per_iso,
            seed_step: k,
            tolerance: params.tolerance,
            to_world,
            trusted: trust
                .as_ref()
                .map(|t| t as &(dyn Fn(&Point3) -> bool + Sync)),
            nodes: Some(&shared_nodes),
            vertices: &shared_vertices,
        };
        outs[..n].par_iter_mut().enumerate().for_each_init(
            || Pooled::take(&tpool, TrackScratch::default),
            |pooled, (slot, out)| {
                let Some(scratch) = pooled.item.as_mut() else {
                    return;
                };
                let id = base + slot;
                let (owned, reach) = &layout[id - blocks.start];
                let t0 = Instant::now();
                track_block(&job, id, owned, reach, scratch, out);
                out.seconds = t0.elapsed().as_secs_f64();
            },
        );
        for (slot, out) in outs[..n].iter().enumerate() {
            let id = base + slot;
            let forget = layered.then(|| layout[id - blocks.start].0[2].start);
            emit(out, forget).map_err(|e| sink_err(id, e))?;
            report.merge_block(out);
            points += out.vertices.len() as u64;
        }
        at += n;
        done += n;
        tick(&mut progress, done, n_done, points)?;
    }
    report.mesh_seconds = t_mesh.elapsed().as_secs_f64();
    Ok(report)
}

fn tick(
    progress: &mut Option<&mut ProgressFn<'_>>,
    done: usize,
    total: usize,
    points: u64,
) -> Result<(), ContourError> {
    if let Some(cb) = progress.as_deref_mut() {
        let p = Progress {
            stencils_done: done,
            stencils_total: total,
            points,
        };
        if cb(&p).is_break() && done < total {
            return Err(ContourError::Cancelled {
                stencils_done: done,
                stencils_total: total,
            });
        }
    }
    Ok(())
}

/// One stencil's seeds (reused across batches).
#[derive(Debug, Default)]
struct SeedOutput {
    seeds: Vec<(u32, u64)>,
    report: ContourReport,
    error: Option<MeshError>,
}

impl SeedOutput {
    fn clear(&mut self, n_iso: usize) {
        self.seeds.clear();
        self.report = ContourReport {
            points_per_isovalue: vec![0; n_iso],
            ..ContourReport::default()
        };
        self.error = None;
    }
}
