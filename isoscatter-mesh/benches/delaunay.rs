//! Criterion benchmarks of `Delaunay3`: stencil-sized sets (30–300 random and voxel-centre
//! points, reported as sets per second; tets per set are printed once per size, so tets per
//! second follow) and large random sets (100,000 and 1,000,000 points).
//!
//! Times are the benchmark thread's **CPU time** (`/proc/thread-self/schedstat`, on Linux;
//! wall time elsewhere), because the build machine is shared: under load, wall time measures
//! the neighbours. Samples are flat (equal iteration counts) so the scheduler's accounting
//! granularity (a few ms) stays small against each sample.

use criterion::measurement::{Measurement, ValueFormatter};
use criterion::{
    criterion_group, criterion_main, BenchmarkId, Criterion, SamplingMode, Throughput,
};
use isoscatter_core::datasets::{uniform_cube, Rng};
use isoscatter_core::Point3;
use isoscatter_mesh::Delaunay3;
use std::hint::black_box;
use std::time::Duration;

/// Voxel centres `(i + ½)·0.1` of the smallest cube holding `n` of them, in scan order,
/// truncated to `n`: nearly cospherical after rounding, the hard case for exact predicates.
fn voxel_centres(n: usize) -> Vec<Point3> {
    let side = (n as f64).cbrt().ceil() as usize;
    let mut v = Vec::with_capacity(side.pow(3));
    for k in 0..side {
        for j in 0..side {
            for i in 0..side {
                v.push(Point3::new(
                    (i as f64 + 0.5) * 0.1,
                    (j as f64 + 0.5) * 0.1,
                    (k as f64 + 0.5) * 0.1,
                ));
            }
        }
    }
    v.truncate(n);
    v
}

/// 64 different random sets of `n` points (so branch predictors cannot learn one).
fn random_sets(n: usize) -> Vec<Vec<Point3>> {
    (0..64).map(|s| uniform_cube(n, 1000 + s)).collect()
}

/// Voxel-centre sets with the points in a random order per set (stencils do not come sorted).
fn voxel_sets(n: usize) -> Vec<Vec<Point3>> {
    let base = voxel_centres(n);
    (0..64)
        .map(|s| {
            let mut rng = Rng::new(77 + s);
            let mut v = base.clone();
            for i in (1..v.len()).rev() {
                v.swap(i, rng.below(i + 1));
            }
            v
        })
        .collect()
}

/// CPU time of the calling thread in nanoseconds.
fn thread_cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse().ok())
        .unwrap_or_else(|| {
            use std::sync::OnceLock;
            static T0: OnceLock<std::time::Instant> = OnceLock::new();
            T0.get_or_init(std::time::Instant::now).elapsed().as_nanos() as u64
        })
}

/// Criterion measurement: thread CPU time.
struct CpuTime;

/// Formats nanoseconds and per-second throughputs.
struct NsFormatter;

impl ValueFormatter for NsFormatter {
    fn scale_values(&self, ns: f64, values: &mut [f64]) -> &'static str {
        let (f, u) = match ns {
            x if x < 1e3 => (1.0, "ns"),
            x if x < 1e6 => (1e-3, "µs"),
            x if x < 1e9 => (1e-6, "ms"),
            _ => (1e-9, "s"),
        };
        values.iter_mut().for_each(|v| *v *= f);
        u
    }
    fn scale_throughputs(&self, typical: f64, t: &Throughput, values: &mut [f64]) -> &'static str {
        let n = match *t {
            Throughput::Elements(e) | Throughput::ElementsAndBytes { elements: e, .. } => e,
            Throughput::Bytes(b) | Throughput::BytesDecimal(b) => b,
            Throughput::Bits(b) => b,
        } as f64;
        let per_s = n * 1e9 / typical;
        let (d, u) = match per_s {
            x if x < 1e3 => (1.0, " elem/s"),
            x if x < 1e6 => (1e3, "Kelem/s"),
            _ => (1e6, "Melem/s"),
        };
        values.iter_mut().for_each(|v| *v = n * 1e9 / *v / d);
        u
    }
    fn scale_for_machines(&self, _values: &mut [f64]) -> &'static str {
        "ns"
    }
}

impl Measurement for CpuTime {
    type Intermediate = u64;
    type Value = u64;
    fn start(&self) -> u64 {
        thread_cpu_ns()
    }
    fn end(&self, i: u64) -> u64 {
        thread_cpu_ns().saturating_sub(i)
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, v: &u64) -> f64 {
        *v as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        &NsFormatter
    }
}

fn small_sets(c: &mut Criterion<CpuTime>) {
    let mut g = c.benchmark_group("delaunay3_sets");
    g.sampling_mode(SamplingMode::Flat);
    g.sample_size(10)
        .measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_secs(1));
    for &n in &[30usize, 50, 100, 300] {
        let variants = [
            ("random", random_sets(n), usize::MAX),
            ("voxel", voxel_sets(n), usize::MAX),
            // The same random sets inserted in BRIO/Morton order, to choose the default
            // `spatial_sort_threshold`.
            ("random_brio", random_sets(n), 0),
        ];
        for (name, sets, threshold) in variants {
            let mut dt = Delaunay3::new();
            dt.set_spatial_sort_threshold(threshold);
            let tets: usize = sets
                .iter()
                .map(|s| {
                    dt.triangulate(s).unwrap();
                    dt.tets().len()
                })
                .sum();
            eprintln!(
                "delaunay3 {name} n={n}: {:.1} tets per set",
                tets as f64 / sets.len() as f64
            );
            g.throughput(Throughput::Elements(1));
            let mut k = 0;
            g.bench_with_input(BenchmarkId::new(name, n), &sets, |b, sets| {
                b.iter(|| {
                    k = (k + 1) % sets.len();
                    dt.triangulate(black_box(&sets[k])).unwrap();
                    black_box(dt.tets().len())
                })
            });
        }
    }
    g.finish();
}

fn large_sets(c: &mut Criterion<CpuTime>) {
    let mut g = c.benchmark_group("delaunay3_large");
    g.sampling_mode(SamplingMode::Flat);
    g.sample_size(10)
        .measurement_time(Duration::from_secs(5))
        .warm_up_time(Duration::from_secs(1));
    let pts = uniform_cube(100_000, 5);
    let mut dt = Delaunay3::new();
    g.throughput(Throughput::Elements(pts.len() as u64));
    g.bench_function("random_100k", |b| {
        b.iter(|| dt.triangulate(black_box(&pts)).unwrap())
    });
    g.finish();

    let mut g = c.benchmark_group("delaunay3_1m");
    g.sampling_mode(SamplingMode::Flat);
    g.sample_size(10)
        .measurement_time(Duration::from_secs(20))
        .warm_up_time(Duration::from_secs(1));
    let pts = uniform_cube(1_000_000, 6);
    g.throughput(Throughput::Elements(pts.len() as u64));
    g.bench_function("random_1m", |b| {
        b.iter(|| dt.triangulate(black_box(&pts)).unwrap())
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().with_measurement(CpuTime);
    targets = small_sets, large_sets
}
criterion_main!(benches);
