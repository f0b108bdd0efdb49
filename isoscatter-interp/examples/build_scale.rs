//! The interpolant's build alone on uniform random points of the Marschner–Lobb field (the
//! scaling benchmark's data, issue 16), for comparing the local solves and the placement:
//! per-phase wall times, the process's CPU time, node and solve counts.
//!
//! `cargo run --release -p isoscatter-interp --example build_scale -- N [default|lu|lblt|full]...`
//! (`RAYON_NUM_THREADS=1` makes wall time CPU time on a shared machine), or the local fits
//! alone: `-- fit POINTS COUNT [default|lu]...` fits `COUNT` balls of `POINTS` uniform
//! points (the data's density at `POINTS` a node) and prints the CPU microseconds a fit.

use isoscatter_core::analytic::MarschnerLobb;
use isoscatter_core::datasets::uniform_cube;
use isoscatter_core::{Params, Point3, ScalarField};
use isoscatter_interp::{Factorization, MpuField, MpuOptions};
use std::time::Instant;

/// CPU seconds used by this process so far (all threads), from /proc (Linux only; 0 elsewhere).
fn cpu_seconds() -> f64 {
    let s = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let rest = s.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = rest.split_whitespace().collect();
    let tick = |i: usize| f.get(i).and_then(|x| x.parse::<f64>().ok()).unwrap_or(0.0);
    (tick(11) + tick(12)) / 100.0
}

fn factorization(name: &str) -> Factorization {
    match name {
        "lu" => Factorization::PartialPivLu,
        "lblt" => Factorization::Lblt,
        "full" => Factorization::FullPivLu,
        _ => MpuOptions::default().factorization,
    }
}

fn fits(args: &[String]) {
    use isoscatter_core::datasets::Rng;
    use isoscatter_interp::{HardyOptions, HardyRbf};
    let n: usize = args[0].parse().unwrap();
    let count: usize = args[1].parse().unwrap();
    let ml = MarschnerLobb::default();
    let mut r = Rng::new(7);
    let balls: Vec<(Vec<Point3>, Vec<f64>)> = (0..count)
        .map(|_| {
            let c = Point3::new(r.range(-0.9, 0.9), r.range(-0.9, 0.9), r.range(-0.9, 0.9));
            let mut pts = Vec::with_capacity(n);
            while pts.len() < n {
                let d = isoscatter_core::Vector3::new(
                    r.range(-1.0, 1.0),
                    r.range(-1.0, 1.0),
                    r.range(-1.0, 1.0),
                );
                if d.norm() <= 1.0 {
                    pts.push(c + d * 0.05);
                }
            }
            let vals = pts.iter().map(|p| ml.value(p)).collect();
            (pts, vals)
        })
        .collect();
    for name in &args[2..] {
        let o = HardyOptions {
            factorization: factorization(name),
            ..HardyOptions::default()
        };
        let c0 = cpu_seconds();
        let mut worst = 0.0f64;
        for (pts, vals) in &balls {
            let h = HardyRbf::fit(pts, vals, &o).unwrap();
            worst = worst.max(h.residual());
        }
        let us = (cpu_seconds() - c0) / count as f64 * 1e6;
        println!("{name:9} {n} points: {us:.1} µs CPU a fit, worst residual {worst:.2e}");
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(|a| a.as_str()) == Some("fit") {
        return fits(&args[1..]);
    }
    let n: usize = args.first().and_then(|a| a.parse().ok()).unwrap_or(200_000);
    let ml = MarschnerLobb::default();
    let unit = uniform_cube(n, 16);
    let vals: Vec<f64> = unit
        .iter()
        .map(|u| {
            ml.value(&Point3::from(
                u.coords * 2.0 - isoscatter_core::Vector3::repeat(1.0),
            ))
        })
        .collect();
    let names: Vec<&str> = if args.len() > 1 {
        args[1..].iter().map(|s| s.as_str()).collect()
    } else {
        vec!["default", "lu"]
    };
    for name in names {
        let o = MpuOptions {
            factorization: factorization(name),
            ..MpuOptions::default()
        };
        let (c0, t0) = (cpu_seconds(), Instant::now());
        let f = MpuField::from_unit_points(&unit, &vals, &Params::default(), &o).unwrap();
        let (cpu, wall) = (cpu_seconds() - c0, t0.elapsed().as_secs_f64());
        let s = f.stats();
        println!(
            "{name:9} n {n} nodes {} cpu {cpu:.2} s wall {wall:.2} s (placement {:.2} fit {:.2} layout {:.2}) \
             direct {} refined {} rescued {} fallback {} residual median {:.2e} max {:.2e}",
            s.local_count,
            s.placement_time.as_secs_f64(),
            s.fit_time.as_secs_f64(),
            s.layout_time.as_secs_f64(),
            s.solved_direct,
            s.solved_refined,
            s.solved_rescued,
            s.fallbacks,
            s.residual.median,
            s.residual.max,
        );
    }
}
