//! The window plan: the 2×2×2 cover condition on every grid size from 3 to 12 cells per side
//! (odd and even, mixed per axis), its negative controls, and the half-open ownership rule.

use isoscatter_core::{BinningGrid, BinningRule, Octree, Point3};
use isoscatter_mesh::internals::axis_windows;
use isoscatter_mesh::StencilPlan;
use proptest::prelude::*;
use std::ops::Range;

/// A binning grid of exactly `dims` cells per axis (the layer included): two points at level 4
/// spanning `dims - 2` cells per axis.
fn grid_with_dims(dims: [usize; 3]) -> BinningGrid {
    let s = 1.0 / 16.0;
    let lo = Point3::new(2.5 * s, 2.5 * s, 2.5 * s);
    let hi = Point3::from([0, 1, 2].map(|a| (2.0 + (dims[a] - 3) as f64 + 0.5) * s));
    let tree = Octree::new(&[lo, hi]);
    let g = BinningGrid::new(&tree, &BinningRule::fixed(4)).unwrap();
    assert_eq!(g.dims(), dims);
    g
}

/// Brute force, independent of the plan's own check: mark every 2×2×2 block lying inside some
/// stencil's window, return the first unmarked block.
fn brute_uncovered(dims: [usize; 3], windows: &[[Range<usize>; 3]]) -> Option<[usize; 3]> {
    let b = [dims[0] - 1, dims[1] - 1, dims[2] - 1];
    let mut covered = vec![false; b[0] * b[1] * b[2]];
    for w in windows {
        for k in w[2].start..w[2].end.saturating_sub(1) {
            for j in w[1].start..w[1].end.saturating_sub(1) {
                for i in w[0].start..w[0].end.saturating_sub(1) {
                    covered[i + b[0] * (j + b[1] * k)] = true;
                }
            }
        }
    }
    covered
        .iter()
        .position(|&c| !c)
        .map(|i| [i % b[0], (i / b[0]) % b[1], i / (b[0] * b[1])])
}

fn windows_of(plan: &StencilPlan) -> Vec<[Range<usize>; 3]> {
    (0..plan.len()).map(|id| plan.window(id)).collect()
}

#[test]
fn axis_windows_cover_every_pair_exactly_once() {
    for w in 2..=6 {
        for n in 2..=40 {
            let ws = axis_windows(n, w);
            assert_eq!(ws[0].start, 0);
            assert_eq!(ws.last().unwrap().end, n, "n {n} w {w}");
            for r in &ws {
                assert!(
                    r.end <= n && r.len() >= 2 && r.len() <= w,
                    "n {n} w {w}: {r:?}"
                );
            }
            // Consecutive windows share exactly one cell (stride w − 1).
            for p in ws.windows(2) {
                assert_eq!(p[1].start + 1, p[0].end, "n {n} w {w}: {ws:?}");
                assert_eq!(p[0].len(), w);
            }
            // Every pair of neighbouring cells in exactly one window.
            for k in 0..n - 1 {
                let hits = ws.iter().filter(|r| r.start <= k && k + 2 <= r.end).count();
                assert_eq!(hits, 1, "n {n} w {w} pair {k}: {ws:?}");
            }
        }
    }
}

#[test]
fn cover_condition_on_every_grid_from_3_to_12_per_side() {
    for w in [2, 3, 4, 5] {
        for nx in 3..=12 {
            for ny in 3..=12 {
                for nz in 3..=12 {
                    let dims = [nx, ny, nz];
                    let g = grid_with_dims(dims);
                    let plan = StencilPlan::new(&g, w);
                    let ws = windows_of(&plan);
                    assert_eq!(brute_uncovered(dims, &ws), None, "dims {dims:?} w {w}");
                    assert_eq!(plan.uncovered_block(), None, "dims {dims:?} w {w}");
                    assert_eq!(plan.sanity_check(), Ok(()), "dims {dims:?} w {w}");
                    // No stencil is wasted: every window holds a block no earlier one holds.
                    assert_eq!(
                        plan.counts(),
                        [0, 1, 2].map(|a| (dims[a] - 2) / (w - 1) + 1),
                        "dims {dims:?} w {w}"
                    );
                }
            }
        }
    }
}

/// Negative control 1: windows of width w at stride w (no shared cell) leave pairs uncovered,
/// and both checks see it.
#[test]
fn negative_control_non_overlapping_windows_are_detected() {
    let mut detected = 0;
    for w in [2, 3, 4] {
        for n in 3..=12 {
            let dims = [n, n, n];
            let g = grid_with_dims(dims);
            let axis: Vec<Range<usize>> = (0..n)
                .step_by(w)
                .map(|s| s..(s + w).min(n))
                .filter(|r| r.len() >= 2)
                .collect();
            let plan = StencilPlan::from_windows(&g, [axis.clone(), axis.clone(), axis]).unwrap();
            let brute = brute_uncovered(dims, &windows_of(&plan));
            assert_eq!(
                brute.is_some(),
                plan.uncovered_block().is_some(),
                "n {n} w {w}"
            );
            // windows that share no cell leave the pairs between them uncovered, and their
            // owned intervals do not meet
            assert_eq!(brute.is_some(), plan.sanity_check().is_err(), "n {n} w {w}");
            if n > w {
                // The pair (w − 1, w) straddles two windows.
                assert!(brute.is_some(), "n {n} w {w}");
                detected += 1;
            }
        }
    }
    assert!(detected > 20);
}

/// Negative control 2: the paper's loop without the fix, 3×3×3 windows centred at odd cells
/// 1, 3, 5, … that fit whole (the last window dropped), fails on exactly the even sides.
#[test]
fn negative_control_dropping_the_last_window_fails_on_even_sides() {
    for n in 3..=12 {
        let axis: Vec<Range<usize>> = (1..n - 1).step_by(2).map(|c| c - 1..c + 2).collect();
        let g = grid_with_dims([n, 5, 5]);
        let full = axis_windows(5, 3);
        let plan = StencilPlan::from_windows(&g, [axis, full.clone(), full]).unwrap();
        let brute = brute_uncovered([n, 5, 5], &windows_of(&plan));
        assert_eq!(brute, plan.uncovered_block());
        assert_eq!(brute.is_some(), plan.sanity_check().is_err(), "n {n}");
        if n % 2 == 0 {
            assert_eq!(brute, Some([n - 2, 0, 0]), "n {n}");
        } else {
            assert_eq!(brute, None, "n {n}");
        }
    }
}

#[test]
fn hand_made_windows_are_validated() {
    let g = grid_with_dims([6, 6, 6]);
    let ok = axis_windows(6, 3);
    let bad = |ax: Vec<Range<usize>>| {
        StencilPlan::from_windows(&g, [ok.clone(), ax, ok.clone()]).is_err()
    };
    assert!(bad(vec![]));
    assert!(bad(vec![0..3, 2..7]));
    assert!(bad(vec![0..1, 1..6]));
    assert!(bad(vec![2..5, 0..3]));
    assert!(!bad(vec![0..3, 2..6]));
}

#[test]
fn owned_boxes_tile_the_covered_box() {
    for w in [2, 3, 4] {
        for dims in [[3, 3, 3], [4, 5, 6], [12, 7, 10], [9, 12, 11]] {
            let g = grid_with_dims(dims);
            let t = g.covered_box();
            let plan = StencilPlan::new(&g, w);
            let vol = |b: &isoscatter_core::Aabb| b.extent().iter().product::<f64>();
            let total: f64 = (0..plan.len()).map(|id| vol(&plan.owned_box(id))).sum();
            approx::assert_relative_eq!(total, vol(&t), max_relative = 1e-12);
            for id in 0..plan.len() {
                let b = plan.owned_box(id);
                // From the centre of the first corner cell to the centre of the last.
                let cc = plan.corner_cells(id);
                assert_eq!(b.min, g.cell_center(cc[0]));
                assert_eq!(b.max, g.cell_center(cc[7]));
                assert!(t.contains(&b.min) && t.contains(&b.max));
                // Interiors pairwise disjoint (with the volume sum: a tiling).
                for other in id + 1..plan.len() {
                    let o = plan.owned_box(other);
                    let overlap = (0..3).all(|a| b.min[a] < o.max[a] && o.min[a] < b.max[a]);
                    assert!(!overlap, "{dims:?} w {w}: {id} and {other}");
                }
            }
        }
    }
}

/// Points on the faces, edges and corners shared by owned boxes, on ∂T, and outside T.
#[test]
fn half_open_rule_gives_every_point_of_t_exactly_one_owner() {
    for w in [2, 3, 4] {
        let g = grid_with_dims([8, 9, 6]);
        let t = g.covered_box();
        let plan = StencilPlan::new(&g, w);
        // Every combination of owned-box boundary coordinates and midpoints.
        let coords: [Vec<f64>; 3] = [0, 1, 2].map(|a| {
            let mut v: Vec<f64> = plan
                .axis(a)
                .iter()
                .map(|r| g.cell_center([r.start; 3])[a])
                .collect();
            v.push(t.max[a]);
            let mids: Vec<f64> = v.windows(2).map(|p| 0.5 * (p[0] + p[1])).collect();
            v.extend(mids);
            v
        });
        let mut n = 0;
        for &x in &coords[0] {
            for &y in &coords[1] {
                for &z in &coords[2] {
                    let p = Point3::new(x, y, z);
                    let owners: Vec<usize> =
                        (0..plan.len()).filter(|&id| plan.owns(id, &p)).collect();
                    assert_eq!(owners.len(), 1, "w {w} {p:?}: {owners:?}");
                    assert_eq!(plan.owner_of(&p), Some(owners[0]));
                    n += 1;
                }
            }
        }
        assert!(n > 100);
        let eps = 1e-12;
        for p in [
            Point3::new(t.min.x - eps, t.center().y, t.center().z),
            Point3::new(t.center().x, t.max.y + eps, t.center().z),
            Point3::new(t.center().x, t.center().y, f64::NAN),
        ] {
            assert_eq!(plan.owner_of(&p), None);
            assert!((0..plan.len()).all(|id| !plan.owns(id, &p)));
        }
    }
}

#[test]
fn stencils_containing_a_cell_match_brute_force() {
    let g = grid_with_dims([11, 6, 9]);
    let dims = g.dims();
    for w in [2, 3, 4] {
        let plan = StencilPlan::new(&g, w);
        let mut out = Vec::new();
        for k in 0..dims[2] {
            for j in 0..dims[1] {
                for i in 0..dims[0] {
                    plan.stencils_containing([i, j, k], &mut out);
                    let brute: Vec<usize> = (0..plan.len())
                        .filter(|&id| {
                            let r = plan.window(id);
                            r[0].contains(&i) && r[1].contains(&j) && r[2].contains(&k)
                        })
                        .collect();
                    assert_eq!(out, brute);
                    assert!(!out.is_empty());
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    #[test]
    fn random_points_of_t_have_one_owner(
        nx in 3usize..13, ny in 3usize..13, nz in 3usize..13, w in 2usize..6,
        f in proptest::array::uniform3(0.0f64..=1.0),
    ) {
        let g = grid_with_dims([nx, ny, nz]);
        let t = g.covered_box();
        let plan = StencilPlan::new(&g, w);
        let p = Point3::from([0, 1, 2].map(|a| t.min[a] + f[a] * (t.max[a] - t.min[a])));
        let owners: Vec<usize> = (0..plan.len()).filter(|&id| plan.owns(id, &p)).collect();
        prop_assert_eq!(owners.len(), 1);
        prop_assert_eq!(plan.owner_of(&p), Some(owners[0]));
        prop_assert!(plan.owned_box(owners[0]).contains(&p));
    }
}
