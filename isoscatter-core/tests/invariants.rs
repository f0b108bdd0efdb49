//! Property tests of the octree, the binning grid, normalization and data validation.

use approx::assert_relative_eq;
use isoscatter_core::{
    datasets, Aabb, BinningGrid, BinningRule, Normalization, Octree, Point3, ScatteredData,
    MAX_DEPTH,
};
use proptest::prelude::*;

/// Point sets of several shapes: uniform, clustered, lattice (with ties on cell faces), shell.
fn point_set() -> impl Strategy<Value = Vec<Point3>> {
    (0usize..4, 8usize..600, any::<u64>()).prop_map(|(kind, n, seed)| match kind {
        0 => datasets::uniform_cube(n, seed),
        1 => datasets::clustered_cube(n, seed),
        2 => {
            // A lattice subset: coordinates k/8 fall exactly on cell faces.
            let mut r = datasets::Rng::new(seed);
            (0..n)
                .map(|_| {
                    Point3::new(
                        r.below(9) as f64 / 8.0,
                        r.below(9) as f64 / 8.0,
                        r.below(9) as f64 / 8.0,
                    )
                })
                .collect()
        }
        _ => datasets::shell(n, seed),
    })
}

fn unit_data(points: Vec<Point3>) -> Option<(ScatteredData, Normalization, Vec<Point3>)> {
    let vals = points.iter().map(|p| p.x + 2.0 * p.y - p.z).collect();
    let data = ScatteredData::new(points, vals).ok()?;
    let norm = Normalization::fit(&data.bounds());
    let unit = data.positions().iter().map(|p| norm.to_unit(p)).collect();
    Some((data, norm, unit))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn every_point_in_exactly_one_leaf(points in point_set()) {
        let Some((_, _, unit)) = unit_data(points) else { return Ok(()) };
        let tree = Octree::new(&unit);
        prop_assert_eq!(tree.sanity_check(), Ok(()));
        prop_assert_eq!(Octree::with_leaf_size(&unit, 8).sanity_check(), Ok(()));
        let mut owner = vec![0usize; unit.len()];
        for n in tree.nodes().iter().filter(|n| n.is_leaf()) {
            for i in n.range() {
                owner[i] += 1;
                prop_assert!(n.cube().contains(&tree.points()[i]));
            }
            // At most one point per leaf, except at the depth cap.
            prop_assert!(n.count() <= 1 || n.level() == MAX_DEPTH);
        }
        prop_assert!(owner.iter().all(|&c| c == 1));
        // leaf_containing agrees.
        for (pos, &orig) in tree.order().iter().enumerate() {
            let leaf = tree.leaf_containing(&unit[orig as usize]);
            prop_assert!(tree.node(leaf).range().contains(&pos));
        }
    }

    #[test]
    fn node_ranges_nest(points in point_set()) {
        let Some((_, _, unit)) = unit_data(points) else { return Ok(()) };
        let tree = Octree::new(&unit);
        let root = tree.node(tree.root());
        prop_assert_eq!(root.range(), 0..unit.len());
        for id in tree.depth_first() {
            let n = tree.node(id);
            if let Some(ch) = n.children() {
                let mut next = n.range().start;
                for c in ch {
                    let c = tree.node(c);
                    prop_assert_eq!(c.range().start, next);
                    next = c.range().end;
                    prop_assert_eq!(c.level(), n.level() + 1);
                    let (cb, nb) = (c.cube(), n.cube());
                    prop_assert!(nb.contains(&cb.min) && nb.contains(&cb.max));
                }
                prop_assert_eq!(next, n.range().end);
            }
        }
    }

    #[test]
    fn binning_grid_cells_and_layer(points in point_set(), fixed in proptest::option::of(0u8..6)) {
        let Some((_, _, unit)) = unit_data(points) else { return Ok(()) };
        let tree = Octree::new(&unit);
        let rule = fixed.map(BinningRule::fixed).unwrap_or_default();
        let grid = BinningGrid::new(&tree, &rule).unwrap();
        prop_assert_eq!(grid.sanity_check(&unit), Ok(()));
        let dims = grid.dims();
        let mut seen = 0;
        for k in 0..dims[2] {
            for j in 0..dims[1] {
                for i in 0..dims[0] {
                    let c = [i, j, k];
                    let pts = grid.cell_points(c);
                    if grid.is_layer(c) {
                        prop_assert!(pts.is_empty(), "layer cell {:?} holds points", c);
                    }
                    for &p in pts {
                        prop_assert!(grid.cell_box(c).contains(&unit[p as usize]));
                        prop_assert_eq!(grid.cell_of(&unit[p as usize]), Some(c));
                    }
                    seen += pts.len();
                    prop_assert_eq!(grid.count(grid.index(c)) == 0,
                        grid.empty_cells().binary_search(&(grid.index(c) as u32)).is_ok());
                }
            }
        }
        prop_assert_eq!(seen, unit.len());
        // Exactly one layer: the interior cells' box holds the data box, and the layer
        // touches it (removing the layer's inner side would cut the data box).
        let data_box = Aabb::from_points(&unit).unwrap();
        let s = grid.cell_size();
        let b = grid.bounds();
        let inner = Aabb::new(b.min + nalgebra::Vector3::repeat(s), b.max - nalgebra::Vector3::repeat(s));
        prop_assert!(inner.contains(&data_box.min) && inner.contains(&data_box.max));
        for a in 0..3 {
            prop_assert!(data_box.min[a] < inner.min[a] + s);
            prop_assert!(data_box.max[a] >= inner.max[a] - s);
        }
        let t = grid.covered_box();
        prop_assert!(t.contains(&data_box.min) && t.contains(&data_box.max));
        if let Some(l) = fixed {
            prop_assert_eq!(grid.level(), l);
        }
    }

    #[test]
    fn normalization_round_trips(points in point_set(), scale in -6.0f64..6.0, shift in -1e3f64..1e3) {
        let k = 10f64.powf(scale);
        let world: Vec<Point3> = points.iter().map(|p| Point3::from(p.coords * k).map(|c| c + shift)).collect();
        let Some(b) = Aabb::from_points(&world) else { return Ok(()) };
        let n = Normalization::fit(&b);
        let ext = b.extent().max();
        for p in &world {
            let u = n.to_unit(p);
            prop_assert!((0..3).all(|a| (-1e-12..=1.0 + 1e-12).contains(&u[a])));
            let back = n.to_world(&u);
            for a in 0..3 {
                assert_relative_eq!(back[a], p[a], epsilon = 1e-12 * (ext + shift.abs()));
            }
        }
        if ext > 0.0 {
            assert_relative_eq!(n.aabb_to_unit(&b).extent().max(), 1.0, epsilon = 1e-12);
        }
    }

    #[test]
    fn duplicates_are_counted(points in point_set(), dup in 0usize..50, seed in any::<u64>()) {
        let mut r = datasets::Rng::new(seed);
        let mut p = points.clone();
        let mut v: Vec<f64> = (0..p.len()).map(|i| i as f64).collect();
        for _ in 0..dup {
            let i = r.below(points.len());
            p.push(points[i]);
            v.push(v[i]);
        }
        let distinct = {
            let mut k: Vec<[u64; 3]> = points.iter().map(|q| [q.x.to_bits(), q.y.to_bits(), q.z.to_bits()]).collect();
            k.sort_unstable();
            k.dedup();
            k.len()
        };
        if let Ok(d) = ScatteredData::new(p.clone(), v) {
            prop_assert_eq!(d.len(), distinct);
            prop_assert_eq!(d.duplicates().merged, p.len() - distinct);
            prop_assert_eq!(d.duplicates().given, p.len());
        }
    }
}

#[test]
fn buckyball_sized_uniform_data_matches_the_paper() {
    // The paper's buckyball: 20,000 uniform random samples, 4,096 local RBFs, 31 empty cells.
    // The median rule gives l_b = 4 (16³ cells, ~4.9 points each), so about
    // 4096 · e^(-4.88) ≈ 31 cells are expected to be empty.
    let pts = datasets::uniform_cube(20_000, 42);
    let (_, _, unit) = unit_data(pts).unwrap();
    let tree = Octree::new(&unit);
    let grid = BinningGrid::new(&tree, &BinningRule::paper()).unwrap();
    assert_eq!(grid.level(), 4);
    assert_eq!(grid.dims(), [18, 18, 18]);
    let empty = grid.interior_empty_count();
    assert!((10..=60).contains(&empty), "{empty} empty cells");
}
