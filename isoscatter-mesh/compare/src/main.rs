//! Writes the benchmark point sets of `benches/delaunay.rs` (random and voxel-centre sets of
//! 30, 50, 100, 300 points; 100,000 random points; plus integer-lattice sets) to a binary file for `cgal_delaunay.cpp`,
//! and times `isoscatter_mesh::Delaunay3` on them in thread CPU time.
//!
//! Usage: `delaunay-compare <points.bin>`. Prints one line per group:
//! `ours <group> <n> <sets timed> <µs per set> <sets/s> <finite tets per set>`.
//!
//! File format (little endian): `u32` group count; per group: `u32` name length, name bytes,
//! `u32` timed repetitions, `u32` number of distinct sets, `u32` points per set; per set:
//! `u32` our finite tetrahedron count, then `3·n` `f64` coordinates.

#![forbid(unsafe_code)]

use isoscatter_core::datasets::{uniform_cube, Rng};
use isoscatter_core::Point3;
use isoscatter_mesh::Delaunay3;
use std::hint::black_box;
use std::io::Write;

/// One group of point sets of the same kind and size.
struct Group {
    name: &'static str,
    reps: usize,
    sets: Vec<Vec<Point3>>,
}

/// Voxel centres `(i + ½)·0.1` of the smallest cube holding `n` of them, in scan order,
/// truncated to `n` (as in `benches/delaunay.rs`).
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

/// 64 different random sets of `n` points (as in `benches/delaunay.rs`).
fn random_sets(n: usize) -> Vec<Vec<Point3>> {
    (0..64).map(|s| uniform_cube(n, 1000 + s)).collect()
}

/// Voxel-centre sets, shuffled per set (as in `benches/delaunay.rs`).
fn voxel_sets(n: usize) -> Vec<Vec<Point3>> {
    shuffled(&voxel_centres(n))
}

/// Integer lattice points `(i, j, k)` of the smallest cube holding `n`, truncated to `n` and
/// shuffled per set: as degenerate as voxel centres, but every predicate value is exact in
/// floating point (not in the criterion bench; here to show where CGAL's filters succeed).
fn lattice_sets(n: usize) -> Vec<Vec<Point3>> {
    let base: Vec<Point3> = voxel_centres(n)
        .iter()
        .map(|p| (p.coords * 10.0).map(|c| (c - 0.5).round()).into())
        .collect();
    shuffled(&base)
}

/// 64 copies of `base`, each in a different random order.
fn shuffled(base: &[Point3]) -> Vec<Vec<Point3>> {
    (0..64)
        .map(|s| {
            let mut rng = Rng::new(77 + s);
            let mut v = base.to_vec();
            for i in (1..v.len()).rev() {
                v.swap(i, rng.below(i + 1));
            }
            v
        })
        .collect()
}

/// CPU time of the calling thread in nanoseconds (`/proc/thread-self/schedstat`, the same
/// clock as `CLOCK_THREAD_CPUTIME_ID`).
fn thread_cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse().ok())
        .expect("/proc/thread-self/schedstat is needed (Linux)")
}

fn groups() -> Vec<Group> {
    let mut g = Vec::new();
    for &n in &[30usize, 50, 100, 300] {
        // About 600,000 inserted points per group: 0.5–2 s of CPU time.
        let reps = 600_000 / n;
        g.push(Group {
            name: "random",
            reps,
            sets: random_sets(n),
        });
        g.push(Group {
            name: "voxel",
            reps,
            sets: voxel_sets(n),
        });
        g.push(Group {
            name: "lattice",
            reps,
            sets: lattice_sets(n),
        });
    }
    g.push(Group {
        name: "random",
        reps: 5,
        sets: vec![uniform_cube(100_000, 5)],
    });
    g
}

fn put(out: &mut Vec<u8>, x: u32) {
    out.extend_from_slice(&x.to_le_bytes());
}

fn main() {
    let path = std::env::args()
        .nth(1)
        .expect("usage: delaunay-compare <points.bin>");
    let groups = groups();
    let mut dt = Delaunay3::new();
    let mut file = Vec::new();
    put(&mut file, groups.len() as u32);
    for g in &groups {
        let n = g.sets[0].len();
        put(&mut file, g.name.len() as u32);
        file.extend_from_slice(g.name.as_bytes());
        put(&mut file, g.reps as u32);
        put(&mut file, g.sets.len() as u32);
        put(&mut file, n as u32);
        // Untimed pass: warm-up, and the tet counts for the C++ side to check.
        let mut counts = Vec::with_capacity(g.sets.len());
        for s in &g.sets {
            dt.triangulate(s).expect("triangulate");
            counts.push(dt.tets().len());
            put(&mut file, dt.tets().len() as u32);
            for p in s {
                for c in [p.x, p.y, p.z] {
                    file.extend_from_slice(&c.to_le_bytes());
                }
            }
        }
        let t0 = thread_cpu_ns();
        let mut sum = 0usize;
        for r in 0..g.reps {
            dt.triangulate(black_box(&g.sets[r % g.sets.len()]))
                .expect("triangulate");
            sum += black_box(dt.tets().len());
        }
        let ns = (thread_cpu_ns() - t0) as f64;
        let us = ns / 1e3 / g.reps as f64;
        let tets = sum as f64 / g.reps as f64;
        println!(
            "ours {} {} {} {:.3} {:.1} {:.1}",
            g.name,
            n,
            g.reps,
            us,
            1e6 / us,
            tets
        );
    }
    std::fs::File::create(&path)
        .and_then(|mut f| f.write_all(&file))
        .expect("write points file");
}
