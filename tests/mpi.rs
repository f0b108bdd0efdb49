//! The distributed driver under `mpirun`: the PLY files of `mpi_extract extract` at 1, 2 and 3
//! ranks are byte-identical to those of `isoscatter extract` (points and welded meshes, two
//! isovalues); a panic on one rank aborts the job instead of hanging it; a cancellation or a
//! failing sink on one rank is an error on every rank; a launcher whose size differs from
//! MPI's world, and ranks given different input, are reported.
//!
//! A custom harness (`harness = false`): this binary is both the test driver and, started by
//! `mpirun` with `ISOSCATTER_MPI_TEST_CHILD` set, the MPI program (the `mpi_extract` example,
//! compiled in as a module, or a small fault-injection program). Needs Open MPI's `mpirun`
//! and `timeout` on the `PATH`.

#[path = "../examples/mpi_extract.rs"]
mod mpi_extract;
#[path = "support/npy.rs"]
mod npy;
#[path = "support/share_parts.rs"]
mod share_parts;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use isoscatter::core::datasets;
use isoscatter::distributed::{self, DistributedError, DistributedOptions, FirstMargin};
use isoscatter::{Params, Point3};
use mpi::traits::*;

const CHILD: &str = "ISOSCATTER_MPI_TEST_CHILD";
/// Seconds before `timeout` kills an `mpirun`.
const TIMEOUT: &str = "120";

fn main() {
    match std::env::var(CHILD).as_deref() {
        Ok("extract") => mpi_extract::main(),
        Ok("panic") => child_panic(),
        Ok("mismatch") => child_mismatch(),
        Ok("faults") => child_faults(),
        Ok("shares") => child_shares(),
        _ => driver(),
    }
}

/// Rank 1 panics before the run while the others wait in its first collective: the hook
/// must abort the job.
fn child_panic() {
    let universe = mpi::initialize_with_threading(mpi::Threading::Funneled)
        .expect("MPI initializes")
        .0;
    distributed::launcher::abort_on_panic();
    let world = universe.world();
    if world.rank() == 1 {
        panic!("injected panic on rank 1");
    }
    let data = datasets::buckyball::generate(1);
    let _ = distributed::extract(&world, &data, &[0.5], &Params::default());
    // not reached when the job is aborted; exit 0 would fail the test
}

/// Rank 1 asks for another isovalue: every rank must report the mismatch (exit 0 when the
/// error is the expected one).
fn child_mismatch() {
    let universe = mpi::initialize_with_threading(mpi::Threading::Funneled)
        .expect("MPI initializes")
        .0;
    let world = universe.world();
    let pts = datasets::uniform_cube(500, 3);
    let c = Point3::new(0.5, 0.5, 0.5);
    let vals = pts.iter().map(|p| (p - c).norm()).collect();
    let data = isoscatter::ScatteredData::new(pts, vals).expect("valid data");
    let iso = if world.rank() == 1 { 0.25 } else { 0.3 };
    let r = distributed::extract(&world, &data, &[iso], &Params::default());
    let ok = matches!(
        r,
        Err(DistributedError::InputMismatch {
            rank: 1,
            what: "isovalues"
        })
    );
    if !ok {
        eprintln!(
            "rank {}: expected an input mismatch, got {r:?}",
            world.rank()
        );
    }
    drop(universe);
    std::process::exit(if ok { 0 } else { 1 });
}

/// Each rank passes only its share of raw points (uneven slices, rank 1's empty from 3 ranks
/// on; 40 duplicate positions with other values on another rank than the points they
/// duplicate, at 2 and 3 ranks): rank 0's welded mesh is bit for bit
/// the one-process mesh of the concatenated points; a share whose lengths differ is an
/// error on its rank and on the others. Exit 0 when every outcome is the expected one.
fn child_shares() {
    use distributed::Share;
    use isoscatter::{Error, Options, ScatteredData, Surface};
    let universe = mpi::initialize_with_threading(mpi::Threading::Funneled)
        .expect("MPI initializes")
        .0;
    distributed::launcher::abort_on_panic();
    let world = universe.world();
    let (rank, size) = (world.rank() as usize, world.size() as usize);
    let mut pts = datasets::uniform_cube(3000, 11);
    let c = Point3::new(0.5, 0.5, 0.5);
    let mut vals: Vec<f64> = pts.iter().map(|p| (p - c).norm()).collect();
    // the first 40 points again at the end, with other values: merged (averaged) across ranks
    for i in 0..40 {
        pts.push(pts[i]);
        vals.push(vals[i] + 0.01);
    }
    // the last isovalue lies above the data's values: its surface is empty, and the report
    // says so
    let iso = [0.3, 0.15, 2.0];
    let p = Params::default();
    let mut opts = Options::default();
    opts.mesh = true;
    let whole = ScatteredData::new(pts.clone(), vals.clone()).expect("valid data");
    let mut reference = Surface::new();
    let one =
        isoscatter::extract_into(&whole, &iso, &p, &mut reference, opts).expect("one process");
    // the report's numbers that do not time anything: the run's, from the shares' reductions
    let facts = |r: &isoscatter::Report| {
        format!(
            "{} {} {} {} {} {} {} {} {} {} {} {:?} {} {} {} {:?} {} {} {} {:?}",
            r.data_points,
            r.duplicates_merged,
            r.local_rbfs,
            r.local_fallbacks,
            r.local_rescued,
            r.local_retried,
            r.kernel,
            r.empty_cells,
            r.regularization_evaluations,
            r.binning_level,
            r.median_level,
            r.grid_dims,
            r.cell_size.to_bits(),
            r.spacing.to_bits(),
            r.tolerance.to_bits(),
            r.messages,
            r.contour.projected,
            r.contour.faces,
            r.contour.seeds,
            r.contour.lattice_cells,
        )
    };
    // slices growing with the rank, rank 1's empty from 3 ranks on: at 2 ranks rank 0 holds
    // the duplicated points and rank 1 their duplicates
    let weights: Vec<usize> = (0..size)
        .map(|r| if r == 1 && size > 2 { 0 } else { r + 1 })
        .collect();
    let total: usize = weights.iter().sum::<usize>().max(1);
    let cut = |r: usize| pts.len() * weights[..r].iter().sum::<usize>() / total;
    let (lo, hi) = if size == 1 {
        (0, pts.len())
    } else {
        (
            cut(rank),
            if rank + 1 == size {
                pts.len()
            } else {
                cut(rank + 1)
            },
        )
    };
    let mut bad = Vec::new();
    if size > 1 && cut(1) < 40 {
        bad.push(format!(
            "rank 0 holds {} points: the duplicates do not cross ranks",
            cut(1)
        ));
    }
    let mut surface = Surface::new();
    let mut opts = Options::default();
    opts.mesh = true;
    let share = Share::new(&pts[lo..hi], &vals[lo..hi]);
    let run = distributed::extract_share_into(
        &world,
        share,
        &iso,
        &p,
        &mut surface,
        opts,
        Default::default(),
    );
    let run = match run {
        Ok(out) => {
            if facts(&out.report) != facts(&one) {
                bad.push(format!(
                    "the report: {}; one process: {}",
                    facts(&out.report),
                    facts(&one)
                ));
            }
            if rank == 0 {
                let bits = |s: &Surface| -> Vec<u64> {
                    s.points
                        .iter()
                        .flat_map(|q| {
                            [
                                q.position.x,
                                q.position.y,
                                q.position.z,
                                q.normal.x,
                                q.radius,
                            ]
                            .map(f64::to_bits)
                            .into_iter()
                            .chain([u64::from(q.iso)])
                        })
                        .collect()
                };
                if bits(&surface) != bits(&reference) || surface.faces != reference.faces {
                    bad.push(format!(
                        "{} points, {} faces; one process: {}, {}",
                        surface.points.len(),
                        surface.faces.len(),
                        reference.points.len(),
                        reference.faces.len()
                    ));
                }
            }
            Some(out)
        }
        Err(e) => {
            bad.push(format!("shares: {e:?}"));
            None
        }
    };
    // the plan of the same shares, without gathering them: the run's partition
    match (&run, distributed::plan_shares(&world, share, &iso, &p)) {
        (Some(out), Ok(plan)) => {
            let got = (
                plan.binning_level,
                plan.points(),
                plan.duplicates_merged,
                plan.ranges.clone(),
                plan.costs.clone(),
            );
            let want = (
                out.report.binning_level,
                out.report.data_points,
                out.report.duplicates_merged,
                out.ranks.iter().map(|r| r.stencils.clone()).collect(),
                out.ranks.iter().map(|r| r.estimated_cost).collect(),
            );
            if got != want {
                bad.push(format!("plan {got:?}; the run's {want:?}"));
            }
            let held = comm_sum(&world, plan.held as u64);
            if held != whole.len() as u64 {
                bad.push(format!("{held} points held after the redistribution"));
            }
        }
        (_, Err(e)) => bad.push(format!("plan: {e:?}")),
        (None, Ok(_)) => {}
    }
    check_plans(&world, &mut bad);
    check_placements(&world, &mut bad);
    check_placement_errors(&world, &mut bad);
    check_trusted_shares(&world, &mut bad);
    share_parts::check(&world, &mut bad);
    // the last rank (its share is never empty) passes one value too few
    if size > 1 {
        let last = size - 1;
        let cut = if rank == last { hi - 1 } else { hi };
        let share = Share::new(&pts[lo..hi], &vals[lo..cut]);
        let r = distributed::extract_share_into(
            &world,
            share,
            &iso,
            &p,
            &mut Surface::new(),
            Options::default(),
            Default::default(),
        );
        let ok = match &r {
            Err(DistributedError::Pipeline {
                rank: r,
                source: Error::Data(_),
            }) => *r == last && rank == last,
            Err(DistributedError::OtherRank { rank: r, .. }) => *r == last && rank != last,
            _ => false,
        };
        if !ok {
            bad.push(format!("a short share on rank {last}: {r:?}"));
        }
    }
    for b in &bad {
        eprintln!("rank {rank}: {b}");
    }
    drop(universe);
    std::process::exit(if bad.is_empty() { 0 } else { 1 });
}

/// The sum of every rank's `x`.
fn comm_sum(world: &mpi::topology::SimpleCommunicator, x: u64) -> u64 {
    let mut sum = 0u64;
    world.all_reduce_into(&x, &mut sum, mpi::collective::SystemOperation::sum());
    sum
}

/// The partition of `data` as one process draws it for `size` ranks: the binning level, the
/// stencils and their costs per rank.
fn one_process_plan(
    data: &isoscatter::ScatteredData,
    iso: &[f64],
    p: &Params,
    size: usize,
) -> (u8, u8, Vec<u64>, Vec<std::ops::Range<usize>>, Vec<u64>) {
    use isoscatter::core::{BinningGrid, Normalization, Octree, QUERY_LEAF_SIZE};
    use isoscatter::mesh::StencilPlan;
    let norm = Normalization::fit(&data.bounds());
    let unit: Vec<Point3> = data.positions().iter().map(|q| norm.to_unit(q)).collect();
    let tree = Octree::with_leaf_size(&unit, QUERY_LEAF_SIZE);
    let grid = BinningGrid::new(&tree, &p.binning).expect("a grid");
    let plan = StencilPlan::new(&grid, p.stencil_width);
    let costs = distributed::partition::costs(&grid, &plan, data.values(), iso);
    let ranges = distributed::partition::balanced_ranges(&costs, size);
    let per_rank = ranges
        .iter()
        .map(|r| costs[r.clone()].iter().sum())
        .collect();
    let mut listed = vec![0u64; 1 + *grid.listed_levels().last().expect("a level") as usize];
    for &l in grid.listed_levels() {
        listed[l as usize] += 1;
    }
    (grid.level(), grid.median_level(), listed, ranges, per_rank)
}

/// Plans of shares without gathering them against one process's partition of their
/// concatenation: clustered points, a shell (the collapse guard raises its level), a fixed
/// level, duplicates kept first; and the errors of invalid shares.
fn check_plans(world: &mpi::topology::SimpleCommunicator, bad: &mut Vec<String>) {
    use distributed::Share;
    use isoscatter::core::{BinningRule, DataError, DuplicatePolicy};
    use isoscatter::{Error, ScatteredData};
    let (rank, size) = (world.rank() as usize, world.size() as usize);
    let mine = |n: usize| (rank * n / size)..((rank + 1) * n / size);
    let c = Point3::new(0.5, 0.5, 0.5);
    let mut shell = datasets::shell(6000, 5);
    shell.extend_from_within(100..140);
    let sets = [
        (
            "clustered",
            datasets::clustered_cube(8000, 9),
            Params::default(),
        ),
        ("shell", shell, Params::default()),
        ("fixed level", datasets::uniform_cube(3000, 2), {
            let mut p = Params::default();
            p.binning = BinningRule::fixed(4);
            p
        }),
    ];
    for (name, pts, p) in sets {
        let vals: Vec<f64> = pts.iter().map(|q| (q - c).norm()).collect();
        let iso = [0.3];
        let policy = DuplicatePolicy::KeepFirst;
        let whole = ScatteredData::with_policy(pts.clone(), vals.clone(), policy).expect("valid");
        let want = one_process_plan(&whole, &iso, &p, size);
        let r = mine(pts.len());
        let mut share = Share::new(&pts[r.clone()], &vals[r]);
        share.duplicates = policy;
        match distributed::plan_shares(world, share, &iso, &p) {
            Ok(plan) => {
                let got = (
                    plan.binning_level,
                    plan.median_level,
                    plan.listed.clone(),
                    plan.ranges.clone(),
                    plan.costs.clone(),
                );
                if got != want || plan.points() != whole.len() {
                    bad.push(format!(
                        "{name}: plan {got:?} of {} points; one process {want:?} of {}",
                        plan.points(),
                        whole.len()
                    ));
                }
            }
            Err(e) => bad.push(format!("{name}: {e:?}")),
        }
    }
    // a non-finite value on the last rank, and conflicting duplicates under the error
    // policy: the one-process errors, global indices, on every rank
    let mut pts = datasets::uniform_cube(900, 4);
    let mut vals: Vec<f64> = pts.iter().map(|q| (q - c).norm()).collect();
    vals[850] = f64::NAN;
    let r = mine(pts.len());
    let data_error = |e: Result<distributed::SharePlan, DistributedError>| match e {
        Err(DistributedError::Pipeline {
            source: Error::Data(d),
            ..
        }) => Some(d),
        _ => None,
    };
    let got = data_error(distributed::plan_shares(
        world,
        Share::new(&pts[r.clone()], &vals[r.clone()]),
        &[0.3],
        &Params::default(),
    ));
    if !matches!(got, Some(DataError::NonFiniteValue { index: 850, .. })) {
        bad.push(format!("a NaN at 850: {got:?}"));
    }
    vals[850] = 0.1;
    for (from, to) in [(10, 890), (700, 20)] {
        pts[to] = pts[from];
        vals[to] = vals[from] + 1.0;
    }
    let want = ScatteredData::with_policy(pts.clone(), vals.clone(), DuplicatePolicy::Error)
        .map(|_| ())
        .unwrap_err();
    let mut share = Share::new(&pts[r.clone()], &vals[r]);
    share.duplicates = DuplicatePolicy::Error;
    let got = data_error(distributed::plan_shares(
        world,
        share,
        &[0.3],
        &Params::default(),
    ));
    if got.as_ref() != Some(&want) {
        bad.push(format!(
            "conflicting duplicates: {got:?}; one process {want:?}"
        ));
    }
    // points on a plane and on a line: the one-process error on every rank; the plane and
    // one point off it, on the last rank's share (every other rank's points, and the
    // Morton cells of all but one, are coplanar): valid
    let plane: Vec<Point3> = datasets::uniform_cube(600, 8)
        .iter()
        .map(|q| Point3::new(q.x, q.y, 0.375))
        .collect();
    let line: Vec<Point3> = (0..600)
        .map(|i| {
            let t = f64::from(i) / 600.0;
            Point3::new(t, t, t)
        })
        .collect();
    let mut lifted = plane.clone();
    lifted[599].z = 0.875;
    for (name, pts) in [
        ("a plane", plane),
        ("a line", line),
        ("a plane and a point", lifted),
    ] {
        let vals: Vec<f64> = pts.iter().map(|q| q.x).collect();
        let want = ScatteredData::new(pts.clone(), vals.clone())
            .map(|_| ())
            .err();
        let r = mine(pts.len());
        let got = match distributed::plan_shares(
            world,
            Share::new(&pts[r.clone()], &vals[r]),
            &[0.3],
            &Params::default(),
        ) {
            Ok(_) => None,
            e => Some(data_error(e)),
        };
        if got != want.clone().map(Some) {
            bad.push(format!("{name}: {got:?}; one process {want:?}"));
        }
    }
}

/// Placements of shares without gathering them against one process's placement of their
/// concatenation, node for node (centre, radius, level, growth, points): clustered points
/// (sparse regions grow their spheres), a shell with duplicates, and small nodes (many grow).
fn check_placements(world: &mpi::topology::SimpleCommunicator, bad: &mut Vec<String>) {
    use distributed::Share;
    use isoscatter::core::{BinningGrid, Octree, QUERY_LEAF_SIZE};
    use isoscatter::interp::internals::{whole_placement, PlacementSteps};
    use isoscatter::interp::MpuOptions;
    let (rank, size) = (world.rank() as usize, world.size() as usize);
    let mine = |n: usize| (rank * n / size)..((rank + 1) * n / size);
    let options = MpuOptions::default();
    for (name, pts, p) in share_parts::sets() {
        let share_parts::One {
            vals,
            policy,
            whole,
            unit,
            tree,
        } = share_parts::one_process(&pts);
        let grid = BinningGrid::new(&tree, &p.binning).expect("a grid");
        let steps = PlacementSteps::new(&p, &options, grid.bounds(), whole.len());
        let want = whole_placement(&tree, &steps);
        let r = mine(pts.len());
        let mut share = Share::new(&pts[r.clone()], &vals[r]);
        share.duplicates = policy;
        match distributed::place_shares(world, share, &[0.3], &p, &options) {
            Ok(got) => {
                let grown = want.iter().filter(|n| n.grown).count();
                if grown == 0 {
                    bad.push(format!("{name}: no node grows: the growth is not tested"));
                }
                // the points of the balls of the nodes this rank fits: the one-process
                // placement's, in its order, from the held points alone
                let held_tree = Octree::with_leaf_size(&got.held, QUERY_LEAF_SIZE);
                let (mut a, mut b) = (Vec::new(), Vec::new());
                for &i in &got.owned {
                    let n = &want[i];
                    a.clear();
                    b.clear();
                    steps.ball_points(&tree, &n.center, n.radius, &mut a);
                    steps.ball_points(&held_tree, &n.center, n.radius, &mut b);
                    let one: Vec<[u64; 4]> = a
                        .iter()
                        .map(|&k| {
                            let p = tree.points()[k as usize];
                            let v = whole.values()[tree.order()[k as usize] as usize];
                            [p.x, p.y, p.z, v].map(f64::to_bits)
                        })
                        .collect();
                    let here: Vec<[u64; 4]> = b
                        .iter()
                        .map(|&k| {
                            let p = held_tree.points()[k as usize];
                            let v = got.held_values[held_tree.order()[k as usize] as usize];
                            [p.x, p.y, p.z, v].map(f64::to_bits)
                        })
                        .collect();
                    if one != here {
                        bad.push(format!(
                            "{name}: node {i}'s ball holds {} points here, {} on one process \
                             (or another order)",
                            here.len(),
                            one.len()
                        ));
                        break;
                    }
                }
                // the fits of this rank's nodes: the one-process field's, bit for bit
                let field = isoscatter::interp::MpuField::from_unit_points(
                    &unit,
                    whole.values(),
                    &p,
                    &options,
                )
                .expect("the one-process field");
                let mut at = 0usize;
                for &i in &got.owned {
                    let n = &want[i];
                    let words = 6 + n.points;
                    let one = field.export_fits(|c, r| *c == n.center && r == n.radius);
                    // export_fits' flag is the Shepard bit alone; the placement's says how
                    // the solve went too
                    let mut here = got.fits.get(at..at + words).map(<[u64]>::to_vec);
                    if let Some(w) = here.as_mut() {
                        w[5] &= isoscatter::interp::internals::FIT_SHEPARD;
                    }
                    if here.as_deref() != Some(&one[..]) {
                        bad.push(format!(
                            "{name}: node {i}'s fit ({} words here at {at}, {} on one process) \
                             differs",
                            words,
                            one.len()
                        ));
                        break;
                    }
                    at += words;
                }
                if at != got.fits.len() {
                    bad.push(format!(
                        "{name}: {} words of fits, {at} read",
                        got.fits.len()
                    ));
                }
                let owned = comm_sum(world, got.owned.len() as u64);
                if owned != want.len() as u64 {
                    bad.push(format!(
                        "{name}: {owned} nodes fitted in all of {}",
                        want.len()
                    ));
                }
                if rank == 0 {
                    println!(
                        "{name}: {} nodes, {} grown; rank 0 fits {} and holds {} points, {} \
                         received",
                        want.len(),
                        grown,
                        got.owned.len(),
                        got.held.len(),
                        got.received
                    );
                }
                if let Some(i) =
                    (0..want.len().max(got.nodes.len())).find(|&i| want.get(i) != got.nodes.get(i))
                {
                    bad.push(format!(
                        "{name}: {} nodes, one process {} ({grown} grown); the first that \
                         differs, {i}: {:?} against {:?}",
                        got.nodes.len(),
                        want.len(),
                        got.nodes.get(i),
                        want.get(i)
                    ));
                }
            }
            Err(e) => bad.push(format!("{name}: {e:?}")),
        }
    }
}

/// Options that differ on one rank, and an explicit domain: the same error on every rank,
/// no hang.
fn check_placement_errors(world: &mpi::topology::SimpleCommunicator, bad: &mut Vec<String>) {
    use distributed::Share;
    use isoscatter::interp::MpuOptions;
    let (rank, size) = (world.rank() as usize, world.size() as usize);
    let pts = datasets::uniform_cube(2000, 8);
    let vals: Vec<f64> = pts.iter().map(|q| q.x).collect();
    let r = (rank * pts.len() / size)..((rank + 1) * pts.len() / size);
    let mut options = MpuOptions::default();
    if size > 1 && rank == size - 1 {
        options.max_level -= 1;
    }
    let share = Share::new(&pts[r.clone()], &vals[r.clone()]);
    let got = distributed::place_shares(world, share, &[0.3], &Params::default(), &options);
    match (size, got) {
        (1, Ok(_)) => {}
        (_, Err(DistributedError::InputMismatch { rank: r, .. })) if r == size - 1 => {}
        (_, other) => bad.push(format!("options differing on the last rank: {other:?}")),
    }
    // a flat domain is no domain
    let options = MpuOptions {
        domain: Some(isoscatter::core::Aabb::new(
            Point3::new(0.0, 0.0, 0.5),
            Point3::new(1.0, 1.0, 0.5),
        )),
        ..MpuOptions::default()
    };
    let share = Share::new(&pts[r.clone()], &vals[r.clone()]);
    match distributed::place_shares(world, share, &[0.3], &Params::default(), &options) {
        Err(DistributedError::Pipeline {
            source: isoscatter::Error::Interp(isoscatter::interp::InterpError::BadDomain),
            ..
        }) => {}
        other => bad.push(format!("a flat domain: {other:?}")),
    }
    // an explicit domain other than the grid's box: the shares' surface is one process's
    let opts = || {
        let mut o = isoscatter::Options::default();
        o.mesh = true;
        o.interpolant.domain = Some(isoscatter::core::Aabb::new(
            Point3::new(-0.0625, -0.03125, 0.0),
            Point3::new(1.0625, 1.125, 1.0),
        ));
        o
    };
    let iso = [0.45];
    let whole = isoscatter::ScatteredData::new(pts.clone(), vals.clone()).expect("valid");
    let mut reference = isoscatter::Surface::new();
    isoscatter::extract_into(&whole, &iso, &Params::default(), &mut reference, opts())
        .expect("one process");
    let mut surface = isoscatter::Surface::new();
    let share = Share::new(&pts[r.clone()], &vals[r]);
    let got = distributed::extract_share_into(
        world,
        share,
        &iso,
        &Params::default(),
        &mut surface,
        opts(),
        Default::default(),
    );
    let bits = |s: &isoscatter::Surface| -> Vec<u64> {
        s.points
            .iter()
            .flat_map(|q| [q.position.x, q.position.y, q.position.z].map(f64::to_bits))
            .collect()
    };
    match got {
        Ok(_) if rank > 0 => {}
        Ok(_) if bits(&surface) == bits(&reference) && surface.faces == reference.faces => {}
        other => bad.push(format!(
            "an explicit domain: {:?}, {} points, {} on one process",
            other.map(|o| o.report.contour.projected),
            surface.points.len(),
            reference.points.len()
        )),
    }
}

/// Clustered shares with a trust region: the surface is one process's (the trust test
/// reads cells beyond a rank's windows, whose points it must hold), and the trust region
/// drops points (else the test would not test it).
fn check_trusted_shares(world: &mpi::topology::SimpleCommunicator, bad: &mut Vec<String>) {
    use distributed::Share;
    use isoscatter::{Options, ScatteredData, Surface};
    let (rank, size) = (world.rank() as usize, world.size() as usize);
    let pts = datasets::clustered_cube(4000, 21);
    let c = Point3::new(0.5, 0.5, 0.5);
    let vals: Vec<f64> = pts.iter().map(|q| (q - c).norm()).collect();
    let whole = ScatteredData::new(pts.clone(), vals.clone()).expect("valid");
    let iso = [0.3];
    let mut p = Params::default();
    let mut untrusted = Surface::new();
    isoscatter::extract_into(&whole, &iso, &p, &mut untrusted, Options::default())
        .expect("one process");
    p.trust = Some(0.5);
    let mut reference = Surface::new();
    isoscatter::extract_into(&whole, &iso, &p, &mut reference, Options::default())
        .expect("one process");
    if reference.points.len() >= untrusted.points.len() {
        bad.push(format!(
            "trust: {} points, {} without: the trust region drops nothing",
            reference.points.len(),
            untrusted.points.len()
        ));
    }
    let r = (rank * pts.len() / size)..((rank + 1) * pts.len() / size);
    let mut surface = Surface::new();
    let got = distributed::extract_share_into(
        world,
        Share::new(&pts[r.clone()], &vals[r]),
        &iso,
        &p,
        &mut surface,
        Options::default(),
        Default::default(),
    );
    let bits = |s: &Surface| -> Vec<u64> {
        s.points
            .iter()
            .flat_map(|q| [q.position.x, q.position.y, q.position.z].map(f64::to_bits))
            .collect()
    };
    match got {
        Ok(_) if rank > 0 || bits(&surface) == bits(&reference) => {}
        other => bad.push(format!(
            "trusted shares: {:?}, {} points, {} on one process",
            other.map(|o| o.report.contour.projected),
            surface.points.len(),
            reference.points.len()
        )),
    }
}

/// A sink that fails once it has been given more than `limit` points, or in `finish`.
struct Failing {
    limit: u64,
    got: u64,
    fail_finish: bool,
}

impl isoscatter::Sink for Failing {
    fn points(&mut self, p: &[isoscatter::SurfacePoint]) -> Result<(), isoscatter::SinkError> {
        self.got += p.len() as u64;
        if self.got > self.limit {
            return Err("the disk is full".into());
        }
        Ok(())
    }
    fn finish(&mut self) -> Result<(), isoscatter::SinkError> {
        if self.fail_finish {
            return Err("cannot close".into());
        }
        Ok(())
    }
}

/// Failures on one rank become errors on every rank, never a hang: a cancellation on rank
/// 1, rank 0's sink failing while it replays rank 1's output (rank 1's messages are
/// drained), rank 0's sink failing in `finish`; a rank that waits for a slower one sleeps
/// instead of polling on a core; then a clean run on the same communicator
/// gives the first run's surface (no message was left in flight), and so do a run whose first
/// margin is too thin (it starts again) and one with the safe margin; a cancellation in a run
/// that would start again ends it. Exit 0 when every
/// outcome is the expected one.
fn child_faults() {
    use isoscatter::contour::ContourError;
    use isoscatter::{Error, Options, Progress, Surface};
    use std::ops::ControlFlow;
    let universe = mpi::initialize_with_threading(mpi::Threading::Funneled)
        .expect("MPI initializes")
        .0;
    distributed::launcher::abort_on_panic();
    let world = universe.world();
    let rank = world.rank() as usize;
    let data = datasets::buckyball::generate(1);
    let iso = [datasets::buckyball::ISOVALUE];
    let p = Params::default();
    let mut bad = Vec::new();

    let (first, rep) = distributed::extract(&world, &data, &iso, &p).expect("a clean run");
    let own = rep.ranks[0].contour.projected;
    assert!(rep.ranks[1].contour.projected > 0, "rank 1 has points");
    // the weld's counts reach every rank, and its shares add up
    let c = &rep.report.contour;
    let shares: u64 = rep.ranks.iter().map(|r| r.contour.projected).sum();
    if c.projected != shares || c.points_per_isovalue.iter().sum::<u64>() != shares {
        bad.push(format!(
            "weld counts: {} points, shares {shares}",
            c.projected
        ));
    }
    if let Some(s) = &first {
        if s.points.len() as u64 != c.projected {
            bad.push(format!(
                "{} points welded, {} reported",
                s.points.len(),
                c.projected
            ));
        }
    }

    // a rank waiting for a slower one does not spin: rank 1's fits pause 1.5 s, and rank 0
    // waits for them in the agreement after its own, with its clock running but not its CPU
    let pause = 1.5;
    let mut paused = false;
    let mut slow = |_: &isoscatter::FitProgress| {
        if rank == 1 && !paused {
            paused = true;
            std::thread::sleep(std::time::Duration::from_secs_f64(pause));
        }
        ControlFlow::Continue(())
    };
    let mut opts = Options::default();
    opts.fit_progress = Some(&mut slow);
    let mut surface = Surface::new();
    match distributed::extract_into(&world, &data, &iso, &p, &mut surface, opts) {
        Ok(rep) => {
            let r0 = &rep.ranks[0];
            let waited = r0.timings.preprocess - r0.preprocess_cpu_seconds;
            if waited < 0.7 * pause {
                bad.push(format!(
                    "rank 0 waited {:.2} s of its {:.2} s of preprocessing without CPU, \
                     not about {pause} s: a wait that polls",
                    waited, r0.timings.preprocess
                ));
            }
        }
        Err(e) => bad.push(format!("a run with slow fits on rank 1: {e:?}")),
    }

    // cancellation on rank 1 (its range holds more than one batch of stencils)
    let mut cancel = |_: &Progress| {
        if rank == 1 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    };
    let mut opts = Options::default();
    opts.progress = Some(&mut cancel);
    let r = distributed::extract_into(&world, &data, &iso, &p, &mut Surface::new(), opts);
    let ok = match (&r, rank) {
        (Err(DistributedError::Pipeline { rank: 1, source }), 1) => {
            matches!(source, Error::Contour(ContourError::Cancelled { .. }))
        }
        (Err(DistributedError::OtherRank { rank: 1, phase }), _) => *phase == "contouring",
        _ => false,
    };
    if !ok {
        bad.push(format!("cancel on rank 1: {r:?}"));
    }

    // rank 0's sink fails on the first points of rank 1 (then on finish)
    for (limit, fail_finish, phase) in [(own, false, "writing"), (u64::MAX, true, "writing")] {
        let mut sink = Failing {
            limit,
            got: 0,
            fail_finish,
        };
        let r = distributed::extract_into(&world, &data, &iso, &p, &mut sink, Options::default());
        let ok = match (&r, rank) {
            (Err(DistributedError::Pipeline { rank: 0, source }), 0) => {
                matches!(source, Error::Contour(ContourError::Sink { .. }))
            }
            (Err(DistributedError::OtherRank { rank: 0, phase: ph }), _) => *ph == phase,
            _ => false,
        };
        if !ok {
            bad.push(format!(
                "sink failure (limit {limit}, finish {fail_finish}): {r:?}"
            ));
        }
    }

    // the first margin: with none at all a seed asks outside its rank's region, and the run
    // starts again with the safe margin; the surface is the first run's either way
    // (the tracking margin restarts or not, by the data: its surface is the first run's too)
    for (margin, restart) in [
        (FirstMargin::Cells(0.0), Some(true)),
        (FirstMargin::Safe, Some(false)),
        (FirstMargin::Tracking, None),
    ] {
        let mut d = DistributedOptions::default();
        d.first_margin = margin;
        let mut surface = Surface::new();
        let r = distributed::extract_into_with(
            &world,
            &data,
            &iso,
            &p,
            &mut surface,
            Options::default(),
            d,
        );
        match r {
            Ok(rep) if restart.is_some_and(|r| r != rep.restarted) => bad.push(format!(
                "{margin:?}: restarted {}, not {restart:?}",
                rep.restarted
            )),
            Ok(_) if rank == 0 && Some(&surface.points) != first.as_ref().map(|s| &s.points) => {
                bad.push(format!("{margin:?}: another surface than the first run's"))
            }
            Ok(_) => {}
            Err(e) => bad.push(format!("{margin:?}: {e:?}")),
        }
    }

    // a failure wins over a restart: rank 1 cancels once, in the first pass of a run that
    // would restart (no margin); the run ends with the cancellation, not with a second
    // attempt that succeeds
    let mut cancelled = false;
    let mut cancel_once = |_: &Progress| {
        if rank == 1 && !cancelled {
            cancelled = true;
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    };
    let mut opts = Options::default();
    opts.progress = Some(&mut cancel_once);
    let mut d = DistributedOptions::default();
    d.first_margin = FirstMargin::Cells(0.0);
    let r = distributed::extract_into_with(&world, &data, &iso, &p, &mut Surface::new(), opts, d);
    let ok = match (&r, rank) {
        (Err(DistributedError::Pipeline { rank: 1, source }), 1) => {
            matches!(source, Error::Contour(ContourError::Cancelled { .. }))
        }
        (Err(DistributedError::OtherRank { rank: 1, .. }), _) => true,
        _ => false,
    };
    if !ok {
        bad.push(format!("cancel once on rank 1 with no margin: {r:?}"));
    }

    // and the communicator is clean afterwards
    let (again, _) = distributed::extract(&world, &data, &iso, &p).expect("a clean run");
    if again.map(|s| s.points) != first.map(|s| s.points) {
        bad.push("a later run differs from the first".into());
    }
    for b in &bad {
        eprintln!("rank {rank}: {b}");
    }
    drop(universe);
    std::process::exit(if bad.is_empty() { 0 } else { 1 });
}

fn mpirun(np: usize, child: &str, args: &[&str]) -> Output {
    let exe = std::env::current_exe().expect("the test's own path");
    let np = np.to_string();
    let mut cmd = Command::new("timeout");
    cmd.args([TIMEOUT, "mpirun", "-np", &np])
        .args(["--oversubscribe", "--bind-to", "none"])
        .args(["--mca", "mpi_yield_when_idle", "1"])
        .args(["-x", CHILD])
        .arg(exe)
        .args(args)
        .env(CHILD, child)
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .env("OMPI_MCA_rmaps_base_oversubscribe", "1");
    cmd.output().expect("timeout and mpirun start")
}

fn show(o: &Output) -> String {
    format!(
        "status {:?}\n--- stdout\n{}--- stderr\n{}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// A small data set with two nested surfaces: the distance to the centre of the unit cube,
/// at 3000 random points, as CSV.
fn write_csv(dir: &Path) -> PathBuf {
    let pts = datasets::uniform_cube(3000, 11);
    let c = Point3::new(0.5, 0.5, 0.5);
    let mut s = String::from("x,y,z,value\n");
    for p in &pts {
        s.push_str(&format!("{},{},{},{}\n", p.x, p.y, p.z, (p - c).norm()));
    }
    let path = dir.join("ball.csv");
    std::fs::write(&path, s).expect("the CSV is written");
    path
}

/// The data of [`write_csv`] as a NumPy N×4 `<f8` array (C order), the value of point `nan`
/// (if any) not a number.
fn write_npy(dir: &Path, name: &str, nan: Option<usize>) -> PathBuf {
    let pts = datasets::uniform_cube(3000, 11);
    let c = Point3::new(0.5, 0.5, 0.5);
    let mut b = Vec::with_capacity(32 * pts.len());
    for (i, p) in pts.iter().enumerate() {
        let v = if nan == Some(i) {
            f64::NAN
        } else {
            (p - c).norm()
        };
        for x in [p.x, p.y, p.z, v] {
            b.extend(x.to_le_bytes());
        }
    }
    let b = npy::npy("'<f8'", false, &format!("({}, 4)", pts.len()), &b);
    let path = dir.join(name);
    std::fs::write(&path, b).expect("the .npy is written");
    path
}

fn same_bytes(a: &Path, b: &Path) -> Result<usize, String> {
    let x = std::fs::read(a).map_err(|e| format!("{}: {e}", a.display()))?;
    let y = std::fs::read(b).map_err(|e| format!("{}: {e}", b.display()))?;
    if x != y {
        let at = x.iter().zip(&y).position(|(p, q)| p != q);
        return Err(format!(
            "{} ({} bytes) and {} ({} bytes) differ (first at byte {at:?})",
            a.display(),
            x.len(),
            b.display(),
            y.len()
        ));
    }
    Ok(x.len())
}

fn driver() {
    let dir = std::env::temp_dir().join(format!("isoscatter-mpi-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    let csv = write_csv(&dir);
    let csv_s = csv.to_str().expect("a UTF-8 path").to_string();
    let mut failures = Vec::new();

    // the one-process reference: `isoscatter extract`
    let reference = dir.join("ref.ply");
    let ref_mesh = dir.join("ref-mesh.ply");
    let code = isoscatter_cli::run([
        "isoscatter",
        "-q",
        "extract",
        &csv_s,
        "--iso",
        "0.3",
        "--iso",
        "0.15",
        "-o",
        reference.to_str().unwrap(),
        "--mesh",
        ref_mesh.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "the reference run succeeds");
    // and without a mesh (the faces are then not sent between the ranks)
    let ref_points = dir.join("ref-points.ply");
    let code = isoscatter_cli::run([
        "isoscatter",
        "-q",
        "extract",
        &csv_s,
        "--iso",
        "0.3",
        "--iso",
        "0.15",
        "-o",
        ref_points.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "the reference run without a mesh succeeds");
    let names = |base: &Path| -> Vec<PathBuf> {
        [0.3, 0.15]
            .iter()
            .map(|&v| isoscatter_cli::internals::output_path(base, v, 2))
            .collect()
    };
    let ref_files: Vec<PathBuf> = names(&reference)
        .into_iter()
        .chain(names(&ref_mesh))
        .collect();
    for f in &ref_files {
        let n = std::fs::metadata(f).map(|m| m.len()).unwrap_or(0);
        assert!(n > 2000, "{}: a reference surface ({n} bytes)", f.display());
    }

    let ref_points = names(&ref_points);
    for (np, with_mesh) in [1, 2, 3].into_iter().flat_map(|n| [(n, true), (n, false)]) {
        let tag = if with_mesh { "" } else { "-points" };
        let out = dir.join(format!("np{np}{tag}.ply"));
        let mesh = dir.join(format!("np{np}-mesh.ply"));
        let mut args = vec![
            "-v",
            "extract",
            &csv_s,
            "--iso",
            "0.3",
            "--iso",
            "0.15",
            "-o",
            out.to_str().unwrap(),
        ];
        if with_mesh {
            args.extend(["--mesh", mesh.to_str().unwrap()]);
        } else {
            // one thread a rank: the global pool must be built before the reading uses rayon
            args.extend(["--threads", "1"]);
        }
        let o = mpirun(np, "extract", &args);
        if !o.status.success() {
            failures.push(format!("-np {np}: mpirun failed\n{}", show(&o)));
            continue;
        }
        let (got, refs): (Vec<PathBuf>, &[PathBuf]) = if with_mesh {
            (
                names(&out).into_iter().chain(names(&mesh)).collect(),
                &ref_files,
            )
        } else {
            (names(&out), &ref_points)
        };
        for (g, r) in got.iter().zip(refs) {
            // Open MPI refusing to start exits 0: the file must exist
            if !g.exists() {
                failures.push(format!("-np {np}: no {}\n{}", g.display(), show(&o)));
                continue;
            }
            match same_bytes(g, r) {
                Ok(n) => println!("-np {np}: {} = {} ({n} bytes)", g.display(), r.display()),
                Err(e) => failures.push(format!("-np {np}: {e}\n{}", show(&o))),
            }
        }
        let ranks = String::from_utf8_lossy(&o.stdout)
            .lines()
            .filter(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit()))
            .count();
        if ranks < np {
            failures.push(format!("-np {np}: {ranks} rank lines\n{}", show(&o)));
        }
        let stray: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
            .collect();
        if !stray.is_empty() {
            failures.push(format!("-np {np}: temporary files left: {stray:?}"));
        }
    }

    // a binary file, each rank reading only its part at its offsets: the same bytes
    let npy = write_npy(&dir, "ball.npy", None);
    let npy_s = npy.to_str().unwrap().to_string();
    let npy_ref = dir.join("npy-ref.ply");
    let code = isoscatter_cli::run([
        "isoscatter",
        "-q",
        "extract",
        &npy_s,
        "--iso",
        "0.3",
        "-o",
        npy_ref.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "the .npy reference run succeeds");
    for np in [2, 3] {
        let out = dir.join(format!("npy-np{np}.ply"));
        let o = mpirun(
            np,
            "extract",
            &[
                "extract",
                &npy_s,
                "--iso",
                "0.3",
                "-o",
                out.to_str().unwrap(),
            ],
        );
        match (o.status.success(), same_bytes(&out, &npy_ref)) {
            (true, Ok(n)) => println!(
                "-np {np}: parts of {} read at offsets: {n} bytes, the same",
                npy.display()
            ),
            (_, e) => failures.push(format!("-np {np}: parts of the .npy: {e:?}\n{}", show(&o))),
        }
    }
    // a NaN in the last rank's part: that rank names the point, the job fails, no output
    let bad = write_npy(&dir, "bad.npy", Some(2900));
    let out = dir.join("bad.ply");
    let o = mpirun(
        3,
        "extract",
        &[
            "extract",
            bad.to_str().unwrap(),
            "--iso",
            "0.3",
            "-o",
            out.to_str().unwrap(),
        ],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    if o.status.code() != Some(1)
        || !err.contains("(rank 2)")
        || !err.contains("point 2900")
        || out.exists()
    {
        failures.push(format!(
            "a NaN in rank 2's part was not reported\n{}",
            show(&o)
        ));
    } else {
        println!(
            "a NaN in rank 2's part: {}",
            err.lines().find(|l| l.contains("point 2900")).unwrap_or("")
        );
    }

    // a panic on rank 1 aborts the job (timeout would exit 124 on a hang)
    let o = mpirun(3, "panic", &[]);
    let code = o.status.code();
    if o.status.success() || code == Some(124) || code == Some(137) {
        failures.push(format!("a panic did not abort the job\n{}", show(&o)));
    } else if !String::from_utf8_lossy(&o.stderr).contains("injected panic") {
        failures.push(format!("the panic message is not shown\n{}", show(&o)));
    } else {
        println!("a panic on rank 1 aborted the job ({:?})", o.status);
    }

    // different input on rank 1 is reported on every rank
    let o = mpirun(2, "mismatch", &[]);
    if !o.status.success() {
        failures.push(format!("an input mismatch was not reported\n{}", show(&o)));
    } else {
        println!("an input mismatch is reported on every rank");
    }

    // each rank passes its own share of the points, at 1, 2 and 3 ranks
    for np in [1, 2, 3] {
        let o = mpirun(np, "shares", &[]);
        if !o.status.success() {
            failures.push(format!("-np {np}: shares\n{}", show(&o)));
        } else {
            println!(
                "-np {np}: the shares' mesh is the one-process mesh of their concatenation, \
                 their plan its partition and their placement its nodes"
            );
        }
    }

    // errors on one rank are errors on all, and leave the communicator clean
    let o = mpirun(2, "faults", &[]);
    if !o.status.success() {
        failures.push(format!(
            "faults were not reported on every rank\n{}",
            show(&o)
        ));
    } else {
        println!("cancellation and sink failures are reported on every rank");
    }

    // a launcher size that is not MPI's world (here: a singleton told it is one of 3)
    let exe = std::env::current_exe().unwrap();
    let single = dir.join("single.ply");
    let o = Command::new("timeout")
        .args([TIMEOUT])
        .arg(&exe)
        .args(["extract", &csv_s, "--iso", "0.3", "-o"])
        .arg(&single)
        .env(CHILD, "extract")
        .env("PMI_SIZE", "3")
        .output()
        .expect("the singleton starts");
    let err = String::from_utf8_lossy(&o.stderr);
    if o.status.code() != Some(1) || !err.contains("PMI_SIZE") || single.exists() {
        failures.push(format!(
            "the launcher mismatch was not reported\n{}",
            show(&o)
        ));
    } else {
        println!(
            "a launcher size mismatch is reported: {}",
            err.lines().next().unwrap_or("")
        );
    }

    let _ = std::fs::remove_dir_all(&dir);
    if !failures.is_empty() {
        for f in &failures {
            eprintln!("FAILED: {f}\n");
        }
        std::process::exit(1);
    }
    println!(
        "test result: ok (mpirun at 1, 2 and 3 ranks, points and meshes, shares, panic, faults, \
         mismatches)"
    );
}
