//! The partitioned preprocessing measured (issue 16): each rank makes its own share of `n`
//! uniform points of the Marschner–Lobb field on `[-1, 1]³` (in situ: no file), then either
//! plans the run of the shares without gathering them (`plan`:
//! [`distributed::plan_shares`]), places its interpolation nodes without gathering them
//! (`place`: [`distributed::place_shares`]; `whole`, on one rank: the one-process octree,
//! grid and placement of the same points, for comparison), builds its part of the
//! interpolant for its region of a run from the placed nodes and fits (`part`:
//! [`distributed::build_run_part`]; `field`, on one rank: the one-process field;
//! both print a hash of the value and gradient bits at 20,000 probes, which must agree at
//! every number of ranks), gathers the points of its stencil windows (`windows`:
//! [`distributed::window_points`]) or runs it (`run`:
//! [`distributed::extract_share_into`], the surface counted, not kept; `gathered`: every
//! rank makes the whole data and runs [`distributed::extract_into`]). Each rank prints its
//! wall and CPU seconds and its peak RSS; rank 0 the plan or the run's partition.
//!
//! ```text
//! cargo build --release --features mpi --example mpi_plan
//! mpirun -np 2 target/release/examples/mpi_plan plan 10000000
//! mpirun -np 2 target/release/examples/mpi_plan run 1000000
//! ```
//! The points are made in chunks of 65,536, each from its own seed, and rank `r` makes the
//! chunks of its range: the data are the same at any number of ranks. `N` = `head`: the
//! demo's head set instead (345,452 points), each rank its contiguous share.

use isoscatter::core::analytic::MarschnerLobb;
use isoscatter::core::datasets::Rng;
use isoscatter::core::{Point3, ScalarField};
use isoscatter::distributed::{self, cpu, Share};
use isoscatter::{Options, Params, Sink, SinkError, SurfacePoint};
use mpi::traits::*;
use std::time::Instant;

/// Points a chunk.
const CHUNK: usize = 1 << 16;

/// The points of chunks `chunks` of `n` in all (the last chunk may be short).
fn make(n: usize, chunks: std::ops::Range<usize>) -> (Vec<Point3>, Vec<f64>) {
    let ml = MarschnerLobb::default();
    let mut pts = Vec::new();
    let mut vals = Vec::new();
    for c in chunks {
        let mut rng = Rng::new(0x15050 + c as u64);
        for _ in c * CHUNK..((c + 1) * CHUNK).min(n) {
            let p = Point3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            );
            vals.push(ml.value(&p));
            pts.push(p);
        }
    }
    (pts, vals)
}

/// Counts the surface's points.
#[derive(Default)]
struct Count(u64);

impl Sink for Count {
    fn points(&mut self, points: &[SurfacePoint]) -> Result<(), SinkError> {
        self.0 += points.len() as u64;
        Ok(())
    }
}

/// The process's peak resident set (`VmHWM`), MiB.
fn peak_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (mode, n) = match args.as_slice() {
        [_, mode, n]
            if [
                "plan", "place", "whole", "part", "field", "windows", "run", "gathered",
            ]
            .contains(&mode.as_str()) =>
        {
            match n.parse::<usize>() {
                Ok(n) => (mode.clone(), n),
                Err(_) if n == "head" => (mode.clone(), 0),
                Err(e) => usage(&format!("{n}: {e}")),
            }
        }
        _ => usage("expected a mode and a number of points"),
    };
    let universe = mpi::initialize().expect("MPI initializes");
    distributed::launcher::abort_on_panic();
    let world = universe.world();
    let (rank, size) = (world.rank() as usize, world.size() as usize);
    // `head`: the head set (345,452 points of the demo, seed 1), each rank its contiguous
    // share; else `n` uniform points of the Marschner–Lobb field
    let ((pts, vals), iso) = if n == 0 {
        let head = isoscatter::core::datasets::head::generate(1);
        let r = if mode == "gathered" {
            0..head.len()
        } else {
            rank * head.len() / size..(rank + 1) * head.len() / size
        };
        let share = (
            head.positions()[r.clone()].to_vec(),
            head.values()[r].to_vec(),
        );
        (share, [isoscatter::core::datasets::head::ISOVALUE])
    } else {
        let chunks = n.div_ceil(CHUNK);
        let mine = if mode == "gathered" {
            0..chunks
        } else {
            rank * chunks / size..(rank + 1) * chunks / size
        };
        (make(n, mine), [0.5])
    };
    let params = Params::default();
    let (t, cpu0) = (Instant::now(), cpu::process_cpu_seconds());
    // `gathered`: the points moved into the whole data (held once, as a caller holds them)
    let given = pts.len();
    let (pts, vals, whole) = if mode == "gathered" {
        let data = isoscatter::ScatteredData::new(pts, vals).expect("valid data");
        (Vec::new(), Vec::new(), Some(data))
    } else {
        (pts, vals, None)
    };
    let share = Share::new(&pts, &vals);
    let line = match mode.as_str() {
        "place" => {
            let options = isoscatter::interp::MpuOptions::default();
            match distributed::place_shares(&world, share, &iso, &params, &options) {
                Ok(p) => {
                    let grown = p.nodes.iter().filter(|n| n.grown).count();
                    format!(
                        "held {}, {} nodes ({grown} grown), {} levels, {} bytes sent, nodes' \
                         fingerprint {:016x}; fits {} nodes from {} points ({} received), {} \
                         bytes of points sent; fits in {:.2} s ({} words)",
                        p.plan.held,
                        p.nodes.len(),
                        p.levels,
                        p.bytes_sent,
                        fingerprint(&p.nodes),
                        p.owned.len(),
                        p.held.len(),
                        p.received,
                        p.point_bytes_sent,
                        p.fit_seconds,
                        p.fits.len()
                    )
                }
                Err(e) => fail(rank, &e),
            }
        }
        "part" => {
            // the regions of a run of the shares (the safe first margin)
            let options = isoscatter::interp::MpuOptions::default();
            let first = distributed::FirstMargin::Safe;
            match distributed::build_run_part(&world, share, &iso, &params, &options, None, first) {
                Ok(part) => {
                    let f = &part.field;
                    let mine = probes_hash(f, |x| part.region.owns(x));
                    let mut all = 0u64;
                    world.all_reduce_into(
                        &mine,
                        &mut all,
                        mpi::collective::SystemOperation::bitwise_xor(),
                    );
                    let p = &part.placement;
                    format!(
                        "{} nodes, fits {} from {} points ({} received); the part keeps {} \
                         nodes ({} imported, {} bytes of fits sent), {} MiB, assembled in \
                         {:.2} s; probes' hash {all:016x}",
                        p.nodes.len(),
                        p.owned.len(),
                        p.held.len(),
                        p.received,
                        f.stats().local_count,
                        part.imported,
                        part.fit_bytes_sent,
                        f.memory().total() >> 20,
                        part.assembly_seconds
                    )
                }
                Err(e) => fail(rank, &e),
            }
        }
        "windows" => match distributed::window_points(&world, share, &iso, &params) {
            Ok(w) => format!(
                "held {} after the plan; its windows' points {} ({} received, {} bytes sent)",
                w.plan.held,
                w.unit.len(),
                w.received,
                w.bytes_sent
            ),
            Err(e) => fail(rank, &e),
        },
        "field" if size == 1 => {
            // one process: the whole field of the same points, and the probes' hash
            use isoscatter::core::{Normalization, Octree, QUERY_LEAF_SIZE};
            let b = isoscatter::core::Aabb::from_points(&pts).expect("points");
            let norm = Normalization::fit(&b);
            let unit: Vec<Point3> = pts.iter().map(|q| norm.to_unit(q)).collect();
            let tree = Octree::with_leaf_size(&unit, QUERY_LEAF_SIZE);
            drop(unit);
            let options = isoscatter::interp::MpuOptions::default();
            let f = isoscatter::interp::MpuField::from_octree(tree, &vals, &params, &options)
                .expect("the field");
            format!(
                "{} nodes, {} MiB; probes' hash {:016x}",
                f.stats().local_count,
                f.memory().total() >> 20,
                probes_hash(&f, |_| true)
            )
        }
        "whole" if size == 1 => {
            // one process: normalization, the octree, the grid and the placement of all the
            // points (no duplicates among uniform random points)
            use isoscatter::core::{BinningGrid, Normalization, Octree, QUERY_LEAF_SIZE};
            use isoscatter::interp::internals::{whole_placement, PlacementSteps};
            let b = isoscatter::core::Aabb::from_points(&pts).expect("points");
            let norm = Normalization::fit(&b);
            let unit: Vec<Point3> = pts.iter().map(|q| norm.to_unit(q)).collect();
            let tree = Octree::with_leaf_size(&unit, QUERY_LEAF_SIZE);
            let grid = BinningGrid::new(&tree, &params.binning).expect("a grid");
            let t_place = Instant::now();
            let options = isoscatter::interp::MpuOptions::default();
            let steps = PlacementSteps::new(&params, &options, grid.bounds(), unit.len());
            let nodes = whole_placement(&tree, &steps);
            let grown = nodes.iter().filter(|n| n.grown).count();
            format!(
                "{} nodes ({grown} grown), placement alone {:.2} s, nodes' fingerprint {:016x}",
                nodes.len(),
                t_place.elapsed().as_secs_f64(),
                fingerprint(&nodes)
            )
        }
        "plan" => match distributed::plan_shares(&world, share, &iso, &params) {
            Ok(plan) => {
                if rank == 0 {
                    println!(
                        "plan: {} points ({} merged), level {} (median {}), {:?} cells, {} \
                         stencils; ranges {:?}, costs {:?}",
                        plan.points(),
                        plan.duplicates_merged,
                        plan.binning_level,
                        plan.median_level,
                        plan.dims,
                        plan.stencils,
                        plan.ranges,
                        plan.costs
                    );
                }
                format!("held {}", plan.held)
            }
            Err(e) => fail(rank, &e),
        },
        _ => {
            let mut count = Count::default();
            let r = if let Some(data) = &whole {
                distributed::extract_into(
                    &world,
                    data,
                    &iso,
                    &params,
                    &mut count,
                    Options::default(),
                )
            } else {
                distributed::extract_share_into(
                    &world,
                    share,
                    &iso,
                    &params,
                    &mut count,
                    Options::default(),
                    Default::default(),
                )
            };
            match r {
                Ok(out) => {
                    let me = &out.ranks[rank];
                    if rank == 0 {
                        println!(
                            "run: {} points, level {}, {} surface points; ranges {:?}, costs \
                             {:?}",
                            out.report.data_points,
                            out.report.binning_level,
                            count.0,
                            out.ranks
                                .iter()
                                .map(|r| r.stencils.clone())
                                .collect::<Vec<_>>(),
                            out.ranks
                                .iter()
                                .map(|r| r.estimated_cost)
                                .collect::<Vec<_>>()
                        );
                    }
                    format!(
                        "octree and grid {:.2} s, partition {:.2} s, local RBFs {:.2} s",
                        me.timings.octree, me.estimate_seconds, me.timings.local_rbf
                    )
                }
                Err(e) => fail(rank, &e),
            }
        }
    };
    println!(
        "rank {rank}: {mode} {:.2} s wall, {:.2} CPU-s, peak {:.0} MiB, {} points given; {line}",
        t.elapsed().as_secs_f64(),
        cpu::process_cpu_seconds() - cpu0,
        peak_mib(),
        given
    );
}

/// The XOR of a hash of each probe's index and the field's value and gradient bits there,
/// over the probes `mine` selects: 20,000 points of the unit cube, the same at any number of
/// ranks.
fn probes_hash(f: &isoscatter::interp::MpuField, mine: impl Fn(&[f64; 3]) -> bool) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut rng = Rng::new(0x9e37);
    let mut acc = 0u64;
    for k in 0..20_000u64 {
        let x = [
            rng.range(0.0, 1.0),
            rng.range(0.0, 1.0),
            rng.range(0.0, 1.0),
        ];
        if mine(&x) {
            let (v, g) = f.value_and_gradient(&Point3::from(x));
            let mut h = std::collections::hash_map::DefaultHasher::new();
            (k, [v, g.x, g.y, g.z].map(f64::to_bits)).hash(&mut h);
            acc ^= h.finish();
        }
    }
    acc
}

/// A hash of the nodes' bits (the same nodes, the same hash, at any number of ranks).
fn fingerprint(nodes: &[isoscatter::interp::internals::NodeSummary]) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    for n in nodes {
        n.center.map(f64::to_bits).hash(&mut h);
        n.radius.to_bits().hash(&mut h);
        (n.level, n.grown, n.points).hash(&mut h);
    }
    h.finish()
}

fn fail(rank: usize, e: &distributed::DistributedError) -> ! {
    eprintln!("rank {rank}: {e}");
    std::process::exit(1)
}

fn usage(why: &str) -> ! {
    eprintln!("mpi_plan: {why}\nusage: mpi_plan plan|place|whole|part|field|windows|run N (whole, field: one rank)");
    std::process::exit(2)
}
