//! Measurements behind the defaults of `isoscatter-interp`: accuracy of the blended field on
//! the analytic fields for each Hardy-constant rule and with/without the constant term, node
//! statistics on the paper-sized data sets, and evaluation throughput.
//!
//! `cargo run --release -p isoscatter-interp --example measure -- [accuracy] [build] [eval] [crules] [between] [buildtime]`
//! (environment: `FACT=lblt|lu|full|nullspace` and `KERNEL=portable|avx2` for `build`/`eval`, `FACTORS=0.815,3.0` for `crules`;
//! for `between`: `DATA=bucky,si,head,sphere-u,sphere-c,torus-u,torus-c,ml60,ml200` and
//! `RULES=nn3,nn3l,cv1-8-4l,...`, see [`rule`])
//!
//! `between` measures the field between the data points: `|F - f|` at random points near the
//! true isosurface (within 1 % of the domain's side, by the first-order distance
//! `|f - iso| / |∇f|`), RMS, 99th percentile and maximum, the mean signed error, the share of
//! points where `F - iso` and `f - iso` differ in sign, and the interpolation error at the data
//! points; with the build time of each rule, measured back to back in the same run.

use isoscatter_core::analytic::{Gyroid, MarschnerLobb, SphereDistance, TorusDistance};
use isoscatter_core::datasets::{buckyball, head, silicium};
use isoscatter_core::datasets::{clustered_cube, uniform_cube, Rng};
use isoscatter_core::{Aabb, Vector3};
use isoscatter_core::{HardyConstant, InWorld, Params, Point3, ScalarField, ScatteredData};
use isoscatter_interp::{Factorization, Kernel, LocalMethod, MpuField, MpuOptions, Polynomial};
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
                        polynomial: if constant_term {
                            Polynomial::Constant
                        } else {
                            Polynomial::None
                        },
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
        Ok("lu") => Factorization::PartialPivLu,
        _ => Factorization::NullSpace,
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

/// A Hardy rule and polynomial from a name: `nn<factor>`, `fixed<c>`, `cv<min>-<max>-<steps>`,
/// each optionally followed by `c` (constant term) or `l` (linear term); `default` is the
/// default of `Params` and `MpuOptions`.
fn rule(name: &str) -> (Params, MpuOptions) {
    let mut params = Params::default();
    let mut opts = MpuOptions::default();
    if name == "default" {
        return (params, opts);
    }
    let (body, poly) = match name.as_bytes().last() {
        Some(b'l') => (&name[..name.len() - 1], Polynomial::Linear),
        Some(b'c') => (&name[..name.len() - 1], Polynomial::Constant),
        _ => (name, Polynomial::None),
    };
    opts.polynomial = poly;
    params.hardy_c = if let Some(f) = body.strip_prefix("nn") {
        HardyConstant::NearestNeighbour(f.parse().expect("nn<factor>"))
    } else if let Some(c) = body.strip_prefix("fixed") {
        HardyConstant::Fixed(c.parse().expect("fixed<c>"))
    } else if let Some(r) = body.strip_prefix("cv") {
        let v: Vec<&str> = r.split('-').collect();
        HardyConstant::CrossValidated {
            min: v[0].parse().expect("cv<min>-<max>-<steps>"),
            max: v[1].parse().expect("cv<min>-<max>-<steps>"),
            steps: v[2].parse().expect("cv<min>-<max>-<steps>"),
        }
    } else {
        panic!("unknown rule {name}")
    };
    (params, opts)
}

/// A data set with its true field, isovalue and box (world coordinates).
struct Case {
    name: &'static str,
    data: ScatteredData,
    truth: Box<dyn ScalarField>,
    iso: f64,
    bounds: Aabb,
}

fn to_box(p: Point3) -> Point3 {
    Point3::from(p.coords * 2.0 - Vector3::repeat(1.0))
}

fn case(name: &str) -> Case {
    let cube = Aabb::new(Point3::new(-1.0, -1.0, -1.0), Point3::new(1.0, 1.0, 1.0));
    let analytic = |name: &'static str, truth: Box<dyn ScalarField>, pts: Vec<Point3>| {
        let pts: Vec<Point3> = pts.into_iter().map(to_box).collect();
        let vals = pts.iter().map(|p| truth.value(p)).collect();
        Case {
            name,
            data: ScatteredData::new(pts, vals).unwrap(),
            truth,
            iso: 0.0,
            bounds: cube,
        }
    };
    let sphere = || {
        Box::new(SphereDistance {
            center: Point3::origin(),
            radius: 0.6,
        }) as Box<dyn ScalarField>
    };
    let torus = || {
        Box::new(TorusDistance {
            center: Point3::origin(),
            major: 0.5,
            minor: 0.2,
        }) as Box<dyn ScalarField>
    };
    match name {
        "bucky" => Case {
            name: "buckyball",
            data: buckyball::generate(7),
            truth: Box::new(buckyball::Buckyball::new()),
            iso: buckyball::ISOVALUE,
            bounds: buckyball::Buckyball::bounds(),
        },
        "si" => Case {
            name: "silicium",
            data: silicium::generate(1),
            truth: Box::new(silicium::Silicium::new()),
            iso: silicium::ISOVALUE,
            bounds: silicium::Silicium::bounds(),
        },
        "head" => Case {
            name: "head",
            data: head::generate(1),
            truth: Box::new(head::SheppLogan::new()),
            iso: head::ISOVALUE,
            bounds: head::SheppLogan::bounds(),
        },
        "sphere-u" => analytic("sphere-uniform", sphere(), uniform_cube(20_000, 1)),
        "sphere-c" => analytic("sphere-clustered", sphere(), clustered_cube(20_000, 1)),
        "torus-u" => analytic("torus-uniform", torus(), uniform_cube(20_000, 1)),
        "torus-c" => analytic("torus-clustered", torus(), clustered_cube(20_000, 1)),
        "ml60" => Case {
            iso: 0.5,
            ..analytic(
                "marschner-lobb-60k",
                Box::<MarschnerLobb>::default(),
                uniform_cube(60_000, 3),
            )
        },
        "ml200" => Case {
            iso: 0.5,
            ..analytic(
                "marschner-lobb-200k",
                Box::<MarschnerLobb>::default(),
                uniform_cube(200_000, 3),
            )
        },
        other => panic!("unknown data set {other}"),
    }
}

/// `n` points of the box whose first-order distance `|f - iso| / |∇f|` to the true
/// isosurface is at most `band` (world units), by rejection (seeded).
fn near_surface(c: &Case, n: usize, band: f64) -> Vec<Point3> {
    let b = c.bounds;
    let chunk = 65_536usize;
    let mut out = Vec::with_capacity(n);
    for round in 0u64..4_000 {
        let cand: Vec<Point3> = (0..chunk as u64)
            .into_par_iter()
            .filter_map(|i| {
                let mut r = Rng::new(round.wrapping_mul(0x9E37_79B9) ^ (i << 20) ^ 0xB4D);
                let p = Point3::new(
                    r.range(b.min.x, b.max.x),
                    r.range(b.min.y, b.max.y),
                    r.range(b.min.z, b.max.z),
                );
                let (v, g) = c.truth.value_and_gradient(&p);
                ((v - c.iso).abs() <= band * g.norm()).then_some(p)
            })
            .collect();
        out.extend(cand);
        if out.len() >= n {
            break;
        }
    }
    out.truncate(n);
    out
}

fn percentile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[((v.len() - 1) as f64 * q).round() as usize]
}

/// |F - f| between the data points (near the isosurface) and at them, per rule.
fn between() {
    let sets = std::env::var("DATA").unwrap_or("bucky,si,sphere-u,sphere-c,torus-u,torus-c".into());
    let rules = std::env::var("RULES").unwrap_or("nn3,nn3c,nn3l,cv1-8-4,cv1-8-4l".into());
    println!(
        "data,rule,n,test,rms,p99,max,mean_signed,sign_flips,data_max,data_rms,range,\
         build_s,fit_s,locals,fallbacks,retried,rescued,c_median"
    );
    for set in sets.split(',') {
        let c = case(set);
        let side = (0..3)
            .map(|a| c.bounds.max[a] - c.bounds.min[a])
            .fold(0.0, f64::max);
        let test = near_surface(&c, 50_000, 0.01 * side);
        let truth: Vec<f64> = test.par_iter().map(|p| c.truth.value(p)).collect();
        let (lo, hi) = c.data.value_range();
        for name in rules.split(',') {
            let (params, opts) = rule(name);
            let m = MpuField::build_with(&c.data, &params, &opts).unwrap();
            let s = m.stats();
            let n = *m.normalization();
            let f: Vec<f64> = test.par_iter().map(|p| m.value(&n.to_unit(p))).collect();
            let mut e: Vec<f64> = f.iter().zip(&truth).map(|(a, b)| (a - b).abs()).collect();
            let k = e.len() as f64;
            let rms = (e.iter().map(|x| x * x).sum::<f64>() / k).sqrt();
            let mean: f64 = f.iter().zip(&truth).map(|(a, b)| a - b).sum::<f64>() / k;
            let flips = f
                .iter()
                .zip(&truth)
                .filter(|(a, b)| (**a - c.iso).signum() != (**b - c.iso).signum())
                .count() as f64
                / k;
            let max = e.iter().cloned().fold(0.0, f64::max);
            let p99 = percentile(&mut e, 0.99);
            let at: Vec<f64> = c
                .data
                .positions()
                .par_iter()
                .zip(c.data.values())
                .map(|(p, v)| (m.value(&n.to_unit(p)) - v).abs())
                .collect();
            let dmax = at.iter().cloned().fold(0.0, f64::max);
            let drms = (at.iter().map(|x| x * x).sum::<f64>() / at.len() as f64).sqrt();
            println!(
                "{},{name},{},{},{rms:.3e},{p99:.3e},{max:.3e},{mean:+.2e},{flips:.4},{dmax:.1e},{drms:.1e},{:.3},{:.3},{:.3},{},{},{},{},{:.2e}",
                c.name,
                c.data.len(),
                test.len(),
                hi - lo,
                s.construction_time().as_secs_f64(),
                s.fit_time.as_secs_f64(),
                s.local_count,
                s.fallbacks,
                s.retried,
                s.solved_rescued,
                s.hardy_c.median,
            );
        }
    }
}

/// The interpolant's construction time (placement, fits, layout) under two rules, built
/// alternately `REPEAT` times (default 7) in one run: medians, minima and their ratios
/// (`RULES=nn3,default` by default: the previous default against the current one).
fn build_time() {
    let sets = std::env::var("DATA").unwrap_or("bucky,head".into());
    let rules = std::env::var("RULES").unwrap_or("nn3,default".into());
    let rules: Vec<&str> = rules.split(',').collect();
    let repeat: usize = std::env::var("REPEAT").map_or(7, |r| r.parse().unwrap());
    println!("data,rule,median_s,min_s,median_ratio,min_ratio");
    for set in sets.split(',') {
        let c = case(set);
        let mut times = vec![Vec::new(); rules.len()];
        for _ in 0..repeat {
            for (k, name) in rules.iter().enumerate() {
                let (params, opts) = rule(name);
                let m = MpuField::build_with(&c.data, &params, &opts).unwrap();
                times[k].push(m.stats().construction_time().as_secs_f64());
            }
        }
        let med = |v: &mut Vec<f64>| percentile(v, 0.5);
        let base_med = med(&mut times[0].clone());
        let base_min = times[0].iter().cloned().fold(f64::INFINITY, f64::min);
        for (k, name) in rules.iter().enumerate() {
            let m = med(&mut times[k].clone());
            let lo = times[k].iter().cloned().fold(f64::INFINITY, f64::min);
            println!(
                "{},{name},{m:.3},{lo:.3},{:.3},{:.3}",
                c.name,
                m / base_med,
                lo / base_min
            );
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "buildtime") {
        build_time();
        return;
    }
    if args.iter().any(|a| a == "between") {
        between();
        if args.len() == 1 {
            return;
        }
    }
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
