//! Stencil point collection: filler points, owned-box corner points, values, each synthetic
//! value evaluated once, deterministic regularization, typed errors, and the stencil sizes on
//! data that collapses the median rule (shell, slab).

use isoscatter_core::analytic::Gyroid;
use isoscatter_core::{datasets, BinningGrid, BinningRule, Octree, Point3, ScalarField, Vector3};
use isoscatter_mesh::MeshError;
use isoscatter_mesh::{StencilWorkspace, Stencils, SYNTHETIC};
use std::collections::{HashMap, HashSet};
use std::sync::Mutex;

const FIELD: Gyroid = Gyroid { period: 0.37 };

/// A field that records every point it is evaluated at.
struct Counting {
    calls: Mutex<HashMap<[u64; 3], usize>>,
}

impl Counting {
    fn new() -> Self {
        Self {
            calls: Mutex::new(HashMap::new()),
        }
    }
}

impl ScalarField for Counting {
    fn value_and_gradient(&self, p: &Point3) -> (f64, Vector3) {
        *self
            .calls
            .lock()
            .unwrap()
            .entry([p.x.to_bits(), p.y.to_bits(), p.z.to_bits()])
            .or_default() += 1;
        FIELD.value_and_gradient(p)
    }
}

fn key(p: &Point3) -> [u64; 3] {
    [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]
}

fn setup(pts: &[Point3], rule: &BinningRule) -> (BinningGrid, Vec<f64>) {
    let tree = Octree::new(pts);
    let grid = BinningGrid::new(&tree, rule).unwrap();
    let vals = pts.iter().map(|p| FIELD.value(p)).collect();
    (grid, vals)
}

fn data_sets() -> Vec<(&'static str, Vec<Point3>)> {
    vec![
        ("uniform", datasets::uniform_cube(3000, 11)),
        ("clustered", datasets::clustered_cube(3000, 12)),
        ("slab", datasets::slab(3000, 0.05, 13)),
    ]
}

#[test]
fn stencil_points_are_data_fillers_and_corners() {
    for (name, pts) in data_sets() {
        let (grid, vals) = setup(&pts, &BinningRule::default());
        for w in [2, 3, 4] {
            let st = Stencils::new(&grid, &pts, &vals, &FIELD, w)
                .unwrap()
                .without_thinning();
            let plan = st.plan();
            let mut ws = StencilWorkspace::new();
            let mut seen = vec![0usize; pts.len()];
            for id in 0..st.len() {
                st.gather(id, &mut ws).unwrap();
                assert_eq!(
                    ws.points.len(),
                    st.point_count(id),
                    "{name} w {w} stencil {id}"
                );
                assert_eq!(ws.values.len(), ws.points.len());
                assert_eq!(ws.synthetic.len(), ws.points.len());
                let win = plan.window(id);
                let mut expected_synth = HashSet::new();
                let mut expected_data = Vec::new();
                for k in win[2].clone() {
                    for j in win[1].clone() {
                        for i in win[0].clone() {
                            let c = [i, j, k];
                            let cp = grid.cell_points(c);
                            if cp.is_empty() {
                                expected_synth.insert(key(&grid.cell_center(c)));
                            } else {
                                expected_data.extend_from_slice(cp);
                            }
                            if grid.is_layer(c) {
                                assert!(cp.is_empty());
                            }
                        }
                    }
                }
                for c in plan.corner_cells(id) {
                    let centre = grid.cell_center(c);
                    let on_data = grid
                        .cell_points(c)
                        .iter()
                        .any(|&i| pts[i as usize] == centre);
                    if !on_data {
                        expected_synth.insert(key(&centre));
                    }
                }
                let mut got_data = Vec::new();
                let mut got_synth = HashSet::new();
                for q in 0..ws.points.len() {
                    if ws.synthetic[q] {
                        assert_eq!(ws.indices[q], SYNTHETIC);
                        // Valued by the field at that very point.
                        assert_eq!(ws.values[q].to_bits(), FIELD.value(&ws.points[q]).to_bits());
                        assert!(
                            got_synth.insert(key(&ws.points[q])),
                            "synthetic point twice"
                        );
                    } else {
                        let i = ws.indices[q] as usize;
                        assert_eq!(ws.points[q], pts[i]);
                        assert_eq!(ws.values[q], vals[i]);
                        got_data.push(i as u32);
                    }
                }
                assert_eq!(got_synth, expected_synth, "{name} w {w} stencil {id}");
                assert_eq!(got_data, expected_data);
                for &i in &got_data {
                    seen[i as usize] += 1;
                }
                // The owned box's 8 corners are points of the stencil.
                let b = plan.owned_box(id);
                for corner in plan.corner_cells(id).map(|c| grid.cell_center(c)) {
                    assert!(ws.points.contains(&corner));
                    assert!(b.contains(&corner));
                }
            }
            // Every data point lies in at least one stencil.
            assert!(seen.iter().all(|&n| n >= 1), "{name} w {w}");
        }
    }
}

#[test]
fn every_synthetic_value_is_evaluated_once() {
    for (name, pts) in data_sets() {
        let (grid, vals) = setup(&pts, &BinningRule::default());
        for w in [3, 4] {
            let field = Counting::new();
            let st = Stencils::new(&grid, &pts, &vals, &field, w).unwrap();
            let calls = field.calls.lock().unwrap().clone();
            assert!(
                calls.values().all(|&n| n == 1),
                "{name} w {w}: a point evaluated twice"
            );
            assert_eq!(calls.len(), st.regularization().evaluations());
            // Exactly the empty cells' centres and the non-empty corner cells' centres.
            let mut expected: HashSet<[u64; 3]> = grid
                .empty_cells()
                .iter()
                .map(|&i| key(&grid.cell_center(grid.coords(i as usize))))
                .collect();
            for id in 0..st.len() {
                for c in st.plan().corner_cells(id) {
                    expected.insert(key(&grid.cell_center(c)));
                }
            }
            let got: HashSet<[u64; 3]> = calls.keys().copied().collect();
            assert_eq!(got, expected, "{name} w {w}");
            // Gathering every stencil evaluates nothing more.
            let mut ws = StencilWorkspace::new();
            for id in 0..st.len() {
                st.gather(id, &mut ws).unwrap();
            }
            assert_eq!(field.calls.lock().unwrap().len(), calls.len());
            assert!(field.calls.lock().unwrap().values().all(|&n| n == 1));
        }
    }
}

#[test]
fn without_corner_points_only_data_and_fillers_remain() {
    let pts = datasets::clustered_cube(2000, 5);
    let (grid, vals) = setup(&pts, &BinningRule::default());
    let st = Stencils::new(&grid, &pts, &vals, &FIELD, 3)
        .unwrap()
        .without_corner_points();
    let mut ws = StencilWorkspace::new();
    for id in 0..st.len() {
        st.gather(id, &mut ws).unwrap();
        let win = st.plan().window(id);
        let cells: usize = win.iter().map(|r| r.len()).product();
        let empty_in_window = ws.synthetic.iter().filter(|&&s| s).count();
        let data: usize = ws.synthetic.iter().filter(|&&s| !s).count();
        let mut expected_empty = 0;
        let mut expected_data = 0;
        for k in win[2].clone() {
            for j in win[1].clone() {
                for i in win[0].clone() {
                    let n = grid.cell_points([i, j, k]).len();
                    expected_data += n;
                    expected_empty += (n == 0) as usize;
                }
            }
        }
        assert!(cells >= 8);
        assert_eq!(empty_in_window, expected_empty);
        assert_eq!(data, expected_data);
        assert_eq!(ws.points.len(), st.point_count(id));
    }
}

#[test]
fn regularization_is_deterministic_across_thread_counts() {
    let pts = datasets::clustered_cube(5000, 21);
    let (grid, vals) = setup(&pts, &BinningRule::default());
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let st = Stencils::new(&grid, &pts, &vals, &FIELD, 3).unwrap();
            let mut ws = StencilWorkspace::new();
            let mut all = Vec::new();
            for id in 0..st.len() {
                st.gather(id, &mut ws).unwrap();
                all.extend(ws.values.iter().map(|v| v.to_bits()));
                all.extend(ws.points.iter().flat_map(key));
            }
            (all, st.stats())
        })
    };
    let (a, sa) = run(1);
    let (b, sb) = run(4);
    assert_eq!(a, b);
    assert_eq!(sa, sb);
}

#[test]
fn bad_input_gives_typed_errors() {
    let pts = datasets::uniform_cube(500, 3);
    let (grid, vals) = setup(&pts, &BinningRule::default());
    assert!(matches!(
        Stencils::new(&grid, &pts, &vals[..10], &FIELD, 3),
        Err(MeshError::LengthMismatch {
            expected: 500,
            got: 10,
            ..
        })
    ));
    assert!(matches!(
        Stencils::new(&grid, &pts[..100], &vals[..100], &FIELD, 3),
        Err(MeshError::PointIndexOutOfRange { len: 100, .. })
    ));
    assert!(matches!(
        Stencils::new(&grid, &pts, &vals, &FIELD, 1),
        Err(MeshError::InvalidWidth(1))
    ));
    // A field that is NaN somewhere in the layer.
    let t = grid.covered_box();
    let nan = isoscatter_core::FnField::new(
        move |p: &Point3| if p.x == t.min.x { f64::NAN } else { 0.0 },
        |_: &Point3| Vector3::zeros(),
    );
    match Stencils::new(&grid, &pts, &vals, &nan, 3) {
        Err(MeshError::NonFiniteFieldValue { cell, value }) => {
            assert_eq!(cell[0], 0);
            assert!(value.is_nan());
        }
        Err(e) => panic!("wrong error {e}"),
        Ok(_) => panic!("a NaN filler was accepted"),
    }
    let st = Stencils::new(&grid, &pts, &vals, &FIELD, 3).unwrap();
    let mut ws = StencilWorkspace::new();
    assert!(matches!(
        st.gather(st.len(), &mut ws),
        Err(MeshError::StencilOutOfRange { .. })
    ));
    assert!(matches!(
        st.build(st.len() + 5, &mut ws),
        Err(MeshError::StencilOutOfRange { .. })
    ));
}

/// The l_b collapse guard: on a thin shell and a thin slab the paper's median rule gives a few
/// huge stencils; the default rule keeps every stencil local.
#[test]
fn shell_and_slab_stencils_stay_local() {
    for (name, pts) in [
        ("shell", datasets::shell(60_000, 31)),
        ("slab", datasets::slab(60_000, 0.01, 32)),
    ] {
        let rule = BinningRule::default();
        let (grid, vals) = setup(&pts, &rule);
        let st = Stencils::new(&grid, &pts, &vals, &FIELD, 3).unwrap();
        let s = st.stats();
        eprintln!("{name}: {s}");
        assert!(grid.max_cell_count() <= rule.max_points_per_cell, "{name}");
        assert!(
            s.max_points <= 27 * rule.max_points_per_cell + 8,
            "{name}: {s}"
        );
        assert!(s.max_points < 2_000, "{name}: {s}");
        assert!(s.min_points >= 8);

        // The same data under the paper's rule: the collapse the guard prevents.
        let (paper, _) = setup(&pts, &BinningRule::paper());
        let sp = Stencils::new(&paper, &pts, &vals, &FIELD, 3)
            .unwrap()
            .without_thinning()
            .stats();
        eprintln!("{name}, paper rule: {sp}");
        assert!(sp.max_points > 10_000, "{name}: {sp}");
        // Even then the default thinning bounds the stencils.
        let st = Stencils::new(&paper, &pts, &vals, &FIELD, 3)
            .unwrap()
            .stats();
        eprintln!("{name}, paper rule, thinned: {st}");
        let k = isoscatter_mesh::DEFAULT_MAX_POINTS_PER_CELL;
        assert!(st.max_points <= 27 * k + 8, "{name}: {st}");
    }
}

/// The Kuhn template for filler-only stencils: right-handed tetrahedra filling the lattice's
/// box exactly, each with an empty circumsphere (exact `insphere`): a Delaunay
/// tetrahedrization of the lattice.
#[test]
fn kuhn_template_is_a_delaunay_tetrahedrization_of_the_lattice() {
    use isoscatter_mesh::internals::kuhn_lattice_tets;
    use robust::{insphere, orient3d, Coord3D};
    for n in [[2, 2, 2], [3, 3, 3], [2, 3, 4], [4, 4, 2], [3, 2, 3]] {
        let s = 0.0625;
        let pts: Vec<Point3> = (0..n[0] * n[1] * n[2])
            .map(|i| {
                let c = [i % n[0], (i / n[0]) % n[1], i / (n[0] * n[1])];
                Point3::from(c.map(|k| (k as f64 + 0.5) * s + 0.25))
            })
            .collect();
        let tets = kuhn_lattice_tets(n);
        assert_eq!(tets.len(), 6 * (n[0] - 1) * (n[1] - 1) * (n[2] - 1));
        let mut volume = 0.0;
        let c = |p: &Point3| Coord3D {
            x: p.x,
            y: p.y,
            z: p.z,
        };
        for t in &tets {
            let [a, b, cc, d] = t.map(|i| pts[i as usize]);
            let v = (b - a).dot(&(cc - a).cross(&(d - a))) / 6.0;
            assert!(v > 0.0, "{n:?}: {t:?} not right-handed");
            volume += v;
            // robust's insphere is positive inside for robust-positive (left-handed) order.
            let (p0, p1, p2, p3) = (c(&a), c(&b), c(&d), c(&cc));
            assert!(orient3d(p0, p1, p2, p3) > 0.0);
            for e in &pts {
                assert!(insphere(p0, p1, p2, p3, c(e)) <= 0.0, "{n:?}: {e:?} inside");
            }
        }
        let box_volume: f64 = n.iter().map(|&k| (k - 1) as f64 * s).product();
        approx::assert_relative_eq!(volume, box_volume, max_relative = 1e-12);
    }
}

/// Thinning crowded cells keeps at most k points per cell, at least one, and point counts in
/// step with what is gathered.
#[test]
fn thinning_caps_points_per_cell() {
    let pts = datasets::clustered_cube(20_000, 8);
    let (grid, vals) = setup(&pts, &BinningRule::default());
    assert!(grid.max_cell_count() > 16);
    let st = Stencils::new(&grid, &pts, &vals, &FIELD, 3)
        .unwrap()
        .with_max_points_per_cell(16);
    let full = Stencils::new(&grid, &pts, &vals, &FIELD, 3)
        .unwrap()
        .without_thinning();
    let mut ws = StencilWorkspace::new();
    let mut max_data = 0;
    for id in 0..st.len() {
        st.gather(id, &mut ws).unwrap();
        assert_eq!(ws.points.len(), st.point_count(id));
        assert!(st.point_count(id) <= full.point_count(id));
        let data = ws.synthetic.iter().filter(|&&s| !s).count();
        let cells: usize = st.plan().window(id).iter().map(|r| r.len()).product();
        assert!(data <= 16 * cells);
        max_data = max_data.max(data);
        // Distinct data points only.
        let mut idx: Vec<u32> = ws
            .indices
            .iter()
            .copied()
            .filter(|&i| i != SYNTHETIC)
            .collect();
        idx.sort_unstable();
        assert!(idx.windows(2).all(|w| w[0] < w[1]));
    }
    let s = st.stats();
    assert!(s.thinned_points > 0);
    assert_eq!(full.stats().thinned_points, 0);
    assert!(s.max_points < full.stats().max_points);
    assert!(max_data > 16);
}

/// The default cap: cells above it are thinned to it, the others untouched.
#[test]
fn default_thinning_touches_only_crowded_cells() {
    use isoscatter_mesh::DEFAULT_MAX_POINTS_PER_CELL as K;
    let pts = datasets::clustered_cube(60_000, 14);
    let (grid, vals) = setup(&pts, &BinningRule::fixed(4));
    let st = Stencils::new(&grid, &pts, &vals, &FIELD, 3).unwrap();
    assert_eq!(st.max_points_per_cell(), Some(K));
    assert!(grid.max_cell_count() > K, "{}", grid.max_cell_count());
    let expected: usize = (0..grid.cell_count())
        .map(|i| grid.count(i).saturating_sub(K))
        .sum();
    assert_eq!(st.stats().thinned_points, expected);
    let mut ws = StencilWorkspace::new();
    for id in (0..st.len()).step_by(5) {
        st.gather(id, &mut ws).unwrap();
        let win = st.plan().window(id);
        for k in win[2].clone() {
            for j in win[1].clone() {
                for i in win[0].clone() {
                    let cp = grid.cell_points([i, j, k]);
                    let got = cp.iter().filter(|&&p| ws.indices.contains(&p)).count();
                    assert_eq!(got, cp.len().min(K));
                }
            }
        }
    }
}
