//! The parts of the interpolant that ranks assemble from their placed nodes and fits
//! (`distributed::build_share_part`), against the one-process field, under `mpirun`.

use isoscatter::core::{
    datasets, Aabb, BinningGrid, DuplicatePolicy, Normalization, Octree, QUERY_LEAF_SIZE,
};
use isoscatter::distributed::{self, DistributedError, Share};
use isoscatter::interp::{MpuField, MpuOptions, Region};
use isoscatter::{Params, Point3, ScalarField, ScatteredData};
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;

/// The sum of every rank's `x`.
fn sum(world: &SimpleCommunicator, x: u64) -> u64 {
    let mut s = 0u64;
    world.all_reduce_into(&x, &mut s, mpi::collective::SystemOperation::sum());
    s
}

/// One slab of the domain's `z` range per rank (equal heights), each owning its own
/// half-open range (the first and last reaching to infinity, so that the own boxes
/// partition space).
fn slabs(domain: &Aabb, size: usize) -> Vec<Region> {
    let (z0, z1) = (domain.min.z, domain.max.z);
    let cut = |k: usize| z0 + (z1 - z0) * k as f64 / size as f64;
    (0..size)
        .map(|r| {
            let lo = if r == 0 { f64::NEG_INFINITY } else { cut(r) };
            let hi = if r + 1 == size {
                f64::INFINITY
            } else {
                cut(r + 1)
            };
            Region::slab(cut(r), cut(r + 1), [lo, hi])
        })
        .collect()
}

fn bits(f: &MpuField, x: &Point3) -> [u64; 4] {
    let (v, g) = f.value_and_gradient(x);
    [v, g.x, g.y, g.z].map(f64::to_bits)
}

/// The data sets of the distributed placement's tests: clustered points, a shell with 40
/// duplicates, and small nodes (each with its parameters).
pub fn sets() -> [(&'static str, Vec<Point3>, Params); 3] {
    let mut shell = datasets::shell(6000, 5);
    shell.extend_from_within(100..140);
    let small = {
        let mut p = Params::default();
        p.min_rbf_points = 30;
        p.max_rbf_points = 60;
        p
    };
    [
        (
            "clustered",
            datasets::clustered_cube(8000, 9),
            Params::default(),
        ),
        ("shell", shell, Params::default()),
        ("small nodes", datasets::clustered_cube(5000, 3), small),
    ]
}

/// A data set on one process: the values (the distance to the cube's centre), the data with
/// duplicates merged (the first kept), its unit-cube points and their octree.
pub struct One {
    pub vals: Vec<f64>,
    pub policy: DuplicatePolicy,
    pub whole: ScatteredData,
    pub unit: Vec<Point3>,
    pub tree: Octree,
}

/// [`One`] of `pts`.
pub fn one_process(pts: &[Point3]) -> One {
    let c = Point3::new(0.5, 0.5, 0.5);
    let vals: Vec<f64> = pts.iter().map(|q| (q - c).norm()).collect();
    let policy = DuplicatePolicy::KeepFirst;
    let whole = ScatteredData::with_policy(pts.to_vec(), vals.clone(), policy).expect("valid");
    let norm = Normalization::fit(&whole.bounds());
    let unit: Vec<Point3> = whole.positions().iter().map(|q| norm.to_unit(q)).collect();
    let tree = Octree::with_leaf_size(&unit, QUERY_LEAF_SIZE);
    One {
        vals,
        policy,
        whole,
        unit,
        tree,
    }
}

/// Every rank's part evaluates in its slab as the one-process field does (value and
/// gradient bits, at points inside and beyond the domain box in `x` and `y`), keeps the
/// nodes the one-process part for its region keeps, and the own counts add up to the whole
/// field's; bad region lists are the same error on every rank.
pub fn check(world: &SimpleCommunicator, bad: &mut Vec<String>) {
    let (rank, size) = (world.rank() as usize, world.size() as usize);
    let mine = |n: usize| (rank * n / size)..((rank + 1) * n / size);
    let options = MpuOptions::default();
    for (name, pts, p) in sets() {
        let One {
            vals,
            policy,
            whole,
            unit,
            tree,
        } = one_process(&pts);
        let domain = BinningGrid::new(&tree, &p.binning)
            .expect("a grid")
            .bounds();
        let field = MpuField::from_octree(&tree, whole.values(), &p, &options).expect("a field");
        let regions = slabs(&domain, size);
        let r = mine(pts.len());
        let mut share = Share::new(&pts[r.clone()], &vals[r]);
        share.duplicates = policy;
        let got = match distributed::build_share_part(world, share, &[0.3], &p, &options, &regions)
        {
            Ok(got) => got,
            Err(e) => {
                bad.push(format!("{name}: {e:?}"));
                continue;
            }
        };
        let region = &regions[rank];
        // the value and gradient bits inside the slab (x and y beyond the box too)
        let (lo, hi) = (region.reach[0].min.z, region.reach[0].max.z);
        let mut differ = 0usize;
        let probes = 400usize;
        for (k, q) in datasets::uniform_cube(probes, 11 + rank as u64)
            .iter()
            .enumerate()
        {
            let x = Point3::new(
                domain.min.x - 0.1 + q.x * (domain.max.x - domain.min.x + 0.2),
                domain.min.y - 0.1 + q.y * (domain.max.y - domain.min.y + 0.2),
                if k == 0 { lo } else { lo + q.z * (hi - lo) },
            );
            if bits(&got.field, &x) != bits(&field, &x) {
                differ += 1;
            }
        }
        // and at the data points in the slab
        let inside: Vec<&Point3> = unit.iter().filter(|q| (lo..=hi).contains(&q.z)).collect();
        let differ_at_data = inside
            .iter()
            .filter(|q| bits(&got.field, q) != bits(&field, q))
            .count();
        if differ + differ_at_data > 0 {
            bad.push(format!(
                "{name}: the part differs from the one-process field at {differ} of {probes} \
                 points of its slab and {differ_at_data} of its {} data points",
                inside.len()
            ));
        }
        // the nodes of the one-process part for the same region, in the same order
        let direct =
            MpuField::from_octree_in_region(&tree, whole.values(), &p, &options, None, region)
                .expect("a part");
        let spheres = |f: &MpuField| f.node_spheres().collect::<Vec<_>>();
        if spheres(&got.field) != spheres(&direct) {
            bad.push(format!(
                "{name}: the part keeps {} nodes, the one-process part {}",
                got.field.stats().local_count,
                direct.stats().local_count
            ));
        }
        let local = sum(world, got.field.owned().local as u64);
        let fallbacks = sum(world, got.field.owned().fallbacks as u64);
        let s = field.stats();
        if (local, fallbacks) != (s.local_count as u64, s.fallbacks as u64) {
            bad.push(format!(
                "{name}: the parts own {local} nodes ({fallbacks} fallbacks), the field has {} \
                 ({})",
                s.local_count, s.fallbacks
            ));
        }
        if rank == 0 {
            println!(
                "{name}: rank 0's part keeps {} of {} nodes, {} with fits from other ranks \
                 ({} bytes of fits sent)",
                got.field.stats().local_count,
                s.local_count,
                got.imported,
                got.fit_bytes_sent
            );
        }
    }
    check_errors(world, bad);
    check_run_parts(world, bad);
    check_windows(world, bad);
}

/// The points of a rank's stencil windows (`distributed::window_points`): every cell of its
/// windows lists the one-process grid's points and values, in order, and the rank holds no
/// other point.
fn check_windows(world: &SimpleCommunicator, bad: &mut Vec<String>) {
    use isoscatter::mesh::StencilPlan;
    let (rank, size) = (world.rank() as usize, world.size() as usize);
    let mine = |n: usize| (rank * n / size)..((rank + 1) * n / size);
    for (name, pts, p) in sets() {
        let one = one_process(&pts);
        let (unit, whole) = (&one.unit, &one.whole);
        let grid = BinningGrid::new(&one.tree, &p.binning).expect("a grid");
        let plan = StencilPlan::new(&grid, p.stencil_width);
        let r = mine(pts.len());
        let mut share = Share::new(&pts[r.clone()], &one.vals[r]);
        share.duplicates = one.policy;
        let got = match distributed::window_points(world, share, &[0.3], &p) {
            Ok(g) => g,
            Err(e) => {
                bad.push(format!("windows, {name}: {e:?}"));
                continue;
            }
        };
        let boxes = distributed::window_cells(&plan, got.plan.ranges[rank].clone());
        let mut listed = 0usize;
        let mut differ = 0usize;
        for b in &boxes {
            for k in b[2].clone() {
                for j in b[1].clone() {
                    for i in b[0].clone() {
                        let c = [i, j, k];
                        let one: Vec<[u64; 4]> = grid
                            .cell_points(c)
                            .iter()
                            .map(|&q| {
                                let u = unit[q as usize];
                                [u.x, u.y, u.z, whole.values()[q as usize]].map(f64::to_bits)
                            })
                            .collect();
                        let here: Vec<[u64; 4]> = got
                            .grid
                            .cell_points(c)
                            .iter()
                            .map(|&q| {
                                let u = got.unit[q as usize];
                                [u.x, u.y, u.z, got.values[q as usize]].map(f64::to_bits)
                            })
                            .collect();
                        listed += here.len();
                        if one != here {
                            differ += 1;
                        }
                    }
                }
            }
        }
        if differ > 0 {
            bad.push(format!(
                "windows, {name}: {differ} cells of rank {rank}'s windows list other points \
                 than one process's"
            ));
        }
        // the windows of overlapping boxes are counted once each: the rank holds exactly
        // the points of its windows' cells
        let distinct: usize = (0..grid.cell_count())
            .map(|i| grid.coords(i))
            .filter(|c| boxes.iter().any(|b| (0..3).all(|a| b[a].contains(&c[a]))))
            .map(|c| grid.cell_points(c).len())
            .sum();
        if got.unit.len() != distinct || listed < distinct {
            bad.push(format!(
                "windows, {name}: rank {rank} holds {} points, its windows' cells {distinct}",
                got.unit.len()
            ));
        }
        if rank == 0 {
            println!(
                "windows, {name}: rank 0 holds {} points of its windows ({} received)",
                got.unit.len(),
                got.received
            );
        }
    }
}

/// The parts of a run's regions ([`distributed::build_run_part`]): the regions are those
/// one process draws from the run's grid (with the safe first margin), and each part keeps
/// the nodes the run's own part keeps and evaluates as the whole field does in its region.
fn check_run_parts(world: &SimpleCommunicator, bad: &mut Vec<String>) {
    use isoscatter::contour::ContourParams;
    use isoscatter::distributed::{region, FirstMargin};
    use isoscatter::mesh::StencilPlan;
    use isoscatter::{Options, Sink, SinkError, SurfacePoint};
    struct Count;
    impl Sink for Count {
        fn points(&mut self, _: &[SurfacePoint]) -> Result<(), SinkError> {
            Ok(())
        }
    }
    let (rank, size) = (world.rank() as usize, world.size() as usize);
    let mine = |n: usize| (rank * n / size)..((rank + 1) * n / size);
    let c = Point3::new(0.5, 0.5, 0.5);
    let iso = [0.3];
    let mut fixed = Params::default();
    fixed.binning = isoscatter::core::BinningRule::fixed(4);
    let sets = [
        (
            "clustered",
            datasets::clustered_cube(9000, 4),
            Params::default(),
        ),
        ("a fixed level", datasets::uniform_cube(6000, 2), fixed),
    ];
    let options = MpuOptions::default();
    for (name, pts, p) in sets {
        let vals: Vec<f64> = pts.iter().map(|q| (q - c).norm()).collect();
        let whole = ScatteredData::new(pts.clone(), vals.clone()).expect("valid");
        let norm = Normalization::fit(&whole.bounds());
        let unit: Vec<Point3> = whole.positions().iter().map(|q| norm.to_unit(q)).collect();
        let tree = Octree::with_leaf_size(&unit, QUERY_LEAF_SIZE);
        let grid = BinningGrid::new(&tree, &p.binning).expect("a grid");
        let plan = StencilPlan::new(&grid, p.stencil_width);
        let (.., ranges, _) = crate::one_process_plan(&whole, &iso, &p, size);
        let cell = grid.cell_size();
        let side = (p.stencil_width.max(2) - 1) as f64 * cell;
        let mut cp = ContourParams::for_cell_size(cell);
        cp.tolerance = p.newton_tol;
        cp.max_iterations = p.newton_max_iterations;
        let margin = region::margin(&cp, cell, side);
        let want = region::regions(&grid, &plan, &ranges, margin);
        let field = MpuField::from_octree(&tree, whole.values(), &p, &options).expect("a field");
        let r = mine(pts.len());
        let got = distributed::build_run_part(
            world,
            Share::new(&pts[r.clone()], &vals[r.clone()]),
            &iso,
            &p,
            &options,
            None,
            FirstMargin::Safe,
        );
        let got = match got {
            Ok(g) => g,
            Err(e) => {
                bad.push(format!("run part, {name}: {e:?}"));
                continue;
            }
        };
        if got.region != want[rank] {
            bad.push(format!(
                "run part, {name}: region {:?}, one process draws {:?}",
                got.region, want[rank]
            ));
        }
        // the nodes the run's own part keeps
        let run = distributed::extract_share_into(
            world,
            Share::new(&pts[r.clone()], &vals[r]),
            &iso,
            &p,
            &mut Count,
            Options::default(),
            Default::default(),
        );
        match run {
            Ok(out) => {
                let kept = got.field.stats().local_count as u64;
                if out.ranks[rank].local_rbfs != kept {
                    bad.push(format!(
                        "run part, {name}: {kept} nodes, the run's part {}",
                        out.ranks[rank].local_rbfs
                    ));
                }
            }
            Err(e) => bad.push(format!("run part, {name}: the run: {e:?}")),
        }
        let region = &got.region;
        let differ = unit
            .iter()
            .filter(|q| region.contains(q))
            .filter(|q| bits(&got.field, q) != bits(&field, q))
            .count();
        if differ > 0 {
            bad.push(format!(
                "run part, {name}: differs from the whole field at {differ} data points of \
                 its region"
            ));
        }
    }
}

/// A region list of the wrong length (on every rank, or on the last alone), and one that
/// differs on the last rank: the same error on every rank, no hang.
fn check_errors(world: &SimpleCommunicator, bad: &mut Vec<String>) {
    let (rank, size) = (world.rank() as usize, world.size() as usize);
    let pts = datasets::uniform_cube(2000, 8);
    let vals: Vec<f64> = pts.iter().map(|q| q.x).collect();
    let r = (rank * pts.len() / size)..((rank + 1) * pts.len() / size);
    let (p, options) = (Params::default(), MpuOptions::default());
    let domain = Aabb::new(Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 1.0, 1.0));
    let short = slabs(&domain, size + 1);
    let share = Share::new(&pts[r.clone()], &vals[r.clone()]);
    match distributed::build_share_part(world, share, &[0.5], &p, &options, &short) {
        Err(DistributedError::Pipeline { rank: at, .. }) if at == rank => {}
        other => bad.push(format!("{} regions: {other:?}", size + 1)),
    }
    if size > 1 {
        let mut regions = slabs(&domain, size);
        if rank == size - 1 {
            regions[0].reach[0].min.z -= 0.01;
        }
        let share = Share::new(&pts[r.clone()], &vals[r.clone()]);
        match distributed::build_share_part(world, share, &[0.5], &p, &options, &regions) {
            Err(DistributedError::InputMismatch { rank: at, .. }) if at == size - 1 => {}
            other => bad.push(format!("regions differing on the last rank: {other:?}")),
        }
        // a list of the wrong length on the last rank alone: no rank waits for it
        let regions = slabs(&domain, if rank == size - 1 { size + 1 } else { size });
        let share = Share::new(&pts[r.clone()], &vals[r]);
        match distributed::build_share_part(world, share, &[0.5], &p, &options, &regions) {
            Err(DistributedError::InputMismatch { rank: at, .. }) if at == size - 1 => {}
            other => bad.push(format!("a longer list on the last rank: {other:?}")),
        }
    }
}
