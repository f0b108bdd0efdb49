//! Distributed extraction over MPI (feature `mpi`): the same surface, byte for byte, from
//! `P` processes of the caller's MPI job.
//!
//! # How it runs
//! [`extract_into`] takes the host's communicator (it duplicates it, and never initializes or
//! finalizes MPI: a simulation code calls it between its time steps). Every rank
//! 1. checks that the launcher started as many processes as MPI's world holds
//!    ([`launcher::check_launcher_size`]) and that every rank was given the same input
//!    (fingerprints of the data, isovalues and parameters, compared in one all-gather);
//! 2. replicates the preprocessing: normalization, octree, binning grid, the MPU interpolant
//!    and the regularization. They are deterministic, so every rank holds the same ones;
//! 3. estimates the cost of its share of the stencils ([`partition::estimate_costs`]),
//!    all-gathers the estimates, and cuts the stencil ids into `P` contiguous ranges of equal
//!    estimated cost ([`partition::balanced_ranges`]);
//! 4. contours its range with the one-machine driver ([`isoscatter_contour::run`], rayon
//!    inside) over a [`StencilRange`], which keeps the whole grid's covered box so that each
//!    stencil's points are those of a one-process run, bit for bit;
//! 5. sends its output to rank 0 in rank order ([`wire`]): rank 0 streams its own range
//!    straight into the caller's sink, then replays every other rank's, chunk by chunk.
//!
//! The sink on rank 0 thus receives the same points and triangles, in the same order, as
//! [`crate::extract_into`] gives it on one machine: a file written from it is
//! byte-identical (tested with the PLY writer of `isoscatter extract` at 1, 2 and 3 ranks).
//!
//! After each phase the ranks agree on whether any failed (one all-reduce), so an error on
//! one rank becomes an error on all ([`DistributedError::OtherRank`]) instead of a hang; a
//! panic on any rank aborts the job ([`launcher::AbortOnPanic`], installed for the call).
//!
//! # What each rank holds
//! The whole data, its unit-cube copy, the octree, the binning grid, the interpolant (local
//! RBFs) and the regularization's values: as much memory as a one-process run's
//! preprocessing (see `docs/DISTRIBUTED.md` for the numbers and for what a partitioned
//! version would hold), plus its own output until it is sent (60 bytes a point). Rank 0 holds
//! one chunk of another rank's output at a time ([`wire::CHUNK_BYTES`]).
//!
//! # Threads
//! MPI is called only from the calling thread; rayon's workers never call it. Initialize MPI
//! with at least `Threading::Funneled` (or `Serialized` if the call is not made from the
//! thread that initialized MPI).
//!
//! # Example
//! ```no_run
//! use isoscatter::{core::datasets, distributed, Params, Surface};
//! let universe = mpi::initialize_with_threading(mpi::Threading::Funneled).unwrap().0;
//! let world = universe.world();
//! let data = datasets::buckyball::generate(1);
//! let mut surface = Surface::new(); // filled on rank 0 only
//! let out = distributed::extract_into(&world, &data, &[datasets::buckyball::ISOVALUE],
//!     &Params::default(), &mut surface, Default::default())?;
//! println!("{} points", out.report.contour.projected); // on every rank
//! # Ok::<(), isoscatter::distributed::DistributedError>(())
//! ```

mod comm;
pub mod cpu;
mod error;
mod hash;
pub mod launcher;
pub mod partition;
mod range;
mod report;
pub mod wire;

pub use error::DistributedError;
pub use range::StencilRange;
pub use report::{DistributedReport, RankStats};

use crate::pipeline::{contour_params, range_messages, Options, Prepared};
use crate::report::{Report, Timings};
use crate::Error;
use isoscatter_contour::{run, ContourError, Sink, SinkError, Surface, SurfaceInfo};
use isoscatter_contour::{SurfacePoint, Triangle};
use isoscatter_core::{Params, ScatteredData};
use isoscatter_interp::MpuField;
use isoscatter_mesh::stencil::Stencils;
use mpi::topology::{Communicator, SimpleCommunicator};
use mpi::traits::*;
use std::time::Instant;

/// The write status codes of the root (sent with the stats).
const WRITE_OK: u64 = 0;
const WRITE_FAILED: u64 = 1;

/// As [`crate::extract`] on every rank of `comm`: the surface on rank 0 (`None` elsewhere)
/// and the report on every rank.
///
/// # Errors
/// As [`extract_into`].
pub fn extract<C: Communicator>(
    comm: &C,
    data: &ScatteredData,
    isovalues: &[f64],
    params: &Params,
) -> Result<(Option<Surface>, DistributedReport), DistributedError> {
    let mut surface = Surface::new();
    let report = extract_into(
        comm,
        data,
        isovalues,
        params,
        &mut surface,
        Options::default(),
    )?;
    let root = comm.rank() == 0;
    Ok((root.then_some(surface), report))
}

/// As [`crate::extract_into`], run by every rank of `comm` together (a collective call: every
/// rank calls it with the same data, isovalues, parameters and options). `sink` is used on
/// rank 0 only, and receives exactly what [`crate::extract_into`] would send it on one
/// machine; the other ranks' sinks are not touched. `options.progress` sees each rank's own
/// range of stencils; a cancellation on any rank ends the run with an error on every rank
/// (the others once their own range is done).
///
/// # Errors
/// - [`DistributedError::LauncherMismatch`] or [`DistributedError::InputMismatch`] before
///   any work;
/// - [`DistributedError::Pipeline`] on the rank where a stage failed (the errors of
///   [`crate::extract_into`], the root's sink included), and
///   [`DistributedError::OtherRank`] on the others;
/// - [`DistributedError::Protocol`] if a rank's output cannot be decoded on rank 0.
pub fn extract_into<C: Communicator, S: Sink + ?Sized>(
    comm: &C,
    data: &ScatteredData,
    isovalues: &[f64],
    params: &Params,
    sink: &mut S,
    options: Options<'_>,
) -> Result<DistributedReport, DistributedError> {
    let t_start = Instant::now();
    let _abort = launcher::AbortOnPanic::install();
    launcher::check_launcher_size()?;
    let comm = comm.duplicate();
    let rank = comm.rank() as usize;
    let size = comm.size() as usize;
    let mut stats = RankStats {
        rank,
        ..RankStats::default()
    };
    let pipeline = |e: Error| DistributedError::Pipeline { rank, source: e };

    // 1. the same input everywhere
    let prints = [
        hash::data_fingerprint(data),
        hash::f64s_fingerprint(isovalues),
        hash::text_fingerprint(&format!(
            "{params:?} {:?} {}",
            options.contour, options.triangles
        )),
    ];
    let all = comm::all_gather_u64s(&comm, &prints);
    stats.bytes_sent += 24 * (size as u64 - 1);
    stats.bytes_received += 24 * (size as u64 - 1);
    for (r, p) in all.iter().enumerate().skip(1) {
        if let Some(k) = (0..3).find(|&k| p.get(k) != all[0].get(k)) {
            return Err(DistributedError::InputMismatch {
                rank: r,
                what: ["data", "isovalues", "parameters"][k],
            });
        }
    }

    // 2. the replicated preprocessing
    let cpu0 = cpu::process_cpu_seconds();
    let t = Instant::now();
    let pre = params
        .validate()
        .map_err(Error::from)
        .and_then(|()| Prepared::new(data, params));
    let Prepared {
        norm,
        unit,
        tree,
        grid,
        ..
    } = agree(&comm, "preprocessing", pre.map_err(pipeline))?;
    stats.timings.octree = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let field = MpuField::from_octree(&tree, data.values(), params, &options.interpolant)
        .map_err(Error::from);
    let field = agree(&comm, "preprocessing", field.map_err(pipeline))?;
    stats.timings.local_rbf = t.elapsed().as_secs_f64();
    let local_rbfs = field.stats().local_count;
    let kernel = format!("{:?}", field.stats().kernel);
    let t = Instant::now();
    let stencils = Stencils::new(&grid, &unit, data.values(), &field, params.stencil_width)
        .map_err(Error::from);
    let stencils = agree(&comm, "preprocessing", stencils.map_err(pipeline))?;
    stats.timings.regularization = t.elapsed().as_secs_f64();
    stats.timings.preprocess =
        stats.timings.octree + stats.timings.local_rbf + stats.timings.regularization;
    let cp = contour_params(&grid, data, params, options.contour, options.triangles);
    let messages = range_messages(data, isovalues);

    // 3. the partition
    let cpu1 = cpu::process_cpu_seconds();
    stats.preprocess_cpu_seconds = cpu1 - cpu0;
    let t_iso = Instant::now();
    let total = stencils.len();
    let mine = partition::even_ranges(total, size)[rank].clone();
    let costs =
        partition::estimate_costs(&stencils, mine, isovalues).map_err(|e| pipeline(Error::Mesh(e)));
    let costs = agree(&comm, "preprocessing", costs)?;
    let all_costs: Vec<u64> = comm::all_gather_u64s(&comm, &costs).concat();
    stats.bytes_sent += 8 * costs.len() as u64 * (size as u64 - 1);
    stats.bytes_received += 8 * (all_costs.len() - costs.len()) as u64;
    let ranges = partition::balanced_ranges(&all_costs, size);
    stats.stencils = ranges[rank].clone();
    stats.estimated_cost = all_costs[stats.stencils.clone()].iter().sum();
    stats.estimate_seconds = t_iso.elapsed().as_secs_f64();

    // 4. this rank's stencils
    let source = StencilRange::new(&stencils, stats.stencils.clone());
    let info = SurfaceInfo {
        isovalues: isovalues.to_vec(),
        stencils: total,
        triangles: cp.triangles,
    };
    let mut encoded = wire::EncodingSink::new();
    let contour = if rank == 0 {
        let mut root = RootSink { inner: sink, info };
        run(
            &source,
            &field,
            isovalues,
            &cp,
            &norm,
            &mut root,
            options.progress,
        )
    } else {
        run(
            &source,
            &field,
            isovalues,
            &cp,
            &norm,
            &mut encoded,
            options.progress,
        )
    };
    stats.contour = agree(&comm, "contouring", contour.map_err(|e| pipeline(e.into())))?;

    // 5. the gather to rank 0, in rank order
    let cpu2 = cpu::process_cpu_seconds();
    stats.contour_cpu_seconds = cpu2 - cpu1;
    let t = Instant::now();
    let mut write: Result<(), DistributedError> = Ok(());
    if rank == 0 {
        let (mut pb, mut tb) = (Vec::<SurfacePoint>::new(), Vec::<Triangle>::new());
        for (r, range) in ranges.iter().enumerate().skip(1) {
            let from = comm.process_at_rank(r as i32);
            let (chunks, _) = from.receive::<u64>();
            stats.bytes_received += 8;
            for _ in 0..chunks {
                let (chunk, _) = from.receive_vec::<u8>();
                stats.bytes_received += chunk.len() as u64;
                if write.is_err() {
                    continue; // drain: the sender must not be left waiting
                }
                write = wire::replay(&chunk, sink, &mut pb, &mut tb).map_err(|e| match e {
                    wire::ReplayError::Decode(d) => DistributedError::Protocol {
                        from: r,
                        to: 0,
                        reason: d.reason(),
                    },
                    wire::ReplayError::Sink(s) => sink_error(rank, range.start, s),
                });
            }
        }
        if write.is_ok() {
            write = sink.finish().map_err(|s| sink_error(rank, total, s));
        }
    } else {
        let chunks = encoded.into_chunks();
        let to = comm.process_at_rank(0);
        to.send(&(chunks.len() as u64));
        stats.bytes_sent += 8;
        for c in &chunks {
            to.send(&c[..]);
            stats.bytes_sent += c.len() as u64;
        }
    }
    stats.gather_seconds = t.elapsed().as_secs_f64();
    stats.gather_cpu_seconds = cpu::process_cpu_seconds() - cpu2;
    stats.timings.isosurface = t_iso.elapsed().as_secs_f64();
    stats.timings.total = t_start.elapsed().as_secs_f64();

    // 6. the stats, and the root's write status, to everyone
    let status = if write.is_ok() {
        WRITE_OK
    } else {
        WRITE_FAILED
    };
    let words = report::encode(&stats, status);
    let all = comm::all_gather_u64s(&comm, &words);
    let mut ranks = Vec::with_capacity(size);
    let mut root_status = WRITE_OK;
    for (r, w) in all.iter().enumerate() {
        let (mut s, st) = report::decode(w).ok_or(DistributedError::Protocol {
            from: r,
            to: rank,
            reason: "malformed stats",
        })?;
        if r == 0 {
            root_status = st;
        }
        let n = w.len() as u64 * 8;
        if r == rank {
            s.bytes_sent += n * (size as u64 - 1);
            s.bytes_received += all.iter().map(|w| w.len() as u64 * 8).sum::<u64>() - n;
        }
        ranks.push(s);
    }
    write?;
    if root_status != WRITE_OK {
        return Err(DistributedError::OtherRank {
            rank: 0,
            phase: "writing",
        });
    }
    let mut contour = isoscatter_contour::ContourReport {
        points_per_isovalue: vec![0; isovalues.len()],
        ..Default::default()
    };
    let mut timings = Timings::default();
    for s in &ranks {
        report::merge_contour(&mut contour, &s.contour);
        report::max_timings(&mut timings, &s.timings);
    }
    let report = Report {
        timings,
        data_points: data.len(),
        duplicates_merged: data.duplicates().merged,
        local_rbfs,
        kernel,
        empty_cells: grid.interior_empty_count(),
        regularization_evaluations: stencils.regularization().evaluations(),
        binning_level: grid.level(),
        median_level: grid.median_level(),
        grid_dims: grid.dims(),
        cell_size: grid.cell_size(),
        spacing: cp.spacing,
        tolerance: cp.tolerance,
        isovalues: isovalues.to_vec(),
        contour,
        messages,
    };
    Ok(DistributedReport { report, ranks })
}

fn sink_error(rank: usize, stencils_done: usize, source: SinkError) -> DistributedError {
    DistributedError::Pipeline {
        rank,
        source: Error::Contour(ContourError::Sink {
            stencils_done,
            source,
        }),
    }
}

/// `local` if every rank succeeded; else this rank's own error, or which rank failed.
fn agree<T>(
    comm: &SimpleCommunicator,
    phase: &'static str,
    local: Result<T, DistributedError>,
) -> Result<T, DistributedError> {
    let first = comm::first_failure(comm, local.is_err());
    match (local, first) {
        (Err(e), _) => Err(e),
        (Ok(_), Some(rank)) => Err(DistributedError::OtherRank { rank, phase }),
        (Ok(v), None) => Ok(v),
    }
}

/// Rank 0's view of the caller's sink during its own range: `begin` announces the whole run,
/// `finish` waits for the other ranks' output.
struct RootSink<'s, S: Sink + ?Sized> {
    inner: &'s mut S,
    info: SurfaceInfo,
}

impl<S: Sink + ?Sized> Sink for RootSink<'_, S> {
    fn begin(&mut self, _local: &SurfaceInfo) -> Result<(), SinkError> {
        self.inner.begin(&self.info)
    }
    fn points(&mut self, points: &[SurfacePoint]) -> Result<(), SinkError> {
        self.inner.points(points)
    }
    fn triangles(&mut self, triangles: &[Triangle]) -> Result<(), SinkError> {
        self.inner.triangles(triangles)
    }
    fn finish(&mut self) -> Result<(), SinkError> {
        Ok(())
    }
}
