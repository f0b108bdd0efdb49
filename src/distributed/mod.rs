//! Distributed extraction over MPI (feature `mpi`): the same surface, byte for byte, from
//! `P` processes of the caller's MPI job.
//!
//! # How it runs
//! [`extract_into`] takes the host's communicator (it duplicates it, and never initializes or
//! finalizes MPI: a simulation code calls it between its time steps). Every rank
//! 1. checks that the launcher started as many processes as MPI's world holds
//!    ([`launcher::check_launcher_size`]) and that every rank was given the same input
//!    (fingerprints of the data, isovalues and parameters, compared in one all-gather);
//! 2. replicates the cheap preprocessing: normalization, octree, binning grid;
//! 3. cuts the stencil ids into `P` contiguous ranges of equal cost, from the grid and the
//!    data's values alone (points, and the cells the isosurface may cross:
//!    [`partition::costs`], [`partition::balanced_ranges`]), and takes its
//!    range's region of the domain ([`region::regions`]: the union of its stencils' windows,
//!    a staircase of at most five boxes, grown on each side by [`region::margin`], as far as
//!    its contouring may ask for values beyond its blocks, or by less: [`FirstMargin`]);
//! 4. builds only its region's part of the MPU interpolant
//!    ([`MpuField::from_octree_in_region`]: the nodes whose spheres may reach the region,
//!    placed by the same queries as the whole field's, so every value inside it is the
//!    whole field's, bit for bit), with the whole field's kernel (the smallest Hardy constant
//!    all-reduced) and the whole run's node counts (summed over the ranks' owned nodes); a
//!    value asked outside the region is never computed but counted ([`guard::Guarded`]), and a
//!    run that asked for one is an error, never another surface;
//! 5. contours its range with the one-machine driver's two passes, [`mesh_range`] with a
//!    seed exchange (rayon inside): it seeds its own stencils, all-gathers the seeds
//!    (12 bytes a seed) so that it tracks from the whole run's, and meshes its own
//!    blocks on the one global lattice, each block's vertices and faces bit for bit those of
//!    a one-process run. With a thinner first margin, where a seed of the first pass asked
//!    for a value beyond its rank's region (the agreement between the passes says so, before
//!    any block is emitted), every rank goes back to 3. with the margin every value needs
//!    ([`DistributedReport::restarted`]);
//! 6. hands its blocks to rank 0, in block order: rank 0 welds its own straight into the
//!    caller's sink while it computes them, then receives every other rank's ([`wire`]:
//!    vertices keyed by lattice edge, faces, exact bits) in rank order, chunk by chunk, and
//!    welds them into the same [`Welder`].
//!
//! Rank 0's sink thus receives the same points and faces, in the same order, as
//! [`crate::extract_into`] gives it on one machine (the weld sees the same blocks in the same
//! order): a file written from it is byte-identical (tested with the PLY writer of
//! `isoscatter extract`, points and meshes, at 1, 2 and 3 ranks).
//!
//! After each phase the ranks agree on whether any failed (one all-reduce), so an error on
//! one rank becomes an error on all ([`DistributedError::OtherRank`]) instead of a hang; a
//! panic on any rank aborts the job ([`launcher::AbortOnPanic`], installed for the call).
//!
//! # What each rank holds
//! With [`extract_share_into`] (each rank passes its own share), no rank holds the whole
//! data or the whole octree: a rank holds its share, the points of its Morton cells after
//! the plan's redistribution, the points of its stencil windows, those of the balls of its
//! region's interpolation nodes (in its part's point table) and its part of the
//! interpolant. What every rank holds whole is the placement's node list (48 bytes a node)
//! and the binning grid's per-cell arrays: counts and list starts (4 bytes a cell each,
//! though only its windows' cells list points) and the regularization's filler values (8
//! bytes an empty cell). `shares_run.rs` says how, `docs/DISTRIBUTED.md` what it measures. The rest of this
//! section is [`extract_into`]'s, where every rank is given the whole data.
//!
//! With [`extract_into`]: the whole data and the binning grid, replicated, and the octree until its part of the
//! interpolant is placed (the part's build frees it, and the unit-cube copy of the positions
//! is made again only for the stencils); its region's part of the interpolant (on the head
//! set at 2 ranks, about 65 % of the whole field's nodes each: `docs/DISTRIBUTED.md`), whose
//! fits it computes for the nodes it owns and receives for the others; the
//! whole run's seed cells; and its own blocks' output until it is sent
//! ([`wire::VERTEX_BYTES`] a block vertex, [`wire::FACE_BYTES`] a face when the run asks for
//! a mesh): one open chunk ([`wire::CHUNK_BYTES`]) in memory, the closed ones in an unnamed
//! temporary file ([`spool`]). Rank 0 holds the weld's index (about one layer of blocks) and
//! one chunk of another rank's output at a time: never the whole surface.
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
pub mod guard;
mod hash;
pub mod launcher;
mod options;
mod part;
pub mod partition;
mod placement;
mod plan;
pub mod region;
mod report;
mod share;
mod shares_run;
pub mod spool;
mod windows;
pub mod wire;

pub use error::DistributedError;
pub use options::{DistributedOptions, FirstMargin};
pub use part::{build_run_part, build_share_part, SharePart};
pub use placement::{place_shares, SharePlacement};
pub use plan::{plan_shares, SharePlan, SPLIT_LEVEL};
pub use report::{DistributedReport, RankStats};
pub use share::{extract_share_into, Share};
pub use windows::{window_cells, window_points, WindowPoints};

use crate::pipeline::{range_messages, resolution_message, Options, Prepared};
use crate::report::{Report, Timings};
use crate::Error;
use isoscatter_contour::BlockOutput;
use isoscatter_contour::{finish_report, mesh_range, ContourError, ContourReport, StencilSource};
use isoscatter_contour::{Sink, SinkError, Surface, SurfaceInfo, Welder};
use isoscatter_core::{Params, ScatteredData};
use isoscatter_interp::MpuField;
use isoscatter_mesh::{StencilPlan, Stencils};
use mpi::collective::SystemOperation;
use mpi::topology::{Communicator, SimpleCommunicator};
use report::{WeldCounts, WeldShare};
use std::ops::Range;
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
/// range of blocks (both passes: [`isoscatter_contour::Progress`]); a cancellation on any
/// rank ends the run with an error on every rank (the others once their own range is done).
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
    extract_into_with(
        comm,
        data,
        isovalues,
        params,
        sink,
        options,
        DistributedOptions::default(),
    )
}

/// As [`extract_into`], with the options of the distribution.
///
/// # Errors
/// As [`extract_into`].
#[allow(clippy::too_many_arguments)]
pub fn extract_into_with<C: Communicator, S: Sink + ?Sized>(
    comm: &C,
    data: &ScatteredData,
    isovalues: &[f64],
    params: &Params,
    sink: &mut S,
    options: Options<'_>,
    distributed: DistributedOptions,
) -> Result<DistributedReport, DistributedError> {
    let _abort = launcher::AbortOnPanic::install();
    launcher::check_launcher_size()?;
    extract_into_inner(
        &comm.duplicate(),
        Input::Whole(data),
        isovalues,
        params,
        sink,
        options,
        distributed,
        (0, 0),
    )
}

/// The input of a run: the whole data on every rank, or each rank's share.
#[derive(Clone, Copy)]
enum Input<'a> {
    Whole(&'a ScatteredData),
    Shares(Share<'a>),
}

/// [`extract_into_with`] on `comm`, the caller's communicator duplicated (after the launcher's
/// check, with the abort hook installed), of `input`, its rank's statistics starting from
/// `moved`: the bytes it sent and received before.
#[allow(clippy::too_many_arguments)]
fn extract_into_inner<S: Sink + ?Sized>(
    comm: &SimpleCommunicator,
    input: Input<'_>,
    isovalues: &[f64],
    params: &Params,
    sink: &mut S,
    mut options: Options<'_>,
    distributed: DistributedOptions,
    moved: (u64, u64),
) -> Result<DistributedReport, DistributedError> {
    let t_start = Instant::now();
    let rank = comm.rank() as usize;
    let size = comm.size() as usize;
    let mut stats = RankStats {
        rank,
        bytes_sent: moved.0,
        bytes_received: moved.1,
        ..RankStats::default()
    };

    // 1. the same input everywhere
    // (each rank's share differs: the plan compares the isovalues and parameters too)
    let prints = [
        match input {
            Input::Whole(data) => hash::data_fingerprint(data),
            Input::Shares(_) => 0,
        },
        hash::f64s_fingerprint(isovalues),
        hash::text_fingerprint(&format!(
            "{params:?} {:?} {} {distributed:?}",
            options.contour, options.mesh
        )),
    ];
    let all = comm::all_gather_u64s(comm, &prints);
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

    // 2.-7., with the first margin, and once more with the safe one where a seed of the
    // first asked beyond it
    let mut began = false;
    let cpu0 = cpu::process_cpu_seconds();
    let mut margin = distributed.first_margin;
    let mut restarted = false;
    loop {
        let times = (t_start, cpu0);
        let done = match input {
            Input::Whole(data) => attempt(
                comm,
                data,
                isovalues,
                params,
                sink,
                &mut options,
                &mut stats,
                times,
                margin,
                &mut began,
            )?,
            Input::Shares(share) => shares_run::attempt_shares(
                comm,
                share,
                isovalues,
                params,
                sink,
                &mut options,
                &mut stats,
                times,
                margin,
                &mut began,
            )?,
        };
        match done {
            Some(mut out) => {
                out.restarted = restarted;
                if restarted {
                    out.report.messages.push(
                        "a seed of the first pass asked for a value beyond a rank's first \
                         margin: the ranks built their parts of the interpolant again with the \
                         margin every value of the contouring needs"
                            .into(),
                    );
                }
                return Ok(out);
            }
            None => {
                margin = FirstMargin::Safe;
                restarted = true;
            }
        }
    }
}

/// Steps 2-7 of [`extract_into_with`] with the regions grown by `first`: `Ok(None)` when
/// (`first` not [`FirstMargin::Safe`]) a seed of the first pass asked for a
/// value outside a rank's region (every rank then returns `None`, before any block reaches
/// the sink) and no rank failed, to be run again with `Safe`. `began`: whether the root's
/// sink has begun; `t_start` and `cpu0`: the run's start (wall clock and process CPU), so
/// that a second attempt's `total` and CPU seconds include the first's (its stage timings
/// are its own).
#[allow(clippy::too_many_arguments)]
fn attempt<S: Sink + ?Sized>(
    comm: &SimpleCommunicator,
    data: &ScatteredData,
    isovalues: &[f64],
    params: &Params,
    sink: &mut S,
    options: &mut Options<'_>,
    stats: &mut RankStats,
    (t_start, cpu0): (Instant, f64),
    first: FirstMargin,
    began: &mut bool,
) -> Result<Option<DistributedReport>, DistributedError> {
    let rank = comm.rank() as usize;
    let size = comm.size() as usize;
    let pipeline = |e: Error| DistributedError::Pipeline { rank, source: e };
    // 2. the replicated preprocessing: normalization, octree, binning grid
    let t = Instant::now();
    let pre = params
        .validate()
        .map_err(Error::from)
        .and_then(|()| Prepared::new(data, params));
    let mut pre = agree(comm, "preprocessing", pre.map_err(pipeline))?;
    let tree = pre.take_tree();
    let (grid, norm) = (&pre.grid, pre.norm);
    stats.timings.octree = t.elapsed().as_secs_f64();

    // 3. the partition, from the grid and the data's values: contiguous ranges of stencils
    //    of equal cost (points, and cells the isosurface may cross), and each rank's region
    let t_part = Instant::now();
    let plan = StencilPlan::new(grid, params.stencil_width);
    let all_costs = partition::costs(grid, &plan, data.values(), isovalues);
    let ranges = partition::balanced_ranges(&all_costs, size);
    let cp = pre.contour_params(data, params, options.contour.clone(), options.mesh);
    let cell = grid.cell_size();
    let side = region::window_side(params.stencil_width, cell);
    let margin = region::first_margin(first, &cp, cell, side);
    let regions = region::regions(grid, &plan, &ranges, margin);
    let mine = regions[rank].clone();
    stats.stencils = ranges[rank].clone();
    stats.estimated_cost = all_costs[stats.stencils.clone()].iter().sum();
    drop(all_costs);
    stats.estimate_seconds = t_part.elapsed().as_secs_f64();

    // 4. this rank's part of the interpolant, with the whole field's kernel
    let t = Instant::now();
    // Each rank fits only the nodes it owns, and takes the fits of the others it holds from
    // their owners: a fit depends only on its node's points and values (same bits).
    let own_here = |c: &[f64; 3]| mine.owns(c);
    let field = MpuField::from_octree_in_region_sharing(
        tree,
        data.values(),
        params,
        &options.interpolant,
        options.fit_progress.as_deref_mut(),
        &mine,
        &own_here,
    )
    .map_err(Error::from);
    let mut field = agree(comm, "preprocessing", field.map_err(pipeline))?;
    let outgoing: Vec<Vec<u64>> = (0..size)
        .map(|q| {
            if q == rank {
                Vec::new()
            } else {
                field.export_fits(|c, r| mine.owns(c) && regions[q].holds_node(c, r))
            }
        })
        .collect();
    let incoming = comm::exchange_u64s(comm, &outgoing);
    stats.bytes_sent += 8 * outgoing.iter().map(|w| w.len() as u64).sum::<u64>();
    stats.bytes_received += 8 * incoming.iter().map(|w| w.len() as u64).sum::<u64>();
    drop(outgoing);
    let mut imported = Ok(());
    for (q, words) in incoming.iter().enumerate().filter(|&(q, _)| q != rank) {
        if let Err(reason) = field.import_fits(|c, _| regions[q].owns(c), words) {
            imported = Err(DistributedError::Protocol {
                from: q,
                to: rank,
                reason,
            });
            break;
        }
    }
    drop(incoming);
    if imported.is_ok() && field.pending_fits() > 0 {
        imported = Err(DistributedError::Protocol {
            from: rank,
            to: rank,
            reason: "local RBFs whose fit no rank sent",
        });
    }
    agree(comm, "preprocessing", imported)?;
    let smallest = comm::all_reduce(comm, &[field.smallest_c2()], SystemOperation::min());
    field.set_kernel(options.interpolant.kernel, smallest[0]);
    let owned = field.owned();
    let counts: [u64; 4] = comm::all_reduce(
        comm,
        &[owned.local, owned.fallbacks, owned.rescued, owned.retried].map(|c| c as u64),
        SystemOperation::sum(),
    )
    .try_into()
    .expect("four counts");
    stats.bytes_sent += 40 * (size as u64 - 1);
    stats.bytes_received += 40 * (size as u64 - 1);
    stats.timings.local_rbf = t.elapsed().as_secs_f64();
    let [local_rbfs, local_fallbacks, local_rescued, local_retried] = counts.map(|c| c as usize);
    let kernel = format!("{:?}", field.stats().kernel);
    stats.local_rbfs = field.stats().local_count as u64;
    let guarded = guard::Guarded::new(&field, &mine);
    let unit = pre.unit(data);
    let stencils = build_stencils(comm, grid, &unit, data.values(), &guarded, plan, stats)?;
    let facts = Report {
        data_points: data.len(),
        duplicates_merged: data.duplicates().merged,
        local_rbfs,
        local_fallbacks,
        local_rescued,
        local_retried,
        kernel,
        empty_cells: grid.interior_empty_count(),
        regularization_evaluations: stencils.regularization().evaluations(),
        binning_level: grid.level(),
        median_level: grid.median_level(),
        grid_dims: grid.dims(),
        cell_size: grid.cell_size(),
        messages: range_messages(data.value_range(), isovalues),
        ..Report::default()
    };
    let built = Built {
        stencils: &stencils,
        guarded: &guarded,
        ranges: &ranges,
        cp,
        norm,
        facts,
    };
    contour_and_gather(
        comm,
        built,
        isovalues,
        sink,
        options,
        stats,
        (t_start, cpu0),
        first,
        began,
    )
}

/// A rank's stencils over `grid` (its points `unit` and `values`) with its guarded part of
/// the interpolant, agreed; the regularization's and the preprocessing's timings in `stats`.
#[allow(clippy::too_many_arguments)]
fn build_stencils<'a>(
    comm: &SimpleCommunicator,
    grid: &'a isoscatter_core::BinningGrid,
    unit: &'a [isoscatter_core::Point3],
    values: &'a [f64],
    guarded: &'a guard::Guarded<'a>,
    plan: StencilPlan,
    stats: &mut RankStats,
) -> Result<Stencils<'a, guard::Guarded<'a>>, DistributedError> {
    let rank = comm.rank() as usize;
    let t = Instant::now();
    let stencils = Stencils::with_plan(grid, unit, values, guarded, plan).map_err(|e| {
        DistributedError::Pipeline {
            rank,
            source: Error::from(e),
        }
    });
    let stencils = agree(comm, "preprocessing", stencils)?;
    // The regularization asks for every empty cell of the grid; those outside the region
    // are not this rank's (their values are never read).
    guarded.take_outside();
    stats.timings.regularization = t.elapsed().as_secs_f64();
    stats.timings.preprocess =
        stats.timings.octree + stats.timings.local_rbf + stats.timings.regularization;
    Ok(stencils)
}

/// What a rank contours: its stencils over its part of the interpolant, guarded by its
/// region; every rank's range of stencils; the contouring's parameters; the normalization.
struct Built<'a> {
    stencils: &'a Stencils<'a, guard::Guarded<'a>>,
    guarded: &'a guard::Guarded<'a>,
    ranges: &'a [Range<usize>],
    cp: isoscatter_contour::ContourParams,
    norm: isoscatter_core::Normalization,
    /// The report's numbers known before the contouring (the same on every rank): the
    /// data's, the interpolant's, the grid's, the range messages.
    facts: Report,
}

/// Steps 5-7 of [`extract_into_with`], once a rank's stencils are built: the contouring of
/// its range, the gather to rank 0 and the report (`Ok(None)`: run again with the safe
/// margin, as [`attempt`] says).
#[allow(clippy::too_many_arguments)]
fn contour_and_gather<S: Sink + ?Sized>(
    comm: &SimpleCommunicator,
    built: Built<'_>,
    isovalues: &[f64],
    sink: &mut S,
    options: &mut Options<'_>,
    stats: &mut RankStats,
    (t_start, cpu0): (Instant, f64),
    first: FirstMargin,
    began: &mut bool,
) -> Result<Option<DistributedReport>, DistributedError> {
    let rank = comm.rank() as usize;
    let size = comm.size() as usize;
    let pipeline = |e: Error| DistributedError::Pipeline { rank, source: e };
    let Built {
        stencils,
        guarded,
        ranges,
        cp,
        norm,
        facts,
    } = built;
    let cpu1 = cpu::process_cpu_seconds();
    stats.preprocess_cpu_seconds = cpu1 - cpu0;
    let t_iso = Instant::now();
    let total = stencils.len();
    let field = guarded;

    // 5. this rank's blocks: welded on rank 0, encoded elsewhere
    let t = Instant::now();
    let mut root = RootWeld::new(isovalues.len(), cp.mesh, layered_by_id(stencils));
    let mut encoded = wire::BlockEncoder::new(cp.mesh);
    // Between the two passes: the whole run's thin-sample counts (the lattice's refinement)
    // and whether any rank's seeding failed.
    // With a first margin, also whether any rank's seeds asked outside its region: then, if
    // no rank failed, every rank stops, to build its part again with the safe margin.
    let restart = std::cell::Cell::new(false);
    let mut agree_counts = |counts: &mut [u64], failed: bool| -> bool {
        let mut mine = counts.to_vec();
        mine.push(failed as u64);
        mine.push(if first != FirstMargin::Safe {
            guarded.take_outside()
        } else {
            0
        });
        let sum = comm::all_reduce(comm, &mine, SystemOperation::sum());
        counts.copy_from_slice(&sum[..counts.len()]);
        // a failure on any rank wins: the run ends with it (and the root's sink is never
        // begun twice)
        restart.set(sum[counts.len()] == 0 && sum[counts.len() + 1] > 0);
        sum[counts.len()] > failed as u64 || restart.get()
    };
    // Between the two passes, after the agreement: every rank's seeds to every rank (12 bytes
    // a seed), so that each tracks from the whole run's seeds without seeding its
    // neighbours' stencils.
    let mut seeds_moved = (0u64, 0u64);
    let mut exchange = |seeds: &mut Vec<(u32, u64)>| {
        let mine: Vec<u64> = seeds.iter().flat_map(|&(i, c)| [u64::from(i), c]).collect();
        let all = comm::all_gather_u64s(comm, &mine);
        seeds_moved.0 += 12 * seeds.len() as u64 * (size as u64 - 1);
        seeds.clear();
        for (r, words) in all.iter().enumerate() {
            if r != rank {
                seeds_moved.1 += 6 * words.len() as u64;
            }
            seeds.extend(words.chunks_exact(2).map(|w| (w[0] as u32, w[1])));
        }
    };
    let contour = if rank == 0 {
        let begun = if *began {
            Ok(())
        } else {
            begin(sink, isovalues, total, &cp)
        };
        *began |= begun.is_ok();
        match begun {
            Ok(()) => mesh_range(
                stencils,
                stats.stencils.clone(),
                field,
                isovalues,
                &cp,
                &norm,
                &mut |out: &BlockOutput, forget: Option<u32>| root.push(out, forget, sink),
                options.progress.as_deref_mut(),
                Some(&mut agree_counts),
                Some(&mut exchange),
            ),
            Err(e) => {
                // A parameter or isovalue the other ranks refuse too (before their
                // agreement); else the sink failed, and the other ranks wait in mesh_range's
                // agreement: take part, as failed.
                let refused_everywhere = matches!(
                    e,
                    ContourError::InvalidParameter { .. } | ContourError::NonFiniteIsovalue { .. }
                );
                if !refused_everywhere {
                    let mut counts = vec![0; cp.max_refinement as usize + 2];
                    agree_counts(&mut counts, true);
                }
                Err(e)
            }
        }
    } else {
        mesh_range(
            stencils,
            stats.stencils.clone(),
            field,
            isovalues,
            &cp,
            &norm,
            &mut |out: &BlockOutput, forget: Option<u32>| {
                encoded.block(out, forget);
                Ok(())
            },
            options.progress.as_deref_mut(),
            Some(&mut agree_counts),
            Some(&mut exchange),
        )
    };
    stats.bytes_sent += seeds_moved.0;
    stats.bytes_received += seeds_moved.1;
    let contour = contour.map(|mut c| {
        c.wall_seconds = t.elapsed().as_secs_f64();
        c
    });
    if rank == 0 && contour.is_ok() {
        root.end_rank();
    }
    // A rank other than the root rewinds its spooled output before the agreement: a spool
    // that cannot be read back is this rank's contouring error.
    let mut spooled = None;
    let contour = match contour {
        Ok(c) if rank > 0 => match std::mem::take(&mut encoded).into_chunks() {
            Ok(chunks) => {
                spooled = Some(chunks);
                Ok(c)
            }
            Err(e) => Err(ContourError::Sink {
                stencils_done: c.stencils as usize,
                source: Box::new(e),
            }),
        },
        c => c,
    };
    if restart.get() {
        // every rank saw the same sum: all build again (the root's sink has only begun)
        return Ok(None);
    }
    stats.contour = match contour {
        // Stopped because another rank's seeding failed: that rank reports why.
        Err(ContourError::OtherPart) => {
            let rank = comm::first_failure(comm, false).unwrap_or(0);
            return Err(DistributedError::OtherRank {
                rank,
                phase: "contouring",
            });
        }
        c => agree(comm, "contouring", c.map_err(|e| pipeline(e.into())))?,
    };

    // every value the contouring used came from inside the region (else it is not the
    // one-process surface)
    let outside = guarded.take_outside();
    let inside = if outside == 0 {
        Ok(())
    } else {
        Err(DistributedError::OutsideRegion {
            rank,
            evaluations: outside,
        })
    };
    agree(comm, "contouring", inside)?;

    // 6. the gather to rank 0, in rank order
    let cpu2 = cpu::process_cpu_seconds();
    stats.contour_cpu_seconds = cpu2 - cpu1;
    let t = Instant::now();
    let mut write: Result<(), DistributedError> = Ok(());
    let mut weld = None;
    if rank == 0 {
        for (r, range) in ranges.iter().enumerate().skip(1) {
            let from = comm.process_at_rank(r as i32);
            let count = comm::receive_vec::<u64>(&from);
            stats.bytes_received += 8 * count.len() as u64;
            let mut decoder = wire::BlockDecoder::new(isovalues.len());
            let protocol = |reason| DistributedError::Protocol {
                from: r,
                to: 0,
                reason,
            };
            let chunks = match count[..] {
                [c] => c,
                _ => {
                    write = write.and(Err(protocol("no chunk count")));
                    0
                }
            };
            for _ in 0..chunks {
                let chunk = comm::receive_vec::<u8>(&from);
                stats.bytes_received += chunk.len() as u64;
                if write.is_err() {
                    continue; // drain: the sender must not be left waiting
                }
                write = decoder
                    .chunk(&chunk, &mut |got| root.push_from(range, got, sink))
                    .map_err(|e| match e {
                        wire::DecodeFailure::Decode(d) => protocol(d.reason()),
                        wire::DecodeFailure::Emit(PushError::Order) => {
                            protocol("block out of order or out of its rank's range")
                        }
                        wire::DecodeFailure::Emit(PushError::Sink(id, s)) => {
                            sink_error(rank, id, s)
                        }
                    });
            }
            if write.is_ok() {
                write = decoder.finish().map_err(|d| protocol(d.reason()));
            }
            root.end_rank();
        }
        if write.is_ok() {
            write = sink.finish().map_err(|s| sink_error(rank, total, s));
        }
        weld = Some(root.counts());
    } else if let Some(chunks) = spooled {
        let to = comm.process_at_rank(0);
        comm::send(&to, &[chunks.len() as u64]);
        stats.bytes_sent += 8;
        for c in chunks {
            let c = c.unwrap_or_else(|e| {
                // the root fails on this record; this rank says why (below)
                write = Err(DistributedError::Spool { rank, source: e });
                vec![wire::SENDER_FAILED]
            });
            comm::send(&to, &c[..]);
            stats.bytes_sent += c.len() as u64;
        }
    }
    stats.gather_seconds = t.elapsed().as_secs_f64();
    stats.gather_cpu_seconds = cpu::process_cpu_seconds() - cpu2;
    stats.timings.isosurface = t_iso.elapsed().as_secs_f64();
    stats.timings.total = t_start.elapsed().as_secs_f64();

    // 7. the stats, the root's write status and the weld's counts, to everyone
    let status = if write.is_ok() {
        WRITE_OK
    } else {
        WRITE_FAILED
    };
    let words = report::encode(stats, status, weld.as_ref());
    let all = comm::all_gather_u64s(comm, &words);
    let mut ranks = Vec::with_capacity(size);
    let mut root_status = WRITE_OK;
    let mut weld = WeldCounts::default();
    for (r, w) in all.iter().enumerate() {
        let malformed = DistributedError::Protocol {
            from: r,
            to: rank,
            reason: "malformed stats",
        };
        let (mut s, st, k) = report::decode(w).ok_or(malformed)?;
        if r == 0 {
            root_status = st;
            weld = k.ok_or(DistributedError::Protocol {
                from: 0,
                to: rank,
                reason: "no weld counts",
            })?;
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
    for (s, share) in ranks.iter_mut().zip(&weld.ranks) {
        share.apply(&mut s.contour);
    }
    ranks[0].contour.peak_weld_vertices = weld.peak;
    let contour = report::merge_contour(&ranks, &weld);
    let mut timings = Timings::default();
    for s in &ranks {
        report::max_timings(&mut timings, &s.timings);
    }
    let mut report = facts;
    report.timings = timings;
    report.spacing = cp.spacing;
    report.tolerance = cp.tolerance;
    report.isovalues = isovalues.to_vec();
    report.messages.extend(resolution_message(&contour, &norm));
    report.contour = contour;
    Ok(Some(DistributedReport {
        report,
        ranks,
        restarted: false,
    }))
}

/// The sink's `begin` for the whole run, after the checks the one-process driver makes
/// before it (so that a run it refuses does not touch the sink either).
fn begin<S: Sink + ?Sized>(
    sink: &mut S,
    isovalues: &[f64],
    stencils: usize,
    cp: &isoscatter_contour::ContourParams,
) -> Result<(), ContourError> {
    cp.validate()?;
    if let Some((index, &value)) = isovalues.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(ContourError::NonFiniteIsovalue { index, value });
    }
    sink.begin(&SurfaceInfo {
        isovalues: isovalues.to_vec(),
        stencils,
        mesh: cp.mesh,
    })
    .map_err(|source| ContourError::Sink {
        stencils_done: 0,
        source,
    })
}

/// Whether the owned boxes' lower `z` never decreases with the id. Then the blocks of the
/// whole run come in layer order, as do those of every range, and the forget values each
/// rank's [`mesh_range`] passes are the whole run's: rank 0 applies them. Otherwise rank 0
/// forgets nothing (in a layered run forgetting only frees memory, so the output is the
/// same either way). The mesh crate's plans number the windows `z` slowest: always true.
fn layered_by_id<S: StencilSource + ?Sized>(source: &S) -> bool {
    let z = |id| source.owned_box(id).min[2];
    (1..source.len()).all(|id| z(id - 1) <= z(id))
}

/// Why rank 0 could not weld a block.
#[derive(Debug)]
enum PushError {
    /// Its id is not after the last one, or not in its sender's range.
    Order,
    /// The sink failed (at block `.0`).
    Sink(usize, SinkError),
}

/// Rank 0's weld: every block of the run, in block order, into the caller's sink, and what
/// each rank's blocks added.
#[derive(Debug)]
struct RootWeld {
    welder: Welder,
    layered: bool,
    /// The block pushed last.
    last: Option<usize>,
    /// The weld's counts when the current rank's blocks began.
    mark: WeldShare,
    /// What the blocks of each rank done added.
    shares: Vec<WeldShare>,
    /// The boundary edges of the faces not sent (a run without a mesh): the weld counts
    /// those of the faces it sees.
    omitted_boundary_edges: u64,
}

impl RootWeld {
    fn new(isovalues: usize, mesh: bool, layered: bool) -> Self {
        Self {
            welder: Welder::new(isovalues, mesh),
            layered,
            last: None,
            mark: WeldShare {
                points_per_isovalue: vec![0; isovalues],
                ..WeldShare::default()
            },
            shares: Vec::new(),
            omitted_boundary_edges: 0,
        }
    }

    fn push<S: Sink + ?Sized>(
        &mut self,
        out: &BlockOutput,
        forget: Option<u32>,
        sink: &mut S,
    ) -> Result<(), SinkError> {
        if let (true, Some(z0)) = (self.layered, forget) {
            self.welder.forget_below(z0);
        }
        self.last = Some(out.id);
        self.welder.push(out, sink)
    }

    /// [`push`](Self::push) for a block received from the rank of `range`.
    fn push_from<S: Sink + ?Sized>(
        &mut self,
        range: &Range<usize>,
        got: wire::Received<'_>,
        sink: &mut S,
    ) -> Result<(), PushError> {
        let out = got.block;
        if !range.contains(&out.id) || self.last.is_some_and(|l| l >= out.id) {
            return Err(PushError::Order);
        }
        self.omitted_boundary_edges += got.omitted_boundary_edges;
        self.push(out, got.forget, sink)
            .map_err(|e| PushError::Sink(out.id, e))
    }

    fn current(&self) -> WeldShare {
        WeldShare {
            points_per_isovalue: self.welder.counts().iter().map(|&c| c as u64).collect(),
            unconverged_vertices: self.welder.unconverged,
            boundary_edges: self.welder.boundary_edges + self.omitted_boundary_edges,
        }
    }

    /// Closes the current rank's share.
    fn end_rank(&mut self) {
        let now = self.current();
        self.shares.push(now.since(&self.mark));
        self.mark = now;
    }

    /// The weld's counts, the whole run's by [`finish_report`] (with the boundary edges of
    /// the faces not sent).
    fn counts(&self) -> WeldCounts {
        let mut whole = ContourReport::default();
        finish_report(&mut whole, &self.welder);
        whole.boundary_edges += self.omitted_boundary_edges;
        WeldCounts {
            total: WeldShare::of(&whole),
            peak: whole.peak_weld_vertices,
            ranks: self.shares.clone(),
        }
    }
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
pub(super) fn agree<T>(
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::distributed::partition::even_ranges;
    use isoscatter_contour::{run, ContourParams, Face};
    use isoscatter_core::analytic::SphereDistance;
    use isoscatter_core::{datasets, Aabb, BinningGrid, Normalization, Octree, Point3};

    fn bits(s: &Surface) -> (Vec<u64>, Vec<Face>) {
        (s.to_bits(), s.faces.clone())
    }

    /// What [`extract_into`] does without MPI: each part meshes its range with the whole
    /// stencils; part 0 welds straight into the sink, the others go through the wire; the
    /// welded surface is the whole run's, bit for bit, points and faces, and so are the
    /// weld's counts.
    #[test]
    fn parts_through_the_wire_weld_to_the_whole_run() {
        let field = SphereDistance {
            center: Point3::new(0.5, 0.5, 0.5),
            radius: 0.3,
        };
        let pts = datasets::uniform_cube(4000, 5);
        let vals: Vec<f64> = pts
            .iter()
            .map(|p| isoscatter_core::ScalarField::value(&field, p))
            .collect();
        let grid = BinningGrid::new(&Octree::new(&pts), &Params::default().binning).unwrap();
        let stencils = Stencils::new(&grid, &pts, &vals, &field, 3).unwrap();
        let mut cp = ContourParams::for_cell_size(grid.cell_size());
        // a domain that cuts the surfaces: boundary edges to count
        cp.domain = Some(Aabb::new(
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(0.7, 1.0, 1.0),
        ));
        let norm = Normalization::fit(&Aabb::new(Point3::origin(), Point3::new(1.0, 1.0, 1.0)));
        let iso = [0.0, 0.1];
        assert!(layered_by_id(&stencils));
        for (mesh, parts) in [true, false]
            .into_iter()
            .flat_map(|m| [1, 2, 3, 7].map(|p| (m, p)))
        {
            cp.mesh = mesh;
            let mut whole = Surface::new();
            let reference = run(&stencils, &field, &iso, &cp, &norm, &mut whole, None).unwrap();
            assert!(whole.len() > 500 && (whole.faces.len() > 1000) == mesh);
            assert!(reference.boundary_edges > 0);
            let mut joined = Surface::new();
            begin(&mut joined, &iso, stencils.len(), &cp).unwrap();
            let mut root = RootWeld::new(iso.len(), cp.mesh, true);
            let mut reports = Vec::new();
            let mut wire_bytes = 0;
            for (r, range) in even_ranges(stencils.len(), parts).iter().enumerate() {
                let mut enc = wire::BlockEncoder::new(mesh);
                let rep = if r == 0 {
                    mesh_range(
                        &stencils,
                        range.clone(),
                        &field,
                        &iso,
                        &cp,
                        &norm,
                        &mut |o: &BlockOutput, f: Option<u32>| root.push(o, f, &mut joined),
                        None,
                        None,
                        None,
                    )
                } else {
                    mesh_range(
                        &stencils,
                        range.clone(),
                        &field,
                        &iso,
                        &cp,
                        &norm,
                        &mut |o: &BlockOutput, f: Option<u32>| {
                            enc.block(o, f);
                            Ok(())
                        },
                        None,
                        None,
                        None,
                    )
                }
                .unwrap();
                let mut dec = wire::BlockDecoder::new(iso.len());
                for c in enc.into_chunks().unwrap() {
                    let c = c.unwrap();
                    wire_bytes += c.len();
                    dec.chunk(&c, &mut |got| root.push_from(range, got, &mut joined))
                        .unwrap();
                }
                dec.finish().unwrap();
                root.end_rank();
                reports.push(RankStats {
                    contour: rep,
                    ..RankStats::default()
                });
            }
            joined.finish().unwrap();
            assert_eq!(bits(&joined), bits(&whole), "{parts} parts, mesh {mesh}");
            assert_eq!(wire_bytes > 0, parts > 1);
            let weld = root.counts();
            let sum: u64 = weld.ranks.iter().flat_map(|s| &s.points_per_isovalue).sum();
            assert_eq!(sum, reference.projected);
            let m = report::merge_contour(&reports, &weld);
            for (a, b, what) in [
                (m.stencils, reference.stencils, "stencils"),
                (m.tets, reference.tets, "tets"),
                (m.samples, reference.samples, "samples"),
                (m.cells_meshed, reference.cells_meshed, "cells meshed"),
                (m.faces, reference.faces, "faces"),
                (m.projected, reference.projected, "points"),
                (m.boundary_edges, reference.boundary_edges, "boundary edges"),
                (
                    m.unconverged_vertices,
                    reference.unconverged_vertices,
                    "unconverged",
                ),
                (
                    m.peak_weld_vertices,
                    reference.peak_weld_vertices,
                    "weld peak",
                ),
            ] {
                assert_eq!(a, b, "{what}, {parts} parts, mesh {mesh}");
            }
            assert_eq!(m.points_per_isovalue, reference.points_per_isovalue);
            assert_eq!(m.faces_per_isovalue, reference.faces_per_isovalue);
            assert_eq!(m.lattice_cells, reference.lattice_cells);
            assert_eq!(m.seeds, reference.seeds);
        }
    }

    /// Blocks out of order or outside their sender's range are refused.
    #[test]
    fn rank_0_refuses_blocks_out_of_order() {
        let mut root = RootWeld::new(1, false, true);
        let mut s = Surface::new();
        let blocks: Vec<BlockOutput> = (0..6)
            .map(|id| BlockOutput {
                id,
                ..BlockOutput::default()
            })
            .collect();
        let b = |id: usize| wire::Received {
            block: &blocks[id],
            forget: None,
            omitted_boundary_edges: 0,
        };
        assert!(root.push_from(&(2..5), b(2), &mut s).is_ok());
        assert!(matches!(
            root.push_from(&(2..5), b(2), &mut s),
            Err(PushError::Order)
        ));
        assert!(matches!(
            root.push_from(&(2..5), b(5), &mut s),
            Err(PushError::Order)
        ));
        assert!(root.push_from(&(2..5), b(4), &mut s).is_ok());
    }
}
