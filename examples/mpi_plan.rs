//! The partitioned preprocessing measured (issue 16): each rank makes its own share of `n`
//! uniform points of the Marschner–Lobb field on `[-1, 1]³` (in situ: no file), then either
//! plans the run of the shares without gathering them (`plan`:
//! [`distributed::plan_shares`]) or runs it (`run`: [`distributed::extract_share_into`],
//! the surface counted, not kept). Each rank prints its wall and CPU seconds and its peak
//! RSS; rank 0 the plan or the run's partition.
//!
//! ```text
//! cargo build --release --features mpi --example mpi_plan
//! mpirun -np 2 target/release/examples/mpi_plan plan 10000000
//! mpirun -np 2 target/release/examples/mpi_plan run 1000000
//! ```
//! The points are made in chunks of 65,536, each from its own seed, and rank `r` makes the
//! chunks of its range: the data are the same at any number of ranks.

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
        [_, mode, n] if mode == "plan" || mode == "run" => match n.parse::<usize>() {
            Ok(n) => (mode.clone(), n),
            Err(e) => usage(&format!("{n}: {e}")),
        },
        _ => usage("expected a mode and a number of points"),
    };
    let universe = mpi::initialize().expect("MPI initializes");
    distributed::launcher::abort_on_panic();
    let world = universe.world();
    let (rank, size) = (world.rank() as usize, world.size() as usize);
    let chunks = n.div_ceil(CHUNK);
    let (pts, vals) = make(n, rank * chunks / size..(rank + 1) * chunks / size);
    let (iso, params) = ([0.5], Params::default());
    let (t, cpu0) = (Instant::now(), cpu::process_cpu_seconds());
    let share = Share::new(&pts, &vals);
    let line = match mode.as_str() {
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
            let r = distributed::extract_share_into(
                &world,
                share,
                &iso,
                &params,
                &mut count,
                Options::default(),
                Default::default(),
            );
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
        pts.len()
    );
}

fn fail(rank: usize, e: &distributed::DistributedError) -> ! {
    eprintln!("rank {rank}: {e}");
    std::process::exit(1)
}

fn usage(why: &str) -> ! {
    eprintln!("mpi_plan: {why}\nusage: mpi_plan plan|run N");
    std::process::exit(2)
}
