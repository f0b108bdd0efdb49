//! Measurements behind the defaults of `isoscatter-interp`: accuracy of the blended field on
//! the analytic fields for each Hardy-constant rule and with/without the constant term, node
//! statistics on the paper-sized data sets, and evaluation throughput.
//!
//! `cargo run --release -p isoscatter-interp --example measure -- [accuracy] [build] [eval] [crules]`
//! (environment: `FACT=lblt|lu|full` and `KERNEL=portable|avx2` for `build`/`eval`, `FACTORS=0.815,3.0` for `crules`)

use isoscatter_core::analytic::{Gyroid, MarschnerLobb, SphereDistance, TorusDistance};
use isoscatter_core::datasets::{clustered_cube, uniform_cube, Rng};
use isoscatter_core::{HardyConstant, InWorld, Params, Point3, ScalarField, ScatteredData};
use isoscatter_interp::{Factorization, Kernel, LocalMethod, MpuField, MpuOptions};
use rayon::prelude::*;
use std::time::Instant;

/// CPU seconds used by this process so far (all threads), from /proc (Linux only; 0 elsewhere).
fn cpu_seconds() -> f64 {
    let s = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let rest = s.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = rest.split_whitespace().collect();
    let tick = |i: usize| f.get(i).and_then(|x| x.parse::<f64>().ok()).unwrap_or(0.0);
    (tick(11) + tick(12)) / 100.0
}

fn fields() -> Vec<(&'static str, Box<dyn ScalarField>)> {
    vec![
        (
            "sphere",
            Box::new(SphereDistance {
                center: Point3::origin(),
                radius: 0.6,
            }),
        ),
        (
            "torus",
            Box::new(TorusDistance {
                center: Point3::origin(),
                major: 0.5,
                minor: 0.2,
            }),
        ),
        ("gyroid", Box::new(Gyroid { period: 1.0 })),
        ("marschner-lobb", Box::new(MarschnerLobb::default())),
    ]
}

/// Points uniform in [-1, 1]³ (world coordinates).
fn cube(n: usize, seed: u64) -> Vec<Point3> {
    uniform_cube(n, seed)
        .into_iter()
        .map(|p| Point3::from(p.coords * 2.0 - nalgebra::Vector3::repeat(1.0)))
        .collect()
}

fn errors(f: &dyn ScalarField, g: &dyn ScalarField, test: &[Point3]) -> (f64, f64) {
    let e: Vec<f64> = test
        .par_iter()
        .map(|p| (f.value(p) - g.value(p)).abs())
        .collect();
    let rms = (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt();
    (rms, e.iter().cloned().fold(0.0, f64::max))
}

fn accuracy(sizes: &[usize]) {
    let test = cube(100_000, 99);
    println!("field,n,c_rule,constant_term,rms,max,range,locals,fallbacks,refined,rescued,build_s");
    for (name, f) in fields() {
        for &n in sizes {
            let pts = cube(n, 1);
            let vals: Vec<f64> = pts.iter().map(|p| f.value(p)).collect();
            let data = ScatteredData::new(pts, vals).unwrap();
            let (lo, hi) = data.value_range();
            for (cname, c) in [
                ("fixed0.025", HardyConstant::Fixed(0.025)),
                ("nn0.815", HardyConstant::NearestNeighbour(0.815)),
                ("nn3.0", HardyConstant::NearestNeighbour(3.0)),
            ] {
                for constant_term in [false, true] {
                    let mut params = Params::default();
                    params.hardy_c = c;
                    let opts = MpuOptions {
                        constant_term,
                        ..MpuOptions::default()
                    };
                    let t = Instant::now();
                    let m = MpuField::build_with(&data, &params, &opts).unwrap();
                    let bt = t.elapsed().as_secs_f64();
                    let w = InWorld {
                        field: &m,
                        map: *m.normalization(),
                    };
                    let (rms, max) = errors(&w, f.as_ref(), &test);
                    let s = m.stats();
                    println!(
                        "{name},{n},{cname},{constant_term},{rms:.3e},{max:.3e},{:.3},{},{},{},{},{bt:.2}",
                        hi - lo,
                        s.local_count,
                        s.fallbacks,
                        s.solved_refined,
                        s.solved_rescued
                    );
                }
            }
            // The second interpolant, for comparison.
            let opts = MpuOptions {
                local: LocalMethod::ModifiedShepard,
                ..MpuOptions::default()
            };
            let m = MpuField::build_with(&data, &Params::default(), &opts).unwrap();
            let w = InWorld {
                field: &m,
                map: *m.normalization(),
            };
            let (rms, max) = errors(&w, f.as_ref(), &test);
            println!(
                "{name},{n},shepard,-,{rms:.3e},{max:.3e},{:.3},{},0,0,0,-",
                hi - lo,
                m.stats().local_count
            );
        }
    }
}

/// Hardy-constant rules on uniform and on clustered data: accuracy where the data is, and
/// solve failures.
fn c_rules() {
    let g = Gyroid { period: 0.25 };
    let ml = MarschnerLobb::default();
    println!("data,field,c_rule,rms,max,fallbacks,refined,rescued,locals");
    for (dname, pts, test) in [
        (
            "uniform200k",
            uniform_cube(200_000, 1),
            uniform_cube(100_000, 2),
        ),
        (
            "clustered345k",
            clustered_cube(345_452, 1),
            clustered_cube(100_000, 2),
        ),
    ] {
        for (fname, f) in [("gyroid0.25", &g as &dyn ScalarField), ("ml", &ml)] {
            // Marschner–Lobb on [-1, 1]³: map the unit cube there.
            let world = |p: &Point3| {
                if fname == "ml" {
                    Point3::from(p.coords * 2.0 - nalgebra::Vector3::repeat(1.0))
                } else {
                    *p
                }
            };
            let vals: Vec<f64> = pts.iter().map(|p| f.value(&world(p))).collect();
            let data = ScatteredData::new(pts.clone(), vals).unwrap();
            let factors: Vec<f64> = std::env::var("FACTORS")
                .unwrap_or("0.815,1.6,3.0".into())
                .split(',')
                .map(|x| x.parse().unwrap())
                .collect();
            let mut rules = vec![("fixed0.025".to_string(), HardyConstant::Fixed(0.025))];
            for f in factors {
                rules.push((format!("nn{f}"), HardyConstant::NearestNeighbour(f)));
            }
            for (cname, c) in rules {
                let mut params = Params::default();
                params.hardy_c = c;
                let m = MpuField::build(&data, &params).unwrap();
                let n = m.normalization();
                let e: Vec<f64> = test
                    .par_iter()
                    .map(|p| (m.value(&n.to_unit(p)) - f.value(&world(p))).abs())
                    .collect();
                let rms = (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt();
                let max = e.iter().cloned().fold(0.0, f64::max);
                let s = m.stats();
                println!(
                    "{dname},{fname},{cname},{rms:.3e},{max:.3e},{},{},{},{}",
                    s.fallbacks, s.solved_refined, s.solved_rescued, s.local_count
                );
            }
        }
    }
}

fn build_report(label: &str, pts: Vec<Point3>, params: &Params) -> MpuField {
    let g = Gyroid { period: 0.25 };
    let vals: Vec<f64> = pts.iter().map(|p| g.value(p)).collect();
    let data = ScatteredData::new(pts, vals).unwrap();
    let t = Instant::now();
    let cpu = cpu_seconds();
    let factorization = match std::env::var("FACT").as_deref() {
        Ok("lblt") => Factorization::Lblt,
        Ok("full") => Factorization::FullPivLu,
        _ => Factorization::PartialPivLu,
    };
    let kernel = match std::env::var("KERNEL").as_deref() {
        Ok("portable") => Kernel::Portable,
        Ok("avx2") => Kernel::Avx2,
        _ => Kernel::Auto,
    };
    let opts = MpuOptions {
        factorization,
        kernel,
        ..MpuOptions::default()
    };
    let m = MpuField::build_with(&data, params, &opts).unwrap();
    let s = m.stats();
    println!(
        "{label} ({factorization:?}, kernel {:?}): build cpu {:.2}s",
        s.kernel,
        cpu_seconds() - cpu
    );
    println!(
        "{label}: n={} total={:.2}s (octree {:.2}s placement {:.2}s fit {:.2}s layout {:.2}s)",
        s.points,
        t.elapsed().as_secs_f64(),
        s.octree_time.as_secs_f64(),
        s.placement_time.as_secs_f64(),
        s.fit_time.as_secs_f64(),
        s.layout_time.as_secs_f64()
    );
    println!(
        "  locals={} (interior {}), internal={}, max_level={}, grown={}, oversized={}",
        s.local_count, s.interior_local_count, s.internal_count, s.max_level, s.grown, s.oversized
    );
    println!("  sizes {:?}", s.sizes);
    println!("  histogram (by 10s) {:?}", s.size_histogram);
    println!(
        "  solves direct={} refined={} rescued={} fallbacks={}; c {:?}",
        s.solved_direct, s.solved_refined, s.solved_rescued, s.fallbacks, s.hardy_c
    );
    println!(
        "  residual {:?}; stored terms {}",
        s.residual, s.stored_terms
    );
    let data_pts = data.positions();
    let mut worst = 0.0f64;
    for (p, v) in data_pts.iter().zip(data.values()) {
        let u = m.normalization().to_unit(p);
        worst = worst.max((m.value(&u) - v).abs());
    }
    let (lo, hi) = data.value_range();
    println!(
        "  max interpolation error at data points {:.3e} (range {:.3})",
        worst,
        hi - lo
    );
    m
}

fn eval(m: &MpuField, label: &str) {
    let d = *m.domain();
    let mut r = Rng::new(5);
    let q: Vec<Point3> = (0..1_000_000)
        .map(|_| {
            Point3::new(
                r.range(d.min.x, d.max.x),
                r.range(d.min.y, d.max.y),
                r.range(d.min.z, d.max.z),
            )
        })
        .collect();
    let (mut nodes, mut terms) = (0, 0);
    for p in &q[..10_000] {
        let (n, t) = m.evaluation_cost(p);
        nodes += n;
        terms += t;
    }
    println!(
        "  {label}: per evaluation {:.1} nodes, {:.0} terms",
        nodes as f64 / 1e4,
        terms as f64 / 1e4
    );
    {
        let t = Instant::now();
        let cpu = cpu_seconds();
        let s: f64 = q.iter().map(|p| m.weight_sum(p)).sum();
        println!(
            "  {label} traversal only (weight_sum), 1 thread: {:.0} /s wall, {:.0} per cpu-second ({s:.1})",
            q.len() as f64 / t.elapsed().as_secs_f64(),
            q.len() as f64 / (cpu_seconds() - cpu)
        );
    }
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let t = Instant::now();
        let cpu = cpu_seconds();
        let s: f64 = pool.install(|| q.par_iter().map(|p| m.value_and_gradient(p).0).sum());
        let dt = t.elapsed().as_secs_f64();
        let dc = cpu_seconds() - cpu;
        println!(
            "  {label} eval {threads} thread(s): {:.0} /s wall, {:.0} per cpu-second (checksum {s:.3})",
            q.len() as f64 / dt,
            q.len() as f64 / dc
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let all = args.is_empty();
    let has = |s: &str| all || args.iter().any(|a| a == s);
    if args.iter().any(|a| a == "crules") {
        c_rules();
    }
    if has("accuracy") {
        accuracy(&[20_000, 200_000]);
    }
    if has("build") || has("eval") {
        let mut params = Params::default();
        let rules = if has("build") {
            vec![
                HardyConstant::Fixed(0.025),
                HardyConstant::NearestNeighbour(0.815),
            ]
        } else {
            vec![Params::default().hardy_c]
        };
        for c in rules {
            params.hardy_c = c;
            println!("== hardy_c {c:?}");
            let a = build_report("uniform 20,000", uniform_cube(20_000, 1), &params);
            if has("eval") {
                eval(&a, "uniform 20,000");
            }
            let b = build_report("clustered 345,452", clustered_cube(345_452, 1), &params);
            if has("eval") {
                eval(&b, "clustered 345,452");
            }
        }
    }
}
