//! Measurements behind the 2D defaults of `isoscatter-interp`: accuracy of
//! [`MpuField2`](isoscatter_interp::plane::MpuField2) on the circle's distance and Franke's
//! function for each Hardy-constant rule, node statistics and build times.
//!
//! `cargo run --release -p isoscatter-interp --example plane_measure -- [accuracy] [build]`
//! (environment: `FACTORS=0.815,3.0` restricts the nearest-neighbour factors, `SIZES=2000`
//! the data sizes)

use isoscatter_core::plane::analytic::{CircleDistance, Franke};
use isoscatter_core::plane::datasets::{clustered_square, uniform_square};
use isoscatter_core::plane::Point2;
use isoscatter_core::ScalarField;
use isoscatter_core::{HardyConstant, Params};
use isoscatter_interp::plane::MpuField2;
use isoscatter_interp::MpuOptions;
use rayon::prelude::*;
use std::time::Instant;

fn uniform(n: usize, seed: u64) -> Vec<Point2> {
    uniform_square(n, seed)
}

fn clustered(n: usize, seed: u64) -> Vec<Point2> {
    clustered_square(n, seed)
}

fn fields() -> Vec<(&'static str, Box<dyn ScalarField<2>>)> {
    vec![
        (
            "circle",
            Box::new(CircleDistance {
                center: Point2::new(0.5, 0.5),
                radius: 0.3,
            }),
        ),
        ("franke", Box::new(Franke)),
    ]
}

fn errors(f: &dyn ScalarField<2>, g: &dyn ScalarField<2>, test: &[Point2]) -> (f64, f64) {
    let e: Vec<f64> = test
        .par_iter()
        .map(|p| (f.value(p) - g.value(p)).abs())
        .collect();
    let rms = (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt();
    (rms, e.iter().cloned().fold(0.0, f64::max))
}

fn env_list(name: &str, default: &[f64]) -> Vec<f64> {
    std::env::var(name)
        .ok()
        .map(|s| s.split(',').filter_map(|x| x.trim().parse().ok()).collect())
        .unwrap_or_else(|| default.to_vec())
}

fn accuracy() {
    let factors = env_list("FACTORS", &[0.815, 1.5, 3.0, 4.5, 6.0]);
    let sizes = env_list("SIZES", &[2000.0, 20000.0]);
    let mut rules = vec![HardyConstant::Fixed(0.025)];
    rules.extend(factors.iter().map(|&f| HardyConstant::NearestNeighbour(f)));
    println!("set n field rule rms max fallbacks refined+rescued");
    for (set, gen) in [
        ("uniform", uniform as fn(usize, u64) -> Vec<Point2>),
        ("clustered", clustered),
    ] {
        for &n in &sizes {
            let n = n as usize;
            // Test points from the data's distribution: the same generator continued (the
            // clustered generator's cluster centres depend on the seed).
            let all = gen(n + 100_000, 1);
            let (pts, test) = all.split_at(n);
            for (name, f) in fields() {
                let vals: Vec<f64> = pts.iter().map(|p| f.value(p)).collect();
                for &rule in &rules {
                    let mut p = Params::default();
                    p.hardy_c = rule;
                    let m = MpuField2::from_unit_points(pts, &vals, &p, &MpuOptions::default())
                        .unwrap();
                    let (rms, max) = errors(&m, f.as_ref(), test);
                    let s = m.stats();
                    println!(
                        "{set} {n} {name} {rule:?} {rms:.3e} {max:.3e} {} {}",
                        s.fallbacks,
                        s.solved_refined + s.solved_rescued
                    );
                }
            }
        }
    }
}

fn build() {
    for (set, gen) in [
        ("uniform", uniform as fn(usize, u64) -> Vec<Point2>),
        ("clustered", clustered),
    ] {
        for n in [100_000usize, 1_000_000] {
            let pts = gen(n, 1);
            let vals: Vec<f64> = pts.iter().map(|p| Franke.value(p)).collect();
            let t = Instant::now();
            let m = MpuField2::from_unit_points(
                &pts,
                &vals,
                &Params::default(),
                &MpuOptions::default(),
            )
            .unwrap();
            let wall = t.elapsed().as_secs_f64();
            let s = m.stats();
            let test = gen(n + 200_000, 1).split_off(n);
            let t = Instant::now();
            let sum: f64 = test.par_iter().map(|p| m.value_and_gradient(p).0).sum();
            let eval = t.elapsed().as_secs_f64();
            let cost: (usize, usize) = test[..1000]
                .iter()
                .map(|p| m.evaluation_cost(p))
                .fold((0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
            println!(
                "{set} {n}: build {wall:.2} s (placement {:.2}, fits {:.2}, layout {:.2}); {} nodes ({} interior), levels to {}, {} grown, sizes {}-{} median {} mean {:.1}; fallbacks {}; eval {:.0} k/s (2 threads), {:.1} discs / {:.0} terms per point [{sum:.3}]",
                s.placement_time.as_secs_f64(),
                s.fit_time.as_secs_f64(),
                s.layout_time.as_secs_f64(),
                s.local_count,
                s.interior_local_count,
                s.max_level,
                s.grown,
                s.sizes.min,
                s.sizes.max,
                s.sizes.median,
                s.sizes.mean,
                s.fallbacks,
                test.len() as f64 / eval / 1e3,
                cost.0 as f64 / 1000.0,
                cost.1 as f64 / 1000.0,
            );
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let all = args.is_empty();
    if all || args.iter().any(|a| a == "accuracy") {
        accuracy();
    }
    if all || args.iter().any(|a| a == "build") {
        build();
    }
}
