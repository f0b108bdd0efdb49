//! `isoscatter extract` (and `isoscatter demo`'s extraction) under `mpirun -np P`: every
//! rank reads its part of the input (binary PLY and `.npy` at the part's offsets:
//! `isoscatter::io::read_points_part`) and passes it to the run as its share
//! (`distributed::extract_share_into`: no rank holds the whole data; other files are read
//! whole by every rank, which keeps its part of them); rank 0
//! writes the PLY files (under a temporary name, renamed when complete), byte-identical to
//! the one-process command's.
//!
//! ```text
//! cargo build --release --features mpi --example mpi_extract
//! mpirun -np 4 target/release/examples/mpi_extract extract data.csv --iso 0.5 -o surface.ply
//! mpirun -np 4 target/release/examples/mpi_extract demo --data head -o head-demo
//! ```
//! The options are those of `isoscatter extract` and `isoscatter demo` (the demo writes the
//! PLY and `report.json`, no picture). With `-v` rank 0 prints each rank's share: stencils,
//! estimated cost, wall and CPU seconds, bytes sent and received. Exit codes: 0 done,
//! 1 failure, 2 usage.

use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand};
use isoscatter::core::{datasets, Aabb, Normalization, Params};
use isoscatter::distributed::{
    self, DistributedError, DistributedOptions, DistributedReport, FirstMargin, Share,
};
use isoscatter::interp::Kernel;
use isoscatter::io::Precision;
use isoscatter::io::{read_points, read_points_part, PointTable};
use isoscatter::{Options, ScatteredData};
use isoscatter_cli::internals::{
    self as cli, DataSet, DemoArgs, ExtractArgs, InputArgs, ParamArgs,
};
use isoscatter_cli::CliError;
use mpi::collective::SystemOperation;
use mpi::traits::*;

/// `isoscatter extract` and `demo` over MPI.
#[derive(Debug, Parser)]
#[command(name = "mpi_extract")]
struct Cli {
    /// Print each rank's share (on rank 0).
    #[arg(short, long, global = true)]
    verbose: bool,
    /// The margin of the ranks' first parts of the interpolant: `safe` (every value the
    /// contouring may ask for), `tracking` (the blocks' reach: smaller parts; a seed beyond it
    /// builds them again with `safe`), or a number of binning cells.
    #[arg(long, global = true, default_value = "safe", value_parser = first_margin)]
    first_margin: FirstMargin,
    /// Every rank reads the whole input file and runs on the whole data (by default each
    /// reads its own part of the file, of a binary PLY or `.npy` file at its offsets, and
    /// passes it to the run as its share: no rank holds the whole data).
    #[arg(long, global = true)]
    read_whole: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
#[allow(clippy::large_enum_variant)]
enum Command {
    /// As `isoscatter extract`.
    Extract(ExtractArgs),
    /// As `isoscatter demo` (the PLY and report.json, no picture).
    Demo(DemoArgs),
}

/// The input as a rank holds it.
#[allow(clippy::large_enum_variant)]
enum Data {
    /// The whole data (read whole, generated, or on one rank).
    Whole(ScatteredData),
    /// This rank's part of a file read in parts, never gathered (the run takes it as the
    /// rank's share), with the duplicates' policy and the whole data's bounding box.
    Part {
        table: PointTable,
        policy: isoscatter::DuplicatePolicy,
        bounds: Aabb,
    },
}

impl Data {
    /// The whole data's bounding box.
    fn bounds(&self) -> Aabb {
        match self {
            Data::Whole(d) => d.bounds(),
            Data::Part { bounds, .. } => *bounds,
        }
    }
}

/// One job, as the CLI's pipeline sees it.
struct Job {
    data: Data,
    name: String,
    isovalues: Vec<f64>,
    outputs: Vec<PathBuf>,
    meshes: Option<Vec<PathBuf>>,
    params: Params,
    report: Option<PathBuf>,
    kernel: Kernel,
    precision: Option<Precision>,
    /// This rank's wall seconds reading the input: its part (or the file), and the exchange.
    read_seconds: [f64; 2],
    /// Whether the file was read in parts at their offsets.
    read_ranged: bool,
}

/// Runs the command line (public so that `tests/mpi.rs` can run it as its MPI program).
pub fn main() {
    let Some((universe, _threading)) = mpi::initialize_with_threading(mpi::Threading::Funneled)
    else {
        eprintln!("mpi_extract: MPI could not be initialized");
        std::process::exit(1);
    };
    distributed::launcher::abort_on_panic();
    let world = universe.world();
    let rank = world.rank();
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            if rank == 0 {
                let _ = e.print();
            }
            drop(universe);
            std::process::exit(if e.use_stderr() { 2 } else { 0 });
        }
    };
    let threads = match &cli.command {
        Command::Extract(a) => a.threads,
        Command::Demo(a) => a.threads,
    };
    let code = match global_pool(threads)
        .and_then(|()| job(&world, cli.command, cli.read_whole))
        .and_then(|j| run(&world, &j, cli.verbose, cli.first_margin))
    {
        Ok(()) => 0,
        Err(Failure::Usage(m)) => {
            if rank == 0 {
                eprintln!("mpi_extract: {m}");
            }
            2
        }
        Err(Failure::Run(e)) => {
            if rank == 0 || !matches!(e, DistributedError::OtherRank { .. }) {
                eprintln!("mpi_extract: {e}");
                let mut s = std::error::Error::source(&e);
                while let Some(c) = s {
                    eprintln!("  caused by: {c}");
                    s = c.source();
                }
            }
            1
        }
        Err(Failure::Other(m)) => {
            eprintln!("mpi_extract (rank {rank}): {m}");
            1
        }
        Err(Failure::Quiet) => 1,
    };
    drop(universe); // MPI_Finalize
    std::process::exit(code);
}

enum Failure {
    Usage(String),
    Run(DistributedError),
    Other(String),
    /// Another rank failed and said why.
    Quiet,
}

fn job(world: &impl Communicator, cmd: Command, read_whole: bool) -> Result<Job, Failure> {
    match cmd {
        Command::Extract(a) => {
            if let Some(v) = a.iso.iter().find(|v| !v.is_finite()) {
                return Err(Failure::Usage(format!("--iso {v}: not a finite number")));
            }
            let mut sorted = a.iso.clone();
            sorted.sort_by(f64::total_cmp);
            if sorted.windows(2).any(|w| w[0] == w[1]) {
                return Err(Failure::Usage("the same --iso is given twice".into()));
            }
            let (data, read_ranged, read_seconds) = load(world, &a.input, read_whole)?;
            let norm = Normalization::fit(&data.bounds());
            let params = params(&a.params, &norm)?;
            let n = a.iso.len();
            let name = a
                .input
                .input
                .file_stem()
                .map_or_else(|| "data".into(), |s| s.to_string_lossy().into_owned());
            Ok(Job {
                data,
                name,
                outputs: a
                    .iso
                    .iter()
                    .map(|&v| cli::output_path(&a.output, v, n))
                    .collect(),
                meshes: a
                    .mesh
                    .as_ref()
                    .map(|m| a.iso.iter().map(|&v| cli::output_path(m, v, n)).collect()),
                isovalues: a.iso,
                params,
                report: a.report,
                kernel: a.kernel.into(),
                precision: a.precision.fixed(),
                read_seconds,
                read_ranged,
            })
        }
        Command::Demo(a) => {
            let (name, stem, iso) = match a.data {
                DataSet::Buckyball => ("buckyball", "bucky", datasets::buckyball::ISOVALUE),
                DataSet::Silicium => ("silicium", "silicium", datasets::silicium::ISOVALUE),
                DataSet::Head => ("head", "head", datasets::head::ISOVALUE),
                DataSet::Franke => {
                    return Err(Failure::Usage(
                        "--data franke: 2D data are not distributed; expected buckyball, \
                         silicium or head"
                            .into(),
                    ))
                }
            };
            let made = std::fs::create_dir_all(&a.output)
                .map_err(|e| Failure::Other(format!("{}: {e}", a.output.display())));
            together(world, made)?;
            let data = match name {
                "buckyball" => datasets::buckyball::generate(a.seed),
                "silicium" => datasets::silicium::generate(a.seed),
                _ => datasets::head::generate(a.seed),
            };
            Ok(Job {
                data: Data::Whole(data),
                name: name.into(),
                isovalues: vec![iso],
                outputs: vec![a.output.join(format!("{stem}.ply"))],
                meshes: None,
                params: Params::default(),
                report: Some(a.output.join("report.json")),
                kernel: Kernel::Auto,
                precision: None,
                read_seconds: [0.0; 2],
                read_ranged: false,
            })
        }
    }
}

/// `--threads`: the global pool (MPI stays on this, the main, thread), built before anything
/// else uses rayon (reading the input and merging its duplicates do).
fn global_pool(threads: Option<usize>) -> Result<(), Failure> {
    let Some(n) = threads else { return Ok(()) };
    if n == 0 {
        return Err(Failure::Usage("--threads 0: at least 1".into()));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build_global()
        .map_err(|e| Failure::Other(format!("{n} threads: {e}")))
}

fn first_margin(s: &str) -> Result<FirstMargin, String> {
    match s {
        "tracking" => Ok(FirstMargin::Tracking),
        "safe" => Ok(FirstMargin::Safe),
        _ => match s.parse::<f64>() {
            Ok(k) if k.is_finite() && k >= 0.0 => Ok(FirstMargin::Cells(k)),
            _ => Err(format!(
                "{s}: `tracking`, `safe` or a number of cells (at least 0)"
            )),
        },
    }
}

fn run(
    world: &impl Communicator,
    job: &Job,
    verbose: bool,
    first_margin: FirstMargin,
) -> Result<(), Failure> {
    let mut opts = Options::default();
    opts.mesh = job.meshes.is_some();
    opts.interpolant.kernel = job.kernel;
    let cpu0 = distributed::cpu::process_cpu_seconds();
    let mut dist = DistributedOptions::default();
    dist.first_margin = first_margin;
    let out = match &job.data {
        Data::Whole(data) => {
            // the CLI's own sink (same header, same precision rule): byte-identical files
            let mut sink = cli::sink(&cli::Job {
                data,
                name: job.name.clone(),
                isovalues: job.isovalues.clone(),
                outputs: job.outputs.clone(),
                meshes: job.meshes.clone(),
                params: job.params.clone(),
                progress: false,
                kernel: job.kernel,
                precision: job.precision,
            });
            distributed::extract_into_with(
                world,
                data,
                &job.isovalues,
                &job.params,
                &mut sink,
                opts,
                dist,
            )
        }
        Data::Part {
            table,
            policy,
            bounds,
        } => {
            let mut share = Share::new(&table.positions, &table.values);
            share.duplicates = *policy;
            // the header names the distinct points, which only the plan of the parts knows
            // (their merge): the run's own plan, made once more first
            let plan = distributed::plan_shares(world, share, &job.isovalues, &job.params)
                .map_err(Failure::Run)?;
            let precision = job
                .precision
                .unwrap_or_else(|| cli::precision_for(bounds, &job.params));
            let mut sink = cli::file_sink(
                &job.name,
                plan.points(),
                precision,
                job.outputs.clone(),
                job.meshes.clone(),
            );
            drop(plan);
            distributed::extract_share_into(
                world,
                share,
                &job.isovalues,
                &job.params,
                &mut sink,
                opts,
                dist,
            )
        }
    }
    .map_err(Failure::Run)?;
    let cpus = gather_f64(world, distributed::cpu::process_cpu_seconds() - cpu0);
    let rss = gather_f64(world, peak_rss_mib().unwrap_or(f64::NAN));
    let read = gather_f64(world, job.read_seconds[0]);
    let exchange = gather_f64(world, job.read_seconds[1]);
    if world.rank() != 0 {
        return Ok(());
    }
    for m in &out.report.messages {
        eprintln!("warning: {m}");
    }
    if let Some(r) = &job.report {
        let mut v = serde_json::to_value(&out).expect("the report serializes");
        v["data_set"] = job.name.clone().into();
        v["process_cpu_seconds"] = cpus.clone().into();
        v["peak_rss_mib"] = rss.clone().into();
        write_json(r, &v)?;
    }
    println!("{}", cli::table1(&job.name, &out.report));
    if verbose {
        print_ranks(&out, &rss);
        let slowest = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
        if job.read_ranged {
            println!(
                "input: each rank read its part at its offsets in at most {:.2} s, the parts' \
                 bounds were reduced in at most {:.2} s",
                slowest(&read),
                slowest(&exchange)
            );
        } else {
            println!(
                "input: read whole in at most {:.2} s a rank",
                slowest(&read)
            );
        }
    }
    for (i, path) in job.outputs.iter().enumerate() {
        let n = out
            .report
            .contour
            .points_per_isovalue
            .get(i)
            .copied()
            .unwrap_or(0);
        let mut line = format!(
            "{}: {n} points on the isosurface {}",
            path.display(),
            job.isovalues[i]
        );
        if let Some(m) = &job.meshes {
            let f = out
                .report
                .contour
                .faces_per_isovalue
                .get(i)
                .copied()
                .unwrap_or(0);
            line.push_str(&format!("; {}: {f} triangles", m[i].display()));
        }
        println!("{line}");
    }
    println!(
        "done in {:.2} s on {} ranks (imbalance {:.2}{})",
        out.report.timings.total,
        out.ranks.len(),
        out.imbalance(),
        if out.restarted {
            "; the parts were built twice: a seed reached beyond the first margin"
        } else {
            ""
        }
    );
    Ok(())
}

fn print_ranks(out: &DistributedReport, rss: &[f64]) {
    println!(
        "rank  stencils          cost  preproc s  preproc cpu s  contour s  contour cpu s  \
         cpu/stencil ms  gather s  gather cpu s  peak MiB  sent B  received B  local RBFs"
    );
    for (s, mib) in out.ranks.iter().zip(rss) {
        let c = &s.contour;
        let per = if c.stencils > 0 {
            1e3 * s.contour_cpu_seconds / c.stencils as f64
        } else {
            0.0
        };
        println!(
            "{:>4}  {:>16}  {:>12}  {:>9.2}  {:>13.2}  {:>9.2}  {:>13.2}  {:>14.4}  {:>8.3}  \
             {:>12.2}  {:>8.0}  {:>6}  {:>10}  {:>10}",
            s.rank,
            format!("{}..{}", s.stencils.start, s.stencils.end),
            s.estimated_cost,
            s.timings.preprocess,
            s.preprocess_cpu_seconds,
            c.wall_seconds,
            s.contour_cpu_seconds,
            per,
            s.gather_seconds,
            s.gather_cpu_seconds,
            mib,
            s.bytes_sent,
            s.bytes_received,
            s.local_rbfs
        );
    }
}

fn gather_f64(world: &impl Communicator, x: f64) -> Vec<f64> {
    let root = world.process_at_rank(0);
    if world.rank() == 0 {
        let mut all = vec![0.0; world.size() as usize];
        root.gather_into_root(&x, &mut all[..]);
        all
    } else {
        root.gather_into(&x);
        Vec::new()
    }
}

/// The peak resident memory of this process, MiB (Linux: `VmHWM` of `/proc/self/status`).
fn peak_rss_mib() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

fn write_json(path: &Path, v: &serde_json::Value) -> Result<(), Failure> {
    cli::write_json(path, v).map_err(Failure::from)
}

/// Reads the input as `isoscatter extract` does (same options, same readers): each rank its
/// own part ([`read_points_part`]: binary PLY and `.npy` at the part's offsets), then the
/// parts all-gathered in rank order, the file's order; or, with `whole`, the whole file on
/// every rank.
fn load(
    world: &impl Communicator,
    a: &InputArgs,
    whole: bool,
) -> Result<(Data, bool, [f64; 2]), Failure> {
    let t = std::time::Instant::now();
    let opts = cli::read_options(a)?;
    let policy = isoscatter::DuplicatePolicy::from(a.duplicates);
    let (mut ranged, mut read_at) = (false, f64::NAN);
    let table = if whole || world.size() == 1 {
        let table = read_points(&a.input, &opts).map_err(|e| Failure::Other(e.to_string()));
        together(world, table)?
    } else {
        let (rank, size) = (world.rank() as usize, world.size() as usize);
        let part = read_points_part(&a.input, &opts, rank, size)
            .map_err(|e| Failure::Other(e.to_string()));
        let part = together(world, part)?;
        ranged = part.ranged;
        read_at = t.elapsed().as_secs_f64();
        // each rank keeps its part: the run takes it as its share
        let bounds = world_bounds(world, &part.table.positions);
        let seconds = [read_at, t.elapsed().as_secs_f64() - read_at];
        let data = Data::Part {
            table: part.table,
            policy,
            bounds,
        };
        return Ok((data, ranged, seconds));
    };
    let all = t.elapsed().as_secs_f64();
    let seconds = if read_at.is_nan() {
        [all, 0.0]
    } else {
        [read_at, all - read_at]
    };
    let data = ScatteredData::with_policy(table.positions, table.values, policy)
        .map_err(|e| Failure::Other(format!("{}: {e}", a.input.display())))?;
    Ok((Data::Whole(data), ranged, seconds))
}

/// `result` on every rank at once: a rank that failed says why, the others stop with it
/// ([`Failure::Quiet`]) instead of waiting for it in the run's first collective.
fn together<T>(world: &impl Communicator, result: Result<T, Failure>) -> Result<T, Failure> {
    let failed = u32::from(result.is_err());
    let mut any = 0u32;
    world.all_reduce_into(&failed, &mut any, SystemOperation::max());
    match result {
        Ok(_) if any > 0 => Err(Failure::Quiet),
        r => r,
    }
}

/// The bounding box of every rank's `positions` (finite: the parts' reader refuses
/// non-finite coordinates), on every rank.
fn world_bounds(world: &impl Communicator, positions: &[isoscatter::core::Point3]) -> Aabb {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in positions {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    let (mut glo, mut ghi) = ([0.0; 3], [0.0; 3]);
    world.all_reduce_into(&lo[..], &mut glo[..], SystemOperation::min());
    world.all_reduce_into(&hi[..], &mut ghi[..], SystemOperation::max());
    Aabb::new(glo.into(), ghi.into())
}

/// The method's parameters as `isoscatter extract` takes them.
fn params(a: &ParamArgs, norm: &Normalization) -> Result<Params, Failure> {
    Ok(cli::params(a, norm)?)
}

impl From<CliError> for Failure {
    fn from(e: CliError) -> Self {
        match e {
            CliError::Usage(m) => Failure::Usage(m),
            e => Failure::Other(e.to_string()),
        }
    }
}
